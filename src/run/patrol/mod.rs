//! `habitbot patrol`: the robot patrols the home on schedule and everything is recorded.
//!
//! Each patrol visits every object's viewing pose and returns to the dock. Physics, lidar and
//! control run only while the robot is out; while it is parked the clock jumps to the next
//! patrol. The loop per step: scan when due (5 Hz) → navigator → physics step → odometry → log.

mod body;
mod recording;
mod serve;
mod trial;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

pub use self::trial::{TrialOptions, TrialResult, TrialSummary, run_localisation_trials};

use self::body::{LookFor, PatrolRun};
use self::serve::Learning;
use crate::Error;
use crate::act::{Servant, Trip};
use crate::eval::{
    ComfortSummary, HabitSummary, MissedVisit, ObjectChanges, OccupantChange, OccupantSummary, PatrolSummary,
};
use crate::habits::{LearnConfig, Learned, Method};
use crate::household::Household;
use crate::log::RecordingTarget;
use crate::nav::Waypoint;
use crate::scenario::Scenario;

/// How to run a patrol.
#[derive(Debug, Clone, Default)]
pub struct PatrolOptions {
    /// Simulated days.
    pub days: f64,
    /// Where the recording goes; `None` records nothing.
    pub recording: Option<RecordingTarget>,
    /// What goes on the recording besides what always does: its layout, which scans, which
    /// patches.
    pub content: crate::log::RecordingContent,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Where to write the observation log (CSV); `None` keeps it in memory only.
    pub observations: Option<std::path::PathBuf>,
    /// Where to write the true states at each patrol's looks, in the observation log's format,
    /// for scoring what is learned; `None` writes none.
    pub truth: Option<std::path::PathBuf>,
    /// Where to write the occupant's own log of changes (CSV, `eval::occupant_log`), for
    /// analysis; `None` writes none.
    pub occupant_log: Option<std::path::PathBuf>,
    /// Learn the habit from the run's observations (and act on it); `None`: do not learn.
    pub learn: Option<LearnPlan>,
    /// A habit learned elsewhere that the robot acts on from the start.
    pub act_with: Option<Learned>,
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

impl PatrolOptions {
    /// Checks the numbers: days finite and not negative, learning and re-learning times too.
    pub fn validate(&self) -> Result<(), Error> {
        crate::check_days("days", self.days)?;
        if let Some(plan) = &self.learn {
            if let Some(days) = plan.act_after_days {
                crate::check_days("act-after-days", days)?;
            }
            if let Some(days) = plan.relearn_every_days {
                // 0 learns again at every patrol.
                crate::check_days("relearn-every-days", days)?;
            }
        }
        Ok(())
    }
}

/// When a run learns next.
struct LearnSchedule<'p> {
    plan: Option<&'p LearnPlan>,
    next_secs: Option<f64>,
    learned: bool,
}

impl<'p> LearnSchedule<'p> {
    fn new(plan: Option<&'p LearnPlan>) -> Self {
        let next_secs = plan.and_then(|p| p.act_after_days).map(|days| days * 86_400.0);
        Self { plan, next_secs, learned: false }
    }

    /// The plan and which learning it is, if one is due at a patrol starting at `start_secs`.
    fn due(&mut self, start_secs: f64) -> Option<(&'p LearnPlan, Learning)> {
        let plan = self.plan?;
        let at_secs = self.next_secs.filter(|at| start_secs >= *at)?;
        self.next_secs = plan.relearn_every_days.map(|every| at_secs + every * 86_400.0);
        Some((plan, self.next()))
    }

    /// The plan, if it has not learned yet (at the end of a run that only observed).
    fn at_end(&mut self) -> Option<(&'p LearnPlan, Learning)> {
        let plan = self.plan.filter(|_| !self.learned)?;
        Some((plan, self.next()))
    }

    fn next(&mut self) -> Learning {
        let learning = if self.learned { Learning::Again } else { Learning::First };
        self.learned = true;
        learning
    }
}

/// What the patrols of a run came to.
#[derive(Default)]
struct Tally {
    patrols: usize,
    visits_reached: usize,
    missed: Vec<MissedVisit>,
    habit: Option<HabitSummary>,
    interrupted: bool,
}

/// Runs the scenario's patrols for `options.days`. `interrupt` ends the run early (Ctrl-C);
/// the summary then says `interrupted` and the recording is closed properly.
pub fn run_patrol(
    scenario: &Scenario,
    options: &PatrolOptions,
    interrupt: &AtomicBool,
) -> Result<PatrolSummary, Error> {
    options.validate()?;
    let wall_start = Instant::now();
    let duration_secs = options.days * 86_400.0;
    let mut run = PatrolRun::open(scenario, options, duration_secs)?;
    if let Some(model) = &options.act_with {
        run.robot.servant = Some(Servant::new(model.clone()));
    }
    let tally = patrol_all(&mut run, options, duration_secs, interrupt);
    // What is buffered goes on the recording even if the run failed, as far as it still can.
    let logged = run.log_tracks().and_then(|()| run.recording.recorder.as_ref().map_or(Ok(()), |r| Ok(r.flush()?)));
    let tally = tally?;
    logged?;
    if let Some(path) = &options.occupant_log {
        super::experiment::write_csv(path, &occupant_changes(run.truth.household.as_ref()))?;
    }
    Ok(summarise(&run, &tally, duration_secs, wall_start))
}

/// The patrols of the run, each visiting every viewing pose and returning to the dock; the
/// household lives on to the end of the run.
fn patrol_all(
    run: &mut PatrolRun,
    options: &PatrolOptions,
    duration_secs: f64,
    interrupt: &AtomicBool,
) -> Result<Tally, Error> {
    let scenario = run.scenario;
    let starts = scenario.file.patrol.start_times_secs(duration_secs);
    let progress = progress_bar(options.progress, duration_secs);
    let route = route(scenario);
    let mut schedule = LearnSchedule::new(options.learn.as_ref());
    let mut tally = Tally::default();
    'patrols: for (k, &start) in starts.iter().enumerate() {
        if interrupt.load(Ordering::Relaxed) {
            break;
        }
        if run.now_secs < start {
            run.now_secs = start; // parked: skip idle time without stepping physics
        }
        tally.patrols += 1;
        run.update_household()?;
        let patrol_start = run.now_secs;
        if let Some((plan, learning)) = schedule.due(patrol_start) {
            tally.habit = Some(run.learn(plan, learning)?);
        }
        run.eyes.start_patrol();
        progress.set_message(format!("patrol {}/{}", k + 1, starts.len()));
        run.note(&format!("patrol {k} started"))?;
        for (i, waypoint) in route.iter().enumerate() {
            // Before going back to the dock, the robot does what the habit asks.
            if !waypoint.dwell && !run.serve(patrol_start, interrupt)? {
                break 'patrols;
            }
            match run.go_to(waypoint, interrupt)? {
                Trip::Arrived if waypoint.dwell => {
                    tally.visits_reached += 1;
                    run.note(&format!("patrol {k}: reached {}", waypoint.name))?;
                    run.dwell(scenario.file.patrol.dwell_secs, interrupt)?;
                    let look_again_below = scenario.file.patrol.look_again_below;
                    if run.look(i, LookFor::Patrol)?.confidence() < look_again_below
                        && !run.look_closer(i, interrupt)?
                    {
                        break 'patrols;
                    }
                }
                Trip::Arrived => run.note(&format!("patrol {k}: back at {}", waypoint.name))?,
                Trip::Failed(failure) => {
                    let reason = failure.to_string();
                    run.warn(&format!("patrol {k}: {} {reason}", waypoint.name))?;
                    let (patrol, target, sim_time_secs) = (k, waypoint.name.clone(), run.now_secs);
                    tally.missed.push(MissedVisit { patrol, target, sim_time_secs, reason });
                }
                Trip::Interrupted => break 'patrols,
            }
        }
        run.end_patrol(patrol_start)?;
        progress.set_position(run.now_secs as u64);
    }
    progress.finish_and_clear();
    tally.interrupted = interrupt.load(Ordering::Relaxed);
    if tally.interrupted {
        run.warn("interrupted")?;
    } else if run.now_secs < duration_secs {
        // The household lives on after the last patrol, to the end of the run.
        run.now_secs = duration_secs;
        run.update_household()?;
    }
    if !tally.interrupted
        && let Some((plan, learning)) = schedule.at_end()
    {
        tally.habit = Some(run.learn(plan, learning)?);
    }
    Ok(tally)
}

/// The occupant's changes over the run, as the occupant log writes them.
fn occupant_changes(household: Option<&Household>) -> Vec<OccupantChange> {
    let actions = household.and_then(Household::occupant).map_or(&[][..], |o| o.actions());
    actions
        .iter()
        .map(|a| OccupantChange {
            time_secs: a.time_secs,
            object: a.object.clone(),
            state: a.new.text(),
            regular: a.regular,
        })
        .collect()
}

/// The run's summary.
fn summarise(run: &PatrolRun, tally: &Tally, duration_secs: f64, wall_start: Instant) -> PatrolSummary {
    let scenario = run.scenario;
    let stats = run.truth.world.stats();
    let nav = run.robot.nav.stats();
    let truth = run.truth.world.robot_pose().position();
    let household = run.truth.household.as_ref();
    PatrolSummary {
        scenario: scenario.file.name.clone(),
        seed: scenario.file.seed,
        sim_seconds: if tally.interrupted { run.now_secs } else { duration_secs.max(run.now_secs) },
        moving_sim_seconds: stats.physics_steps as f64 * f64::from(run.truth.world.dt_secs()),
        wall_seconds: wall_start.elapsed().as_secs_f64(),
        patrols: tally.patrols,
        visits_planned: tally.patrols * scenario.file.objects.len(),
        visits_reached: tally.visits_reached,
        unreachable: tally.missed.clone(),
        wall_contacts: stats.wall_contacts,
        min_wall_clearance_m: stats.min_wall_clearance_m,
        distance_m: stats.distance_m,
        physics_steps: stats.physics_steps,
        lidar_rays: run.truth.lidar.rays_cast(),
        plans: nav.plans,
        replans: nav.replans,
        recoveries: nav.recoveries,
        odometry_error_m: (run.robot.odometry.pose().position() - truth).length(),
        localisation: run.truth.localisation_score.summary(&run.robot.localiser.stats()),
        end_pose: {
            let pose = run.truth.world.robot_pose();
            [pose.x, pose.y, pose.yaw_rad.to_degrees()]
        },
        object_changes: household.map_or_else(Vec::new, |household| {
            let counts = household.objects().change_counts().into_iter();
            counts.map(|((actor, kind), count)| ObjectChanges { actor, kind, count }).collect()
        }),
        occupant_contacts: stats.occupant_contacts,
        min_occupant_gap_m: stats.min_occupant_gap_m.is_finite().then_some(stats.min_occupant_gap_m),
        occupant: household.and_then(Household::occupant).map(OccupantSummary::of),
        perception: run.eyes.truth.summary().clone(),
        habit: tally.habit.clone(),
        actions: run.robot.servant.as_ref().map(Servant::summary),
        comfort: household.filter(|h| h.occupant().is_some()).map(|h| ComfortSummary::of(h.comfort())),
        interrupted: tally.interrupted,
    }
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
