//! Behavioural footprints and their cues, from the observation log alone.
//!
//! A footprint is a change of an object's perceived state between two consecutive patrols that
//! the robot did not make (it does not act yet, so every change is the occupant's); its cue is
//! the home as the robot perceived it on the patrol before — the paper's samples "right before
//! the operator's emergence". A patrol with the occupant seen and nothing changed since the one
//! before is an agreeable sample: they were there and left the home as it was. Thermometer
//! readings drift with the climate and are cues, never footprints.

use crate::perception::{ObservationRecord, Percept};
use crate::sim::DoorState;

/// A state that someone can set: a door's or a switch's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// A door's state.
    Door(DoorState),
    /// A switch's state.
    Switch(bool),
}

impl Setting {
    /// The setting a percept shows, if it is one.
    pub fn of(percept: &Percept) -> Option<Self> {
        match *percept {
            Percept::Door { state, .. } => Some(Self::Door(state)),
            Percept::Switch { on, .. } => Some(Self::Switch(on)),
            Percept::Thermometer { .. } => None,
        }
    }
}

/// One footprint: an object's setting changed between two patrols.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// Index of the patrol (log row) where the change was first seen.
    pub row: usize,
    /// The object's name.
    pub object: String,
    /// Its setting before and after.
    pub from: Setting,
    /// After.
    pub to: Setting,
    /// Whether the occupant was seen on either patrol.
    pub occupant_seen: bool,
}

/// The footprints of a log, in order, and the rows that are agreeable samples.
pub fn footprints(records: &[ObservationRecord]) -> (Vec<Footprint>, Vec<usize>) {
    let mut found = Vec::new();
    let mut agreeable = Vec::new();
    for (row, pair) in records.windows(2).enumerate().map(|(i, pair)| (i + 1, pair)) {
        let (before, after) = (&pair[0], &pair[1]);
        let mut changed = false;
        for ((name, was), (_, now)) in before.objects.iter().zip(&after.objects) {
            let (Some(was), Some(now)) = (was.as_ref().and_then(Setting::of), now.as_ref().and_then(Setting::of))
            else {
                continue;
            };
            if was != now {
                changed = true;
                found.push(Footprint {
                    row,
                    object: name.clone(),
                    from: was,
                    to: now,
                    occupant_seen: before.occupant.is_some() || after.occupant.is_some(),
                });
            }
        }
        if !changed && after.occupant.is_some() {
            agreeable.push(row);
        }
    }
    (found, agreeable)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier2d::math::Vector;

    fn record(door: DoorState, ac: bool, reading_c: f32, seen: bool) -> ObservationRecord {
        ObservationRecord {
            time_secs: 0.0,
            local_time: None,
            outdoor: None,
            objects: vec![
                ("door".into(), Some(Percept::Door { state: door, angle_deg: 0.0, confidence: 1.0 })),
                ("ac".into(), Some(Percept::Switch { on: ac, confidence: 1.0 })),
                ("thermometer".into(), Some(Percept::Thermometer { reading_c, confidence: 1.0 })),
            ],
            occupant: seen.then_some(Vector::new(1.0, 1.0)),
        }
    }

    #[test]
    fn changes_between_patrols_are_footprints_and_quiet_company_is_agreeable() {
        let log = vec![
            record(DoorState::Closed, false, 26.0, false),
            // The occupant comes home and opens the door: a footprint in row 1.
            record(DoorState::Open, false, 26.5, true),
            // Warmer, nothing set differently, occupant there: agreeable (row 2).
            record(DoorState::Open, false, 27.4, true),
            // They switch the AC on and are not seen: still a footprint (row 3), not agreeable.
            record(DoorState::Open, true, 27.0, false),
            // Nothing changes, nobody seen: neither.
            record(DoorState::Open, true, 25.0, false),
        ];
        let (found, agreeable) = footprints(&log);
        assert_eq!(found.len(), 2, "the thermometer's drift is not a footprint: {found:?}");
        assert_eq!((found[0].row, found[0].object.as_str()), (1, "door"));
        assert_eq!((found[0].from, found[0].to), (Setting::Door(DoorState::Closed), Setting::Door(DoorState::Open)));
        assert!(found[0].occupant_seen);
        assert_eq!((found[1].row, found[1].to, found[1].occupant_seen), (3, Setting::Switch(true), true));
        assert_eq!(agreeable, vec![2]);
    }

    #[test]
    fn an_object_not_seen_on_one_of_two_patrols_gives_no_footprint() {
        let mut unseen = record(DoorState::Open, false, 26.0, true);
        unseen.objects[0].1 = None;
        let log = vec![record(DoorState::Closed, false, 26.0, false), unseen];
        assert!(footprints(&log).0.is_empty());
    }
}
