//! The household's objects and their states: a door, air-conditioner switches, a thermometer.
//!
//! This is ground truth, kept by the simulated world and read only by it and by scoring. A state
//! changes only through contact — the one who changes it must stand within reach of the object —
//! and every change is an event saying when, what, from which state to which, and who did it.

use std::collections::BTreeMap;

use rapier2d::math::Vector;
use serde::Serialize;

use crate::vocab::{ObjectKind, ObjectState};

/// Who changed an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Actor {
    /// The person living there.
    Occupant,
    /// The robot.
    Robot,
}

/// One change of an object's state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChangeEvent {
    /// Sim time \[s\].
    pub time_secs: f64,
    /// The object's name.
    pub object: String,
    /// Its state before.
    pub old: ObjectState,
    /// Its state after.
    pub new: ObjectState,
    /// Who changed it.
    pub actor: Actor,
}

/// Why a change was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChangeError {
    /// No object has that name.
    #[error("no object named \"{0}\"")]
    Unknown(String),
    /// The actor is too far away to touch it.
    #[error("{object} is {distance_m:.2} m away, out of reach ({reach_m} m)")]
    OutOfReach {
        /// The object.
        object: String,
        /// The actor's distance from it \[m\].
        distance_m: f32,
        /// The reach \[m\].
        reach_m: f32,
    },
    /// The new state is for another kind of object (a door cannot be switched on).
    #[error("{object} is a {kind:?}; it cannot take the state {new:?}")]
    WrongKind {
        /// The object.
        object: String,
        /// Its kind.
        kind: ObjectKind,
        /// The state asked for.
        new: ObjectState,
    },
}

/// The objects of a home, their states, and the log of changes.
#[derive(Debug, Clone, Default)]
pub struct Objects {
    /// By name: where the object is \[m\] and its state.
    entries: BTreeMap<String, (Vector, ObjectState)>,
    /// How close someone must be to change an object \[m\].
    reach_m: f32,
    events: Vec<ChangeEvent>,
}

impl Objects {
    /// Objects that can be changed from within `reach_m` of them.
    pub fn new(reach_m: f32) -> Self {
        Self { entries: BTreeMap::new(), reach_m, events: Vec::new() }
    }

    /// Adds an object at `position_m` in `state`.
    pub fn add(&mut self, name: &str, position_m: Vector, state: ObjectState) {
        self.entries.insert(name.to_string(), (position_m, state));
    }

    /// An object's state.
    pub fn state(&self, name: &str) -> Option<ObjectState> {
        self.entries.get(name).map(|(_, state)| *state)
    }

    /// Every object's name and state, in name order.
    pub fn states(&self) -> impl Iterator<Item = (&String, ObjectState)> {
        self.entries.iter().map(|(name, (_, state))| (name, *state))
    }

    /// Every object's state, by name: the objects' part of a full home state.
    pub fn snapshot(&self) -> BTreeMap<String, ObjectState> {
        self.states().map(|(name, state)| (name.clone(), state)).collect()
    }

    /// Whether any air-conditioner switch is on.
    pub fn any_ac_on(&self) -> bool {
        self.entries.values().any(|(_, state)| matches!(state, ObjectState::Switch { on: true }))
    }

    /// The largest openness of any door (0 with none): how widely the house is open.
    pub fn max_door_openness(&self) -> f32 {
        self.entries
            .values()
            .filter_map(|(_, state)| match state {
                ObjectState::Door(door) => Some(door.openness()),
                _ => None,
            })
            .fold(0.0, f32::max)
    }

    /// Changes an object's state by `actor` standing at `actor_position_m`, recording the event;
    /// setting the state it already has records nothing.
    pub fn change(
        &mut self,
        name: &str,
        new: ObjectState,
        actor: Actor,
        actor_position_m: Vector,
        time_secs: f64,
    ) -> Result<(), ChangeError> {
        let reach_m = self.reach_m;
        let (position, state) = self.entries.get_mut(name).ok_or_else(|| ChangeError::Unknown(name.to_string()))?;
        if new.kind() != state.kind() {
            return Err(ChangeError::WrongKind { object: name.to_string(), kind: state.kind(), new });
        }
        let distance_m = (*position - actor_position_m).length();
        if distance_m > reach_m {
            return Err(ChangeError::OutOfReach { object: name.to_string(), distance_m, reach_m });
        }
        if *state != new {
            self.events.push(ChangeEvent { time_secs, object: name.to_string(), old: *state, new, actor });
            *state = new;
        }
        Ok(())
    }

    /// Sets every thermometer's reading: they show the indoor temperature, no one touches them.
    pub fn set_thermometer_readings(&mut self, reading_c: f64) {
        for (_, state) in self.entries.values_mut() {
            if let ObjectState::Thermometer { reading_c: shown } = state {
                *shown = reading_c;
            }
        }
    }

    /// Every change so far, in order.
    pub fn events(&self) -> &[ChangeEvent] {
        &self.events
    }

    /// Changes counted by actor and kind of object.
    pub fn change_counts(&self) -> BTreeMap<(Actor, ObjectKind), usize> {
        let mut counts = BTreeMap::new();
        for event in &self.events {
            *counts.entry((event.actor, event.new.kind())).or_insert(0) += 1;
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::DoorState;

    fn home() -> Objects {
        let mut objects = Objects::new(0.6);
        objects.add("door", Vector::new(0.0, 0.0), ObjectState::Door(DoorState::Closed));
        objects.add("ac", Vector::new(5.0, 0.0), ObjectState::Switch { on: false });
        objects.add("thermometer", Vector::new(5.0, 3.0), ObjectState::Thermometer { reading_c: 0.0 });
        objects
    }

    #[test]
    fn a_change_needs_contact_and_is_recorded() {
        let mut objects = home();
        // 0.5 m from the switch: within reach.
        objects.change("ac", ObjectState::Switch { on: true }, Actor::Occupant, Vector::new(4.5, 0.0), 60.0).unwrap();
        assert!(objects.any_ac_on());
        let event = &objects.events()[0];
        assert_eq!((event.object.as_str(), event.actor, event.time_secs), ("ac", Actor::Occupant, 60.0));
        assert_eq!((event.old, event.new), (ObjectState::Switch { on: false }, ObjectState::Switch { on: true }));
        // 1.0 m from the door: out of reach, nothing changes.
        let err = objects.change("door", ObjectState::Door(DoorState::Open), Actor::Robot, Vector::new(1.0, 0.0), 70.0);
        assert!(matches!(err, Err(ChangeError::OutOfReach { distance_m, .. }) if (distance_m - 1.0).abs() < 1e-6));
        assert_eq!(objects.state("door"), Some(ObjectState::Door(DoorState::Closed)));
        assert_eq!(objects.events().len(), 1);
    }

    #[test]
    fn states_must_fit_the_object_and_no_change_is_no_event() {
        let mut objects = home();
        let err = objects.change("door", ObjectState::Switch { on: true }, Actor::Robot, Vector::ZERO, 0.0);
        assert!(matches!(err, Err(ChangeError::WrongKind { kind: ObjectKind::Door, .. })));
        objects.change("door", ObjectState::Door(DoorState::Closed), Actor::Robot, Vector::ZERO, 0.0).unwrap();
        assert!(objects.events().is_empty());
        assert!(matches!(
            objects.change("window", ObjectState::Door(DoorState::Open), Actor::Robot, Vector::ZERO, 0.0),
            Err(ChangeError::Unknown(_))
        ));
    }

    #[test]
    fn thermometers_show_the_indoor_temperature_and_changes_are_counted() {
        let mut objects = home();
        objects.set_thermometer_readings(27.5);
        assert_eq!(objects.state("thermometer"), Some(ObjectState::Thermometer { reading_c: 27.5 }));
        assert!(objects.events().is_empty(), "a reading is not somebody's change");
        objects.change("ac", ObjectState::Switch { on: true }, Actor::Occupant, Vector::new(5.0, 0.1), 1.0).unwrap();
        objects.change("ac", ObjectState::Switch { on: false }, Actor::Robot, Vector::new(5.0, 0.1), 2.0).unwrap();
        objects.change("door", ObjectState::Door(DoorState::HalfOpen), Actor::Occupant, Vector::ZERO, 3.0).unwrap();
        let counts = objects.change_counts();
        assert_eq!(counts.get(&(Actor::Occupant, ObjectKind::AcSwitch)), Some(&1));
        assert_eq!(counts.get(&(Actor::Robot, ObjectKind::AcSwitch)), Some(&1));
        assert_eq!(counts.get(&(Actor::Occupant, ObjectKind::Door)), Some(&1));
    }
}
