//! The acting robot between two learns: a change the occupant undid is held back until the
//! habit is learned again.

use habitbot::act::{ActionSummary, Servant};
use habitbot::habits::{LearnConfig, Learner, Method};
use habitbot::obslog::{ObservationRecord, Percept};
use habitbot::vocab::{DoorState, ObjectState, OutdoorState};

/// A patrol at minute `minute` that saw the door `open` or closed, at 22 °C, the occupant there.
fn patrol(minute: f64, open: bool) -> ObservationRecord {
    let state = if open { DoorState::Open } else { DoorState::Closed };
    ObservationRecord {
        time_secs: 60.0 * minute,
        local_time: None,
        weather: OutdoorState { temperature_c: 22.0, humidity_pct: 50.0, wind_mps: 1.0, rain_mm: Some(0.0) }.into(),
        cues: Vec::new(),
        objects: vec![("door".to_string(), Some(Percept::Door { state, angle_deg: 0.0, confidence: 1.0 }))],
        occupant: Some(habitbot::vocab::Point::new(0.0, 0.0)),
        robot_changes: Vec::new(),
    }
}

#[test]
fn a_change_the_occupant_undid_waits_for_the_next_learn() {
    let names = vec!["door".to_string()];
    // The occupant opens the closed door at 22 °C: the memorising baseline opens it there.
    let log = [patrol(0.0, false), patrol(30.0, true), patrol(60.0, true)];
    let mut learner = Learner::new(&names);
    learner.observe(&log);
    let model = learner.learn(Method::BaselineNearest, &LearnConfig::default()).unwrap().model;
    let opens = |decided: &[habitbot::act::Decision]| {
        decided.len() == 1 && decided[0].state == ObjectState::Door(DoorState::Open)
    };
    let mut servant = Servant::new(model.clone());
    let mut first = patrol(90.0, false);
    assert!(opens(&servant.decide(&names, &first)));
    first.robot_changes = vec![("door".to_string(), "open".to_string())];
    servant.believe(&names, 0, &first);
    // The next patrol sees it closed again: undone, and not made again...
    let undone = patrol(120.0, false);
    assert!(servant.decide(&names, &undone).is_empty());
    servant.believe(&names, 1, &undone);
    assert!(servant.decide(&names, &patrol(150.0, false)).is_empty());
    assert_eq!(servant.summary().held_back, 2);
    // ... until the habit is learned again (from the log that shows the undoing).
    let mut relearned = Servant::after(model.clone(), &names, &[first.clone(), undone], servant.summary());
    assert!(opens(&relearned.decide(&names, &patrol(180.0, false))));
    // A change the next patrol sees kept is no veto, even if the occupant undoes it later.
    let mut kept = Servant::new(model);
    kept.believe(&names, 0, &first);
    kept.believe(&names, 1, &patrol(120.0, true));
    assert!(opens(&kept.decide(&names, &patrol(150.0, false))));
    assert_eq!(kept.summary(), ActionSummary { patrols_judged: 1, ..ActionSummary::default() });
}
