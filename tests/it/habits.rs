//! Habit learning: a planted reward recovered, feature expectations against hand calculation,
//! the regularity filter on injected irregular behaviour, clustering of duplicated dimensions,
//! the baselines, and degenerate logs.

use habitbot::habits::basis::{Basis, BasisKind, Coding, Discount, DiscountConfig};
use habitbot::habits::cells::Cell;
use habitbot::habits::clusters::{Abstraction, ClusterConfig, CueCluster, EdgesAt};
use habitbot::habits::footprints::Sample;
use habitbot::habits::learn::Fits;
use habitbot::habits::model::SettingChoices;
use habitbot::habits::regularity::{RegularityConfig, filter};
use habitbot::habits::state::{Dimension, DimensionKind, View};
use habitbot::habits::transitions::{TransitionConfig, Transitions};
use habitbot::habits::{FitReport, HabitModel, LearnConfig, LearnError, LearnReport, Learned, Learner, Method};
use habitbot::obslog::{ObservationRecord, Percept};
use habitbot::vocab::DoorState;
use habitbot::vocab::OutdoorState;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One patrol's record: weather, then the objects as given, occupant seen or not.
fn record(time_secs: f64, weather: [f32; 4], objects: Vec<(&str, Percept)>, seen: bool) -> ObservationRecord {
    ObservationRecord {
        time_secs,
        local_time: None,
        weather: OutdoorState {
            temperature_c: weather[0],
            humidity_pct: weather[1],
            wind_mps: weather[2],
            rain_mm: Some(weather[3]),
        }
        .into(),
        cues: Vec::new(),
        objects: objects.into_iter().map(|(n, p)| (n.to_string(), Some(p))).collect(),
        occupant: seen.then_some(habitbot::vocab::Point::new(0.0, 0.0)),
        robot_changes: Vec::new(),
    }
}

fn door(level: usize) -> Percept {
    let state = [DoorState::Closed, DoorState::HalfOpen, DoorState::Open][level];
    Percept::Door { state, angle_deg: 45.0 * level as f32, confidence: 1.0 }
}

fn switch(on: bool) -> Percept {
    Percept::Switch { on, confidence: 1.0 }
}

fn thermometer(reading_c: f32) -> Percept {
    Percept::Thermometer { reading_c, confidence: 1.0 }
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| (*s).to_string()).collect()
}

fn learn(objects: &[&str], records: &[ObservationRecord], method: Method, config: &LearnConfig) -> Learned {
    let mut learner = Learner::new(&names(objects));
    learner.observe(records);
    learner.learn(method, config).unwrap().model
}

/// A planted occupant: weather cues each take one of three values (so that the quantile bins
/// the learner finds are exactly those values), the thermometer one of three, rain two; their
/// reward is a random weight for every (setting level, cue, cue value) — a reward that lies in
/// the learner's basis — and each patrol they put the door and the AC in the best levels for
/// the cue they see.
struct Planted {
    /// weights[setting][level][cue][value].
    weights: Vec<Vec<Vec<Vec<f64>>>>,
}

const VALUES: [[f32; 3]; 5] =
    [[15.0, 22.0, 30.0], [40.0, 60.0, 90.0], [2.0, 5.0, 9.0], [0.0, 1.5, 1.5], [22.0, 26.0, 30.0]];
const LEVELS: [usize; 2] = [3, 2];

impl Planted {
    fn new(rng: &mut ChaCha8Rng) -> Self {
        let weights = LEVELS
            .iter()
            .map(|&levels| {
                (0..levels)
                    .map(|_| (0..5).map(|_| (0..3).map(|_| rng.random_range(-1.0..1.0)).collect()).collect())
                    .collect()
            })
            .collect();
        Self { weights }
    }

    /// Value indices of a random cue (rain: 0 dry, 1 or 2 wet).
    fn cue(rng: &mut ChaCha8Rng) -> [usize; 5] {
        std::array::from_fn(|_| rng.random_range(0..3))
    }

    /// The bin a value index falls in (rain's two wet values are one bin).
    fn bin(c: usize, v: usize) -> usize {
        if c == 3 { v.min(1) } else { v }
    }

    fn best(&self, cue: &[usize; 5]) -> [usize; 2] {
        std::array::from_fn(|s| {
            let value = |l: usize| (0..5).map(|c| self.weights[s][l][c][Self::bin(c, cue[c])]).sum::<f64>();
            (0..LEVELS[s]).max_by(|&a, &b| value(a).total_cmp(&value(b))).unwrap()
        })
    }

    fn record(time_secs: f64, cue: &[usize; 5], settings: [usize; 2]) -> ObservationRecord {
        let weather = std::array::from_fn(|c| VALUES[c][cue[c]]);
        let objects = vec![
            ("door", door(settings[0])),
            ("ac", switch(settings[1] == 1)),
            ("thermometer", thermometer(VALUES[4][cue[4]])),
        ];
        record(time_secs, weather, objects, true)
    }

    /// A log of `patrols`: each patrol's settings are the occupant's best for the one before's cue.
    fn log(&self, patrols: usize, rng: &mut ChaCha8Rng) -> Vec<ObservationRecord> {
        let mut settings = [0, 0];
        (0..patrols)
            .map(|k| {
                let cue = Self::cue(rng);
                let r = Self::record(k as f64 * 1800.0, &cue, settings);
                settings = self.best(&cue);
                r
            })
            .collect()
    }
}

#[test]
fn a_planted_reward_is_recovered_well_enough_to_judge_and_act_on_new_states() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let occupant = Planted::new(&mut rng);
    let log = occupant.log(3000, &mut rng);
    // The planted occupant looks one patrol ahead and has no consistent cues to filter by; the
    // reward lies in the span of the paper's pairs.
    let config = LearnConfig {
        filter: false,
        discount: DiscountConfig { gamma_per_hour: 0.81, horizon_hours: 0.5 },
        basis: BasisKind::Pairs,
        ..LearnConfig::default()
    };
    let mut learner = Learner::new(&names(&["door", "ac", "thermometer"]));
    learner.observe(&log);
    let report = learner.learn(Method::Irl, &config).unwrap();
    let irl = report.irl().unwrap();
    assert!(!irl.soft_margin && irl.margin > 0.0, "a planted reward separates: {}", irl.margin);
    // 5 cue clusters of 3, 3, 3, 2, 3 bins; door 3 + AC 2 levels.
    assert_eq!(irl.weights.len(), (3 + 2) * 14, "{:?}", report.clusters);
    let mut agree = 0;
    let mut same_action = 0;
    let n = 2000;
    for k in 0..n {
        let cue = Planted::cue(&mut rng);
        let settings = [rng.random_range(0..3), rng.random_range(0..2)];
        let r = Planted::record(k as f64, &cue, settings);
        let values: Vec<f64> = r
            .weather
            .outdoor()
            .map(|o| vec![o.temperature_c, o.humidity_pct, o.wind_mps, o.rain_mm.unwrap()])
            .unwrap()
            .into_iter()
            .map(f64::from)
            .chain([settings[0] as f64, settings[1] as f64, f64::from(VALUES[4][cue[4]])])
            .collect();
        let best = occupant.best(&cue);
        agree += usize::from(report.model.agreeable(&values) == (best == settings));
        let mut after = settings;
        for (d, level) in report.model.best_action(&values) {
            after[d - 4] = level;
        }
        same_action += usize::from(after == best);
    }
    let (r_a, r_act) = (agree as f64 / n as f64, same_action as f64 / n as f64);
    println!("planted: agreeability {r_a:.4}, best action {r_act:.4}");
    assert!(r_a >= 0.99, "agreeability judged right {r_a}");
    assert!(r_act >= 0.99, "planted best action chosen {r_act}");
}

/// An occupant whose door no reward additive over (door level, one cue's bin) pairs can follow:
/// open when it is warm and dry, or cool and humid (a sultry day aired out), closed otherwise.
/// By hand: an additive preference f(t) + g(h) for open would need f(warm) + g(dry) > 0 and
/// f(cool) + g(humid) > 0, yet f(warm) + g(humid) < 0 and f(cool) + g(dry) < 0 — the same sum
/// both positive and negative. Cues take three values each (the learner's quantile bins are then
/// those values); wind and rain are noise.
struct Sultry;

impl Sultry {
    const TEMPERATURE: [f32; 3] = [18.0, 24.0, 30.0];
    const HUMIDITY: [f32; 3] = [40.0, 60.0, 90.0];

    fn cue(rng: &mut ChaCha8Rng) -> [usize; 4] {
        std::array::from_fn(|_| rng.random_range(0..3))
    }

    /// The door level the occupant wants at a cue: 2 (open) or 0 (closed).
    fn wanted(cue: &[usize; 4]) -> usize {
        let (warm, humid) = (cue[0] == 2, cue[1] == 2);
        if warm != humid { 2 } else { 0 }
    }

    fn weather(cue: &[usize; 4]) -> [f32; 4] {
        [Self::TEMPERATURE[cue[0]], Self::HUMIDITY[cue[1]], [2.0, 5.0, 9.0][cue[2]], [0.0, 0.0, 1.5][cue[3]]]
    }

    /// A log of `patrols`, each patrol's door the occupant's answer to the one before's cue.
    fn log(patrols: usize, rng: &mut ChaCha8Rng) -> Vec<ObservationRecord> {
        let mut level = 0;
        (0..patrols)
            .map(|k| {
                let cue = Self::cue(rng);
                let r = record(k as f64 * 1800.0, Self::weather(&cue), vec![("door", door(level))], true);
                level = Self::wanted(&cue);
                r
            })
            .collect()
    }

    /// The share of (cue, door) states on which `model` decides otherwise than the occupant:
    /// judges the home wrongly, or changes the door to other than what they want.
    fn decided_otherwise(model: &Learned, rng: &mut ChaCha8Rng, n: usize) -> f64 {
        let mut wrong = 0;
        for _ in 0..n {
            let cue = Self::cue(rng);
            let level = [0, 2][rng.random_range(0..2)];
            let values: Vec<f64> = Self::weather(&cue).iter().map(|v| f64::from(*v)).chain([level as f64]).collect();
            let wanted = Self::wanted(&cue);
            let mut after = level;
            for (_, l) in model.best_action(&values) {
                after = l;
            }
            wrong += usize::from(model.agreeable(&values) != (level == wanted) || after != wanted);
        }
        wrong as f64 / n as f64
    }
}

#[test]
fn a_habit_no_pair_basis_can_express_is_learned_by_the_grown_basis() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let log = Sultry::log(1500, &mut rng);
    let config = |basis| LearnConfig {
        filter: false,
        discount: DiscountConfig { gamma_per_hour: 0.81, horizon_hours: 0.5 },
        basis,
        ..LearnConfig::default()
    };
    let pairs = learn(&["door"], &log, Method::Irl, &config(BasisKind::Pairs));
    let grown = learn(&["door"], &log, Method::Irl, &config(BasisKind::Grown));
    let (pairs_wrong, grown_wrong) =
        (Sultry::decided_otherwise(&pairs, &mut rng, 2000), Sultry::decided_otherwise(&grown, &mut rng, 2000));
    println!("decided otherwise than the occupant: pairs {pairs_wrong:.3}, grown {grown_wrong:.3}");
    // The pairs must get a sizeable share wrong (a quarter or more of the cue cells, by the
    // argument above, at one door level or the other); the cells can hold every cell.
    assert!(pairs_wrong > 0.10, "the pair basis cannot express this habit, yet decided otherwise only {pairs_wrong}");
    assert!(grown_wrong <= 0.10, "the grown basis decided otherwise than the occupant at {grown_wrong}");
}

/// On an additive habit — the door open when it is warm, shut otherwise, whatever the humidity,
/// wind and rain, with one patrol in twenty finding it set at random (irregular changes) — the
/// grown cells cut the temperature and nothing else: a conjunction with a cue the occupant does
/// not read would be the noise's, which the trees must not take for a habit.
#[test]
fn on_an_additive_habit_the_grown_cells_cut_only_the_cue_it_reads() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut level = 0;
    let log: Vec<ObservationRecord> = (0..1500)
        .map(|k| {
            let cue = Sultry::cue(&mut rng);
            let r = record(k as f64 * 1800.0, Sultry::weather(&cue), vec![("door", door(level))], true);
            level = if rng.random_range(0..20) == 0 { [0, 1, 2][rng.random_range(0..3)] } else { [0, 0, 2][cue[0]] };
            r
        })
        .collect();
    let Learned::Irl(model) = learn(&["door"], &log, Method::Irl, &LearnConfig::default()) else { unreachable!() };
    let names: Vec<&str> =
        model.abstraction.cues.iter().map(|c| model.abstraction.dims[c.members[0]].name.as_str()).collect();
    let cut: std::collections::BTreeSet<&str> = model.basis.cells[0]
        .iter()
        .flat_map(|cell| (0..names.len()).filter(|&c| cell.low[c] != 0 || cell.high[c] + 1 != model.basis.bins[c]))
        .map(|c| names[c])
        .collect();
    assert_eq!(cut, ["outdoor_c"].into(), "the door's cells: {:?}", model.basis.cells[0]);
}

/// An occupant of habit and inertia: the door opened when it is warm, shut when it is cool, and
/// left as it is when it is mild, open or shut (humidity, wind and rain are noise). A reward of
/// the door's level after the choice ranks the two levels the same way whatever it found, so it
/// can hold this only by a tie at the mild cues (here, where nothing else weighs on them, the
/// contradicting comparisons may well give one; on the development split they did not, docs/
/// METHOD.md). A cell that reads the level found holds it outright: "found shut, keep it shut;
/// found open, keep it open".
struct Inertia;

impl Inertia {
    fn wanted(cue: &[usize; 4], found: usize) -> usize {
        match cue[0] {
            0 => 0,
            2 => 2,
            _ => found,
        }
    }

    fn log(patrols: usize, rng: &mut ChaCha8Rng) -> Vec<ObservationRecord> {
        let mut level = 0;
        (0..patrols)
            .map(|k| {
                let cue = Sultry::cue(rng);
                let r = record(k as f64 * 1800.0, Sultry::weather(&cue), vec![("door", door(level))], true);
                level = Self::wanted(&cue, level);
                r
            })
            .collect()
    }

    /// The share of (cue, door) states, drawn afresh, on which `model` judges or changes the
    /// door otherwise than the occupant, and that share among the mild cues alone.
    fn decided_otherwise(model: &Learned, rng: &mut ChaCha8Rng, n: usize) -> (f64, f64) {
        let (mut wrong, mut mild, mut mild_wrong) = (0, 0, 0);
        for _ in 0..n {
            let cue = Sultry::cue(rng);
            let level = [0, 2][rng.random_range(0..2)];
            let values: Vec<f64> = Sultry::weather(&cue).iter().map(|v| f64::from(*v)).chain([level as f64]).collect();
            let wanted = Self::wanted(&cue, level);
            let after = model.best_action(&values).last().map_or(level, |&(_, l)| l);
            let otherwise = model.agreeable(&values) != (level == wanted) || after != wanted;
            wrong += usize::from(otherwise);
            if cue[0] == 1 {
                mild += 1;
                mild_wrong += usize::from(otherwise);
            }
        }
        (wrong as f64 / n as f64, mild_wrong as f64 / mild as f64)
    }
}

#[test]
fn cells_that_read_the_level_found_keep_what_the_occupant_leaves_alone() {
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let log = Inertia::log(1500, &mut rng);
    let config = LearnConfig {
        filter: false,
        discount: DiscountConfig { gamma_per_hour: 0.81, horizon_hours: 0.5 },
        basis: BasisKind::Cells,
        cells: habitbot::habits::cells::CellConfig { found_level: true, supported_only: false, ..Default::default() },
        ..LearnConfig::default()
    };
    let mut learner = Learner::new(&names(&["door"]));
    learner.observe(&log);
    let report = learner.learn(Method::Irl, &config).unwrap();
    let basis = &report.irl().unwrap().basis;
    assert!(
        basis.iter().any(|b| b.contains("& found closed")) && basis.iter().any(|b| b.contains("& found open")),
        "the cells must be cut on the level found: {basis:?}"
    );
    let (wrong, mild) = Inertia::decided_otherwise(&report.model, &mut rng, 3000);
    println!("decided otherwise than the occupant: {wrong:.3} (at mild cues {mild:.3})");
    assert!(wrong <= 0.05 && mild <= 0.05, "with the level found: {wrong} (mild {mild})");
}

#[test]
#[allow(clippy::needless_range_loop)] // the joint chain's states, indexed as written by hand
fn cell_expectations_match_a_brute_force_roll_out_of_the_cue_model() {
    // Two cue clusters (3 and 2 bins), one switch, transitions conditioned on it, random; the
    // expectation of [cue ∈ cell] computed by rolling out the joint chain over all 6 cue states
    // (the product of the clusters' matrices), independently of the per-cluster code. The last
    // cell reads the level found: at the first step it counts if the switch was found on, at
    // the later ones if it was set on.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let bins = [3usize, 2];
    let stochastic = random_stochastic;
    let matrices: Vec<Vec<Vec<Vec<f64>>>> =
        bins.iter().map(|&n| (0..2).map(|_| stochastic(n, &mut rng)).collect()).collect();
    let transitions = Transitions { setting_levels: vec![2], conditioned: true, matrices: matrices.clone() };
    let cells = vec![
        Cell { low: vec![0, 0], high: vec![2, 1], moves: Vec::new(), found: None },
        Cell { low: vec![1, 0], high: vec![2, 0], moves: Vec::new(), found: None },
        Cell { low: vec![0, 1], high: vec![0, 1], moves: Vec::new(), found: None },
        Cell { low: vec![1, 0], high: vec![2, 1], moves: Vec::new(), found: Some([1, 1]) },
    ];
    let basis =
        Basis { levels: vec![2], bins: bins.to_vec(), coding: Coding::Bins, pairs: true, cells: vec![cells.clone()] };
    let discount = Discount { gamma: 0.8, horizon: 4, step_hours: 0.5 };
    for (start, found) in [[0usize, 0], [2, 1], [1, 0]].into_iter().flat_map(|s| [(s, 0), (s, 1)]) {
        for level in 0..2 {
            let mu = basis.expectations(&transitions, &discount, &start, &[found], &[level]);
            assert_eq!(mu.len(), 2 * 5 + 2 * 4);
            // The joint chain: state (a, b), next (a′, b′) with P = M₀[a][a′]·M₁[b][b′].
            let mut p = [[0.0f64; 2]; 3];
            p[start[0]][start[1]] = 1.0;
            let mut want_cells = [0.0; 4];
            let mut want_pairs = [0.0; 5];
            let mut weight = 1.0;
            for t in 0..discount.horizon {
                if t > 0 {
                    let mut next = [[0.0f64; 2]; 3];
                    for a in 0..3 {
                        for b in 0..2 {
                            for a2 in 0..3 {
                                for b2 in 0..2 {
                                    next[a2][b2] += p[a][b] * matrices[0][level][a][a2] * matrices[1][level][b][b2];
                                }
                            }
                        }
                    }
                    p = next;
                    weight *= discount.gamma;
                }
                let switch_then = if t == 0 { found } else { level };
                for (j, cell) in cells.iter().enumerate() {
                    if j == 3 && switch_then != 1 {
                        continue;
                    }
                    for a in 0..3 {
                        for b in 0..2 {
                            if cell.holds(&[a, b]) {
                                want_cells[j] += weight * p[a][b];
                            }
                        }
                    }
                }
                for a in 0..3 {
                    want_pairs[a] += weight * (p[a][0] + p[a][1]);
                }
                for b in 0..2 {
                    want_pairs[3 + b] += weight * (p[0][b] + p[1][b] + p[2][b]);
                }
            }
            // Layout: the pairs of level 0, of level 1, then the cells of level 0, of level 1.
            let other = 1 - level;
            assert_close(&mu[level * 5..level * 5 + 5], &want_pairs);
            assert_close(&mu[other * 5..other * 5 + 5], &[0.0; 5]);
            assert_close(&mu[10 + level * 4..10 + level * 4 + 4], &want_cells);
            assert_close(&mu[10 + other * 4..10 + other * 4 + 4], &[0.0; 4]);
        }
    }
}

/// An n × n row-stochastic matrix of random entries, none near 0.
fn random_stochastic(n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            let row: Vec<f64> = (0..n).map(|_| rng.random_range(0.05..1.0)).collect();
            let total: f64 = row.iter().sum();
            row.iter().map(|v| v / total).collect()
        })
        .collect()
}

/// One cue cluster of two bins and one switch: a chain small enough to work out by hand.
fn chain(matrices: Vec<Vec<Vec<f64>>>) -> (Basis, Transitions) {
    let basis = Basis { levels: vec![2], bins: vec![2], coding: Coding::Bins, pairs: true, cells: Vec::new() };
    let conditioned = matrices.len() == 2;
    (basis, Transitions { setting_levels: vec![2], conditioned, matrices: vec![matrices] })
}

fn assert_close(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{got:?} != {want:?}");
    }
}

#[test]
fn feature_expectations_match_the_hand_computed_chain() {
    // The cue leaves bin 0 with probability ½ each step and never leaves bin 1.
    let (basis, transitions) = chain(vec![vec![vec![0.5, 0.5], vec![0.0, 1.0]]]);
    let mu = |gamma: f64, levels: &[usize]| {
        basis.expectations(&transitions, &Discount { gamma, horizon: 3, step_hours: 0.5 }, &[0], levels, levels)
    };
    // Bin occupancy from bin 0: t0 (1, 0), t1 (½, ½), t2 (¼, ¾). Basis order: (off, bin 0),
    // (off, bin 1), (on, bin 0), (on, bin 1).
    assert_close(&mu(0.0, &[1]), &[0.0, 0.0, 1.0, 0.0]);
    // γ = 0.9: 1 + 0.9·½ + 0.81·¼ = 1.6525 and 0.9·½ + 0.81·¾ = 1.0575.
    assert_close(&mu(0.9, &[1]), &[0.0, 0.0, 1.6525, 1.0575]);
    assert_close(&mu(1.0, &[0]), &[1.75, 1.25, 0.0, 0.0]);
    // Coded as steps, a cluster's first entry is the constant (all its occupancy, 1 + 0.9 +
    // 0.81 = 2.71) and the second the occupancy above the edge, the same 1.0575.
    let steps = Basis { coding: Coding::Steps, ..basis.clone() };
    let discount = Discount { gamma: 0.9, horizon: 3, step_hours: 0.5 };
    assert_close(&steps.expectations(&transitions, &discount, &[0], &[1], &[1]), &[0.0, 0.0, 2.71, 1.0575]);
    // Three bins, one step ahead: in bin b the steps read [1, b ≥ 1, b ≥ 2].
    let three = Basis { levels: vec![1], bins: vec![3], coding: Coding::Steps, pairs: true, cells: Vec::new() };
    let stay = Transitions { setting_levels: vec![1], conditioned: false, matrices: vec![vec![vec![vec![1.0; 3]; 3]]] };
    let now = Discount { gamma: 0.9, horizon: 1, step_hours: 0.5 };
    for (bin, want) in [(0, [1.0, 0.0, 0.0]), (1, [1.0, 1.0, 0.0]), (2, [1.0, 1.0, 1.0])] {
        assert_close(&three.expectations(&stay, &now, &[bin], &[0], &[0]), &want);
    }

    // Conditioned on the switch: off, the cue stays warm (bin 1); on, it cools half the time.
    let (basis, transitions) = chain(vec![vec![vec![0.5, 0.5], vec![0.0, 1.0]], vec![vec![1.0, 0.0], vec![0.5, 0.5]]]);
    let discount = Discount { gamma: 0.9, horizon: 3, step_hours: 0.5 };
    assert_close(&basis.expectations(&transitions, &discount, &[1], &[0], &[0]), &[0.0, 2.71, 0.0, 0.0]);
    // On: t0 (0, 1), t1 (½, ½), t2 (¾, ¼): 0.45 + 0.6075 and 1 + 0.45 + 0.2025.
    assert_close(&basis.expectations(&transitions, &discount, &[1], &[1], &[1]), &[0.0, 0.0, 1.0575, 1.6525]);
}

#[test]
fn feature_expectations_from_kept_rollouts_are_the_rolled_out_ones() {
    // The conditioned chain above, by the table a model keeps: the same hand-computed numbers.
    let (basis, transitions) = chain(vec![vec![vec![0.5, 0.5], vec![0.0, 1.0]], vec![vec![1.0, 0.0], vec![0.5, 0.5]]]);
    let discount = Discount { gamma: 0.9, horizon: 3, step_hours: 0.5 };
    let kept = basis.rollouts(&transitions, &discount);
    assert_close(&basis.expectations_from(&kept, &discount, &[1], &[1], &[1]), &[0.0, 0.0, 1.0575, 1.6525]);
    assert_close(&basis.expectations_from(&kept, &discount, &[1], &[0], &[0]), &[0.0, 2.71, 0.0, 0.0]);

    // Two cue clusters (3 and 2 bins), two settings (2 and 3 levels), transitions conditioned
    // on all six combinations and drawn at random, cells and both codings: every cue and every
    // setting gives the same numbers bit for bit (a table indexed wrongly, by cluster, bin or
    // combination, gives another cluster's or combination's roll-out).
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let bins = [3, 2];
    let mut stochastic = |n: usize| random_stochastic(n, &mut rng);
    let matrices = bins.iter().map(|&n| (0..6).map(|_| stochastic(n)).collect()).collect();
    let transitions = Transitions { setting_levels: vec![2, 3], conditioned: true, matrices };
    let cells = vec![
        vec![
            Cell { low: vec![0, 0], high: vec![1, 1], moves: Vec::new(), found: None },
            Cell { low: vec![2, 0], high: vec![2, 1], moves: Vec::new(), found: None },
        ],
        vec![Cell::whole(&bins)],
    ];
    let discount = Discount { gamma: 0.8, horizon: 4, step_hours: 0.5 };
    for coding in [Coding::Bins, Coding::Steps] {
        let basis = Basis { levels: vec![2, 3], bins: bins.to_vec(), coding, pairs: true, cells: cells.clone() };
        let kept = basis.rollouts(&transitions, &discount);
        for cue in [[0, 0], [0, 1], [1, 0], [1, 1], [2, 0], [2, 1]] {
            for levels in [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]] {
                let rolled = basis.expectations(&transitions, &discount, &cue, &levels, &levels);
                assert_eq!(
                    basis.expectations_from(&kept, &discount, &cue, &levels, &levels),
                    rolled,
                    "{coding:?} {cue:?} {levels:?}"
                );
            }
        }
    }
}

#[test]
fn one_setting_moved_in_mu_is_mu_rolled_out_for_the_new_settings() {
    // A cue model that does not read the settings (one matrix for all three combinations of
    // levels), two cue clusters, settings of 2 and 3 levels, pairs and cells (one reading the
    // level found): μ with setting s's functions at its level cleared and those at l written
    // apart must be, bit for bit, μ put together for the new settings (a big home's comparisons
    // and its best settings, searched setting by setting, rely on it).
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let bins = [3, 2];
    let matrices = bins.iter().map(|&n| vec![random_stochastic(n, &mut rng)]).collect();
    let transitions = Transitions { setting_levels: vec![2, 3], conditioned: false, matrices };
    let cells = vec![
        vec![Cell::whole(&bins)],
        vec![
            Cell { low: vec![0, 0], high: vec![1, 1], moves: Vec::new(), found: Some([1, 2]) },
            Cell { low: vec![2, 0], high: vec![2, 1], moves: Vec::new(), found: None },
        ],
    ];
    let basis = Basis { levels: vec![2, 3], bins: bins.to_vec(), coding: Coding::Bins, pairs: true, cells };
    let discount = Discount { gamma: 0.8, horizon: 4, step_hours: 0.5 };
    let kept = basis.rollouts(&transitions, &discount);
    for cue in [[0, 0], [1, 1], [2, 0]] {
        for found in [[0, 0], [1, 2]] {
            for levels in [[0, 0], [0, 2], [1, 1]] {
                for (s, l) in [(0, 0), (0, 1), (1, 0), (1, 1), (1, 2)] {
                    // The cells' probabilities made for μ, read again for the move.
                    let mut steps = basis.cell_steps(&discount);
                    let mut mu = basis.expectations_with(&kept, &discount, &mut steps, (&cue, &found, &levels));
                    assert_eq!(mu, basis.expectations_from(&kept, &discount, &cue, &found, &levels));
                    for block in basis.blocks(s, levels[s]) {
                        mu[block].fill(0.0);
                    }
                    basis.setting_expectations(
                        (&kept, &discount, &mut steps),
                        (&cue, &levels),
                        (s, found[s], l),
                        &mut mu,
                    );
                    let mut moved = levels;
                    moved[s] = l;
                    let fresh = basis.expectations(&transitions, &discount, &cue, &found, &moved);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&mu), bits(&fresh), "{cue:?} found {found:?} {levels:?}, {s} to {l}");
                }
            }
        }
    }
}

#[test]
fn a_big_home_s_best_settings_searched_one_setting_at_a_time_are_the_best_of_all() {
    // Thirteen switches (8,192 combinations, more than the search enumerates, and a cue model
    // that does not read them), each switched on by the occupant, at random, more often the
    // warmer or wetter it is: the best settings found setting by setting must be, by V, the
    // best of every combination (enumerated here), and their gain V(best) − V(as they are).
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let names: Vec<String> = (0..13).map(|i| format!("switch_{i}")).collect();
    let mut on = [false; 13];
    let log: Vec<ObservationRecord> = (0..600)
        .map(|k| {
            let cue = Sultry::cue(&mut rng);
            let objects = names.iter().zip(&on).map(|(n, &o)| (n.as_str(), switch(o))).collect();
            let r = record(k as f64 * 1800.0, Sultry::weather(&cue), objects, true);
            for (i, o) in on.iter_mut().enumerate() {
                *o = rng.random_range(0..4) < cue[i % 2] + usize::from(i % 3 == 0);
            }
            r
        })
        .collect();
    let pairs = LearnConfig { basis: BasisKind::Pairs, ..LearnConfig::default() };
    // Cells grown in full: the random switching reads the level found only by chance, which
    // pruning would cut away, and the search by setting must meet cells that read it.
    let cells = habitbot::habits::cells::CellConfig { cut_gain: 0.0, ..Default::default() };
    for config in [pairs, LearnConfig { cells, ..LearnConfig::default() }] {
        let mut learner = Learner::new(&names);
        learner.observe(&log);
        let Learned::Irl(irl) = learner.learn(Method::Irl, &config).unwrap().model else { panic!("not IRL") };
        assert!(irl.basis.levels.iter().product::<usize>() > 4096, "settings clustered: {:?}", irl.basis.levels);
        assert!(!irl.transitions.conditioned);
        let counts = irl.abstraction.cue_bin_counts();
        let reads: Vec<Vec<usize>> = (0..irl.basis.levels.len()).map(|s| irl.basis.clusters_read(s)).collect();
        if !irl.basis.pairs {
            // The cells read the level found, and some setting's read some clusters, not all:
            // what the kept choices are keyed by.
            assert!(irl.basis.reads_found());
            assert!(reads.iter().any(|r| !r.is_empty() && r.len() < counts.len()), "{reads:?}");
        }
        // One pass of questions: the choices kept from one state answer the next, which differs
        // from it in one setting's level or in a cue cluster's bin (one some settings do not
        // read); each answer must be a fresh search's, and the best of all.
        let mut choices = SettingChoices::default();
        let mut bins: Vec<usize> = counts.iter().map(|&n| rng.random_range(0..n)).collect();
        let mut now: Vec<usize> = irl.basis.levels.iter().map(|&n| rng.random_range(0..n)).collect();
        for k in 0..8 {
            if k % 2 == 0 {
                let c = rng.random_range(0..counts.len());
                bins[c] = (bins[c] + 1) % counts[c];
            } else {
                let s = rng.random_range(0..now.len());
                now[s] = (now[s] + 1) % irl.basis.levels[s];
            }
            let (best, gain) = irl.best_levels_with(&bins, &now, &mut choices);
            let (fresh, fresh_gain) = irl.best_levels_at(&bins, &now);
            assert_eq!(best, fresh, "kept choices answer otherwise than a fresh search");
            assert!((gain - fresh_gain).abs() < 1e-12, "gain {gain}, fresh {fresh_gain}");
            let mut levels = vec![0; now.len()];
            let mut most = f64::NEG_INFINITY;
            loop {
                most = most.max(irl.value(&bins, &now, &levels));
                let Some(s) = (0..levels.len()).rev().find(|&s| levels[s] + 1 < irl.basis.levels[s]) else { break };
                levels[s] += 1;
                levels[s + 1..].fill(0);
            }
            let (v_best, v_now) = (irl.value(&bins, &now, &best), irl.value(&bins, &now, &now));
            assert!(v_best >= most - 1e-7, "{v_best} against the best of all {most}");
            assert!((gain - (v_best - v_now)).abs() < 1e-9, "gain {gain}, V {v_best} - {v_now}");
        }
    }
}

#[test]
fn the_transition_model_counts_what_it_saw() {
    let dims = vec![
        Dimension { name: "ac".into(), kind: DimensionKind::Switch },
        Dimension { name: "thermometer".into(), kind: DimensionKind::Reading },
    ];
    // Readings 20 (bin 0) and 30 (bin 1). AC off: 0→1 twice, 0→0 once, 1→1 once, 1→0 once; the
    // step on which it is switched on counts only without condition; AC on: 1→0, 0→0.
    let sequence = [(0, 20.0), (0, 30.0), (0, 30.0), (0, 20.0), (0, 20.0), (0, 30.0), (1, 30.0), (1, 20.0), (1, 20.0)];
    let views: Vec<View> = sequence
        .iter()
        .enumerate()
        .map(|(row, &(ac, t))| View {
            row,
            time_secs: row as f64,
            values: vec![ac as f64, t],
            occupant_seen: false,
            robot_set: Vec::new(),
        })
        .collect();
    let abstraction = Abstraction::partition(
        &dims,
        &views,
        &[],
        &ClusterConfig { bins: 2, edges_at: EdgesAt::Patrols, ..ClusterConfig::default() },
    );
    assert_eq!(abstraction.cues[0].edges, vec![20.0]);
    let fitted = Transitions::fit(&abstraction, &views, &TransitionConfig { smoothing: 0.0, prior: 0.0 });
    let (off, on) = (&fitted.matrices[0][0], &fitted.matrices[0][1]);
    assert_close(&off[0], &[1.0 / 3.0, 2.0 / 3.0]);
    assert_close(&off[1], &[0.5, 0.5]);
    assert_close(&on[0], &[1.0, 0.0]);
    assert_close(&on[1], &[1.0, 0.0]);
    // Smoothed: from bin 0 the settings-free counts are 2 and 2, plus ½ each: (½, ½); with the
    // AC on, its one 0→0 and a prior of 2 of those: (1 + 1, 0 + 1) / 3.
    let smoothed = Transitions::fit(&abstraction, &views, &TransitionConfig { smoothing: 0.5, prior: 2.0 });
    assert_close(&smoothed.matrices[0][1][0], &[2.0 / 3.0, 1.0 / 3.0]);
}

/// Cues of a regularity experiment: outdoor °C, humidity %, wind m/s, rain mm, thermometer °C.
fn random_cue(rng: &mut ChaCha8Rng) -> Vec<f64> {
    let rain = if rng.random_bool(0.15) { rng.random_range(0.2..3.0) } else { 0.0 };
    vec![
        rng.random_range(10.0..35.0),
        rng.random_range(30.0..95.0),
        rng.random_range(0.0..10.0),
        rain,
        rng.random_range(20.0..32.0),
    ]
}

/// Share of irregular and of regular samples the filter drops, in an experiment of `seed`.
fn regularity_experiment(seed: u64, config: &RegularityConfig) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut dims: Vec<Dimension> = ["outdoor_c", "humidity_pct", "wind_mps", "rain_mm"]
        .iter()
        .map(|n| Dimension { name: (*n).into(), kind: DimensionKind::Weather })
        .collect();
    dims.push(Dimension { name: "thermometer".into(), kind: DimensionKind::Reading });
    dims.push(Dimension { name: "door".into(), kind: DimensionKind::Door });
    dims.push(Dimension { name: "ac".into(), kind: DimensionKind::Switch });
    // The home's spread, from patrols of every kind of weather.
    let views: Vec<View> = (0..2000)
        .map(|row| {
            let mut values = random_cue(&mut rng);
            values.extend([f64::from(rng.random_range(0..3u8)), f64::from(u8::from(rng.random_bool(0.5)))]);
            View { row, time_secs: 0.0, values, occupant_seen: true, robot_set: Vec::new() }
        })
        .collect();
    // The habit: AC on at 27–29 °C inside and off at 23–25; the door opened at 19–25 °C
    // outside when dry, closed in rain. Irregular (every fifth sample): the same changes under cues
    // the habit never produces (AC on in the cool, off in the heat, the door opened at 32 °C),
    // and a door set half open whatever the weather.
    let sample = |cue: Vec<f64>, door: usize, ac: usize, change: (usize, usize)| {
        let mut values = cue;
        values.extend([door as f64, ac as f64]);
        Sample { row: 0, time_secs: 0.0, cue: values, changes: vec![change] }
    };
    let mut samples = Vec::new();
    let mut irregular = Vec::new();
    for k in 0..400 {
        let mut cue = random_cue(&mut rng);
        let injected = k % 5 == 0;
        let s = match (k / 5 % 4, injected) {
            (0, false) => {
                cue[4] = rng.random_range(27.0..29.0);
                sample(cue, 0, 0, (6, 1))
            }
            (0, true) => {
                cue[4] = 22.0 + rng.random_range(-1.0..1.0);
                sample(cue, 0, 0, (6, 1))
            }
            (1, false) => {
                cue[4] = rng.random_range(23.0..25.0);
                sample(cue, 0, 1, (6, 0))
            }
            (1, true) => {
                cue[4] = 30.5 + rng.random_range(-1.0..1.0);
                sample(cue, 0, 1, (6, 0))
            }
            (2, false) => {
                cue[0] = rng.random_range(19.0..25.0);
                cue[3] = 0.0;
                sample(cue, 0, 0, (5, 2))
            }
            (2, true) => {
                cue[0] = 32.0 + rng.random_range(-1.5..1.5);
                sample(cue, 0, 0, (5, 2))
            }
            (_, false) => {
                cue[3] = rng.random_range(0.2..3.0);
                sample(cue, 2, 0, (5, 0))
            }
            (_, true) => sample(cue, 0, 1, (5, 1)),
        };
        samples.push(s);
        irregular.push(injected);
    }
    let filtered = filter(&dims, &samples, &views, config);
    let dropped_of = |want: bool| {
        let all = irregular.iter().filter(|&&i| i == want).count();
        let dropped = filtered.dropped.iter().zip(&irregular).filter(|(d, i)| d.is_some() && **i == want).count();
        dropped as f64 / all as f64
    };
    if seed == 1 {
        let on = filtered.behaviours.iter().find(|b| b.behaviour == "ac off→on").unwrap();
        assert_eq!(on.consistent, vec!["thermometer".to_string()], "the AC's cue is the thermometer: {on:?}");
    }
    (dropped_of(true), dropped_of(false))
}

#[test]
fn the_regularity_filter_drops_injected_irregular_behaviour_and_keeps_the_habit() {
    // 20 experiments of 400 samples, a fifth of them irregular.
    let config = RegularityConfig::default();
    let runs: Vec<(f64, f64)> = (1..=20).map(|seed| regularity_experiment(seed, &config)).collect();
    let irregular_dropped = runs.iter().map(|r| r.0).sum::<f64>() / runs.len() as f64;
    let regular_dropped = runs.iter().map(|r| r.1).sum::<f64>() / runs.len() as f64;
    let worst = runs.iter().map(|r| r.0).fold(1.0, f64::min);
    println!(
        "regularity: {irregular_dropped:.3} of irregular dropped (worst run {worst:.3}), {regular_dropped:.3} of regular"
    );
    assert!(irregular_dropped >= 0.9, "irregular dropped {irregular_dropped}: {runs:?}");
    assert!(regular_dropped <= 0.1, "regular dropped {regular_dropped}: {runs:?}");
}

/// A week-like log: weather that varies, a door and an AC the occupant sets from it, and
/// optionally more objects derived from the same patrol.
fn home_log(
    extra: impl Fn(usize, f32, bool, &mut ChaCha8Rng) -> Vec<(&'static str, Percept)>,
) -> Vec<ObservationRecord> {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut door_open = false;
    let mut ac_on = false;
    (0..400)
        .map(|k| {
            let weather = [rng.random_range(15.0..33.0), rng.random_range(40.0..95.0), rng.random_range(0.0..9.0), 0.0];
            let indoor = rng.random_range(22.0..31.0);
            let mut objects = vec![
                ("door", door(2 * usize::from(door_open))),
                ("ac", switch(ac_on)),
                ("thermometer", thermometer(indoor)),
            ];
            objects.extend(extra(k, indoor, ac_on, &mut rng));
            let r = record(k as f64 * 1800.0, weather, objects, true);
            door_open = (18.0..27.0).contains(&weather[0]) && weather[1] < 80.0;
            ac_on = indoor > 27.0;
            r
        })
        .collect()
}

fn basis_of(objects: &[&str], log: &[ObservationRecord]) -> Vec<String> {
    let mut learner = Learner::new(&names(objects));
    learner.observe(log);
    let report =
        learner.learn(Method::Irl, &LearnConfig { basis: BasisKind::Pairs, ..LearnConfig::default() }).unwrap();
    report.irl().unwrap().basis.clone()
}

#[test]
fn a_duplicated_dimension_leaves_the_basis_unchanged_and_an_independent_one_adds_to_it() {
    let base = basis_of(&["door", "ac", "thermometer"], &home_log(|_, _, _, _| vec![]));
    // A second thermometer reading the same as the first, and a second AC switched with the first.
    let copies = home_log(|_, indoor, ac_on, _| vec![("thermometer_2", thermometer(indoor)), ("ac_2", switch(ac_on))]);
    let with_copies = basis_of(&["door", "ac", "thermometer", "thermometer_2", "ac_2"], &copies);
    assert_eq!(with_copies.len(), base.len(), "{with_copies:?}");
    assert!(with_copies.iter().any(|b| b.contains("ac+ac_2=on") && b.contains("thermometer+thermometer_2")));
    // A thermometer somewhere else (its own readings) is a new cue cluster of its own (how many
    // bins it gets depends on whether the occupant's answers change along it).
    let independent = home_log(|_, _, _, rng| vec![("attic_thermometer", thermometer(rng.random_range(15.0..40.0)))]);
    let with_attic = basis_of(&["door", "ac", "thermometer", "attic_thermometer"], &independent);
    assert!(with_attic.iter().any(|b| b.contains("& attic_thermometer")), "{with_attic:?}");
    assert!(!with_attic.iter().any(|b| b.contains("thermometer+attic_thermometer")), "{with_attic:?}");
    // Removing an object needs nothing but a log without it.
    let without_ac: Vec<ObservationRecord> = home_log(|_, _, _, _| vec![])
        .into_iter()
        .map(|mut r| {
            r.objects.remove(1);
            r
        })
        .collect();
    let fewer = basis_of(&["door", "thermometer"], &without_ac);
    assert!(!fewer.is_empty() && fewer.len() < base.len() && fewer.iter().all(|b| !b.contains("ac")));
}

#[test]
fn one_action_sets_every_member_of_a_setting_cluster() {
    let copies = home_log(|_, _, ac_on, _| vec![("ac_2", switch(ac_on))]);
    let model = learn(&["door", "ac", "thermometer", "ac_2"], &copies, Method::Irl, &LearnConfig::default());
    // Hot inside (31 °C), both ACs off: the occupant's habit switches the AC on.
    let hot = [24.0, 50.0, 2.0, 0.0, 2.0, 0.0, 31.0, 0.0];
    let action = model.best_action(&hot);
    assert!(action.contains(&(5, 1)) && action.contains(&(7, 1)), "both ACs on: {action:?}");
}

#[test]
fn the_baselines_replay_what_they_saw_and_do_nothing_on_a_cue_they_did_not() {
    let log = home_log(|_, _, _, _| vec![]);
    let exact = learn(&["door", "ac", "thermometer"], &log, Method::BaselineExact, &LearnConfig::default());
    let nearest = learn(&["door", "ac", "thermometer"], &log, Method::BaselineNearest, &LearnConfig::default());
    let Learned::Baseline(memory) = &exact else { panic!("a baseline") };
    // Replaying a remembered footprint at its own cue gives its behaviour: nearest finds the
    // record itself; exact finds it among those of the same discretised cue, which all agree.
    let unanimous = memory
        .records
        .iter()
        .find(|r| {
            !r.changes.is_empty() && memory.records.iter().filter(|o| o.key == r.key).all(|o| o.changes == r.changes)
        })
        .unwrap();
    let scale = &memory.abstraction.scale;
    let cue: Vec<f64> =
        unanimous.cue.iter().zip(scale.mean.iter().zip(&scale.std)).map(|(z, (m, s))| z * s + m).collect();
    assert_eq!(nearest.best_action(&cue), unanimous.changes);
    assert_eq!(exact.best_action(&cue), unanimous.changes);
    // Weather never seen (−20 °C, a gale, the door half open): exact has no match and does
    // nothing; nearest still replays something.
    let strange = [-20.0, 10.0, 40.0, 0.0, 1.0, 0.0, 10.0];
    assert!(exact.agreeable(&strange));
}

#[test]
fn degenerate_logs_give_a_clear_result_or_error() {
    // The paper's regularity filter on (the default is off), for the "all irregular" case.
    let config = LearnConfig { filter: true, ..LearnConfig::default() };
    let objects = names(&["door", "ac"]);
    let learn_from = |records: &[ObservationRecord]| {
        let mut learner = Learner::new(&objects);
        learner.observe(records);
        learner.learn(Method::Irl, &config)
    };
    // Empty.
    assert!(matches!(learn_from(&[]), Err(LearnError::NoViews)));
    let quiet = |seen: bool| -> Vec<ObservationRecord> {
        (0..20)
            .map(|k| {
                record(
                    k as f64,
                    [20.0 + k as f32 * 0.1, 50.0, 3.0, 0.0],
                    vec![("door", door(0)), ("ac", switch(false))],
                    seen,
                )
            })
            .collect()
    };
    // Nobody seen, nothing changed: no samples.
    let error = learn_from(&quiet(false)).unwrap_err();
    assert!(matches!(error, LearnError::NoSamples { patrols: 20 }), "{error}");
    // No footprints, all agreeable: a model that leaves the home as it is.
    let report = learn_from(&quiet(true)).unwrap();
    assert_eq!((report.samples.footprints, report.samples.agreeable), (0, 19));
    assert!(report.irl().unwrap().weights.iter().all(|w| w.is_finite()));
    assert!(report.model.agreeable(&[21.0, 50.0, 3.0, 0.0, 0.0, 0.0]));
    // Contradictory: at the same cue the door is opened, then closed, again and again. Both
    // behaviours have no consistent cue, so the filter drops them all...
    let flip: Vec<ObservationRecord> = (0..20)
        .map(|k| {
            record(k as f64, [20.0, 50.0, 3.0, 0.0], vec![("door", door(2 * (k % 2))), ("ac", switch(false))], true)
        })
        .collect();
    let error = learn_from(&flip).unwrap_err();
    assert!(matches!(error, LearnError::AllIrregular { footprints: 19 }), "{error}");
    // ... and without it, the paper's pairs cannot separate the comparisons, which contradict
    // each other at one cue...
    let mut learner = Learner::new(&objects);
    learner.observe(&flip);
    let pairs = LearnConfig { filter: false, basis: BasisKind::Pairs, ..config };
    let report = learner.learn(Method::Irl, &pairs).unwrap();
    let irl = report.irl().unwrap();
    assert!(irl.soft_margin, "contradictions cannot be separated: {}", irl.margin);
    assert!(irl.weights.iter().all(|w| w.is_finite()) && irl.margin.is_finite());
    // ... while to cells that read the level a setting is found at (the default) they are one
    // habit: the door found closed is opened, found open is closed.
    let report = learner.learn(Method::Irl, &LearnConfig { filter: false, ..config }).unwrap();
    let irl = report.irl().unwrap();
    assert!(!irl.soft_margin && irl.margin > 0.0, "the flips are a habit to the level found: {}", irl.margin);
    for (found, to) in [(0.0, 2), (2.0, 0)] {
        assert_eq!(report.model.best_action(&[20.0, 50.0, 3.0, 0.0, found, 0.0]), [(4, to)], "door found at {found}");
    }
    // No door or switch: nothing to learn.
    let only_weather: Vec<ObservationRecord> = (0..5)
        .map(|k| record(k as f64, [20.0, 50.0, 3.0, 0.0], vec![("thermometer", thermometer(24.0))], true))
        .collect();
    let mut learner = Learner::new(&names(&["thermometer"]));
    learner.observe(&only_weather);
    assert!(matches!(learner.learn(Method::Irl, &config), Err(LearnError::NoSettings)));
}

#[test]
fn learning_in_two_steps_is_learning_once() {
    let log = home_log(|_, _, _, _| vec![]);
    let objects = names(&["door", "ac", "thermometer"]);
    let mut once = Learner::new(&objects);
    once.observe(&log);
    let mut twice = Learner::new(&objects);
    twice.observe(&log[..150]);
    let early = twice.learn(Method::Irl, &LearnConfig::default()).unwrap();
    twice.observe(&log[150..]);
    let (a, b) = (
        once.learn(Method::Irl, &LearnConfig::default()).unwrap(),
        twice.learn(Method::Irl, &LearnConfig::default()).unwrap(),
    );
    assert_eq!(a.irl().unwrap().weights, b.irl().unwrap().weights);
    assert!(b.samples.kept > early.samples.kept, "the old samples are kept and new ones added");
}

#[test]
fn a_shared_fit_is_the_fit_made_alone_and_made_once() {
    let no_clusters =
        LearnConfig { clusters: ClusterConfig { relation: 2.0, ..ClusterConfig::default() }, ..LearnConfig::default() };
    let filtered = LearnConfig { filter: true, ..LearnConfig::default() };
    let without_time = |mut report: LearnReport| {
        if let FitReport::Irl(irl) = &mut report.fit {
            irl.solve_secs = 0.0;
        }
        report
    };
    let joined = home_log(|_, _, ac_on, _| vec![("ac_2", switch(ac_on))]);
    let apart = home_log(|_, _, _, _| vec![]);
    // The second AC, switched with the first, is clustered with it: the ablation without
    // clustering learns another model, which sharing must not hand out; in the home without it
    // clustering joins nothing, and the ablation is the fit made before.
    for (objects, log, same_without_clusters) in [
        (&["door", "ac", "thermometer", "ac_2"][..], &joined, false),
        (&["door", "ac", "thermometer"][..], &apart, true),
    ] {
        let mut learner = Learner::new(&names(objects));
        learner.observe(log);
        let fits = Fits::default();
        let mut made = Vec::new();
        let mut models = Vec::new();
        for config in [LearnConfig::default(), no_clusters, filtered] {
            let shared = without_time(learner.learn_sharing(Method::Irl, &config, &fits).unwrap());
            made.push(fits.made());
            assert_eq!(shared, without_time(learner.learn(Method::Irl, &config).unwrap()), "{objects:?} {config:?}");
            models.push(shared.model);
        }
        assert_eq!(models[0] == models[1], same_without_clusters, "{objects:?}");
        assert_eq!(made[1] == made[0], same_without_clusters, "{objects:?}: fits made {made:?}");
        assert!(made[0] > 0);
    }
}

#[test]
fn learned_cluster_edges_are_quantiles_of_the_observations() {
    // Hand check of the discretisation: 0..100 in steps of 1, four bins: edges at 25, 50, 75.
    let dims = vec![Dimension { name: "thermometer".into(), kind: DimensionKind::Reading }];
    let views: Vec<View> = (0..100)
        .map(|k| View { row: k, time_secs: 0.0, values: vec![k as f64], occupant_seen: false, robot_set: Vec::new() })
        .collect();
    let quartiles = ClusterConfig { edges_at: EdgesAt::Patrols, ..ClusterConfig::default() };
    let a = Abstraction::partition(&dims, &views, &[], &quartiles);
    assert_eq!(a.cues, vec![CueCluster { members: vec![0], edges: vec![25.0, 50.0, 75.0] }]);
    assert_eq!(a.cue_bins(&[25.0]), vec![0]);
    assert_eq!(a.cue_bins(&[25.5]), vec![1]);
    assert_eq!(a.cue_bins(&[99.0]), vec![3]);
    // At the footprints' cues instead: four footprints at 10, 20, 30, 40 give edges at the
    // quantiles of those, 20, 30, 40 (none of them the home's maximum); with three footprints,
    // fewer than the bins, the patrols' edges again.
    let footprints = EdgesAt::Footprints;
    let prints: Vec<Sample> = [40.0, 10.0, 30.0, 20.0]
        .iter()
        .map(|&c| Sample { row: 0, time_secs: 0.0, cue: vec![c], changes: vec![(0, 1)] })
        .collect();
    let cues: Vec<&Sample> = prints.iter().collect();
    let at = |cues: &[&Sample]| {
        Abstraction::partition(&dims, &views, cues, &ClusterConfig { edges_at: footprints, ..Default::default() })
    };
    assert_eq!(at(&cues).cues[0].edges, vec![20.0, 30.0, 40.0]);
    assert_eq!(at(&cues[..3]).cues[0].edges, vec![25.0, 50.0, 75.0]);
}

#[test]
fn the_robot_believes_what_it_set_until_it_looks_again() {
    let names = vec!["door".to_string(), "ac".to_string()];
    let weather = [24.0, 85.0, 3.0, 0.0];
    let mut set_it = record(0.0, weather, vec![("door", door(0)), ("ac", switch(false))], true);
    set_it.robot_changes = vec![("door".into(), "open".into())];
    // Next patrol the door is not seen (a closed room, say), then it is seen closed again.
    let mut unseen = record(1800.0, weather, vec![("ac", switch(false))], false);
    unseen.objects.insert(0, ("door".into(), None));
    let closed = record(3600.0, weather, vec![("door", door(0)), ("ac", switch(false))], false);
    let records = [set_it, unseen, closed];
    let dims = habitbot::habits::state::dimensions(&names, &records, &Default::default());
    let d = dims.iter().position(|dim| dim.name == "door").unwrap();
    let views = habitbot::habits::state::views(&dims, &names, &records);
    // The first view is what it saw (closed), with what it set (open = level 2) beside it.
    assert_eq!((views[0].values[d], views[0].robot_set.clone()), (0.0, vec![(d, 2)]));
    assert_eq!(views[1].values[d], 2.0, "unseen, the door is as the robot left it");
    // The occupant, seen on the first patrol, kept the door open a while (agreeable), then shut it:
    // a footprint open→closed whose cue has the door open.
    let found = habitbot::habits::footprints::samples(&dims, &views, false);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].agreeable() && found[0].cue[d] == 2.0, "{found:?}");
    assert_eq!((found[1].changes.clone(), found[1].cue[d]), (vec![(d, 0)], 2.0));
}
