//! The patrol's eyes: at each viewing pose the camera renders the object as the world has it,
//! the classifier reads the patch, and the reading (never the truth) goes into the observation
//! log; every lidar scan goes to the person detector. The truth is consulted here only to render
//! and to score.

use image::RgbImage;
use rand_chacha::ChaCha8Rng;
use rapier2d::math::Vector;
use serde::Serialize;

use crate::geometry::Pose;
use crate::household::{Household, ObjectKind, ObjectState};
use crate::map::Map;
use crate::perception::{
    Conditions, ObservationLog, ObservationRecord, Percept, PersonDetector, Shown, classify, daylight_at, focal_px,
    occlusion_by, render,
};
use crate::scenario::ObjectSpec;
use crate::sim::{LidarSpec, Scan, WallCaster};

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

/// The camera, the person detector and the observation log of a run.
pub(super) struct Eyes {
    rng: ChaCha8Rng,
    detector: PersonDetector,
    log: Option<ObservationLog>,
    /// The true states at the looks, in the same format, for scoring only.
    truth_log: Option<ObservationLog>,
    /// Every patrol's record, for learning at the end of the run.
    pub records: Vec<ObservationRecord>,
    /// This patrol: each object's best reading so far (and whether it agrees with the truth,
    /// for scoring), the last sighting, scans with the occupant truly in view, and whether
    /// anyone was home at all.
    current: Vec<Option<(Percept, bool)>>,
    truth: Vec<Option<ObjectState>>,
    occupant_truth: Option<Vector>,
    /// What the robot set on this patrol (object, state).
    robot_changes: Vec<(String, String)>,
    sighting: Option<Vector>,
    in_view_scans: u32,
    occupant_home: bool,
    /// Scans seen in the run.
    scans: u64,
    pub summary: PerceptionSummary,
}

/// What one look produced: the reading, the patch, and whether it agrees with the truth.
pub(super) struct Look {
    pub percept: Percept,
    pub patch: RgbImage,
    pub agrees: bool,
    pub truth: ObjectState,
}

impl Eyes {
    pub fn new(
        rng: ChaCha8Rng,
        objects: &[ObjectSpec],
        log: Option<ObservationLog>,
        truth_log: Option<ObservationLog>,
    ) -> Self {
        // Door leaves move; their swing is not a person.
        let movers =
            objects.iter().filter_map(|o| o.door.map(|d| (d.hinge(), d.length_m + d.thickness_m + 0.1))).collect();
        Self {
            rng,
            detector: PersonDetector::new(movers),
            log,
            truth_log,
            records: Vec::new(),
            current: vec![None; objects.len()],
            truth: vec![None; objects.len()],
            occupant_truth: None,
            robot_changes: Vec::new(),
            sighting: None,
            in_view_scans: 0,
            occupant_home: false,
            scans: 0,
            summary: PerceptionSummary::default(),
        }
    }

    pub fn start_patrol(&mut self) {
        self.current.iter_mut().for_each(|p| *p = None);
        self.truth.iter_mut().for_each(|p| *p = None);
        self.occupant_truth = None;
        self.robot_changes.clear();
        self.sighting = None;
        self.in_view_scans = 0;
        self.occupant_home = false;
    }

    /// Feeds every other scan to the detector (2.5 Hz is enough to confirm someone within its
    /// 1.5 s), and notes (for scoring) whether the occupant was in view.
    pub fn on_scan(
        &mut self,
        map: &Map,
        scan: &Scan,
        lidar: &LidarSpec,
        caster: &WallCaster,
        occupant: Option<Vector>,
    ) {
        self.scans += 1;
        if self.scans.is_multiple_of(2)
            && let Some(sighting) = self.detector.update(map, scan, lidar)
        {
            self.sighting = Some(sighting.position);
        }
        if let Some(person) = occupant {
            self.occupant_home = true;
            self.occupant_truth = Some(person);
            let to_person = person - scan.pose.position();
            let distance = to_person.length();
            let direction = to_person / distance.max(1e-6);
            let walls = caster.cast(scan.pose.position(), direction, distance).unwrap_or(f32::INFINITY);
            if distance <= lidar.max_range_m && walls >= distance - 0.2 {
                self.in_view_scans += 1;
            }
        }
    }

    /// Looks at `spec` from the camera at `camera`, the world as `household` has it at
    /// `now_secs`.
    pub fn look(&mut self, spec: &ObjectSpec, camera: Pose, household: Option<&Household>, now_secs: f64) -> Look {
        let object = spec.pose.pose();
        let truth = household.and_then(|h| h.objects().state(&spec.name)).unwrap_or(ObjectState::initial(spec.kind));
        let shown = match truth {
            ObjectState::Door(door) => Shown::Door { angle_deg: 90.0 * door.openness() },
            ObjectState::Switch { on } => Shown::Switch { on },
            ObjectState::Thermometer { reading_c } => Shown::Thermometer { reading_c: reading_c as f32 },
        };
        let view = crate::perception::Viewpoint::from_poses(camera, object);
        let conditions = scene(spec.kind, camera, object.position(), household, now_secs);
        let patch = render(&shown, &view, &conditions, &mut self.rng);
        let percept = classify(spec.kind, &patch).expect("a rendered patch has the camera's size");
        let agrees = match (truth, percept) {
            (ObjectState::Door(door), Percept::Door { state, .. }) => door == state,
            (ObjectState::Switch { on }, Percept::Switch { on: read, .. }) => on == read,
            (ObjectState::Thermometer { reading_c }, Percept::Thermometer { reading_c: read, .. }) => {
                (f64::from(read) - reading_c).abs() <= 1.5
            }
            _ => false,
        };
        Look { percept, patch, agrees, truth }
    }

    /// Keeps the better of what was read of object `index` on this patrol.
    pub fn keep(&mut self, index: usize, look: &Look) {
        let slot = &mut self.current[index];
        if slot.is_none_or(|(p, _)| look.percept.confidence() > p.confidence()) {
            *slot = Some((look.percept, look.agrees));
            self.truth[index] = Some(look.truth);
        }
    }

    /// Counts a second look.
    pub fn looked_again(&mut self) {
        self.summary.second_looks += 1;
    }

    /// What this patrol has perceived so far, as the log's record of a patrol that started at
    /// `start_secs`.
    pub fn record(&self, start_secs: f64, objects: &[ObjectSpec], household: Option<&Household>) -> ObservationRecord {
        ObservationRecord {
            time_secs: start_secs,
            local_time: household.map(|h| h.home().local_time(start_secs)),
            // The robot reads a weather feed, as in the paper.
            outdoor: household.map(|h| h.home().outdoor(start_secs)),
            objects: objects.iter().zip(&self.current).map(|(o, p)| (o.name.clone(), p.map(|(p, _)| p))).collect(),
            occupant: self.sighting,
            robot_changes: self.robot_changes.clone(),
        }
    }

    /// Notes that the robot set `object` to `state` (as the log writes it) on this patrol.
    pub fn robot_changed(&mut self, object: &str, state: String) {
        self.robot_changes.push((object.to_string(), state));
    }

    /// Where the person detector last saw someone on this patrol.
    pub fn sighting(&self) -> Option<Vector> {
        self.sighting
    }

    /// Closes the patrol that started at `start_secs`: scores it and appends its row to the log.
    pub fn end_patrol(
        &mut self,
        start_secs: f64,
        objects: &[ObjectSpec],
        household: Option<&Household>,
    ) -> Result<(), crate::perception::ObservationLogError> {
        for (_, agrees) in self.current.iter().flatten() {
            self.summary.observations += 1;
            self.summary.agreeing += usize::from(*agrees);
        }
        // A second of scans (5 at 5 Hz) in view counts as "in view".
        if self.in_view_scans >= 5 {
            self.summary.patrols_occupant_in_view += 1;
            self.summary.patrols_occupant_detected += usize::from(self.sighting.is_some());
        }
        if !self.occupant_home {
            self.summary.patrols_home_empty += 1;
            self.summary.false_detections += usize::from(self.sighting.is_some());
        }
        let record = self.record(start_secs, objects, household);
        if let Some(log) = &mut self.log {
            log.append(&record)?;
        }
        if let Some(log) = &mut self.truth_log {
            let objects = objects.iter().zip(&self.truth).map(|(o, t)| (o.name.clone(), t.map(as_percept)));
            let truth =
                ObservationRecord { objects: objects.collect(), occupant: self.occupant_truth, ..record.clone() };
            log.append(&truth)?;
        }
        self.records.push(record);
        Ok(())
    }
}

/// A true state written as a certain percept, for the truth log.
fn as_percept(state: ObjectState) -> Percept {
    match state {
        ObjectState::Door(state) => Percept::Door { state, angle_deg: 90.0 * state.openness(), confidence: 1.0 },
        ObjectState::Switch { on } => Percept::Switch { on, confidence: 1.0 },
        ObjectState::Thermometer { reading_c } => Percept::Thermometer { reading_c: reading_c as f32, confidence: 1.0 },
    }
}

/// The light, sensor and occlusion of a shot at `now_secs`.
fn scene(kind: ObjectKind, camera: Pose, object: Vector, household: Option<&Household>, now_secs: f64) -> Conditions {
    let (hour, raining) = match household {
        Some(h) => {
            let local = h.home().local_time(now_secs);
            let hour = f64::from(chrono::Timelike::num_seconds_from_midnight(&local)) / 3600.0;
            (hour, h.home().outdoor(now_secs).is_raining())
        }
        None => ((now_secs / 3600.0).rem_euclid(24.0), false),
    };
    let daylight = daylight_at(hour, raining);
    let occupant = household.and_then(|h| h.occupant_position(now_secs));
    let radius_m = household.and_then(Household::occupant).map_or(0.2, |o| o.radius_m());
    let mut conditions = Conditions {
        daylight,
        // Someone at home switches the lamps on when it gets dark.
        lamps_on: occupant.is_some() && daylight < 0.3,
        noise_sigma: 0.0,
        // The robot stands still to look.
        blur_px: 0.0,
        occlusion: occupant.and_then(|p| occlusion_by(camera.position(), object, p, radius_m, focal_px(kind))),
    };
    // Less light, more noise: from σ 0.005 in full light to 0.035 with the robot's lamp alone.
    conditions.noise_sigma = (0.005 + 0.03 * (1.3 - conditions.indoor_light())).clamp(0.005, 0.035);
    conditions
}
