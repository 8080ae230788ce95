//! The demo: two weeks of the small house. In week 1 the robot only observes; at the start of
//! week 2 it learns the habit and from then on acts on it by itself. It is run twice, in
//! parallel — the IRL robot (recorded) and the memorising baseline robot — and the household once
//! more with no robot at all; week 2 is scored for each from the run's truth log: r_A and r_D of
//! what the robot did (and of the habit it learned in week 1), the occupant's comfort, the
//! changes they undid and those they still made themselves.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::household::build_household;
use super::patrol::{LearnPlan, PatrolOptions, run_patrol};
use crate::Error;
use crate::act::ActionSummary;
use crate::eval::{
    ComfortSummary, HabitSummary, OccupantSummary, PatrolSummary, plot_comfort, score_habit, score_robot_decisions,
};
use crate::habits::{LearnConfig, LearnReport, Method};
use crate::household::Habit;
use crate::log::RecordingTarget;
use crate::obslog::{ObservationRecord, read_observations};
use crate::scenario::Scenario;
use crate::sim::World;

/// Days the robot only observes; as many again it acts.
pub const OBSERVE_DAYS: usize = 7;

/// How often the acting robots learn again in week 2, from all they have seen.
pub const RELEARN_EVERY_DAYS: f64 = 1.0;

/// One robot's week of acting.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoArm {
    /// How its habit was learned.
    pub method: Method,
    /// The habit it acted on last.
    pub learned: Option<HabitSummary>,
    /// r_A of what the robot did in week 2: over its patrols, the share where it changed nothing
    /// exactly when the occupant's habit found the true home agreeable.
    pub r_a: f64,
    /// r_D of what it did: over the occupant's decision points in week 2 (at home, something
    /// they would change), the share where its changes were not theirs.
    pub r_d: f64,
    /// Those decision points.
    pub decision_points: usize,
    /// r_A of the habit learned in week 1, judging week 2's states (which the robot's acting
    /// shaped) as `habitbot score` does.
    pub habit_r_a: f64,
    /// Its r_D there.
    pub habit_r_d: f64,
    /// Its decision points.
    pub habit_decision_points: usize,
    /// The occupant's comfort in week 2.
    pub comfort: Option<f64>,
    /// Their comfort on each day of the two weeks.
    pub comfort_by_day: Vec<Option<f64>>,
    /// What the robot did by itself.
    pub actions: Option<ActionSummary>,
    /// Of its changes, those the occupant had undone by the next patrol (ground truth).
    pub robot_changes_undone: usize,
    /// The changes the occupant still made themselves in week 2.
    pub occupant_changes: Option<usize>,
    /// Wall and occupant contacts over the two weeks.
    pub wall_contacts: u64,
    /// Robot–occupant contacts.
    pub occupant_contacts: u64,
    /// Smallest gap between the robot's and the occupant's bodies \[m\].
    pub min_occupant_gap_m: Option<f32>,
    /// Wall-clock time of its run \[s\].
    pub wall_seconds: f64,
}

/// The demo's results (`out/demo/report.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoReport {
    /// The scenario and seed.
    pub scenario: String,
    /// Its seed.
    pub seed: u64,
    /// The occupant's comfort in week 2 with no robot.
    pub comfort_without_robot: Option<f64>,
    /// With no robot, on each day.
    pub comfort_without_robot_by_day: Vec<Option<f64>>,
    /// The changes the occupant made in week 2 with no robot.
    pub occupant_changes_without_robot: Option<usize>,
    /// The memorising baseline robot (exact match).
    pub baseline: DemoArm,
    /// The IRL robot.
    pub irl: DemoArm,
}

/// Runs the demo, writing `recording` (holding `content`) and the logs and report
/// into `out`.
pub fn run_demo(
    scenario: &Scenario,
    recording: &Path,
    content: crate::log::RecordingContent,
    out: &Path,
    interrupt: &AtomicBool,
) -> Result<DemoReport, Error> {
    let Some(habit) = scenario.habit.as_ref() else {
        return Err(Error::NoHousehold { path: scenario.source.clone() });
    };
    let days = 2 * OBSERVE_DAYS;
    // The IRL robot is recorded (with a progress bar); the baseline runs beside it unrecorded.
    let arm = |method: Method, recording: Option<RecordingTarget>| {
        let name = if method == Method::Irl { "irl" } else { "baseline" };
        let options = PatrolOptions {
            days: days as f64,
            progress: recording.is_some(),
            recording,
            content,
            observations: Some(out.join(format!("{name}_observations.csv"))),
            truth: Some(out.join(format!("{name}_truth.csv"))),
            occupant_log: None,
            learn: Some(LearnPlan {
                method,
                config: LearnConfig::default(),
                act_after_days: Some(OBSERVE_DAYS as f64),
                relearn_every_days: Some(RELEARN_EVERY_DAYS),
                save_to: Some(habit_file(out, name)),
            }),
            act_with: None,
        };
        (name, options)
    };
    let (irl_name, irl_options) = arm(Method::Irl, Some(RecordingTarget::File(recording.to_path_buf())));
    let (baseline_name, baseline_options) = arm(Method::BaselineExact, None);
    // A habit file is written only if the first learning succeeds: none may be left from before.
    for name in [irl_name, baseline_name] {
        let path = habit_file(out, name);
        match std::fs::remove_file(&path) {
            Err(error) if error.kind() != std::io::ErrorKind::NotFound => return Err(Error::Write { path, error }),
            _ => {}
        }
    }
    // The two robots are independent runs of the same scenario: one core each; the household
    // alone (a few seconds) follows the shorter, baseline run.
    let (irl, baseline, alone) = std::thread::scope(|scope| {
        let others = scope.spawn(|| {
            let baseline = run_patrol(scenario, &baseline_options, interrupt);
            (baseline, without_robot(scenario, days))
        });
        let irl = run_patrol(scenario, &irl_options, interrupt);
        let (baseline, alone) = others.join().unwrap_or_else(|_| {
            let stopped = || Error::DemoArm { arm: "baseline" };
            (Err(stopped()), Err(stopped()))
        });
        (irl, baseline, alone)
    });
    let (irl, baseline, (alone, occupant_alone)) = (irl?, baseline?, alone?);
    let report = DemoReport {
        scenario: scenario.file.name.clone(),
        seed: scenario.file.seed,
        comfort_without_robot: alone.share_of_days(OBSERVE_DAYS, days),
        comfort_without_robot_by_day: daily(&alone),
        occupant_changes_without_robot: occupant_alone.map(|o| o.changes_on_days(OBSERVE_DAYS, days)),
        baseline: score_arm(habit, out, baseline_name, Method::BaselineExact, &baseline)?,
        irl: score_arm(habit, out, irl_name, Method::Irl, &irl)?,
    };
    crate::write_json(&out.join("report.json"), &report)?;
    crate::write_text(&out.join("table.txt"), &report.table())?;
    let series = [
        ("no robot", report.comfort_without_robot_by_day.clone()),
        ("baseline robot", report.baseline.comfort_by_day.clone()),
        ("IRL robot", report.irl.comfort_by_day.clone()),
    ];
    plot_comfort(&series, OBSERVE_DAYS, &out.join("comfort.png"))?;
    Ok(report)
}

impl DemoReport {
    /// The results as a short table: what `habitbot demo` prints, and writes to `table.txt`
    /// beside the report (the README's demo table is that file; CI compares them).
    pub fn table(&self) -> String {
        let share = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1} %", 100.0 * v));
        let count = |v: Option<usize>| v.map_or("-".to_string(), |v| v.to_string());
        let mut lines = vec![
            format!(
                "week 2 of {} (seed {}), the robot acting on what it learned in week 1 (and learning on):",
                self.scenario, self.seed
            ),
            format!(
                "{:<16} {:>8} {:>8} {:>9} {:>31} {:>19}",
                "", "r_A", "r_D", "comfort", "robot's changes", "occupant's changes"
            ),
            format!(
                "{:<16} {:>8} {:>8} {:>9} {:>31} {:>19}",
                "no robot",
                "-",
                "-",
                share(self.comfort_without_robot),
                "-",
                count(self.occupant_changes_without_robot)
            ),
        ];
        for (name, arm) in [("baseline robot", &self.baseline), ("IRL robot", &self.irl)] {
            let actions = arm.actions.map_or("-".to_string(), |a| {
                format!("{} ({} confirmed, {} undone)", a.made, a.confirmed, arm.robot_changes_undone)
            });
            lines.push(format!(
                "{:<16} {:>8} {:>8} {:>9} {:>31} {:>19}",
                name,
                share(Some(arm.r_a)),
                share(Some(arm.r_d)),
                share(arm.comfort),
                actions,
                count(arm.occupant_changes)
            ));
        }
        for (name, arm) in [("baseline robot", &self.baseline), ("IRL robot", &self.irl)] {
            lines.push(format!(
                "{name}: {} wall and {} occupant contacts, closest to the occupant {}",
                arm.wall_contacts,
                arm.occupant_contacts,
                arm.min_occupant_gap_m.map_or("-".to_string(), |g| format!("{g:.2} m"))
            ));
        }
        lines.join("\n")
    }

    /// What the columns of [`DemoReport::table`] mean.
    pub const LEGEND: &str = "r_A: patrols where the robot did something exactly when the occupant would; r_D: their decisions it made otherwise (lower is better); comfort: their time at home in agreeable states; undone: its changes they reverted by the next patrol.";
}

/// Where an arm's first habit is saved.
fn habit_file(out: &Path, name: &str) -> PathBuf {
    out.join(format!("{name}_habit.json"))
}

/// Week 2 of one robot's run, scored from its own logs against the occupant's `habit`.
fn score_arm(habit: &Habit, out: &Path, name: &str, method: Method, run: &PatrolSummary) -> Result<DemoArm, Error> {
    let (names, observed) = read_observations(&out.join(format!("{name}_observations.csv")))?;
    let (_, truth) = read_observations(&out.join(format!("{name}_truth.csv")))?;
    // The first learning saved its habit, unless it failed (then the run's summary says why).
    let habit_file = habit_file(out, name);
    let learned = habit_file.exists().then(|| LearnReport::from_json_file(&habit_file)).transpose()?;
    let from_secs = (OBSERVE_DAYS * 86_400) as f64;
    let score =
        learned.map(|report| score_habit(&report.model, &names, &observed, &truth, habit, from_secs)).transpose()?;
    let acted = score_robot_decisions(&truth, habit, from_secs);
    Ok(DemoArm {
        method,
        learned: run.habit.clone(),
        r_a: acted.r_a,
        r_d: acted.r_d,
        decision_points: acted.decision_points,
        habit_r_a: score.as_ref().map_or(0.0, |s| s.r_a),
        habit_r_d: score.as_ref().map_or(0.0, |s| s.r_d),
        habit_decision_points: score.as_ref().map_or(0, |s| s.decision_points),
        comfort: run.comfort.as_ref().and_then(|c| c.share_of_days(OBSERVE_DAYS, 2 * OBSERVE_DAYS)),
        comfort_by_day: run.comfort.as_ref().map_or_else(Vec::new, daily),
        actions: run.actions,
        robot_changes_undone: undone(&truth),
        occupant_changes: run.occupant.as_ref().map(|o| o.changes_on_days(OBSERVE_DAYS, 2 * OBSERVE_DAYS)),
        wall_contacts: run.wall_contacts,
        occupant_contacts: run.occupant_contacts,
        min_occupant_gap_m: run.min_occupant_gap_m,
        wall_seconds: run.wall_seconds,
    })
}

/// The robot's changes that the true state no longer shows at the next patrol: the occupant
/// undid them.
fn undone(truth: &[ObservationRecord]) -> usize {
    truth
        .windows(2)
        .flat_map(|pair| pair[0].robot_changes.iter().map(move |change| (change, &pair[1])))
        .filter(|((object, state), next)| {
            let now = next.objects.iter().find(|(name, _)| name == object).and_then(|(_, p)| p.as_ref());
            now.is_some_and(|p| p.text() != *state)
        })
        .count()
}

/// Comfort on each day of the demo (a sample at its very end opens no new day).
fn daily(comfort: &ComfortSummary) -> Vec<Option<f64>> {
    (0..comfort.by_day.len().min(2 * OBSERVE_DAYS)).map(|d| comfort.share_of_days(d, d + 1)).collect()
}

/// The household over `days` with the robot never leaving its dock: the occupant's comfort on
/// their own, and what they did.
fn without_robot(scenario: &Scenario, days: usize) -> Result<(ComfortSummary, Option<OccupantSummary>), Error> {
    let file = &scenario.file;
    let mut world = World::new(&scenario.map, file.robot.model.spec(), file.robot.start.pose(), file.dt_secs);
    let secs = (days * 86_400) as f64;
    let mut household = build_household(scenario, &mut world, Default::default(), secs)
        .ok_or_else(|| Error::NoHousehold { path: scenario.source.clone() })?;
    household.advance_to(secs, &mut world);
    Ok((ComfortSummary::of(household.comfort()), household.occupant().map(OccupantSummary::of)))
}
