//! The learning commands' file handling: read an observation log (and a learning config),
//! learn; read a learned model back with the logs and habit it is scored against.

use std::path::Path;

use crate::Error;
use crate::habits::{LearnConfig, LearnReport, Learner, Method};
use crate::household::Habit;
use crate::perception::{ObservationRecord, read_observations};

use super::score::{HabitScore, object_kinds, score_habit};

/// A file of the learning stage that cannot be used, with what is wrong.
fn bad(path: &Path, message: impl std::fmt::Display) -> Error {
    Error::Learn { path: path.to_path_buf(), message: message.to_string() }
}

/// Reads an observation log, as learning needs it (a malformed one is bad input).
pub(super) fn read_log(path: &Path) -> Result<(Vec<String>, Vec<ObservationRecord>), Error> {
    read_observations(path).map_err(|e| bad(path, e.message))
}

/// Reads a learning configuration (TOML, every field optional; docs/FORMATS.md).
pub fn read_learn_config(path: &Path) -> Result<LearnConfig, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| bad(path, format!("cannot read: {e}")))?;
    toml::from_str(&text).map_err(|e| bad(path, crate::toml_error::describe_toml_error(&e, &text)))
}

/// Learns by `method` from the log at `log`, from its first `days` days only if given.
pub fn learn_from_log(
    log: &Path,
    method: Method,
    config: &LearnConfig,
    days: Option<f64>,
) -> Result<LearnReport, Error> {
    let (names, mut records) = read_log(log)?;
    if let (Some(days), Some(first)) = (days, records.first().map(|r| r.time_secs)) {
        records.retain(|r| r.time_secs < first + days * 86_400.0);
    }
    let mut learner = Learner::new(&names);
    learner.observe(&records);
    learner.learn(method, config).map_err(|e| match e {
        crate::habits::LearnError::Irl(irl) => Error::Irl(irl),
        other => bad(log, other),
    })
}

/// Scores the model in the report file `model` on the patrols of `log` from day `from_day` on
/// (counted from the log's first patrol), against `habit` on the true states of `truth`.
pub fn score_from_logs(
    model: &Path,
    log: &Path,
    truth: &Path,
    habit: &Path,
    from_day: f64,
) -> Result<HabitScore, Error> {
    let text = std::fs::read_to_string(model).map_err(|e| bad(model, format!("cannot read: {e}")))?;
    let report: LearnReport =
        serde_json::from_str(&text).map_err(|e| bad(model, format!("not a learned habit: {e}")))?;
    let (names, observed) = read_log(log)?;
    let (truth_names, true_records) = read_log(truth)?;
    if truth_names != names {
        return Err(bad(
            truth,
            format!("its objects ({}) are not the log's ({})", truth_names.join(", "), names.join(", ")),
        ));
    }
    let habit = Habit::load(habit, &object_kinds(&names, &true_records)).map_err(crate::ScenarioError::from)?;
    let from_secs = observed.first().map_or(0.0, |r| r.time_secs) + from_day * 86_400.0;
    score_habit(&report.model, &names, &observed, &true_records, &habit, from_secs).map_err(|e| bad(truth, e))
}
