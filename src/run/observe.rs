//! The patrol's eyes: at each viewing pose the camera renders the object as the world has it,
//! the classifier reads the patch, and the reading (never the truth) goes into the observation
//! log; every lidar scan goes to the person detector. The world's truth is used here only to
//! render; scoring it is [`crate::eval::TruthKeeper`]'s, beside.

use image::RgbImage;
use rand_chacha::ChaCha8Rng;
use rapier2d::math::Vector;

use crate::eval::TruthKeeper;
use crate::geometry::Pose;
use crate::household::Household;
use crate::map::Map;
use crate::obslog::{ObservationLog, ObservationLogError, ObservationRecord, Percept};
use crate::perception::{
    Conditions, PersonDetector, Shown, Viewpoint, classify, daylight_at, focal_px, occlusion_by, render,
};
use crate::scenario::{ObjectSpec, ScenarioFile};
use crate::sim::{LidarSpec, Scan, WallCaster};
use crate::vocab::{ObjectKind, ObjectState, Point};

/// The camera, the person detector and the observation log of a run, and beside them the truth
/// that scores them.
pub(super) struct Eyes {
    rng: ChaCha8Rng,
    detector: PersonDetector,
    log: Option<ObservationLog>,
    /// Every patrol's record, for learning.
    pub records: Vec<ObservationRecord>,
    /// This patrol: each object's best reading so far.
    current: Vec<Option<Percept>>,
    /// What the robot set on this patrol (object, state).
    robot_changes: Vec<(String, String)>,
    /// Where the detector last saw someone on this patrol.
    sighting: Option<Vector>,
    /// Scans seen in the run.
    scans: u64,
    /// The truth at the same looks and scans (scoring only).
    pub truth: TruthKeeper,
}

/// What one look produced: the reading, the patch, and the true state it was rendered from.
pub(super) struct Look {
    pub percept: Percept,
    pub patch: RgbImage,
    pub truth: ObjectState,
}

impl Eyes {
    pub fn new(
        rng: ChaCha8Rng,
        file: &ScenarioFile,
        log: Option<ObservationLog>,
        truth_log: Option<ObservationLog>,
    ) -> Self {
        let objects = &file.objects;
        // Door leaves move; their swing is not a person.
        let movers = file.door_leaves().map(|(_, d)| (d.hinge(), d.length_m + d.thickness_m + 0.1)).collect();
        Self {
            rng,
            detector: PersonDetector::new(movers),
            log,
            records: Vec::new(),
            current: vec![None; objects.len()],
            robot_changes: Vec::new(),
            sighting: None,
            scans: 0,
            truth: TruthKeeper::new(objects.len(), truth_log),
        }
    }

    pub fn start_patrol(&mut self) {
        self.current.iter_mut().for_each(|p| *p = None);
        self.robot_changes.clear();
        self.sighting = None;
        self.truth.start_patrol();
    }

    /// Feeds every other scan (placed at the robot's estimate) to the detector (2.5 Hz is
    /// enough to confirm someone within its 1.5 s); the truth notes whether the occupant was in
    /// view of the lidar at its true pose `truth`.
    pub fn on_scan(
        &mut self,
        map: &Map,
        scan: &Scan,
        truth: Pose,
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
        self.truth.on_scan(truth, lidar, caster, occupant);
    }

    /// Looks at `spec` from the camera truly at `camera`, the robot believing it is at
    /// `believed` (the patch is cropped where that puts the object), the world as `household`
    /// has it at `now_secs`.
    pub fn look(
        &mut self,
        spec: &ObjectSpec,
        camera: Pose,
        believed: Pose,
        household: Option<&Household>,
        now_secs: f64,
    ) -> Look {
        let object = spec.pose.pose();
        let truth = household.and_then(|h| h.objects().state(&spec.name)).unwrap_or(ObjectState::initial(spec.kind));
        let shown = match truth {
            ObjectState::Door(door) => Shown::Door { angle_deg: door.nominal_angle_deg() },
            ObjectState::Switch { on } => Shown::Switch { on },
            ObjectState::Thermometer { reading_c } => Shown::Thermometer { reading_c: reading_c as f32 },
        };
        let view = Viewpoint::from_poses(camera, object).cropped_at(camera, believed, object, focal_px(spec.kind));
        let conditions = scene(spec.kind, camera, object.position(), household, now_secs);
        let patch = render(&shown, &view, &conditions, &mut self.rng);
        let percept = classify(spec.kind, &patch).expect("a rendered patch has the camera's size");
        Look { percept, patch, truth }
    }

    /// Keeps the better of what was read of object `index` on this patrol.
    pub fn keep(&mut self, index: usize, look: &Look) {
        let slot = &mut self.current[index];
        if slot.is_none_or(|p| look.percept.confidence() > p.confidence()) {
            *slot = Some(look.percept);
            self.truth.kept(index, look.truth, &look.percept);
        }
    }

    /// What this patrol has perceived so far, as the log's record of a patrol that started at
    /// `start_secs`.
    pub fn record(&self, start_secs: f64, objects: &[ObjectSpec], household: Option<&Household>) -> ObservationRecord {
        ObservationRecord {
            time_secs: start_secs,
            local_time: household.map(|h| h.home().local_time(start_secs)),
            // The robot reads a weather feed, as in the paper.
            weather: household.map(|h| h.home().outdoor(start_secs).into()).unwrap_or_default(),
            cues: Vec::new(),
            objects: objects.iter().zip(&self.current).map(|(o, p)| (o.name.clone(), *p)).collect(),
            occupant: self.sighting.map(|p| Point::new(p.x, p.y)),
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

    /// Closes the patrol that started at `start_secs`: appends its row to the log, and the
    /// truth's to the truth log.
    pub fn end_patrol(
        &mut self,
        start_secs: f64,
        objects: &[ObjectSpec],
        household: Option<&Household>,
    ) -> Result<(), ObservationLogError> {
        let record = self.record(start_secs, objects, household);
        if let Some(log) = &mut self.log {
            log.append(&record)?;
        }
        self.truth.end_patrol(&record)?;
        self.records.push(record);
        Ok(())
    }
}

/// The light, sensor and occlusion of a shot at `now_secs`.
fn scene(kind: ObjectKind, camera: Pose, object: Vector, household: Option<&Household>, now_secs: f64) -> Conditions {
    let (hour, raining) = match household {
        Some(h) => (crate::vocab::hour_of_day(h.home().local_time(now_secs)), h.home().outdoor(now_secs).is_raining()),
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
