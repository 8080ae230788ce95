//! The learning commands, which need no simulator: learn from an observation log file, score a
//! learned model on a run's logs against the occupant's habit file or on any log against what
//! the occupant did next, and say what a model would do at each row of a log.

use std::path::Path;

use crate::Error;
use crate::eval::{HabitScore, ScoreError, object_kinds, score_habit};
use crate::habits::asking::never_given;
use crate::habits::{
    BehaviourScore, LearnConfig, LearnError, LearnReport, Learner, Method, Pairs, RowDecision, decide_on_log,
    score_on_behaviour,
};
use crate::household::Habit;
use crate::obslog::{ObservationRecord, read_observations};

/// Learns by `method` from the log at `log`, from its first `days` days only if given.
pub fn learn_from_log(
    log: &Path,
    method: Method,
    config: &LearnConfig,
    days: Option<f64>,
) -> Result<LearnReport, Error> {
    let (names, mut records) = read_observations(log)?;
    if let (Some(days), Some(first)) = (days, records.first().map(|r| r.time_secs)) {
        records.retain(|r| r.time_secs < first + days * 86_400.0);
    }
    let mut learner = Learner::new(&names);
    learner.observe(&records);
    learner.learn(method, config).map_err(|error| match error {
        LearnError::Irl(irl) => Error::Irl(irl),
        error => Error::Learn { path: log.to_path_buf(), error },
    })
}

/// What the model in `report` reads that no row of `records` (objects `names`) gives, as
/// warnings.
fn unread(report: &LearnReport, names: &[String], records: &[ObservationRecord]) -> Vec<String> {
    never_given(report.model.dims(), names, records, &report.model.abstraction().scale.median)
}

/// Scores the model in the report file `model` on the patrols of `log` from day `from_day` on
/// (counted from the log's first patrol), against `habit` on the true states of `truth`; and
/// what the model reads that the log never gives, as warnings.
pub fn score_from_logs(
    model: &Path,
    log: &Path,
    truth: &Path,
    habit: &Path,
    from_day: f64,
) -> Result<(HabitScore, Vec<String>), Error> {
    let report = LearnReport::from_json_file(model)?;
    let (names, observed) = read_observations(log)?;
    let (truth_names, true_records) = read_observations(truth)?;
    if truth_names != names {
        return Err(ScoreError::Objects { path: truth.to_path_buf(), truth: truth_names, observed: names }.into());
    }
    let habit = Habit::load(habit, &object_kinds(&names, &true_records))?;
    let from_secs = observed.first().map_or(0.0, |r| r.time_secs) + from_day * 86_400.0;
    let score = score_habit(&report.model, &names, &observed, &true_records, &habit, from_secs)
        .map_err(|error| Error::ScoreLogs { path: truth.to_path_buf(), error })?;
    Ok((score, unread(&report, &names, &observed)))
}

/// Scores the model in the report file `model` on the log at `log` against what the occupant
/// did next, over the pairs of rows from day `from_day` on (no truth needed: a real home's log);
/// and what the model reads that the log never gives, as warnings.
pub fn score_on_log(model: &Path, log: &Path, from_day: f64) -> Result<(BehaviourScore, Vec<String>), Error> {
    let report = LearnReport::from_json_file(model)?;
    let (names, records) = read_observations(log)?;
    let from_secs = records.first().map_or(0.0, |r| r.time_secs) + from_day * 86_400.0;
    let score = score_on_behaviour(&report.model, &names, &records, from_secs, Pairs::All);
    if score.judge.pairs == 0 {
        let reads: Vec<&str> = report.model.dims().iter().map(|d| d.name.as_str()).collect();
        return Err(ScoreError::NoPairs { path: log.to_path_buf(), from_day, reads: reads.join(", ") }.into());
    }
    Ok((score, unread(&report, &names, &records)))
}

/// What the model in the report file `model` would do at each row of the log at `log` from day
/// `from_day` on; and what the model reads that the log never gives, as warnings.
pub fn decide_from_log(model: &Path, log: &Path, from_day: f64) -> Result<(Vec<RowDecision>, Vec<String>), Error> {
    let report = LearnReport::from_json_file(model)?;
    let (names, records) = read_observations(log)?;
    let from_secs = records.first().map_or(0.0, |r| r.time_secs) + from_day * 86_400.0;
    Ok((decide_on_log(&report.model, &names, &records, from_secs), unread(&report, &names, &records)))
}
