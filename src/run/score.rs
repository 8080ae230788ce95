//! Scoring a learned habit against the occupant's (ground truth, for evaluation only): r_A, the
//! share of home states the model judges as the occupant would, and r_D, the share of the
//! occupant's decision points — patrols with them at home and something in the home they would
//! change — where the model would do otherwise than they would.
//!
//! The model judges each held-out patrol from what the robot perceived (the observation log,
//! believed forward as in learning); the oracle judges the true state at the same patrol (the
//! truth log a run writes with `--truth`).

use serde::Serialize;

use crate::habits::{HabitModel, Learned, state::Belief};
use crate::household::{Cues, Habit, HomeState, ObjectKind, ObjectState};
use crate::perception::{ObservationRecord, Percept, object_state_text};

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
    /// Decision points: held-out patrols with the occupant home and a change they would make.
    pub decision_points: usize,
    /// Of those, where the model's changes are not the occupant's.
    pub decisions_differing: usize,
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

/// Scores `model` on the patrols at or after `from_secs`; `observed` and `truth` are the same
/// run's logs, row for row.
pub fn score_habit(
    model: &Learned,
    names: &[String],
    observed: &[ObservationRecord],
    truth: &[ObservationRecord],
    habit: &Habit,
    from_secs: f64,
) -> Result<HabitScore, String> {
    if observed.len() != truth.len() {
        return Err(format!(
            "the logs have {} and {} patrols; they must be of the same run",
            observed.len(),
            truth.len()
        ));
    }
    let mut score = HabitScore::default();
    let mut belief = Belief::default();
    for (row, (seen, true_record)) in observed.iter().zip(truth).enumerate() {
        if (seen.time_secs - true_record.time_secs).abs() > 1.0 {
            return Err(format!("row {}: the patrols start at different times", row + 2));
        }
        belief.update(model.dims(), names, row, seen);
        let Some(state) = home_state(true_record) else { continue };
        // Every setting must have been seen; a cue the feed does not give (no rain in the
        // file) is taken as the model's typical value, as when acting.
        let settings_known =
            model.dims().iter().enumerate().all(|(d, dim)| !dim.kind.is_setting() || belief.is_known(d));
        if seen.time_secs < from_secs || !settings_known {
            continue;
        }
        let values = belief.values_or(&model.abstraction().scale.median);
        let verdict = habit.verdict(&state);
        let truly = verdict.agreeable();
        let action = model.best_action(&values);
        let judged = action.is_empty();
        let dims = model.dims();
        let mut model_changes: Vec<String> =
            action.iter().map(|&(d, l)| format!("{}={}", dims[d].name, dims[d].kind.level_name(l))).collect();
        let mut occupant_changes: Vec<String> =
            verdict.changes.iter().map(|(o, s)| format!("{o}={}", object_state_text(*s))).collect();
        model_changes.sort();
        occupant_changes.sort();
        if true_record.occupant.is_some() && !truly {
            score.decision_points += 1;
            score.decisions_differing += usize::from(model_changes != occupant_changes);
        }
        if truly != judged {
            score.mistakes.push(Mistake {
                row,
                model: model_changes.join(", "),
                occupant: occupant_changes.join(", "),
            });
        }
        score.states += 1;
        score.correct += usize::from(truly == judged);
        score.truly_agreeable += usize::from(truly);
        score.judged_agreeable += usize::from(judged);
    }
    score.r_a = if score.states > 0 { score.correct as f64 / score.states as f64 } else { 0.0 };
    score.r_d =
        if score.decision_points > 0 { score.decisions_differing as f64 / score.decision_points as f64 } else { 0.0 };
    Ok(score)
}

/// The true home state of a truth-log row (none if something was not looked at).
fn home_state(record: &ObservationRecord) -> Option<HomeState> {
    let outdoor = record.outdoor?;
    let mut objects = std::collections::BTreeMap::new();
    let mut indoor_c = None;
    for (name, percept) in &record.objects {
        let state = match (*percept)? {
            Percept::Door { state, .. } => ObjectState::Door(state),
            Percept::Switch { on, .. } => ObjectState::Switch { on },
            Percept::Thermometer { reading_c, .. } => {
                indoor_c.get_or_insert(f64::from(reading_c));
                ObjectState::Thermometer { reading_c: f64::from(reading_c) }
            }
        };
        objects.insert(name.clone(), state);
    }
    Some(HomeState { cues: Cues { outdoor, indoor_c: indoor_c? }, objects })
}
