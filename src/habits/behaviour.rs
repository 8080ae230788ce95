//! Scoring on the occupant's own behaviour, for a real home's log: no truth log, no habit file
//! (`habitbot score` without them, and the choice of derived cues in [`super::learn`]).
//! Every consecutive pair of rows (h, h + 1) from the first scored day on is a test: the home
//! at h — believed forward, as the robot left it (its own changes made, so they are never taken
//! for the occupant's) — against what the occupant did by h + 1, the settings that differ then.
//!
//! Changes are rare in a real log, so every score stands beside references computed by the
//! same code on the same pairs: the majority (the commonest outcome of the pairs, every time —
//! "nothing changes" wherever changes are rare), persistence (the settings stay as they are) and
//! the occupant's own schedule, as a learning thermostat would keep it (`schedule.rs`).

use std::collections::BTreeMap;

use serde::Serialize;

use super::asking::Asking;
use super::learn::Learned;
use super::schedule::Schedule;
use super::state::{Belief, Dimension, View};
use crate::obslog::ObservationRecord;

/// How well the model judges the home disagreeable when the occupant changes something next.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct JudgeScore {
    /// Pairs of rows scored.
    pub pairs: usize,
    /// Pairs across which the occupant changed a setting.
    pub changes: usize,
    /// Of those, judged disagreeable.
    pub caught: usize,
    /// Pairs with nothing changed, judged disagreeable.
    pub false_alarms: usize,
    /// Share of pairs judged as they turned out.
    pub accuracy: f64,
    /// The mean of the recalls of changed and kept pairs.
    pub balanced_accuracy: f64,
}

/// How well the model predicts the settings at the next row.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ActScore {
    /// Pairs of rows scored.
    pub pairs: usize,
    /// Pairs across which the occupant changed a setting.
    pub changes: usize,
    /// Of those, the exact change predicted.
    pub changes_right: usize,
    /// Pairs where a change was predicted and the occupant did something else or nothing.
    pub wrong_changes: usize,
    /// Share of pairs whose next settings were predicted exactly.
    pub accuracy: f64,
    /// The mean of the recalls of changed pairs (the change right) and kept pairs (no change
    /// predicted).
    pub balanced_accuracy: f64,
}

/// A trivial predictor's scores.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Reference {
    /// Its judgements.
    pub judge: JudgeScore,
    /// Its predicted settings.
    pub act: ActScore,
}

/// The references.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct References {
    /// The commonest outcome of the pairs, every time.
    pub majority: Reference,
    /// The next settings equal the current ones.
    pub persistence: Reference,
    /// The occupant's changes repeated at about the same time on two earlier days of the same
    /// kind, made again (a learning thermostat's schedule, [`Schedule`]).
    pub schedule: Reference,
}

/// The model on the occupant's own behaviour, beside the trivial predictors.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct BehaviourScore {
    /// The model's judgements.
    pub judge: JudgeScore,
    /// The model's predicted settings.
    pub act: ActScore,
    /// The same for the references.
    pub reference: References,
}

/// One pair: the home at h as the robot left it, and the occupant's changes by h + 1
/// (dimension, level; sorted).
struct Pair {
    /// The log row of h.
    row: usize,
    values: Vec<f64>,
    changed: Changes,
}

/// Which pairs of rows are scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairs {
    /// Every pair.
    All,
    /// Only pairs whose first row saw the occupant — where they were there to act or not. A
    /// model cannot score there by knowing that nothing changes while nobody is home. (Changes
    /// made on coming home, after a row that did not see them, are left out with the rest.)
    OccupantSeen,
}

/// Scores `model` on the pairs of rows of `records` (objects `names`) whose first row is at or
/// after `from_secs`, of those `which` says.
pub fn score_on_behaviour(
    model: &Learned,
    names: &[String],
    records: &[ObservationRecord],
    from_secs: f64,
    which: Pairs,
) -> BehaviourScore {
    let dims = model.dims();
    let (views, pairs) = scored_pairs(dims, names, records, from_secs, which);
    let mut outcomes: BTreeMap<&[(usize, usize)], usize> = BTreeMap::new();
    for pair in &pairs {
        *outcomes.entry(pair.changed.as_slice()).or_default() += 1;
    }
    // The commonest outcome; among equals, nothing changed (the empty list sorts first).
    let commonest: Changes = outcomes
        .iter()
        .max_by_key(|(outcome, n)| (**n, std::cmp::Reverse(**outcome)))
        .map_or(Vec::new(), |(o, _)| o.to_vec());
    let model_says = model_says(model, &pairs);
    let majority: Vec<Changes> = pairs
        .iter()
        .map(|pair| commonest.iter().copied().filter(|&(d, level)| pair.values[d] != level as f64).collect())
        .collect();
    let persistence: Vec<Changes> = vec![Vec::new(); pairs.len()];
    let schedule = Schedule::from_log(dims, &views, records);
    let scheduled: Vec<Changes> = pairs
        .iter()
        .map(|pair| match (records[pair.row].local_time, records[pair.row + 1].local_time) {
            (Some(from), Some(to)) => schedule.changes_between(from, to, &pair.values),
            _ => Vec::new(),
        })
        .collect();
    let both = |predicted: &[Changes]| Reference { judge: judge(&pairs, predicted), act: act(&pairs, predicted) };
    BehaviourScore {
        judge: judge(&pairs, &model_says),
        act: act(&pairs, &model_says),
        reference: References {
            majority: both(&majority),
            persistence: both(&persistence),
            schedule: both(&scheduled),
        },
    }
}

/// [`score_on_behaviour`]'s judgements of the model alone, without the references (the
/// choice of derived cues in [`super::learn`] needs no more).
pub fn judge_on_behaviour(
    model: &Learned,
    names: &[String],
    records: &[ObservationRecord],
    from_secs: f64,
    which: Pairs,
) -> JudgeScore {
    let (_, pairs) = scored_pairs(model.dims(), names, records, from_secs, which);
    judge(&pairs, &model_says(model, &pairs))
}

/// The rows of `records` believed forward, and the pairs of them scored.
fn scored_pairs(
    dims: &[Dimension],
    names: &[String],
    records: &[ObservationRecord],
    from_secs: f64,
    which: Pairs,
) -> (Vec<Option<View>>, Vec<Pair>) {
    let mut belief = Belief::default();
    let views: Vec<Option<View>> =
        records.iter().enumerate().map(|(row, record)| belief.update(dims, names, row, record)).collect();
    let pairs = views
        .windows(2)
        .zip(records)
        .enumerate()
        .filter(|(_, (_, record))| record.time_secs >= from_secs && (which == Pairs::All || record.occupant.is_some()))
        .filter_map(|(row, (pair, _))| {
            let (before, after) = (pair[0].as_ref()?, pair[1].as_ref()?);
            Some(Pair { row, values: before.left_as(), changed: before.occupant_changes(after, dims) })
        })
        .collect();
    (views, pairs)
}

/// What the model would change at each pair.
fn model_says(model: &Learned, pairs: &[Pair]) -> Vec<Changes> {
    let mut asking = Asking::new(model);
    pairs
        .iter()
        .map(|pair| {
            let mut changes = asking.best_action(&pair.values);
            changes.sort_unstable();
            changes
        })
        .collect()
}

/// Changes (dimension, level), sorted.
type Changes = Vec<(usize, usize)>;

/// The mean of the recalls of the classes that occur.
fn balanced(recalls: [(usize, usize); 2]) -> f64 {
    let shares: Vec<f64> = recalls.iter().filter(|(_, of)| *of > 0).map(|&(hit, of)| hit as f64 / of as f64).collect();
    if shares.is_empty() { 0.0 } else { shares.iter().sum::<f64>() / shares.len() as f64 }
}

fn share(hit: usize, of: usize) -> f64 {
    if of == 0 { 0.0 } else { hit as f64 / of as f64 }
}

/// The judgements of `predicted` (one set of changes per pair; none: agreeable).
fn judge(pairs: &[Pair], predicted: &[Changes]) -> JudgeScore {
    let mut s = JudgeScore { pairs: pairs.len(), ..JudgeScore::default() };
    let mut kept_right = 0;
    for (pair, predicted) in pairs.iter().zip(predicted) {
        let disagreeable = !predicted.is_empty();
        match (pair.changed.is_empty(), disagreeable) {
            (false, true) => s.caught += 1,
            (true, true) => s.false_alarms += 1,
            (true, false) => kept_right += 1,
            (false, false) => {}
        }
        s.changes += usize::from(!pair.changed.is_empty());
    }
    s.accuracy = share(s.caught + kept_right, s.pairs);
    s.balanced_accuracy = balanced([(s.caught, s.changes), (kept_right, s.pairs - s.changes)]);
    s
}

/// The next settings `predicted` gives (one set of changes per pair).
fn act(pairs: &[Pair], predicted: &[Changes]) -> ActScore {
    let mut s = ActScore { pairs: pairs.len(), ..ActScore::default() };
    let mut kept_right = 0;
    for (pair, predicted) in pairs.iter().zip(predicted) {
        let right = *predicted == pair.changed;
        if pair.changed.is_empty() {
            kept_right += usize::from(right);
        } else {
            s.changes += 1;
            s.changes_right += usize::from(right);
        }
        s.wrong_changes += usize::from(!predicted.is_empty() && !right);
    }
    s.accuracy = share(s.changes_right + kept_right, s.pairs);
    s.balanced_accuracy = balanced([(s.changes_right, s.changes), (kept_right, s.pairs - s.changes)]);
    s
}
