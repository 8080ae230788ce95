//! One patrol run's world and robot: the physics world, the household, the sensors, the
//! navigator, the clock and the recording, and what the robot does with them — drive, dwell,
//! sense, look.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

use rapier2d::math::Vector;

use super::PatrolOptions;
use super::recording::Recording;
use crate::Error;
use crate::act::{Servant, Trip};
use crate::eval::LocalisationScore;
use crate::geometry::{Pose, wrap_angle};
use crate::household::{Household, Occupant};
use crate::localisation::Localiser;
use crate::log::{LidarRecording, PatchRecording, Recorder, RecordingContent};
use crate::nav::{NavStatus, Navigator, Recovery, Waypoint, estimate_impossible, retries_for};
use crate::obslog::{ObservationLog, Percept};
use crate::run::household::build_household;
use crate::run::observe::Eyes;
use crate::scenario::Scenario;
use crate::seed::{Stream, rng_for};
use crate::sim::{BoxObstacle, Lidar, Odometry, Scan, Twist, WallCaster, World};

/// Sim time between cuts of a file recording \[s\]: chunks of a quarter day, about as large
/// as rerun's own `rrd optimize` makes them (a chunk per entity per patrol cost ~1 kB of schema
/// each, some 2 MB a day: as much as a compact day's data). A viewer streamed to gets a cut
/// after every patrol.
const FILE_CHUNK_SECS: f64 = 6.0 * 3600.0;

/// Room a recovery leaves behind the robot's back when it backs up \[m\].
const BACK_UP_CLEARANCE_M: f32 = 0.1;

/// What a look is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LookFor {
    /// A patrol's look: its reading is kept for the observation log.
    Patrol,
    /// The look that confirms the robot's own change: recorded, not kept.
    Confirmation,
}

/// The state of one run: the truth, the robot, the camera, the recording and the clock.
pub(super) struct PatrolRun<'a> {
    pub scenario: &'a Scenario,
    /// What only the simulation may read.
    pub truth: Truth,
    /// What the robot senses and decides with.
    pub robot: Robot,
    /// Camera, person detector and observation log (and the truth that scores them).
    pub eyes: Eyes,
    /// What goes on the recording, and when.
    pub recording: Recording,
    pub now_secs: f64,
    next_scan_secs: f64,
}

/// The simulated home and sensors: the physics world (the true pose), the household (the true
/// states), what casts the lidar's rays, and the estimate's score against the true pose. The
/// robot reads none of it; the lidar's scans and the odometry are what reach it.
pub(super) struct Truth {
    pub world: World,
    /// Weather, climate, objects and occupant, if the scenario has a household.
    pub household: Option<Household>,
    caster: WallCaster,
    pub lidar: Lidar,
    /// The estimate against the true pose (scoring only).
    pub localisation_score: LocalisationScore,
}

/// The robot: its odometry, where it believes it is, how it drives, and the habit it acts on.
pub(super) struct Robot {
    pub odometry: Odometry,
    /// Where the robot believes it is: everything it does runs from this.
    pub localiser: Localiser,
    pub nav: Navigator,
    /// The habit the robot acts on, once learned.
    pub servant: Option<Servant>,
    /// The nearest the last scan saw anything within 30° of straight behind the robot \[m\]:
    /// whether it may back up, by its own sensor (a recovery backs up when the estimate may be
    /// wrong, so the map cannot say).
    clear_behind_m: f32,
}

impl Robot {
    /// Where the robot believes it is.
    pub fn estimate(&self) -> Pose {
        self.localiser.pose(self.odometry.pose())
    }
}

impl<'a> PatrolRun<'a> {
    /// Opens the run's recording and logs and builds its world; refuses a run longer than the
    /// household's weather.
    pub fn open(scenario: &'a Scenario, options: &PatrolOptions, duration_secs: f64) -> Result<Self, Error> {
        // The weather first, before any output is opened: a run it cannot cover leaves nothing.
        if let (Some((trace, offset_secs)), Some(config)) = (&scenario.weather, &scenario.file.household) {
            let covered_secs = trace.duration_secs() - offset_secs;
            if covered_secs < duration_secs {
                return Err(crate::ScenarioError::Field {
                    file: scenario.source.clone(),
                    field: "household.weather".into(),
                    problem: format!(
                        "covers {:.2} days from the start ({}), the run asks for {} days",
                        covered_secs / 86_400.0,
                        trace.start() + chrono::TimeDelta::milliseconds((offset_secs * 1000.0) as i64),
                        options.days
                    ),
                }
                .into());
            }
            // Missing weather longer than the limit matters only where the run uses it.
            trace.check_period(*offset_secs, offset_secs + duration_secs, config.max_gap_hours)?;
        }
        let recorder = options
            .recording
            .as_ref()
            .map(|target| Recorder::open(target, &scenario.file.name, scenario.file.seed))
            .transpose()?;
        let names = scenario.object_names();
        if let Some(recorder) = recorder.as_ref().filter(|_| options.content.blueprint) {
            let grid = &scenario.map.grid;
            let (low, high) = grid.known_bounds_m().unwrap_or_else(|| grid.bounds_m());
            recorder.send_patrol_blueprint(&names, [[low.x, low.y], [high.x, high.y]])?;
        }
        let log = options.observations.as_ref().map(|path| ObservationLog::create(path, &names)).transpose()?;
        let truth = options.truth.as_ref().map(|path| ObservationLog::create(path, &names)).transpose()?;
        Self::new(scenario, recorder, options.content, duration_secs, log, truth)
    }

    fn new(
        scenario: &'a Scenario,
        recorder: Option<Recorder>,
        content: RecordingContent,
        duration_secs: f64,
        log: Option<ObservationLog>,
        truth: Option<ObservationLog>,
    ) -> Result<Self, Error> {
        let file = &scenario.file;
        let spec = file.robot.model.spec();
        let start = file.robot.start.pose();
        let mut world = World::new(&scenario.map, spec, start, file.dt_secs);
        let obstacles: Vec<BoxObstacle> = file
            .obstacles
            .iter()
            .map(|o| BoxObstacle { pose: o.pose.pose(), half_extents_m: Vector::new(o.size_m[0], o.size_m[1]) / 2.0 })
            .collect();
        for obstacle in &obstacles {
            world.add_box_obstacle(obstacle);
        }
        // Every leaf is a body; the household turns the objects' ones.
        let mut door_bodies: BTreeMap<String, usize> =
            file.door_leaves().map(|(name, &leaf)| (name.to_string(), world.add_door(leaf))).collect();
        door_bodies.retain(|name, _| file.objects.iter().any(|o| o.name == *name));
        let household = build_household(scenario, &mut world, door_bodies, duration_secs);
        let odometry = Odometry::new(file.robot.odometry, rng_for(file.seed, Stream::Odometry), start);
        let localiser = Localiser::new(
            file.localisation,
            &scenario.map,
            spec.radius_m,
            file.lidar.max_range_m,
            file.localisation.initial_pose.map_or(start, |p| p.pose()),
            odometry.pose(),
            rng_for(file.seed, Stream::Localisation),
        )
        .map_err(|e| crate::ScenarioError::Field {
            file: scenario.source.clone(),
            field: "localisation.global".into(),
            problem: e.to_string(),
        })?;
        if let Some(recorder) = &recorder {
            recorder.set_time(0.0);
            recorder.log_map(&scenario.map)?;
            let boxes: Vec<(Pose, Vector)> = obstacles.iter().map(|o| (o.pose, o.half_extents_m)).collect();
            recorder.log_obstacles(&boxes)?;
            recorder.log_layout(&file.objects, file.dock.pose(), spec.radius_m)?;
            recorder.log_robot_pose(start)?;
            for (name, state) in household.iter().flat_map(|h| h.objects().states()) {
                recorder.log_object_state(name, state)?;
            }
        }
        Ok(Self {
            scenario,
            truth: Truth {
                world,
                household,
                caster: WallCaster::new(&scenario.map),
                lidar: Lidar::new(file.lidar, rng_for(file.seed, Stream::Lidar)),
                localisation_score: LocalisationScore::default(),
            },
            robot: Robot {
                odometry,
                localiser,
                nav: Navigator::new(&scenario.map, spec, file.nav),
                servant: None,
                clear_behind_m: 0.0,
            },
            eyes: Eyes::new(rng_for(file.seed, Stream::Camera), file, log, truth),
            recording: Recording::new(recorder, content, file.objects.len()),
            now_secs: 0.0,
            next_scan_secs: 0.0,
        })
    }

    /// Brings the household up to now — the occupant's doings, the objects, the climate — puts
    /// the occupant's body where they are, and records what happened since the last call.
    pub fn update_household(&mut self) -> Result<(), Error> {
        let Some(household) = &mut self.truth.household else { return Ok(()) };
        household.advance_to(self.now_secs, &mut self.truth.world);
        household.update_climate(self.now_secs);
        self.truth.world.place_occupant(household.occupant_position(self.now_secs));
        if let Some(recorder) = &self.recording.recorder {
            recorder.set_time(self.now_secs);
            recorder.log_climate(&household.home().outdoor(self.now_secs), &household.home().indoor())?;
            // The day of the run the last sample fell in: at midnight, the day just ended (its
            // full share) rather than a new day of one sample.
            let today = ((self.now_secs - 1.0).max(0.0) / 86_400.0) as usize;
            if let Some(share) = household.comfort().share(today, today + 1) {
                recorder.log_comfort(share)?;
            }
        }
        self.log_household()
    }

    /// Closes the patrol that started at `patrol_start`: the robot parks, the patrol's record
    /// goes to the logs and to the acting robot's belief, and the recording is cut when due (every
    /// [`FILE_CHUNK_SECS`] to a file, every patrol to a viewer).
    pub fn end_patrol(&mut self, patrol_start: f64) -> Result<(), Error> {
        self.truth.world.park();
        self.eyes.end_patrol(patrol_start, &self.scenario.file.objects, self.truth.household.as_ref())?;
        self.believe_last_patrol();
        let since_cut_secs = self.now_secs - self.recording.last_cut_secs;
        if self.recording.recorder.as_ref().is_some_and(|r| r.is_live() || since_cut_secs >= FILE_CHUNK_SECS) {
            self.log_tracks()?;
            if let Some(recorder) = &self.recording.recorder {
                recorder.cut()?;
            }
            self.recording.last_cut_secs = self.now_secs;
        }
        Ok(())
    }

    /// Looks at object `index` from where the robot stands: the reading is recorded with its
    /// patch, kept for the observation log on a patrol's look, and returned.
    pub fn look(&mut self, index: usize, purpose: LookFor) -> Result<Percept, Error> {
        let spec = &self.scenario.file.objects[index];
        let (camera, believed) = (self.truth.world.robot_pose(), self.estimate());
        let look = self.eyes.look(spec, camera, believed, self.truth.household.as_ref(), self.now_secs);
        if purpose == LookFor::Patrol {
            self.eyes.keep(index, &look);
        }
        if self.recording.content.lidar == LidarRecording::Patrols {
            self.recording.scans.append(&mut self.recording.last_scan);
        }
        if let Some(recorder) = &self.recording.recorder {
            let last = &mut self.recording.recorded_readings[index];
            let patch = match self.recording.content.patches {
                PatchRecording::Every => true,
                PatchRecording::Changes => last.as_ref().is_none_or(|l| crate::log::reading_changed(l, &look.percept)),
                PatchRecording::Off => false,
            };
            if patch {
                *last = Some(look.percept);
            }
            recorder.set_time(self.now_secs);
            recorder.log_look(&spec.name, patch.then_some(&look.patch), &look.percept, &look.truth)?;
        }
        if !crate::eval::agrees(look.truth, &look.percept) {
            let text = format!(
                "perception: {} read as {} ({:.2}), truly {:?}",
                spec.name,
                look.percept.text(),
                look.percept.confidence(),
                look.truth
            );
            self.warn(&text)?;
        }
        Ok(look.percept)
    }

    /// Looks at object `index` again from a pose 40 % closer along the line from the object to
    /// its viewing pose, but no closer to the object than the robot's radius and 0.1 m (objects
    /// hang on walls; the margin is for the error of the robot's estimate). Returns false if the
    /// run was interrupted on the way.
    pub fn look_closer(&mut self, index: usize, interrupt: &AtomicBool) -> Result<bool, Error> {
        let spec = &self.scenario.file.objects[index];
        let (object, view) = (spec.pose.pose().position(), spec.view.pose());
        let away = view.position() - object;
        let nearest = self.truth.world.spec().radius_m + 0.1;
        let closer = object + away * (0.6f32).max(nearest / away.length().max(1e-6)).min(1.0);
        let waypoint = Waypoint {
            name: format!("{} (closer)", spec.name),
            pose: Pose::new(closer.x, closer.y, view.yaw_rad),
            dwell: true,
        };
        self.eyes.truth.looked_again();
        match self.go_to(&waypoint, interrupt)? {
            Trip::Arrived => {
                self.dwell(self.scenario.file.patrol.dwell_secs, interrupt)?;
                self.look(index, LookFor::Patrol)?;
            }
            Trip::Failed(failure) => self.warn(&format!("{}: {failure}", waypoint.name))?,
            Trip::Interrupted => return Ok(false),
        }
        Ok(true)
    }

    /// Drives to a waypoint until the navigator arrives or gives up; the leg's trail is logged
    /// when it ends.
    pub fn go_to(&mut self, waypoint: &Waypoint, interrupt: &AtomicBool) -> Result<Trip, Error> {
        Ok(self.go_until(waypoint, f64::INFINITY, interrupt)?.unwrap_or(Trip::Interrupted))
    }

    /// [`Self::go_to`], stopping at sim time `deadline_secs`: `None` if it got there first.
    pub fn go_until(
        &mut self,
        waypoint: &Waypoint,
        deadline_secs: f64,
        interrupt: &AtomicBool,
    ) -> Result<Option<Trip>, Error> {
        let trip = self.drive_to(waypoint, deadline_secs, interrupt)?;
        self.end_leg(super::recording::Trail::Drawn)?;
        Ok(trip)
    }

    /// Drives to `waypoint`, and when the navigator gives up, recovers and tries again as Nav2
    /// does ([`Recovery`]): a goal is given up only after its recoveries ([`retries_for`]).
    fn drive_to(
        &mut self,
        waypoint: &Waypoint,
        deadline_secs: f64,
        interrupt: &AtomicBool,
    ) -> Result<Option<Trip>, Error> {
        for tries in 0.. {
            let trip = self.try_drive_to(waypoint, deadline_secs, interrupt)?;
            let Some(Trip::Failed(failure)) = trip else { return Ok(trip) };
            let allowed = retries_for(&failure);
            if tries >= allowed {
                return Ok(trip);
            }
            let recovery = if estimate_impossible(&failure) {
                self.robot.localiser.relocalise(self.robot.odometry.pose());
                Recovery::Relocalise
            } else {
                Recovery::nth(tries)
            };
            self.warn(&format!(
                "{}: {failure}; recovery {} of {allowed}: {}",
                waypoint.name,
                tries + 1,
                recovery.name()
            ))?;
            if !self.recover(recovery, deadline_secs, interrupt)? {
                return Ok(if self.now_secs >= deadline_secs { None } else { Some(Trip::Interrupted) });
            }
        }
        unreachable!("the loop returns")
    }

    /// Runs one recovery behaviour, sensing as it goes; false if the deadline or an interrupt
    /// came first.
    fn recover(&mut self, recovery: Recovery, deadline_secs: f64, interrupt: &AtomicBool) -> Result<bool, Error> {
        self.robot.nav.count_recovery();
        if recovery == Recovery::ClearObstacles {
            self.robot.nav.clear_obstacles();
        }
        let (from, started) = (self.robot.odometry.pose(), self.now_secs);
        while self.now_secs - started < recovery.time_limit_secs() {
            if interrupt.load(Ordering::Relaxed) || self.now_secs >= deadline_secs {
                return Ok(false);
            }
            self.sense()?;
            let free_behind = self.robot.clear_behind_m > self.truth.world.spec().radius_m + BACK_UP_CLEARANCE_M;
            let settled = self.robot.localiser.last_estimate().converged();
            let elapsed = self.now_secs - started;
            let Some(command) = recovery.command(from, self.robot.odometry.pose(), elapsed, free_behind, settled)
            else {
                break;
            };
            self.step(command);
        }
        Ok(true)
    }

    fn try_drive_to(
        &mut self,
        waypoint: &Waypoint,
        deadline_secs: f64,
        interrupt: &AtomicBool,
    ) -> Result<Option<Trip>, Error> {
        // A first scan before the first plan: after a global start the estimate means nothing
        // until the filter has weighed one.
        self.sense()?;
        let map = &self.scenario.map;
        if let Err(failure) = self.robot.nav.start(map, waypoint.pose, self.estimate(), self.now_secs) {
            return Ok(Some(Trip::Failed(failure)));
        }
        loop {
            if interrupt.load(Ordering::Relaxed) {
                return Ok(Some(Trip::Interrupted));
            }
            if self.now_secs >= deadline_secs {
                return Ok(None);
            }
            self.sense()?;
            let (pose, twist) = (self.estimate(), self.robot.odometry.twist());
            let status = self.robot.nav.update(&self.scenario.map, pose, twist, self.now_secs);
            self.log_path_if_new()?;
            match status {
                NavStatus::Driving(command) => self.step(command),
                NavStatus::Arrived => return Ok(Some(Trip::Arrived)),
                NavStatus::Failed(failure) => return Ok(Some(Trip::Failed(failure))),
            }
        }
    }

    /// Stands still for `secs`, still sensing (the time to look at an object).
    pub fn dwell(&mut self, secs: f64, interrupt: &AtomicBool) -> Result<(), Error> {
        let until = self.now_secs + secs;
        while self.now_secs < until && !interrupt.load(Ordering::Relaxed) {
            self.sense()?;
            self.step(Twist::default());
        }
        self.end_leg(super::recording::Trail::None)
    }

    /// Where the robot believes it is.
    pub fn estimate(&self) -> Pose {
        self.robot.estimate()
    }

    /// Scans when a scan is due: the localiser takes it, then the navigator and the eyes, which
    /// place it where the robot believes it is.
    pub(super) fn sense(&mut self) -> Result<(), Error> {
        if self.now_secs + 1e-9 < self.next_scan_secs {
            return Ok(());
        }
        let map = &self.scenario.map;
        let truth = self.truth.world.robot_pose();
        // Cast from the true pose, the scan is placed where the odometry puts it before the robot
        // sees it: sensor data only.
        let scan = Scan {
            pose: self.robot.odometry.pose(),
            ..self.truth.lidar.scan(&self.truth.caster, &self.truth.world, truth, self.now_secs)
        };
        let updated = self.robot.localiser.on_scan(&scan, self.robot.odometry.pose());
        if updated
            && let Some(recorder) = &self.recording.recorder
            && self.now_secs + 1e-9 >= self.recording.next_particles_log_secs
        {
            recorder.set_time(self.now_secs);
            recorder.log_localisation(&self.robot.localiser.last_estimate(), self.robot.localiser.particles())?;
            self.recording.next_particles_log_secs = self.now_secs + self.scenario.file.log.particles_every_secs;
        }
        self.robot.clear_behind_m = (0..scan.ranges_m.len())
            .filter(|&i| wrap_angle(scan.beam_angle_rad(i) - std::f32::consts::PI).abs() <= 30f32.to_radians())
            // Too close to read (NaN) counts as touching.
            .map(|i| if scan.ranges_m[i].is_nan() { 0.0 } else { scan.ranges_m[i] })
            .fold(f32::INFINITY, f32::min);
        let believed = self.estimate();
        let converged = self.robot.localiser.last_estimate().converged();
        let period = 1.0 / f64::from(self.truth.lidar.spec().rate_hz);
        self.truth.localisation_score.observe(self.now_secs, truth, believed, converged, period);
        let scan = Scan { pose: believed, ..scan };
        self.robot.nav.observe(map, &scan, self.truth.lidar.spec());
        self.eyes.on_scan(
            map,
            &scan,
            truth,
            self.truth.lidar.spec(),
            &self.truth.caster,
            self.truth.world.occupant_position(),
        );
        self.next_scan_secs = self.now_secs + period;
        match self.recording.content.lidar {
            _ if self.recording.recorder.is_none() => {}
            LidarRecording::Every if self.now_secs + 1e-9 >= self.recording.next_scan_log_secs => {
                self.recording.scans.push(self.now_secs, Recorder::scan_points(&scan));
                self.recording.next_scan_log_secs = self.now_secs + self.scenario.file.log.lidar_every_secs;
            }
            LidarRecording::Patrols => {
                self.recording.last_scan.clear();
                self.recording.last_scan.push(self.now_secs, Recorder::scan_points(&scan));
            }
            _ => {}
        }
        Ok(())
    }

    /// One physics step with `command`: the occupant gives way and moves, the world steps, the
    /// odometry integrates.
    pub(super) fn step(&mut self, command: Twist) {
        let dt = self.truth.world.dt_secs();
        if let Some(household) = &mut self.truth.household {
            // The occupant lets the robot by, then everything moves on by one step together.
            let robot = self.truth.world.robot_pose().position();
            let clearance_m =
                self.truth.world.spec().radius_m + household.occupant().map_or(0.0, Occupant::radius_m) + 0.15;
            household.give_way(self.now_secs, f64::from(dt), robot, clearance_m);
            let next_secs = self.now_secs + f64::from(dt);
            household.advance_to(next_secs, &mut self.truth.world);
            if let Some(position) = household.occupant_position(next_secs) {
                self.truth.world.move_occupant(position);
            }
        }
        self.truth.world.step(command);
        self.robot.odometry.update(self.truth.world.robot_twist(), dt);
        self.now_secs += f64::from(dt);
        if self.recording.recorder.is_some() && self.now_secs + 1e-9 >= self.recording.next_pose_log_secs {
            self.recording.track.push(
                self.now_secs,
                self.truth.world.robot_pose(),
                self.robot.odometry.pose(),
                self.estimate(),
            );
            self.recording.next_pose_log_secs = self.now_secs + self.scenario.file.log.pose_every_secs;
        }
    }
}
