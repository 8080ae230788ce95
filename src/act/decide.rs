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
    /// Changes the habit asked for that the robot held back: it had made them before and the
    /// occupant undid them, and it has not learned since.
    pub held_back: usize,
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
///
/// A change the occupant undid (the robot set an object, the next patrol sees it otherwise) is
/// not made again until the habit is learned again — as a thermostat holds a manual override —
/// so that the robot does not fight the occupant between two learns; the next learn has the
/// undoing among its footprints (`habits::footprints`).
#[derive(Debug, Clone)]
pub struct Servant {
    model: Learned,
    belief: Belief,
    summary: ActionSummary,
    /// What the robot set after the last closed patrol's looks (object, state as the log writes
    /// it).
    last_set: Vec<(String, String)>,
    /// The changes the occupant undid since the model was learned (object, state).
    undone: Vec<(String, String)>,
}

impl Servant {
    /// A robot that acts on `model`, believing nothing yet.
    pub fn new(model: Learned) -> Self {
        Self::after(model, &[], &[], ActionSummary::default())
    }

    /// A robot that acts on `model` and believes what the patrols of `records` (of objects
    /// `names`) showed, with what it has done so far counted in `summary`.
    pub fn after(model: Learned, names: &[String], records: &[ObservationRecord], summary: ActionSummary) -> Self {
        let mut servant = Self { model, belief: Belief::default(), summary, last_set: Vec::new(), undone: Vec::new() };
        for (row, record) in records.iter().enumerate() {
            servant.believe(names, row, record);
        }
        // What was undone before the model was learned, it has learned from.
        servant.undone.clear();
        servant
    }

    /// What it has done so far.
    pub fn summary(&self) -> ActionSummary {
        self.summary
    }

    /// Adds a closed patrol's record (row `row` of the log) to the belief.
    pub fn believe(&mut self, names: &[String], row: usize, record: &ObservationRecord) {
        self.belief.update(self.model.dims(), names, row, record);
        self.note_undone(record);
        self.last_set.clone_from(&record.robot_changes);
    }

    /// Notes each change the robot made after the last closed patrol's looks that `record`
    /// (a later patrol's, so far) sees undone.
    fn note_undone(&mut self, record: &ObservationRecord) {
        for (object, state) in &self.last_set {
            let seen = record.objects.iter().find(|(name, _)| name == object).and_then(|(_, p)| p.as_ref());
            let change = (object.clone(), state.clone());
            if seen.is_some_and(|p| p.text() != *state) && !self.undone.contains(&change) {
                self.undone.push(change);
            }
        }
    }

    /// What the habit would change in the home as the patrol so far (`record`) shows it, the
    /// rest believed from earlier patrols.
    pub fn decide(&mut self, names: &[String], record: &ObservationRecord) -> Vec<Decision> {
        self.note_undone(record);
        let mut belief = self.belief.clone();
        belief.update(self.model.dims(), names, 0, record);
        // What it has never seen (a room it could not get into) it takes to be as usual.
        let values = belief.values_or(&self.model.abstraction().scale.median);
        self.summary.patrols_judged += 1;
        let dims = self.model.dims();
        let decisions: Vec<Decision> = self
            .model
            .best_action(&values)
            .into_iter()
            .filter_map(|(d, level)| {
                let object = names.iter().position(|n| *n == dims[d].name)?;
                Some(Decision { object, state: object_state(dims[d].kind, level)? })
            })
            .collect();
        let (held_back, made): (Vec<Decision>, Vec<Decision>) = decisions
            .into_iter()
            .partition(|d| self.undone.iter().any(|(o, s)| *o == names[d.object] && *s == d.state.text()));
        self.summary.held_back += held_back.len();
        made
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
