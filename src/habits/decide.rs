//! What a learned habit would do at each row of a log, with no simulator: `habitbot decide`.
//! Each row's home is the belief the robot would hold there (the log believed forward, what was
//! never given taken as usual), and the answer is the model's best action on it.

use serde::Serialize;

use super::asking::{Asking, believed_forward};
use super::learn::Learned;
use crate::obslog::ObservationRecord;

/// One change, as the log writes it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct StateChange {
    /// The object.
    pub object: String,
    /// The state to set it to.
    pub state: String,
}

/// The model's answer at one row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RowDecision {
    /// The row's time \[s\].
    pub time_secs: f64,
    /// Whether the model leaves the home as it is.
    pub agreeable: bool,
    /// How much its best settings raise V over the settings as they are (IRL; none for the
    /// other methods, which rank nothing).
    pub gain: Option<f64>,
    /// What it would change (empty when agreeable).
    pub changes: Vec<StateChange>,
}

/// The model's answer at each row of `records` (objects `names`) from `from_secs` on.
pub fn decide_on_log(
    model: &Learned,
    names: &[String],
    records: &[ObservationRecord],
    from_secs: f64,
) -> Vec<RowDecision> {
    let dims = model.dims();
    let mut asking = Asking::new(model);
    let mut decisions = Vec::new();
    for believed in believed_forward(dims, names, records, &model.abstraction().scale.median) {
        let time_secs = records[believed.row].time_secs;
        if time_secs < from_secs {
            continue;
        }
        let (action, gain) = asking.best_action_and_gain(&believed.values);
        let changes: Vec<StateChange> = action
            .into_iter()
            .map(|(d, level)| StateChange {
                object: dims[d].name.clone(),
                state: dims[d].kind.level_name(level).to_string(),
            })
            .collect();
        decisions.push(RowDecision { time_secs, agreeable: changes.is_empty(), gain, changes });
    }
    decisions
}
