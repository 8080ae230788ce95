//! The truth beside the robot's eyes: for each patrol, the true state of every object at the look
//! the robot kept, where the occupant truly was, and whether they were in the lidar's view — to
//! score perception and to write the truth log (the observation log's format, for scoring what
//! is learned). The robot never reads any of it.

use rapier2d::math::Vector;
use serde::Serialize;

use crate::geometry::Pose;
use crate::obslog::{ObservationLog, ObservationLogError, ObservationRecord, Percept};
use crate::sim::{LidarSpec, WallCaster};
use crate::vocab::{ObjectState, Point};

/// A thermometer's reading within this of the truth agrees with it \[°C\].
const THERMOMETER_TOLERANCE_C: f64 = 1.5;

/// Scans of the occupant in view (at 5 Hz: a second) for a patrol to count as "in view".
const IN_VIEW_SCANS: u32 = 5;

/// How the robot's perception did over a run, scored against the truth.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct PerceptionSummary {
    /// Objects read (a second look counts once, as its better reading).
    pub observations: usize,
    /// Second looks from closer in.
    pub second_looks: usize,
    /// Readings that agree with the true state (thermometers: within 1.5 °C).
    pub agreeing: usize,
    /// Patrols during which the occupant was in the lidar's view (in line of sight within
    /// range for at least 1 s of scans).
    pub patrols_occupant_in_view: usize,
    /// Of those, patrols on which the detector saw them.
    pub patrols_occupant_detected: usize,
    /// Patrols with nobody home.
    pub patrols_home_empty: usize,
    /// Of those, patrols on which the detector saw someone anyway.
    pub false_detections: usize,
}

/// Whether a reading agrees with the true state (thermometers: within 1.5 °C).
pub fn agrees(truth: ObjectState, percept: &Percept) -> bool {
    match (truth, *percept) {
        (ObjectState::Door(door), Percept::Door { state, .. }) => door == state,
        (ObjectState::Switch { on }, Percept::Switch { on: read, .. }) => on == read,
        (ObjectState::Thermometer { reading_c }, Percept::Thermometer { reading_c: read, .. }) => {
            (f64::from(read) - reading_c).abs() <= THERMOMETER_TOLERANCE_C
        }
        _ => false,
    }
}

/// The truth of a run's patrols, kept beside what the robot perceives.
pub struct TruthKeeper {
    log: Option<ObservationLog>,
    /// This patrol: each object's true state and whether the kept reading agrees with it.
    kept: Vec<Option<(ObjectState, bool)>>,
    occupant: Option<Point>,
    in_view_scans: u32,
    occupant_home: bool,
    summary: PerceptionSummary,
}

impl TruthKeeper {
    /// The truth of `objects` objects, written to `log` if given.
    pub fn new(objects: usize, log: Option<ObservationLog>) -> Self {
        Self {
            log,
            kept: vec![None; objects],
            occupant: None,
            in_view_scans: 0,
            occupant_home: false,
            summary: PerceptionSummary::default(),
        }
    }

    /// Forgets the last patrol.
    pub fn start_patrol(&mut self) {
        self.kept.iter_mut().for_each(|k| *k = None);
        self.occupant = None;
        self.in_view_scans = 0;
        self.occupant_home = false;
    }

    /// Notes where the occupant truly is at a scan, and whether the lidar could see them: in
    /// range of the lidar truly at `lidar_at`, and no wall closer along the line to them.
    pub fn on_scan(&mut self, lidar_at: Pose, lidar: &LidarSpec, caster: &WallCaster, occupant: Option<Vector>) {
        let Some(person) = occupant else { return };
        self.occupant_home = true;
        self.occupant = Some(Point::new(person.x, person.y));
        let to_person = person - lidar_at.position();
        let distance = to_person.length();
        let direction = to_person / distance.max(1e-6);
        let walls = caster.cast(lidar_at.position(), direction, distance).unwrap_or(f32::INFINITY);
        if distance <= lidar.max_range_m && walls >= distance - 0.2 {
            self.in_view_scans += 1;
        }
    }

    /// The robot kept a reading of object `index`, truly in state `truth`.
    pub fn kept(&mut self, index: usize, truth: ObjectState, percept: &Percept) {
        self.kept[index] = Some((truth, agrees(truth, percept)));
    }

    /// Counts a second look.
    pub fn looked_again(&mut self) {
        self.summary.second_looks += 1;
    }

    /// Closes a patrol whose perceived record is `record` (with the detector's sighting, if any):
    /// scores it and appends the true record to the truth log.
    pub fn end_patrol(&mut self, record: &ObservationRecord) -> Result<(), ObservationLogError> {
        for (_, agrees) in self.kept.iter().flatten() {
            self.summary.observations += 1;
            self.summary.agreeing += usize::from(*agrees);
        }
        let sighted = record.occupant.is_some();
        if self.in_view_scans >= IN_VIEW_SCANS {
            self.summary.patrols_occupant_in_view += 1;
            self.summary.patrols_occupant_detected += usize::from(sighted);
        }
        if !self.occupant_home {
            self.summary.patrols_home_empty += 1;
            self.summary.false_detections += usize::from(sighted);
        }
        if let Some(log) = &mut self.log {
            let objects = record.objects.iter().zip(&self.kept);
            let objects = objects.map(|((name, _), kept)| (name.clone(), kept.map(|(t, _)| Percept::certain(t))));
            let truth = ObservationRecord { objects: objects.collect(), occupant: self.occupant, ..record.clone() };
            log.append(&truth)?;
        }
        Ok(())
    }

    /// The perception scores so far.
    pub fn summary(&self) -> &PerceptionSummary {
        &self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::DoorState;

    #[test]
    fn readings_agree_with_the_truth_by_state_and_thermometers_within_a_degree_and_a_half() {
        let door = ObjectState::Door(DoorState::Open);
        assert!(agrees(door, &Percept::certain(door)));
        assert!(!agrees(door, &Percept::certain(ObjectState::Door(DoorState::HalfOpen))));
        let truth = ObjectState::Thermometer { reading_c: 24.0 };
        let read = |reading_c: f32| Percept::Thermometer { reading_c, confidence: 0.8 };
        assert!(agrees(truth, &read(25.5)) && agrees(truth, &read(22.5)));
        assert!(!agrees(truth, &read(25.6)));
        // A reading of another kind never agrees.
        assert!(!agrees(truth, &Percept::certain(ObjectState::Switch { on: true })));
    }

    #[test]
    fn a_patrol_counts_its_kept_readings_and_a_sighting_in_an_empty_home_is_false() {
        let mut truth = TruthKeeper::new(2, None);
        truth.start_patrol();
        let (door, switch) = (ObjectState::Door(DoorState::Closed), ObjectState::Switch { on: true });
        truth.kept(0, door, &Percept::certain(door));
        truth.kept(1, switch, &Percept::certain(ObjectState::Switch { on: false }));
        // Nobody was home (no scan saw the occupant), yet the detector saw someone.
        let record = ObservationRecord { occupant: Some(Point::new(1.0, 1.0)), ..Default::default() };
        truth.end_patrol(&record).unwrap();
        let summary = truth.summary();
        assert_eq!((summary.observations, summary.agreeing), (2, 1));
        assert_eq!((summary.patrols_home_empty, summary.false_detections), (1, 1));
        assert_eq!((summary.patrols_occupant_in_view, summary.patrols_occupant_detected), (0, 0));
    }
}
