//! The error decomposition: for each cause, a hand-made case where that cause is the only error,
//! so each category can be wrong and be caught; and the evidence read from a hand-made log.

use std::collections::{BTreeMap, BTreeSet};

use habitbot::eval::causes::{Evidence, Footprints};
use habitbot::eval::score::{OccupantAnswers, verdict_text};
use habitbot::eval::{Answered, Cause, ErrorCauses, Judged, OccupantChange, decompose};
use habitbot::habits::asking::Asking;
use habitbot::habits::{LearnConfig, Learned, Learner, Method};
use habitbot::household::{Cues, Habit, HabitFile, HomeState};
use habitbot::obslog::{ObservationRecord, Percept};
use habitbot::vocab::{DoorState, ObjectKind, ObjectState, OutdoorState, Point};

/// The AC on above 27 °C indoors and off below 25 °C; the door open when it is 18–27 °C outside,
/// and no rule for it otherwise (the occupant does not care).
fn habit() -> Habit {
    let file: HabitFile = toml::from_str(
        r#"
        name = "hand"
        [[rules]]
        object = "ac"
        set = "on"
        when = { indoor_c = { above = 27.0 } }
        [[rules]]
        object = "ac"
        set = "off"
        when = { indoor_c = { below = 25.0 } }
        [[rules]]
        object = "door"
        set = "open"
        when = { outdoor_c = { above = 18.0, below = 27.0 } }
        "#,
    )
    .unwrap();
    let objects = [
        ("door".to_string(), ObjectKind::Door),
        ("ac".to_string(), ObjectKind::AcSwitch),
        ("thermometer".to_string(), ObjectKind::Thermometer),
    ];
    Habit::from_file(file, std::path::Path::new("hand.toml"), &objects).unwrap()
}

fn names() -> Vec<String> {
    ["door", "ac", "thermometer"].map(String::from).to_vec()
}

fn record(k: usize, outdoor_c: f32, door: DoorState, ac: bool, indoor_c: f32) -> ObservationRecord {
    ObservationRecord {
        time_secs: k as f64 * 1800.0,
        local_time: None,
        weather: OutdoorState { temperature_c: outdoor_c, humidity_pct: 60.0, wind_mps: 2.0, rain_mm: Some(0.0) }
            .into(),
        cues: Vec::new(),
        objects: vec![
            ("door".into(), Some(Percept::Door { state: door, angle_deg: 0.0, confidence: 1.0 })),
            ("ac".into(), Some(Percept::Switch { on: ac, confidence: 1.0 })),
            ("thermometer".into(), Some(Percept::Thermometer { reading_c: indoor_c, confidence: 1.0 })),
        ],
        occupant: Some(Point::new(0.0, 0.0)),
        robot_changes: Vec::new(),
    }
}

/// Four days of an occupant who follows the habit exactly: the house warms while the AC is off
/// and cools while it runs, they switch it at the thresholds; the door stays open, it is 22 °C
/// outside.
fn week() -> Vec<ObservationRecord> {
    let (mut indoor, mut ac) = (24.0f32, false);
    (0..192)
        .map(|k| {
            let r = record(k, 22.0, DoorState::Open, ac, indoor);
            if indoor > 27.0 {
                ac = true;
            } else if indoor < 25.0 {
                ac = false;
            }
            indoor += if ac { -0.6 } else { 0.45 };
            r
        })
        .collect()
}

fn learn(method: Method) -> Learned {
    let mut learner = Learner::new(&names());
    learner.observe(&week());
    learner.learn(method, &LearnConfig::default()).unwrap().model
}

/// The model's dimensions are the weather's four, then door, ac, thermometer.
fn values(outdoor_c: f64, door: DoorState, ac: bool, indoor_c: f64) -> Vec<f64> {
    vec![outdoor_c, 60.0, 2.0, 0.0, door.level() as f64, f64::from(u8::from(ac)), indoor_c]
}

fn home(outdoor_c: f32, door: DoorState, ac: bool, indoor_c: f64) -> HomeState {
    let outdoor = OutdoorState { temperature_c: outdoor_c, humidity_pct: 60.0, wind_mps: 2.0, rain_mm: Some(0.0) };
    let objects = BTreeMap::from([
        ("door".to_string(), ObjectState::Door(door)),
        ("ac".to_string(), ObjectState::Switch { on: ac }),
        ("thermometer".to_string(), ObjectState::Thermometer { reading_c: indoor_c }),
    ]);
    HomeState { cues: Cues { outdoor, indoor_c, hour: None, home: Some(true) }, objects }
}

/// Evidence of plenty of kept, regular footprints of both AC changes, and pure cells.
fn plenty() -> Evidence {
    let prints = Footprints { found: 10, kept: 10, kept_irregular: 0 };
    Evidence {
        footprints: BTreeMap::from([("ac=on".to_string(), prints), ("ac=off".to_string(), prints)]),
        occupant_changes: BTreeMap::from([("ac=on".to_string(), 10), ("ac=off".to_string(), 10)]),
        answers: BTreeMap::new(),
    }
}

/// Explains one patrol the model answered with `decided`, the true home `truth`, perceived as
/// `perceived`; the only error must be of `cause`, for the judgement and the decision alike.
fn only(cause: Cause, model: &Learned, evidence: &Evidence, values: Vec<f64>, decided: &[&str], truth: HomeState) {
    only_perceived(cause, model, evidence, values, decided, truth.clone(), truth);
}

/// [`decompose`] on one decision point: the model's answer `judged`, the true home and the home
/// as perceived.
fn explain(model: &Learned, evidence: &Evidence, judged: &Judged, truth: &HomeState, seen: &HomeState) -> ErrorCauses {
    let (occupant, perceived) = (verdict_text(&habit(), truth), verdict_text(&habit(), seen));
    let answered = Answered { judged, truth, occupant: &occupant, perceived: Some(&perceived), decision_point: true };
    decompose(&mut Asking::new(model), evidence, &habit(), &[answered])
}

fn only_perceived(
    cause: Cause,
    model: &Learned,
    evidence: &Evidence,
    values: Vec<f64>,
    decided: &[&str],
    truth: HomeState,
    perceived: HomeState,
) {
    let judged = Judged { row: 0, values, decided: decided.iter().map(|s| s.to_string()).collect() };
    let causes: ErrorCauses = explain(model, evidence, &judged, &truth, &perceived);
    assert_eq!(causes.misjudged.total(), 1, "{cause:?}: one wrong judgement: {causes:?}");
    assert_eq!(causes.misjudged.get(cause), 1, "{cause:?}: {causes:?}");
    // The decision is wrong too where the occupant wants a change (a decision point).
    if !habit().verdict(&truth).agreeable() {
        assert_eq!((causes.misdecided.total(), causes.misdecided.get(cause)), (1, 1), "{cause:?}: {causes:?}");
    }
}

#[test]
fn a_misread_home_is_perceptions_fault() {
    // 28 °C indoors, the AC off: they want it on. The robot read the switch as on, so it did
    // nothing — as the occupant would have, had the switch been on.
    let model = learn(Method::BaselineExact);
    let truth = home(22.0, DoorState::Open, false, 28.0);
    let seen = home(22.0, DoorState::Open, true, 28.0);
    only_perceived(Cause::Perception, &model, &plenty(), values(22.0, DoorState::Open, true, 28.0), &[], truth, seen);
}

#[test]
fn a_misread_elsewhere_does_not_explain_a_wrong_decision() {
    // 28 °C indoors, AC off, mild outside, door closed: they want the AC on and the door open.
    // The robot misread the door as open, so on the perceived home only "AC on" is wanted.
    let model = learn(Method::BaselineExact);
    let truth = home(22.0, DoorState::Closed, false, 28.0);
    let seen = home(22.0, DoorState::Open, false, 28.0);
    let state = values(22.0, DoorState::Open, false, 28.0);
    let judged = Judged { row: 0, values: state, decided: vec!["door=closed".into()] };
    let causes = explain(&model, &plenty(), &judged, &truth, &seen);
    // The model would close the door and leave the AC: wrong on both, and on the door the
    // misread explains it — perception.
    assert_eq!(causes.misdecided.total(), 1);
    assert_eq!(causes.misdecided.get(Cause::Perception), 1, "{causes:?}");
    // The model would open the door and leave the AC: wrong only on the AC, which the robot saw
    // right — not perception (plenty of footprints, no mixed cell: the model's own fault).
    let judged =
        Judged { row: 0, values: values(22.0, DoorState::Open, false, 28.0), decided: vec!["door=open".into()] };
    let causes = explain(&model, &plenty(), &judged, &truth, &seen);
    assert_eq!(causes.misdecided.total(), 1);
    assert_eq!(causes.misdecided.get(Cause::Reward), 1, "{causes:?}");
}

#[test]
fn a_change_to_an_object_they_do_not_care_about_is_dont_care() {
    // 30 °C outside: no rule for the door; the model closes it.
    let model = learn(Method::BaselineExact);
    let truth = home(30.0, DoorState::Open, false, 26.0);
    let state = values(30.0, DoorState::Open, false, 26.0);
    only(Cause::DontCare, &model, &plenty(), state, &["door=closed"], truth);
}

#[test]
fn a_change_learned_from_irregular_footprints_is_irregular() {
    // Mild outside: they want the door open, and it is. The model half-closes it, having kept a
    // footprint of that which was one of the occupant's irregular changes.
    let model = learn(Method::BaselineExact);
    let mut evidence = plenty();
    evidence.footprints.insert("door=half_open".into(), Footprints { found: 2, kept: 2, kept_irregular: 1 });
    let truth = home(22.0, DoorState::Open, false, 26.0);
    only(Cause::Irregular, &model, &evidence, values(22.0, DoorState::Open, false, 26.0), &["door=half_open"], truth);
}

#[test]
fn a_missed_change_is_blamed_on_the_footprints_it_lacked() {
    let model = learn(Method::BaselineExact);
    let truth = || home(22.0, DoorState::Open, false, 28.0);
    let state = || values(22.0, DoorState::Open, false, 28.0);
    let with = |prints: Footprints, made: usize| {
        let mut evidence = plenty();
        evidence.footprints.insert("ac=on".into(), prints);
        evidence.occupant_changes.insert("ac=on".into(), made);
        evidence
    };
    // They switched it on while the robot observed, but no patrol ever saw it on.
    let unseen = with(Footprints::default(), 3);
    only(Cause::UnseenChange, &model, &unseen, state(), &[], truth());
    // Never switched on at all while observed.
    only(Cause::TooFewSamples, &model, &with(Footprints::default(), 0), state(), &[], truth());
    // Seen four times, every one dropped by the filter.
    let dropped = with(Footprints { found: 4, kept: 0, kept_irregular: 0 }, 4);
    only(Cause::FilterDropped, &model, &dropped, state(), &[], truth());
    // Two kept: too few.
    let few = with(Footprints { found: 2, kept: 2, kept_irregular: 0 }, 2);
    only(Cause::TooFewSamples, &model, &few, state(), &[], truth());
}

#[test]
fn a_cell_that_mixes_answers_is_the_basis() {
    let model = learn(Method::BaselineExact);
    let state = values(22.0, DoorState::Open, false, 28.0);
    let mut evidence = plenty();
    let key = ("ac".to_string(), Evidence::cell_of(&model, &habit(), "ac", &state));
    evidence.answers.insert(key.clone(), BTreeSet::from([String::new(), "ac=on".to_string()]));
    only(Cause::Basis, &model, &evidence, state.clone(), &[], home(22.0, DoorState::Open, false, 28.0));
    // The same cell, pure: not the basis (the baseline has no threshold: its own fault).
    evidence.answers.insert(key, BTreeSet::from(["ac=on".to_string()]));
    only(Cause::Reward, &model, &evidence, state, &[], home(22.0, DoorState::Open, false, 28.0));
}

#[test]
fn irl_below_its_threshold_is_the_threshold_and_a_wrong_ranking_is_the_reward() {
    let Learned::Irl(mut irl) = learn(Method::Irl) else { unreachable!() };
    let state = values(22.0, DoorState::Open, false, 29.5);
    let truth = || home(22.0, DoorState::Open, false, 29.5);
    // Learned from an occupant who follows the rule, the reward ranks "on" first at 29.5 °C.
    assert_eq!(
        habitbot::habits::HabitModel::best_action(&irl, &state),
        vec![(5, 1)],
        "the learned reward switches the AC on when hot"
    );
    // A threshold above any gain: it does nothing, and the threshold is to blame.
    irl.better_by = 1e9;
    only(Cause::Threshold, &Learned::Irl(irl.clone()), &plenty(), state.clone(), &[], truth());
    // A reward that ranks nothing above anything (all weights 0): no change gains, whatever the
    // threshold — the reward's fault.
    irl.better_by = 0.0;
    irl.weights.iter_mut().for_each(|w| *w = 0.0);
    let flat = Learned::Irl(irl);
    assert!(habitbot::habits::HabitModel::best_action(&flat, &state).is_empty());
    only(Cause::Reward, &flat, &plenty(), state, &[], truth());
}

#[test]
fn right_answers_have_no_cause() {
    let model = learn(Method::BaselineExact);
    let truth = home(22.0, DoorState::Open, false, 28.0);
    let judged = Judged { row: 0, values: values(22.0, DoorState::Open, false, 28.0), decided: vec!["ac=on".into()] };
    let causes = explain(&model, &plenty(), &judged, &truth, &truth);
    assert_eq!((causes.misjudged.total(), causes.misdecided.total()), (0, 0));
}

#[test]
fn the_evidence_is_read_from_the_log_the_filter_and_the_occupants_own_log() {
    // Six patrols: the occupant switches the AC on between patrols 1 and 2 (regular) and
    // half-closes the door between 3 and 4 (irregular); between 4 and 5 they switch the AC off
    // and on again, which no patrol sees.
    let rows = [
        record(0, 22.0, DoorState::Open, false, 28.0),
        record(1, 22.0, DoorState::Open, false, 28.5),
        record(2, 22.0, DoorState::Open, true, 27.5),
        record(3, 22.0, DoorState::Open, true, 26.5),
        record(4, 22.0, DoorState::HalfOpen, true, 25.5),
        record(5, 22.0, DoorState::HalfOpen, true, 25.0),
    ];
    let change = |k: f64, object: &str, state: &str, regular: bool| OccupantChange {
        time_secs: k * 1800.0,
        object: object.into(),
        state: state.into(),
        regular,
    };
    let occupant = [
        change(1.5, "ac", "on", true),
        change(3.5, "door", "half_open", false),
        change(4.2, "ac", "off", true),
        change(4.6, "ac", "on", true),
        // After the last observed patrol: not counted.
        change(7.0, "ac", "off", true),
    ];
    let model = learn(Method::BaselineExact);
    // The filter kept the door's footprint (row 4) and dropped the AC's (row 2).
    let kept = BTreeSet::from([4]);
    let answers = OccupantAnswers::of(&habit(), &rows);
    let evidence = Evidence::gather(&model, &names(), &rows, &answers, &kept, &occupant, &habit());
    assert_eq!(evidence.footprints["ac=on"], Footprints { found: 1, kept: 0, kept_irregular: 0 });
    assert_eq!(evidence.footprints["door=half_open"], Footprints { found: 1, kept: 1, kept_irregular: 1 });
    assert_eq!(evidence.footprints.len(), 2, "{:?}", evidence.footprints);
    assert_eq!(evidence.occupant_changes.get("ac=on"), Some(&2));
    assert_eq!(evidence.occupant_changes.get("ac=off"), Some(&1));
    assert!(!evidence.occupant_changes.contains_key("door=half_open"), "irregular changes are not the habit's");
    // Row 1 (28.5 °C, AC off): they want it on; row 3 (26.5 °C, on): they leave it.
    let cell = |k: usize| {
        let state = values(22.0, DoorState::Open, k >= 2, [28.0, 28.5, 27.5, 26.5][k]);
        ("ac".to_string(), Evidence::cell_of(&model, &habit(), "ac", &state))
    };
    assert!(evidence.answers[&cell(1)].contains("ac=on"));
    assert!(evidence.answers[&cell(3)].contains(""));
    // The AC's cell is the thermometer's bin and the AC's level: the outdoor weather, which its
    // rules do not read, is not in it.
    assert_eq!(cell(1).1.len(), 2, "{:?}", cell(1));
}
