//! Scoring a learned habit against the occupant's (ground truth, for evaluation only): r_A, the
//! share of home states the model judges as the occupant would, and r_D, the share of the
//! occupant's decision points — patrols with them at home and something in the home they would
//! change — where the model would do otherwise than they would.
//!
//! The model judges each held-out patrol from what the robot perceived (the observation log,
//! believed forward as in learning); the oracle judges the true state at the same patrol (the
//! truth log a run writes with `--truth`).

use serde::Serialize;

use crate::habits::asking::{Asking, believed_forward};
use crate::habits::{Dimension, Learned};
use crate::household::{Cues, Habit, HomeState};
use crate::obslog::{ObservationRecord, Percept};
use crate::vocab::{ObjectKind, ObjectState};

/// Why two logs cannot be scored together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScoreError {
    /// The logs have different numbers of patrols.
    #[error("the logs have {observed} and {truth} patrols; they must be of the same run")]
    Lengths {
        /// Patrols in the observation log.
        observed: usize,
        /// Patrols in the truth log.
        truth: usize,
    },
    /// A patrol starts at different times in the two logs.
    #[error("row {line}: the patrols start at different times")]
    Times {
        /// The line of the files, 1 = the header.
        line: usize,
    },
    /// No pair of rows to score on.
    #[error(
        "{}: no two consecutive rows from day {from_day} on give every dimension the model reads ({reads})",
        path.display()
    )]
    NoPairs {
        /// The log.
        path: std::path::PathBuf,
        /// The first day scored.
        from_day: f64,
        /// The model's dimensions.
        reads: String,
    },
    /// The truth log is of other objects than the observation log.
    #[error("{}: its objects ({}) are not the log's ({})", path.display(), truth.join(", "), observed.join(", "))]
    Objects {
        /// The truth log.
        path: std::path::PathBuf,
        /// Its objects.
        truth: Vec<String>,
        /// The observation log's.
        observed: Vec<String>,
    },
}

/// How well a model judges agreeability and chooses actions.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct HabitScore {
    /// Held-out states judged.
    pub states: usize,
    /// Judged as the occupant would.
    pub correct: usize,
    /// r_A = correct / states.
    pub r_a: f64,
    /// States the occupant finds agreeable.
    pub truly_agreeable: usize,
    /// States the model judges agreeable.
    pub judged_agreeable: usize,
    /// Of the truly agreeable states, those the model judges agreeable.
    pub agreeable_recognised: usize,
    /// Of the truly disagreeable states, those the model judges disagreeable.
    pub disagreeable_recognised: usize,
    /// The balanced accuracy of the judgement: the mean of the two recalls,
    /// agreeable_recognised / truly_agreeable and disagreeable_recognised / truly disagreeable
    /// (a class with no state left out; 0 with no state). Unlike r_A, "always agreeable" scores
    /// 0.5 on it however rare the disagreeable states are.
    pub balanced_a: f64,
    /// Decision points: held-out patrols with the occupant home and a change they would make.
    pub decision_points: usize,
    /// Of those, where the model's changes are not the occupant's.
    pub decisions_differing: usize,
    /// Of those, where they are.
    pub decisions_right: usize,
    /// r_D = decisions_differing / decision_points.
    pub r_d: f64,
    /// Each state judged wrongly: its row, what the model would change and what the occupant
    /// would.
    pub mistakes: Vec<Mistake>,
}

/// A state the model judged differently from the occupant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mistake {
    /// The log row (the first patrol is row 0).
    pub row: usize,
    /// What the model would change (empty: nothing).
    pub model: String,
    /// What the occupant would change (empty: nothing).
    pub occupant: String,
}

/// The objects (name, kind) a truth log shows.
pub fn object_kinds(names: &[String], truth: &[ObservationRecord]) -> Vec<(String, ObjectKind)> {
    names
        .iter()
        .enumerate()
        .filter_map(|(k, name)| {
            let kind = truth.iter().find_map(|r| r.objects.get(k).and_then(|(_, p)| p.as_ref()))?.kind();
            Some((name.clone(), kind))
        })
        .collect()
}

/// One held-out patrol as a model judged it.
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    /// The log row (the first patrol is row 0).
    pub row: usize,
    /// The home as the robot believed it, in the model's dimensions (a cue never seen: the
    /// model's median of it).
    pub values: Vec<f64>,
    /// What the model would change, as `object=state`, sorted (empty: agreeable).
    pub decided: Vec<String>,
}

/// Every patrol at or after `from_secs` that the model `asking` asks can judge — every setting
/// seen and a full true state — as it judges it; `observed` and `truth` are the same run's
/// logs, row for row.
pub fn judge(
    asking: &mut Asking,
    names: &[String],
    observed: &[ObservationRecord],
    truth: &[ObservationRecord],
    from_secs: f64,
) -> Result<Vec<Judged>, ScoreError> {
    if observed.len() != truth.len() {
        return Err(ScoreError::Lengths { observed: observed.len(), truth: truth.len() });
    }
    if let Some(row) =
        observed.iter().zip(truth).position(|(seen, true_record)| (seen.time_secs - true_record.time_secs).abs() > 1.0)
    {
        return Err(ScoreError::Times { line: row + 2 });
    }
    let model = asking.model();
    let mut judged = Vec::new();
    // Every setting must have been seen; a cue the feed does not give (no rain in the file) is
    // taken as the model's typical value, as when acting.
    for believed in believed_forward(model.dims(), names, observed, &model.abstraction().scale.median) {
        let seen = &observed[believed.row];
        if seen.time_secs < from_secs || !believed.settings_known || !shows_home(&truth[believed.row]) {
            continue;
        }
        let decided = action_text(model.dims(), &asking.best_action(&believed.values));
        judged.push(Judged { row: believed.row, values: believed.values, decided });
    }
    Ok(judged)
}

/// Changes (dimension, level) as sorted `object=state` texts.
pub fn action_text(dims: &[Dimension], changes: &[(usize, usize)]) -> Vec<String> {
    let mut text: Vec<String> =
        changes.iter().map(|&(d, l)| format!("{}={}", dims[d].name, dims[d].kind.level_name(l))).collect();
    text.sort();
    text
}

/// Scores `model` on the patrols at or after `from_secs`; `observed` and `truth` are the same
/// run's logs, row for row.
pub fn score_habit(
    model: &Learned,
    names: &[String],
    observed: &[ObservationRecord],
    truth: &[ObservationRecord],
    habit: &Habit,
    from_secs: f64,
) -> Result<HabitScore, ScoreError> {
    let judged = judge(&mut Asking::new(model), names, observed, truth, from_secs)?;
    Ok(score_judged(&judged, truth, &OccupantAnswers::of(habit, truth)))
}

/// The occupant's side of a log, the same for every model judged on it: at each patrol the
/// home (none where the record does not show all of it) and the occupant's verdict on it
/// (`object=state`, sorted; empty: agreeable, or no home).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupantAnswers {
    /// The home at each patrol.
    pub homes: Vec<Option<HomeState>>,
    /// The occupant's verdict on it.
    pub verdicts: Vec<Vec<String>>,
}

impl OccupantAnswers {
    /// The answers at each patrol of `truth`.
    pub fn of(habit: &Habit, truth: &[ObservationRecord]) -> Self {
        Self::of_homes(habit, truth.iter().map(home_state).collect())
    }

    /// The answers on `homes` (the home as perceived, say).
    pub fn of_homes(habit: &Habit, homes: Vec<Option<HomeState>>) -> Self {
        let verdicts =
            homes.iter().map(|home| home.as_ref().map(|h| verdict_text(habit, h)).unwrap_or_default()).collect();
        Self { homes, verdicts }
    }
}

/// Scores patrols as [`judge`] judged them against `truth` (the log they were judged on) and
/// the occupant's `answers` there.
pub fn score_judged(judged: &[Judged], truth: &[ObservationRecord], answers: &OccupantAnswers) -> HabitScore {
    let mut score = HabitScore::default();
    for judged in judged.iter().filter(|j| answers.homes[j.row].is_some()) {
        score.tally(judged.row, &truth[judged.row], &answers.verdicts[judged.row], judged.decided.clone());
    }
    score.finish()
}

/// An analysis reference, never the robot's input: the occupant's own rules applied to the home
/// as the robot perceived it (each object as last seen, the weather feed), scored like a
/// model — a reference for what perception and the patrols' timing allow (a model could still
/// guess a change made since an object was last seen). `observed` is the full
/// observation log of every object.
pub fn score_oracle_on_perception(
    names: &[String],
    observed: &[ObservationRecord],
    truth: &[ObservationRecord],
    habit: &Habit,
    from_secs: f64,
) -> Result<HabitScore, ScoreError> {
    if observed.len() != truth.len() {
        return Err(ScoreError::Lengths { observed: observed.len(), truth: truth.len() });
    }
    let mut score = HabitScore::default();
    for (row, (state, record)) in perceived_states(names, observed).into_iter().zip(truth).enumerate() {
        let (Some(seen), Some(true_state)) = (state, home_state(record)) else { continue };
        if record.time_secs < from_secs {
            continue;
        }
        score.tally(row, record, &verdict_text(habit, &true_state), verdict_text(habit, &seen));
    }
    Ok(score.finish())
}

/// The occupant's verdict on `state` as sorted `object=state` texts.
pub fn verdict_text(habit: &Habit, state: &HomeState) -> Vec<String> {
    let mut text: Vec<String> = habit.verdict(state).changes.iter().map(|(o, s)| format!("{o}={}", s.text())).collect();
    text.sort();
    text
}

/// The home as perceived at each patrol: each object as last seen (its most recent reading)
/// and the patrol's weather; `None` until every object has been seen once.
pub fn perceived_states(names: &[String], observed: &[ObservationRecord]) -> Vec<Option<HomeState>> {
    let mut last: Vec<Option<Percept>> = vec![None; names.len()];
    observed
        .iter()
        .map(|record| {
            for (slot, (_, percept)) in last.iter_mut().zip(&record.objects) {
                if percept.is_some() {
                    slot.clone_from(percept);
                }
            }
            let believed = ObservationRecord {
                objects: names.iter().cloned().zip(last.iter().cloned()).collect(),
                ..record.clone()
            };
            home_state(&believed)
        })
        .collect()
}

/// The acting robot's own decisions in `truth` (a run's truth log, which lists what it set
/// after each patrol's looks) from `from_secs` on, scored as [`score_habit`] scores a model:
/// doing nothing is judging the home agreeable, and what it set is its decision.
pub fn score_robot_decisions(truth: &[ObservationRecord], habit: &Habit, from_secs: f64) -> HabitScore {
    let mut score = HabitScore::default();
    for (row, record) in truth.iter().enumerate() {
        let Some(state) = home_state(record).filter(|_| record.time_secs >= from_secs) else { continue };
        let decided = record.robot_changes.iter().map(|(object, state)| format!("{object}={state}")).collect();
        score.tally(row, record, &verdict_text(habit, &state), decided);
    }
    score.finish()
}

impl HabitScore {
    /// Counts one patrol: `decided` (`object=state` each; none: "agreeable") against the
    /// occupant's verdict `occupant` on the true state of `record`.
    fn tally(&mut self, row: usize, record: &ObservationRecord, occupant: &[String], mut decided: Vec<String>) {
        let truly = occupant.is_empty();
        let judged = decided.is_empty();
        decided.sort();
        if is_decision_point(record, truly) {
            self.decision_points += 1;
            self.decisions_differing += usize::from(decided != occupant);
            self.decisions_right += usize::from(decided == occupant);
        }
        if truly != judged {
            self.mistakes.push(Mistake { row, model: decided.join(", "), occupant: occupant.join(", ") });
        }
        self.states += 1;
        self.correct += usize::from(truly == judged);
        self.truly_agreeable += usize::from(truly);
        self.judged_agreeable += usize::from(judged);
        self.agreeable_recognised += usize::from(truly && judged);
        self.disagreeable_recognised += usize::from(!truly && !judged);
    }

    /// The shares from the counts.
    fn finish(mut self) -> Self {
        self.r_a = if self.states > 0 { self.correct as f64 / self.states as f64 } else { 0.0 };
        let disagreeable = self.states - self.truly_agreeable;
        let recalls: Vec<f64> =
            [(self.agreeable_recognised, self.truly_agreeable), (self.disagreeable_recognised, disagreeable)]
                .into_iter()
                .filter(|&(_, of)| of > 0)
                .map(|(recognised, of)| recognised as f64 / of as f64)
                .collect();
        self.balanced_a = if recalls.is_empty() { 0.0 } else { recalls.iter().sum::<f64>() / recalls.len() as f64 };
        self.r_d =
            if self.decision_points > 0 { self.decisions_differing as f64 / self.decision_points as f64 } else { 0.0 };
        self
    }
}

/// Whether a patrol of the truth log is a decision point: the occupant at home and something
/// in the home they would change (`agreeable` false).
pub fn is_decision_point(record: &ObservationRecord, agreeable: bool) -> bool {
    record.occupant.is_some() && !agreeable
}

/// Whether a record shows the full home state: [`home_state`] is some.
fn shows_home(record: &ObservationRecord) -> bool {
    let thermometer = |p: &Option<Percept>| matches!(p, Some(Percept::Thermometer { .. }));
    record.weather.outdoor().is_some()
        && record.objects.iter().all(|(_, p)| p.is_some())
        && record.objects.iter().any(|(_, p)| thermometer(p))
}

/// The full home state a record shows, if it shows every object and the weather.
pub fn home_state(record: &ObservationRecord) -> Option<HomeState> {
    let outdoor = record.weather.outdoor()?;
    let mut objects = std::collections::BTreeMap::new();
    let mut indoor_c = None;
    for (name, percept) in &record.objects {
        let state = percept.as_ref().map(Percept::state)?;
        if let ObjectState::Thermometer { reading_c } = state {
            indoor_c.get_or_insert(reading_c);
        }
        objects.insert(name.clone(), state);
    }
    let hour = record.local_time.map(crate::vocab::hour_of_day);
    let cues = Cues { outdoor, indoor_c: indoor_c?, hour, home: Some(record.occupant.is_some()) };
    Some(HomeState { cues, objects })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::household::HabitFile;
    use crate::vocab::{DoorState, OutdoorState, Point};

    /// A patrol's true record: outdoor °C, the door, someone home, what the robot set after it.
    fn patrol(
        time_secs: f64,
        outdoor_c: f32,
        door: DoorState,
        home: bool,
        robot: &[(&str, &str)],
    ) -> ObservationRecord {
        ObservationRecord {
            time_secs,
            local_time: None,
            weather: OutdoorState { temperature_c: outdoor_c, humidity_pct: 50.0, wind_mps: 2.0, rain_mm: Some(0.0) }
                .into(),
            cues: Vec::new(),
            objects: vec![
                ("door".into(), Some(Percept::Door { state: door, angle_deg: 0.0, confidence: 1.0 })),
                ("thermometer".into(), Some(Percept::Thermometer { reading_c: 25.0, confidence: 1.0 })),
            ],
            occupant: home.then_some(Point::new(0.0, 0.0)),
            robot_changes: robot.iter().map(|(o, s)| (o.to_string(), s.to_string())).collect(),
        }
    }

    /// Door open when it is below 30 °C outside, closed above; a thermometer.
    fn door_habit() -> Habit {
        let file: HabitFile = toml::from_str(
            "name = \"t\"\n[[rules]]\nobject = \"door\"\nset = \"closed\"\nwhen = { outdoor_c = { above = 30.0 } }\n\
             [[rules]]\nobject = \"door\"\nset = \"open\"\n",
        )
        .unwrap();
        let objects = [("door".to_string(), ObjectKind::Door), ("thermometer".to_string(), ObjectKind::Thermometer)];
        Habit::from_file(file, std::path::Path::new("t.toml"), &objects).unwrap()
    }

    #[test]
    fn the_robots_own_decisions_are_scored_against_the_habit() {
        let habit = door_habit();
        let truth = [
            // Before `from_secs`: not scored.
            patrol(0.0, 35.0, DoorState::Open, true, &[]),
            // Hot, open, home: a decision point; the robot closes it — right on both counts.
            patrol(10.0, 35.0, DoorState::Open, true, &[("door", "closed")]),
            // Hot, open, home: a decision point; the robot does nothing — wrong on both.
            patrol(20.0, 35.0, DoorState::Open, true, &[]),
            // Mild, open: agreeable; the robot half-opens it — a wrong judgement, no decision point.
            patrol(30.0, 20.0, DoorState::Open, true, &[("door", "half_open")]),
            // Mild, closed, nobody home: disagreeable, no decision point; the robot opens it: right.
            patrol(40.0, 20.0, DoorState::Closed, false, &[("door", "open")]),
        ];
        let score = score_robot_decisions(&truth, &habit, 10.0);
        assert_eq!((score.states, score.correct, score.decision_points, score.decisions_differing), (4, 2, 2, 1));
        assert_eq!((score.r_a, score.r_d), (0.5, 0.5));
        // One agreeable state (row 3), judged wrongly: recall 0; three disagreeable (rows 1, 2,
        // 4), two judged so: recall 2/3; balanced (0 + 2/3) / 2. One decision made right (row 1).
        assert_eq!((score.agreeable_recognised, score.disagreeable_recognised, score.decisions_right), (0, 2, 1));
        assert!((score.balanced_a - 1.0 / 3.0).abs() < 1e-12, "{}", score.balanced_a);
        let mistaken: Vec<usize> = score.mistakes.iter().map(|m| m.row).collect();
        assert_eq!(mistaken, vec![2, 3]);
    }

    #[test]
    fn the_oracle_on_the_perceived_home_keeps_what_was_last_seen() {
        let habit = door_habit();
        let names = ["door".to_string(), "thermometer".to_string()];
        // The truth: open, then (hot) still open, then closed by the occupant.
        let truth = [
            patrol(0.0, 20.0, DoorState::Open, true, &[]),
            patrol(10.0, 35.0, DoorState::Open, true, &[]),
            patrol(20.0, 35.0, DoorState::Closed, true, &[]),
        ];
        // The robot saw the door open at the first patrol and not again: it believes it open.
        let mut observed = truth.clone();
        observed[1].objects[0].1 = None;
        observed[2].objects[0].1 = None;
        let perceived = perceived_states(&names, &observed);
        assert!(
            perceived
                .iter()
                .all(|p| p.as_ref().is_some_and(|p| p.objects["door"] == ObjectState::Door(DoorState::Open)))
        );
        let score = score_oracle_on_perception(&names, &observed, &truth, &habit, 10.0).unwrap();
        // Row 1: hot and open, truly disagreeable, judged so — right (a decision point, the
        // same change). Row 2: truly closed (agreeable), believed open: judged disagreeable — wrong.
        assert_eq!((score.states, score.correct, score.decision_points, score.decisions_right), (2, 1, 1, 1));
        assert_eq!(score.mistakes.iter().map(|m| m.row).collect::<Vec<_>>(), vec![2]);
    }
}
