//! The comparisons of the max-margin problem, built from the kept samples: the feature
//! expectations of what the occupant chose against each alternative.

use super::footprints::Sample;
use super::irl::{Posed, Row, SpanRows};
use super::learn::LearnConfig;
use super::model::IrlHabit;

/// The comparisons of the max-margin problem: at each kept sample's cue, the settings the
/// occupant chose against each setting of one cluster changed to another level — the paper's
/// α1 (agreeable with the habit) against α2 (the disagreeable alternatives). Identical
/// comparisons constrain ω identically and are posed once — weighing, with `count_repeats`, as
/// many as the samples that posed them. With `weak_agreeable`, only a setting the occupant
/// changed is held to the margin; the settings they left as they were are held weakly (not
/// worse than the alternative).
pub(super) fn comparisons(model: &IrlHabit, kept: &[&Sample], config: &LearnConfig) -> Comparisons {
    use std::collections::HashMap;
    use std::collections::hash_map::Entry;
    type Map<K, V> = HashMap<K, V, foldhash::fast::FixedState>;
    // What each sample asks about: its cue bins, the settings chosen, the settings met.
    let asked_by: Vec<[Vec<usize>; 3]> = kept
        .iter()
        .map(|sample| {
            let levels = |values: &[f64]| model.abstraction.setting_levels(values);
            [model.abstraction.cue_bins(&sample.cue), levels(&sample.chosen()), levels(&sample.cue)]
        })
        .collect();
    // First the comparisons by what poses them — the cue bins, the settings chosen, the setting
    // changed, its other level and whether it is held to the margin — each with the first
    // sample of its group and how many the group holds. Samples at one cue bin with one choice pose the
    // same comparisons, and are rolled out once: they are grouped first, one key a sample and
    // not one for each comparison it poses (a year's log: 49,516 samples, 2 million
    // comparisons asked, whose keys' hashing was a fifth of its learn). Where what they met
    // decides how a comparison is held (`weak_agreeable`) or what it is (cells cut on the level
    // found), it is part of the key; two groups that differ only in it then pose some
    // comparisons twice, and the second is taken back below, as any comparison posed before.
    // Counted first, the rows are then written into one allocation of their number, not grown
    // (a copy of every row at each doubling).
    let reads_found = model.basis.reads_found();
    // (cue bins, settings chosen, settings met where they count)
    type Group<'a> = (&'a [usize], &'a [usize], &'a [usize]);
    let mut groups: Map<Group<'_>, usize> = Map::default();
    // (first sample, samples) of each group, in the order of their first samples.
    let mut firsts: Vec<(usize, f64)> = Vec::new();
    for (i, [bins, chosen, met]) in asked_by.iter().enumerate() {
        let met: &[usize] = if reads_found || config.weak_agreeable { met } else { &[] };
        match groups.entry((bins, chosen, met)) {
            Entry::Occupied(at) => firsts[*at.get()].1 += 1.0,
            Entry::Vacant(at) => {
                at.insert(firsts.len());
                firsts.push((i, 1.0));
            }
        }
    }
    drop(groups);
    // (sample, setting, other level, held to the margin, times asked)
    let mut asks: Vec<(usize, usize, usize, bool, f64)> = Vec::new();
    for &(i, times) in &firsts {
        let [_, chosen, met] = &asked_by[i];
        for s in 0..chosen.len() {
            let margin = !config.weak_agreeable || chosen[s] != met[s];
            asks.extend((0..model.basis.levels[s]).filter(|&l| l != chosen[s]).map(|l| (i, s, l, margin, times)));
        }
    }
    let mut program = Comparisons { rows: SpanRows::new(model.basis.len()), posed: Vec::new() };
    // Comparisons posed so far by a hash of their values' bits (and how each is held), each
    // hash with the comparisons that have it; equal only if every bit is. Keyed by the bits
    // themselves this map held a second copy of every comparison (a year's learn: 168 MB a
    // cue choice).
    let mut seen: Map<(u64, bool), Vec<usize>> = Map::default();
    let bits_hash = |row: Row<'_>| {
        use std::hash::{BuildHasher, Hasher};
        let mut hasher = foldhash::fast::FixedState::default().build_hasher();
        row.key().for_each(|v| hasher.write_u64(v));
        hasher.finish()
    };
    // Where the cue model does not read the settings, a cue cluster rolls out alike under any
    // settings, and μ of the alternative differs from μ of the choice only in setting s's
    // functions (they read s's level set and found, nothing else): the comparison is the
    // choice's minus the alternative's there — the numbers the whole subtraction gives, bit
    // for bit — and 0 elsewhere, x − x. A home of many objects (more than 64 setting
    // combinations) learns only that span a row, and writes only it (a year's log with cells
    // that read the level found: three quarters of its learn went into whole μ of alternatives).
    let unconditioned = !model.transitions.conditioned;
    // Each setting's functions at each level, and a range that holds all of them, looked up once.
    let blocks: Vec<Vec<_>> = (0..model.basis.levels.len())
        .map(|s| (0..model.basis.levels[s]).map(|l| model.basis.blocks(s, l)).collect())
        .collect();
    let spans: Vec<_> = (0..model.basis.levels.len()).map(|s| model.basis.setting_span(s)).collect();
    let mut row = vec![0.0; model.basis.len()];
    // The alternative's functions of the setting changed (zero elsewhere).
    let mut alternative_part = vec![0.0; model.basis.len()];
    let expectations = |bins: &[usize], met: &[usize], levels: &[usize]| model.expectations(bins, met, levels);
    // The chosen settings' μ, of the sample whose comparisons are being written. An
    // alternative's μ is not kept: in a year's log 2 % of them are asked again.
    let mut chosen_mu: Option<(usize, Vec<f64>)> = None;
    // The cells' probabilities at that sample's cue, made for its μ and read again by its
    // alternatives'.
    let mut steps = model.basis.cell_steps(&model.discount);
    // There, too, a comparison of setting s is its cue bins, s's chosen level and the other
    // one (and, with cells cut on it, the level s was found at), whatever the other settings
    // are: one asked again under other settings is the row already posed, bit for bit, and is
    // not written again (a year's log: most of them). Keyed by (cue bins' number, s, its level
    // found where read, its chosen level, the other, how it is held); each with the comparison
    // it was posed as.
    let mut bins_number: Map<&[usize], usize> = Map::default();
    let mut posed_as: Map<(usize, usize, usize, usize, usize, bool), usize> = Map::default();
    for &(i, s, l, margin, times) in &asks {
        let [bins, chosen, met] = &asked_by[i];
        let asked_before = unconditioned.then(|| {
            let next = bins_number.len();
            let found = if reads_found { met[s] } else { 0 };
            (*bins_number.entry(bins).or_insert(next), s, found, chosen[s], l, margin)
        });
        if let Some(&k) = asked_before.as_ref().and_then(|key| posed_as.get(key)) {
            if config.count_repeats {
                program.posed[k].weight += times;
            }
            continue;
        }
        let mu = match &chosen_mu {
            Some((of, mu)) if *of == i => mu,
            _ => {
                steps = model.basis.cell_steps(&model.discount);
                &chosen_mu.insert((i, model.expectations_with(&mut steps, (bins, met, chosen)))).1
            }
        };
        // Written, then taken back if it was posed before.
        if unconditioned {
            // The choice's functions of s are its blocks at the chosen level, the alternative's
            // those at l (the span between them may hold other settings' pairs: x − x there).
            model.setting_expectations(&mut steps, (bins, chosen), (s, met[s], l), &mut alternative_part);
            for block in blocks[s][chosen[s]].iter().chain(&blocks[s][l]) {
                for ((r, m), a) in
                    row[block.clone()].iter_mut().zip(&mu[block.clone()]).zip(&alternative_part[block.clone()])
                {
                    *r = m - a;
                }
            }
            let within = spans[s].clone();
            program.rows.push_within(&row, within.clone());
            row[within.clone()].fill(0.0);
            alternative_part[within].fill(0.0);
        } else {
            let mut other = chosen.clone();
            other[s] = l;
            let alternative = expectations(bins, met, &other);
            row.iter_mut().zip(mu.iter().zip(&alternative)).for_each(|(r, (a, b))| *r = a - b);
            program.rows.push(&row);
        }
        let new = program.rows.row(program.len());
        let hashed = (bits_hash(new), margin);
        let found =
            seen.get(&hashed).and_then(|ks| ks.iter().copied().find(|&k| program.rows.row(k).key().eq(new.key())));
        let weight = if config.count_repeats { times } else { 1.0 };
        let posed = match found {
            Some(k) => {
                program.rows.pop();
                if config.count_repeats {
                    program.posed[k].weight += times;
                }
                k
            }
            None => {
                seen.entry(hashed).or_default().push(program.len());
                program.posed.push(Posed { weight, margin });
                program.len() - 1
            }
        };
        if let Some(key) = asked_before {
            posed_as.insert(key, posed);
        }
    }
    program
}

/// The comparisons of one max-margin program, each held as the span of functions it touches
/// (where the cue model does not read the settings, one setting's block), handed to the solver
/// without a copy.
pub(super) struct Comparisons {
    /// The comparisons.
    pub rows: SpanRows,
    /// How each is posed.
    pub posed: Vec<Posed>,
}

impl Comparisons {
    /// The number of comparisons.
    pub(super) fn len(&self) -> usize {
        self.posed.len()
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::habits::basis::BasisKind;
    use crate::habits::cells::CellConfig;
    use crate::habits::{Learned, Learner, Method};
    use crate::obslog::{ObservationRecord, Percept};
    use crate::vocab::{OutdoorState, Point};

    /// Seven switches (128 combinations: a cue model that does not read them), each switched
    /// at random, more often the warmer or wetter it is.
    fn log(rng: &mut ChaCha8Rng) -> (Vec<String>, Vec<ObservationRecord>) {
        let names: Vec<String> = (0..7).map(|i| format!("switch_{i}")).collect();
        let mut on = [false; 7];
        let records = (0..400)
            .map(|k| {
                let (warm, wet) = (rng.random_range(0..3), rng.random_range(0..3));
                let weather = OutdoorState {
                    temperature_c: [18.0, 24.0, 30.0][warm],
                    humidity_pct: [40.0, 60.0, 90.0][wet],
                    wind_mps: 3.0,
                    rain_mm: Some(0.0),
                };
                let objects =
                    names.iter().zip(&on).map(|(n, &o)| (n.clone(), Some(Percept::Switch { on: o, confidence: 1.0 })));
                let record = ObservationRecord {
                    time_secs: k as f64 * 1800.0,
                    local_time: None,
                    weather: weather.into(),
                    cues: Vec::new(),
                    objects: objects.collect(),
                    occupant: Some(Point::new(0.0, 0.0)),
                    robot_changes: Vec::new(),
                };
                for (i, o) in on.iter_mut().enumerate() {
                    *o = rng.random_range(0..4) < [warm, wet][i % 2] + usize::from(i % 3 == 0);
                }
                record
            })
            .collect();
        (names, records)
    }

    #[test]
    fn a_big_home_s_comparisons_are_the_choice_s_mu_less_each_alternative_s() {
        // Written one setting's functions at a time, each comparison must be what subtracting
        // the two μ put together whole gives, bit for bit — with the pairs and cells together
        // (a setting's span then holds other settings' pairs), the cells alone, and cells that
        // read the level found — on samples drawn afresh.
        let mut rng = ChaCha8Rng::seed_from_u64(35);
        let (names, records) = log(&mut rng);
        let found = CellConfig { found_level: true, ..CellConfig::default() };
        let bins_only = CellConfig { found_level: false, ..found };
        for (basis, cells) in [(BasisKind::Grown, found), (BasisKind::Grown, bins_only), (BasisKind::Cells, found)] {
            let config = LearnConfig { basis, cells, ..LearnConfig::default() };
            let mut learner = Learner::new(&names);
            learner.observe(&records);
            let Learned::Irl(model) = learner.learn(Method::Irl, &config).unwrap().model else { panic!("not IRL") };
            assert!(!model.transitions.conditioned);
            assert_eq!(model.basis.pairs, basis == BasisKind::Grown);
            assert!(!model.basis.cells.iter().all(|c| c.len() <= 1), "no cell was cut");
            let dims = &model.abstraction.dims;
            let samples: Vec<Sample> = (0..60)
                .map(|k| {
                    let cue: Vec<f64> = dims
                        .iter()
                        .map(|d| {
                            if d.kind.is_setting() {
                                rng.random_range(0..d.kind.levels()) as f64
                            } else {
                                rng.random_range(15.0..95.0)
                            }
                        })
                        .collect();
                    let mut changes = Vec::new();
                    for d in (0..dims.len()).filter(|&d| dims[d].kind.is_setting()) {
                        if rng.random_bool(0.3) {
                            changes.push((d, rng.random_range(0..dims[d].kind.levels())));
                        }
                    }
                    Sample { row: k, time_secs: 0.0, cue, changes }
                })
                .collect();
            let kept: Vec<&Sample> = samples.iter().collect();
            let program = comparisons(&model, &kept, &config);
            let key = |row: &[f64]| row.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let mut written: Vec<Vec<u64>> = (0..program.len()).map(|k| key(&program.rows.row(k).to_dense())).collect();
            let mut subtracted = Vec::new();
            for sample in &samples {
                let bins = model.abstraction.cue_bins(&sample.cue);
                let met = model.abstraction.setting_levels(&sample.cue);
                let chosen = model.abstraction.setting_levels(&sample.chosen());
                let mu = model.expectations(&bins, &met, &chosen);
                for s in 0..chosen.len() {
                    for l in (0..model.basis.levels[s]).filter(|&l| l != chosen[s]) {
                        let mut other = chosen.clone();
                        other[s] = l;
                        let alternative = model.expectations(&bins, &met, &other);
                        subtracted.push(key(&mu.iter().zip(&alternative).map(|(a, b)| a - b).collect::<Vec<_>>()));
                    }
                }
            }
            for rows in [&mut written, &mut subtracted] {
                rows.sort_unstable();
                rows.dedup();
            }
            assert_eq!(written.len(), subtracted.len(), "{basis:?}, found level {}", cells.found_level);
            assert!(written == subtracted, "{basis:?}, found level {}: rows differ", cells.found_level);
        }
    }
}
