//! Deciding what to change: the learned habit's best action on the home as the robot believes
//! it, as object states to set.

use serde::Serialize;

use super::carry::Change;
use crate::habits::state::Belief;
use crate::habits::{DimensionKind, HabitModel, Learned};
use crate::obslog::ObservationRecord;
use crate::vocab::{DoorState, ObjectState};

/// What the robot did by itself over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ActionSummary {
    /// Patrols on which the habit was asked.
    pub patrols_judged: usize,
    /// Changes the habit asked for.
    pub decided: usize,
    /// Of those, left alone because the occupant was at the object.
    pub left_to_occupant: usize,
    /// Of those, not made because the robot could not get there.
    pub unreachable: usize,
    /// Changes made.
    pub made: usize,
    /// Changes the camera confirmed afterwards.
    pub confirmed: usize,
}

/// One change the habit asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The object, by its place in the log's objects.
    pub object: usize,
    /// The state to set it to.
    pub state: ObjectState,
}

/// The object state a setting's level stands for (none for a cue): door closed 0, half open
/// 1, open 2; switch off 0, on 1.
pub fn object_state(kind: DimensionKind, level: usize) -> Option<ObjectState> {
    match kind {
        DimensionKind::Door => Some(ObjectState::Door(DoorState::from_level(level))),
        DimensionKind::Switch => Some(ObjectState::Switch { on: level >= 1 }),
        DimensionKind::Weather | DimensionKind::Cue | DimensionKind::Derived | DimensionKind::Reading => None,
    }
}

/// The learned habit the robot acts on, its belief of the home between patrols, and what it
/// has done so far.
#[derive(Debug, Clone)]
pub struct Servant {
    model: Learned,
    belief: Belief,
    summary: ActionSummary,
}

impl Servant {
    /// A robot that acts on `model`, believing nothing yet.
    pub fn new(model: Learned) -> Self {
        Self { model, belief: Belief::default(), summary: ActionSummary::default() }
    }

    /// A robot that acts on `model` and believes what the patrols of `records` (of objects
    /// `names`) showed, with what it has done so far counted in `summary`.
    pub fn after(model: Learned, names: &[String], records: &[ObservationRecord], summary: ActionSummary) -> Self {
        let mut servant = Self { model, belief: Belief::default(), summary };
        for (row, record) in records.iter().enumerate() {
            servant.believe(names, row, record);
        }
        servant
    }

    /// What it has done so far.
    pub fn summary(&self) -> ActionSummary {
        self.summary
    }

    /// Adds a closed patrol's record (row `row` of the log) to the belief.
    pub fn believe(&mut self, names: &[String], row: usize, record: &ObservationRecord) {
        self.belief.update(self.model.dims(), names, row, record);
    }

    /// What the habit would change in the home as the patrol so far (`record`) shows it, the
    /// rest believed from earlier patrols.
    pub fn decide(&mut self, names: &[String], record: &ObservationRecord) -> Vec<Decision> {
        let mut belief = self.belief.clone();
        belief.update(self.model.dims(), names, 0, record);
        // What it has never seen (a room it could not get into) it takes to be as usual.
        let values = belief.values_or(&self.model.abstraction().scale.median);
        self.summary.patrols_judged += 1;
        let dims = self.model.dims();
        self.model
            .best_action(&values)
            .into_iter()
            .filter_map(|(d, level)| {
                let object = names.iter().position(|n| *n == dims[d].name)?;
                Some(Decision { object, state: object_state(dims[d].kind, level)? })
            })
            .collect()
    }

    /// Counts a decided change and how it went.
    pub fn count(&mut self, change: Change) {
        self.summary.decided += 1;
        match change {
            Change::InUse => self.summary.left_to_occupant += 1,
            Change::Unreachable => self.summary.unreachable += 1,
            Change::Made { confirmed } => {
                self.summary.made += 1;
                self.summary.confirmed += usize::from(confirmed);
            }
            Change::Interrupted => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_settings_level_is_the_state_the_log_names_by_it() {
        // The learner's level names and the acting robot's states are one encoding.
        for (kind, levels) in [(DimensionKind::Door, 3), (DimensionKind::Switch, 2)] {
            for level in 0..levels {
                let state = object_state(kind, level).unwrap();
                assert_eq!(state.text(), kind.level_name(level));
            }
        }
        assert_eq!(object_state(DimensionKind::Reading, 0), None);
    }
}
