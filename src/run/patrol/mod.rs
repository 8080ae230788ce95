//! `habitbot patrol`: the robot patrols the home on schedule and everything is recorded.
//!
//! Each patrol visits every object's viewing pose and returns to the dock. Physics, lidar and
//! control run only while the robot is out; while it is parked the clock jumps to the next
//! patrol. The loop per step: scan when due (5 Hz) → navigator → physics step → odometry → log.

mod recording;

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rapier2d::math::Vector;

use crate::Error;
use crate::geometry::Pose;
use crate::household::{Household, Occupant};
use crate::log::{Recorder, RecordingTarget};
use crate::nav::{NavFailure, NavStatus, Navigator, Waypoint};
use crate::perception::{ObservationLog, state_text};
use crate::scenario::Scenario;
use crate::seed::{Stream, rng_for};
use crate::sim::{BoxObstacle, Lidar, Odometry, Twist, WallCaster, World};

mod act;

pub use self::act::ActionSummary;
use self::act::Servant;
use super::household::build_household;
use super::observe::Eyes;
use super::summary::{ComfortSummary, MissedVisit, ObjectChanges, OccupantSummary, PatrolSummary};
use crate::habits::{LearnConfig, Method};
use crate::perception::Percept;

/// How to run a patrol.
#[derive(Debug, Clone, Default)]
pub struct PatrolOptions {
    /// Simulated days.
    pub days: f64,
    /// Where the recording goes; `None` records nothing.
    pub recording: Option<RecordingTarget>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Where to write the observation log (CSV); `None` keeps it in memory only.
    pub observations: Option<std::path::PathBuf>,
    /// Where to write the true states at each patrol's looks, in the observation log's format,
    /// for scoring what is learned; `None` writes none.
    pub truth: Option<std::path::PathBuf>,
    /// Learn the habit from the run's observations (and act on it); `None`: do not learn.
    pub learn: Option<LearnPlan>,
    /// A habit learned elsewhere that the robot acts on from the start.
    pub act_with: Option<crate::habits::Learned>,
}

/// When and how a run learns the occupant's habit, and whether the robot then acts on it.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnPlan {
    /// The method.
    pub method: Method,
    /// Its parameters.
    pub config: LearnConfig,
    /// Learn at the first patrol at or after this many days and act on the habit from then on;
    /// `None`: learn at the end of the run, and only observe.
    pub act_after_days: Option<f64>,
    /// While acting, learn again this often from every patrol so far — those where the occupant
    /// kept or undid the robot's changes among them; `None`: keep the first habit.
    pub relearn_every_days: Option<f64>,
    /// Where to write the habit learned first (the JSON of `habitbot learn --out`), if anywhere:
    /// the one learned from observing only, which the demo scores on the days after.
    pub save_to: Option<std::path::PathBuf>,
}

/// Runs the scenario's patrols for `options.days`. `interrupt` ends the run early (Ctrl-C);
/// the summary then says `interrupted` and the recording is closed properly.
pub fn run_patrol(
    scenario: &Scenario,
    options: &PatrolOptions,
    interrupt: &AtomicBool,
) -> Result<PatrolSummary, Error> {
    let wall_start = Instant::now();
    let recorder = options
        .recording
        .as_ref()
        .map(|target| Recorder::open(target, &scenario.file.name, scenario.file.seed))
        .transpose()?;
    let duration_secs = options.days * 86_400.0;
    let names = scenario.object_names();
    let log = options.observations.as_ref().map(|path| ObservationLog::create(path, &names)).transpose()?;
    let truth = options.truth.as_ref().map(|path| ObservationLog::create(path, &names)).transpose()?;
    let mut run = PatrolRun::new(scenario, recorder, duration_secs, log, truth)?;
    if let Some(model) = &options.act_with {
        run.servant = Some(Servant::new(model.clone()));
    }
    if let Some(home) = run.household.as_ref().map(Household::home)
        && home.covered_secs() < duration_secs
    {
        return Err(crate::ScenarioError::Field {
            file: scenario.source.clone(),
            field: "household.weather".into(),
            problem: format!(
                "covers {:.2} days from the start ({}), the run asks for {} days",
                home.covered_secs() / 86_400.0,
                home.local_time(0.0),
                options.days
            ),
        }
        .into());
    }
    let starts = scenario.file.patrol.start_times_secs(duration_secs);
    let progress = progress_bar(options.progress, duration_secs);
    let route = route(scenario);

    let mut patrols = 0;
    let mut learned = false;
    let mut learn_at_secs = options.learn.as_ref().and_then(|p| p.act_after_days).map(|d| d * 86_400.0);
    let mut habit = None;
    let mut visits_reached = 0;
    let mut missed = Vec::new();
    'patrols: for (k, &start) in starts.iter().enumerate() {
        if interrupt.load(Ordering::Relaxed) {
            break;
        }
        if run.now_secs < start {
            run.now_secs = start; // parked: skip idle time without stepping physics
        }
        patrols += 1;
        run.update_household()?;
        let patrol_start = run.now_secs;
        if let Some(plan) = &options.learn
            && let Some(at_secs) = learn_at_secs
            && patrol_start >= at_secs
        {
            habit = Some(run.learn(plan, !learned)?);
            learned = true;
            learn_at_secs = plan.relearn_every_days.map(|every| at_secs + every * 86_400.0);
        }
        run.eyes.start_patrol();
        progress.set_message(format!("patrol {}/{}", k + 1, starts.len()));
        run.event(false, &format!("patrol {k} started"))?;
        for (i, waypoint) in route.iter().enumerate() {
            // Before going back to the dock, the robot does what the habit asks.
            if !waypoint.dwell && !run.serve(patrol_start, interrupt)? {
                break 'patrols;
            }
            match run.go_to(waypoint, interrupt)? {
                Outcome::Arrived => {
                    if waypoint.dwell {
                        visits_reached += 1;
                        run.event(false, &format!("patrol {k}: reached {}", waypoint.name))?;
                        run.dwell(scenario.file.patrol.dwell_secs, interrupt)?;
                        let look_again_below = scenario.file.patrol.look_again_below;
                        if run.look(i, true)?.confidence() < look_again_below && !run.look_closer(i, interrupt)? {
                            break 'patrols;
                        }
                    } else {
                        run.event(false, &format!("patrol {k}: back at {}", waypoint.name))?;
                    }
                }
                Outcome::Failed(failure) => {
                    let reason = failure.to_string();
                    run.event(true, &format!("patrol {k}: {} {reason}", waypoint.name))?;
                    missed.push(MissedVisit {
                        patrol: k,
                        target: waypoint.name.clone(),
                        sim_time_secs: run.now_secs,
                        reason,
                    });
                }
                Outcome::Interrupted => break 'patrols,
            }
        }
        run.world.park();
        run.eyes.end_patrol(patrol_start, &scenario.file.objects, run.household.as_ref())?;
        run.believe_last_patrol();
        if let Some(recorder) = &run.recorder {
            recorder.cut()?;
        }
        progress.set_position(run.now_secs as u64);
    }
    progress.finish_and_clear();
    let interrupted = interrupt.load(Ordering::Relaxed);
    if interrupted {
        run.event(true, "interrupted")?;
    } else if run.now_secs < duration_secs {
        // The household lives on after the last patrol, to the end of the run.
        run.now_secs = duration_secs;
        run.update_household()?;
    }
    if let Some(plan) = &options.learn
        && !learned
        && !interrupted
    {
        habit = Some(run.learn(plan, true)?);
    }
    if let Some(recorder) = &run.recorder {
        recorder.flush()?;
    }

    let stats = run.world.stats();
    let nav = run.nav.stats();
    let truth = run.world.robot_pose().position();
    Ok(PatrolSummary {
        scenario: scenario.file.name.clone(),
        seed: scenario.file.seed,
        sim_seconds: if interrupted { run.now_secs } else { duration_secs.max(run.now_secs) },
        moving_sim_seconds: stats.physics_steps as f64 * f64::from(run.world.dt_secs()),
        wall_seconds: wall_start.elapsed().as_secs_f64(),
        patrols,
        visits_planned: patrols * scenario.file.objects.len(),
        visits_reached,
        unreachable: missed,
        wall_contacts: stats.wall_contacts,
        min_wall_clearance_m: stats.min_wall_clearance_m,
        distance_m: stats.distance_m,
        physics_steps: stats.physics_steps,
        lidar_rays: run.lidar.rays_cast(),
        plans: nav.plans,
        replans: nav.replans,
        recoveries: nav.recoveries,
        odometry_error_m: (run.odometry.pose().position() - truth).length(),
        object_changes: run.household.as_ref().map_or_else(Vec::new, |household| {
            household
                .objects()
                .change_counts()
                .into_iter()
                .map(|((actor, kind), count)| ObjectChanges { actor, kind, count })
                .collect()
        }),
        occupant_contacts: stats.occupant_contacts,
        min_occupant_gap_m: stats.min_occupant_gap_m.is_finite().then_some(stats.min_occupant_gap_m),
        occupant: run.household.as_ref().and_then(Household::occupant).map(OccupantSummary::of),
        perception: run.eyes.summary.clone(),
        habit,
        actions: run.servant.as_ref().map(|s| s.summary),
        comfort: run.household.as_ref().filter(|h| h.occupant().is_some()).map(|h| ComfortSummary::of(h.comfort())),
        interrupted,
    })
}

/// Every object's viewing pose in the scenario's order, then the dock.
fn route(scenario: &Scenario) -> Vec<Waypoint> {
    let mut route: Vec<Waypoint> = scenario
        .file
        .objects
        .iter()
        .map(|o| Waypoint { name: o.name.clone(), pose: o.view.pose(), dwell: true })
        .collect();
    route.push(Waypoint { name: "dock".into(), pose: scenario.file.dock.pose(), dwell: false });
    route
}

fn progress_bar(enabled: bool, duration_secs: f64) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(duration_secs as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {percent}% of simulated time ({elapsed})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

enum Outcome {
    Arrived,
    Failed(NavFailure),
    Interrupted,
}

/// The state of one run: world, sensors, navigator, clock and recording.
struct PatrolRun<'a> {
    scenario: &'a Scenario,
    world: World,
    /// Weather, climate, objects and occupant (ground truth), if the scenario has a household.
    household: Option<Household>,
    /// Object changes already on the recording, and of them the occupant's.
    logged_changes: (usize, usize),
    /// Camera, person detector and observation log.
    eyes: Eyes,
    caster: WallCaster,
    lidar: Lidar,
    odometry: Odometry,
    nav: Navigator,
    recorder: Option<Recorder>,
    now_secs: f64,
    next_scan_secs: f64,
    next_pose_log_secs: f64,
    next_scan_log_secs: f64,
    logged_plans: u64,
    /// Poses of the current leg not yet logged: times \[s\], true poses, odometry poses.
    track: (Vec<f64>, Vec<Pose>, Vec<Pose>),
    /// Scans of the current leg not yet logged: times \[s\], returns, returns per scan.
    scans: (Vec<f64>, Vec<[f32; 3]>, Vec<usize>),
    /// The habit the robot acts on, once learned.
    servant: Option<Servant>,
}

impl<'a> PatrolRun<'a> {
    fn new(
        scenario: &'a Scenario,
        recorder: Option<Recorder>,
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
        let door_bodies: BTreeMap<String, usize> =
            file.objects.iter().filter_map(|o| o.door.map(|door| (o.name.clone(), world.add_door(door)))).collect();
        let household = build_household(scenario, &mut world, door_bodies, duration_secs);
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
            world,
            household,
            logged_changes: (0, 0),
            eyes: Eyes::new(rng_for(file.seed, Stream::Camera), &file.objects, log, truth),
            caster: WallCaster::new(&scenario.map),
            lidar: Lidar::new(file.lidar, rng_for(file.seed, Stream::Lidar)),
            odometry: Odometry::new(file.robot.odometry, rng_for(file.seed, Stream::Odometry), start),
            nav: Navigator::new(&scenario.map, spec, file.nav),
            recorder,
            now_secs: 0.0,
            next_scan_secs: 0.0,
            next_pose_log_secs: 0.0,
            next_scan_log_secs: 0.0,
            logged_plans: 0,
            track: (Vec::new(), Vec::new(), Vec::new()),
            scans: (Vec::new(), Vec::new(), Vec::new()),
            servant: None,
        })
    }

    /// Brings the household up to now — the occupant's doings, the objects, the climate — puts
    /// the occupant's body where they are, and records what happened since the last call.
    fn update_household(&mut self) -> Result<(), Error> {
        let Some(household) = &mut self.household else { return Ok(()) };
        household.advance_to(self.now_secs, &mut self.world);
        household.update_climate(self.now_secs);
        self.world.place_occupant(household.occupant_position(self.now_secs));
        if let Some(recorder) = &self.recorder {
            recorder.set_time(self.now_secs);
            recorder.log_climate(&household.home().outdoor(self.now_secs), &household.home().indoor())?;
        }
        self.log_household()
    }

    /// Looks at object `index` from where the robot stands: the reading is recorded with its
    /// patch, kept for the observation log if `keep` (the patrol's looks; not the looks that
    /// confirm the robot's own changes), and returned.
    fn look(&mut self, index: usize, keep: bool) -> Result<Percept, Error> {
        let spec = &self.scenario.file.objects[index];
        let look = self.eyes.look(spec, self.world.robot_pose(), self.household.as_ref(), self.now_secs);
        if keep {
            self.eyes.keep(index, &look);
        }
        if let Some(recorder) = &self.recorder {
            recorder.set_time(self.now_secs);
            recorder.log_look(&spec.name, &look.patch, &look.percept, &look.truth)?;
        }
        if !look.agrees {
            let text = format!(
                "perception: {} read as {} ({:.2}), truly {:?}",
                spec.name,
                state_text(&look.percept),
                look.percept.confidence(),
                look.truth
            );
            self.event(true, &text)?;
        }
        Ok(look.percept)
    }

    /// Looks at object `index` again from a pose 40 % closer along the line from the object to
    /// its viewing pose. Returns false if the run was interrupted on the way.
    fn look_closer(&mut self, index: usize, interrupt: &AtomicBool) -> Result<bool, Error> {
        let spec = &self.scenario.file.objects[index];
        let (object, view) = (spec.pose.pose().position(), spec.view.pose());
        let closer = object + (view.position() - object) * 0.6;
        let waypoint = Waypoint {
            name: format!("{} (closer)", spec.name),
            pose: Pose::new(closer.x, closer.y, view.yaw_rad),
            dwell: true,
        };
        self.eyes.looked_again();
        match self.go_to(&waypoint, interrupt)? {
            Outcome::Arrived => {
                self.dwell(self.scenario.file.patrol.dwell_secs, interrupt)?;
                self.look(index, true)?;
            }
            Outcome::Failed(failure) => self.event(true, &format!("{}: {failure}", waypoint.name))?,
            Outcome::Interrupted => return Ok(false),
        }
        Ok(true)
    }

    /// Drives to a waypoint until the navigator arrives or gives up; the leg's poses and trail
    /// are logged when it ends.
    fn go_to(&mut self, waypoint: &Waypoint, interrupt: &AtomicBool) -> Result<Outcome, Error> {
        let outcome = self.drive_to(waypoint, interrupt)?;
        self.log_track(true)?;
        Ok(outcome)
    }

    fn drive_to(&mut self, waypoint: &Waypoint, interrupt: &AtomicBool) -> Result<Outcome, Error> {
        let map = &self.scenario.map;
        let pose = self.world.robot_pose();
        if let Err(failure) = self.nav.start(map, waypoint.pose, pose, self.now_secs) {
            return Ok(Outcome::Failed(failure));
        }
        loop {
            if interrupt.load(Ordering::Relaxed) {
                return Ok(Outcome::Interrupted);
            }
            self.sense()?;
            let status = self.nav.update(map, self.world.robot_pose(), self.world.robot_twist(), self.now_secs);
            self.log_path_if_new()?;
            match status {
                NavStatus::Driving(command) => self.step(command)?,
                NavStatus::Arrived => return Ok(Outcome::Arrived),
                NavStatus::Failed(failure) => return Ok(Outcome::Failed(failure)),
            }
        }
    }

    /// Stands still for `secs`, still sensing (the time to look at an object).
    fn dwell(&mut self, secs: f64, interrupt: &AtomicBool) -> Result<(), Error> {
        let until = self.now_secs + secs;
        while self.now_secs < until && !interrupt.load(Ordering::Relaxed) {
            self.sense()?;
            self.step(Twist::default())?;
        }
        self.log_track(false)
    }

    /// Scans when a scan is due and feeds it to the navigator.
    fn sense(&mut self) -> Result<(), Error> {
        if self.now_secs + 1e-9 < self.next_scan_secs {
            return Ok(());
        }
        let map = &self.scenario.map;
        let scan = self.lidar.scan(&self.caster, &self.world, self.world.robot_pose(), self.now_secs);
        self.nav.observe(map, &scan, self.lidar.spec());
        self.eyes.on_scan(map, &scan, self.lidar.spec(), &self.caster, self.world.occupant_position());
        self.next_scan_secs = self.now_secs + 1.0 / f64::from(self.lidar.spec().rate_hz);
        if self.recorder.is_some() && self.now_secs + 1e-9 >= self.next_scan_log_secs {
            let before = self.scans.1.len();
            self.scans.1.extend(Recorder::scan_points(&scan));
            self.scans.2.push(self.scans.1.len() - before);
            self.scans.0.push(self.now_secs);
            self.next_scan_log_secs = self.now_secs + self.scenario.file.log.lidar_every_secs;
        }
        Ok(())
    }

    fn step(&mut self, command: Twist) -> Result<(), Error> {
        let dt = self.world.dt_secs();
        if let Some(household) = &mut self.household {
            // The occupant lets the robot by, then everything moves on by one step together.
            let robot = self.world.robot_pose().position();
            let clearance_m = self.world.spec().radius_m + household_radius(household) + 0.15;
            household.give_way(self.now_secs, f64::from(dt), robot, clearance_m);
            let next_secs = self.now_secs + f64::from(dt);
            household.advance_to(next_secs, &mut self.world);
            if let Some(position) = household.occupant_position(next_secs) {
                self.world.move_occupant(position);
            }
        }
        self.world.step(command);
        self.odometry.update(self.world.robot_twist(), dt, self.world.spec());
        self.now_secs += f64::from(dt);
        if self.recorder.is_some() && self.now_secs + 1e-9 >= self.next_pose_log_secs {
            self.track.0.push(self.now_secs);
            self.track.1.push(self.world.robot_pose());
            self.track.2.push(self.odometry.pose());
            self.next_pose_log_secs = self.now_secs + self.scenario.file.log.pose_every_secs;
        }
        Ok(())
    }
}

/// The occupant's radius (0 with nobody home).
fn household_radius(household: &Household) -> f32 {
    household.occupant().map_or(0.0, Occupant::radius_m)
}
