//! Issue 15: the robot runs from its own estimate of where it is.
//!
//! The leak test: a robot told the wrong start pose, with exact odometry and no filter, must end
//! its patrol where it *believes* the dock is — off the true dock by the error it was given. If
//! the true pose reached navigation anywhere, it would end on the true dock instead.

use std::sync::atomic::AtomicBool;

use habitbot::eval::PatrolSummary;
use habitbot::localisation::LocaliserKind;
use habitbot::scenario::PoseSpec;
use habitbot::sim::OdometryConfig;
use habitbot::{PatrolOptions, Scenario, run_patrol};

use crate::support::repo;

fn run(scenario: &Scenario, days: f64) -> PatrolSummary {
    let options = PatrolOptions { days, recording: None, progress: false, observations: None, ..Default::default() };
    run_patrol(scenario, &options, &AtomicBool::new(false)).unwrap()
}

/// tiny_rooms with exact odometry and dead reckoning, told it starts `told_dx_m` east of where
/// it does (west if negative).
fn dead_reckoning(told_dx_m: f32) -> Scenario {
    let mut scenario = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    scenario.file.robot.odometry = OdometryConfig::exact();
    scenario.file.localisation.kind = LocaliserKind::Odometry;
    let start = scenario.file.robot.start;
    scenario.file.localisation.initial_pose = Some(PoseSpec { x: start.x + told_dx_m, ..start });
    scenario
}

#[test]
fn a_robot_told_the_wrong_start_ends_where_it_believes_the_dock_is() {
    let dock = dead_reckoning(0.0).file.dock;
    // Told the truth: it ends on the dock (within the goal tolerance, 0.08 m).
    let right = run(&dead_reckoning(0.0), 0.01);
    assert!(right.visits_reached >= 1);
    assert!((right.end_pose[0] - dock.x).hypot(right.end_pose[1] - dock.y) < 0.08, "{:?}", right.end_pose);
    // Exact odometry still integrates the body's twist, not its pose: a few millimetres.
    assert!(right.localisation.ate_rmse_m < 5e-3, "{:?}", right.localisation);
    // Told it starts 0.25 m west of the truth: it believes itself 0.25 m west all along, so it
    // parks 0.25 m east of the dock (the goal tolerance, 0.08 m, and a graze of a wall on the way
    // allow a few centimetres more).
    let wrong = run(&dead_reckoning(-0.25), 0.01);
    assert!(wrong.visits_reached >= 1);
    let off = |x: f32, y: f32| (wrong.end_pose[0] - x).hypot(wrong.end_pose[1] - y);
    assert!(off(dock.x + 0.25, dock.y) < 0.1, "ended at {:?}, dock at {dock:?}", wrong.end_pose);
    assert!(off(dock.x, dock.y) > 0.15, "ended on the true dock: the true pose leaked");
    assert!((wrong.localisation.ate_rmse_m - 0.25).abs() < 0.01, "{:?}", wrong.localisation);
}

#[test]
fn the_filter_corrects_a_wrong_start_that_dead_reckoning_keeps() {
    // A 0.15 m error, now with the particle filter (σ 0.1 m around the wrong pose) and
    // noisy odometry: within the first metres it finds the truth, so the robot parks on the dock.
    let mut scenario = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let start = scenario.file.robot.start;
    scenario.file.localisation.initial_pose = Some(PoseSpec { x: start.x + 0.15, ..start });
    let dock = scenario.file.dock;
    let summary = run(&scenario, 0.01);
    // Parked within the goal tolerance (0.08 m) of where it believes the dock is, and its belief
    // a couple of centimetres off: well inside the 0.15 m that dead reckoning would keep.
    assert!((summary.end_pose[0] - dock.x).hypot(summary.end_pose[1] - dock.y) < 0.1, "{:?}", summary.end_pose);
    assert!(summary.localisation.updates > 10, "{:?}", summary.localisation);
    assert!(summary.localisation.p95_error_m < 0.1, "{:?}", summary.localisation);
}

#[test]
fn a_day_in_the_small_house_runs_from_the_estimate_within_3_cm() {
    let scenario = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    let summary = run(&scenario, 0.25);
    let l = &summary.localisation;
    assert_eq!(summary.visits_reached, summary.visits_planned, "{:?}", summary.unreachable);
    assert_eq!(summary.wall_contacts, 0);
    assert!(l.ate_rmse_m <= 0.03 && l.heading_rmse_deg <= 1.0 && l.lost_secs == 0.0, "{l:?}");
    // KLD-sampling shrinks a converged filter from 2,000 towards its minimum (the floor of a
    // confident filter).
    let least = scenario.file.localisation.confident_particles as f64;
    assert!(l.mean_particles >= least && l.mean_particles < 1500.0, "{l:?}");
    assert!(summary.perception.agreeing == summary.perception.observations, "{:?}", summary.perception);
}

#[test]
fn trials_recover_a_kidnapped_robot_and_one_started_with_no_pose() {
    use habitbot::run::{TrialOptions, run_localisation_trials};
    let interrupt = AtomicBool::new(false);
    // tiny_rooms' left room, from no pose at all: its walls leave one place that fits.
    let tiny = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let global = TrialOptions { trials: 3, seed: Some(1), global: true };
    let found = run_localisation_trials(&tiny, &global, &interrupt).unwrap();
    assert_eq!(found.recovered, 3, "{found:?}");
    // The small house, kidnapped: the robot is put at a random free pose without telling the
    // filter, and within a minute the filter must find it again.
    let house = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    let kidnap = TrialOptions { trials: 4, seed: Some(1), global: false };
    let summary = run_localisation_trials(&house, &kidnap, &interrupt).unwrap();
    assert_eq!(summary.trials, 4);
    assert!(summary.recovered >= 3, "{summary:?}");
    assert!(summary.recovered_within_30s <= summary.recovered);
    for run in &summary.runs {
        // A recovered trial ends on an estimate within the bounds it recovered to.
        if let Some(secs) = run.recovery_secs {
            assert!((0.0..=60.0).contains(&secs), "{run:?}");
            assert!(run.final_error_m <= 0.45, "{run:?}");
        }
    }
}

#[test]
fn the_kidnap_that_once_broke_the_physics_runs_to_its_end() {
    // Seed 3035's trial teleports the robot while rapier2d 0.36.1 had it asleep; the island
    // bookkeeping then failed an assertion (`extract_sleeping_sub_island`) and the command
    // panicked. The robot's body no longer sleeps: the trial ends, with a result.
    use habitbot::run::{TrialOptions, run_localisation_trials};
    let interrupt = AtomicBool::new(false);
    let house = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    let options = TrialOptions { trials: 1, seed: Some(3035), global: false };
    let summary = run_localisation_trials(&house, &options, &interrupt).unwrap();
    assert_eq!((summary.trials, summary.runs.len()), (1, 1), "{summary:?}");
    assert_eq!(summary.runs[0].seed, 3035);
}

#[test]
fn a_robot_whose_estimate_is_put_inside_a_wall_recovers_and_makes_its_visits() {
    // Told it starts on a wall cell 0.5 m or more from its true start (as a user's wrong
    // initial pose would put it; nearer, the particles about it, σ 0.1 m, reach the truth and
    // the first scan pulls the estimate out): the first plan starts in an obstacle. Without a recovery the robot never
    // moves, its filter never updates, and every visit fails; recovering as Nav2 does, with a
    // search about the estimate first, it finds itself and makes every visit.
    let mut scenario = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let start = scenario.file.robot.start;
    let grid = &scenario.map.grid;
    let wall = (0..grid.len())
        .map(|i| grid.cell_of_index(i))
        .filter(|&cell| grid.is_occupied(cell))
        .map(|cell| grid.center_of(cell))
        .map(|p| ((p.x - start.x).hypot(p.y - start.y), p))
        .filter(|(d, _)| *d >= 0.5)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
        .1;
    scenario.file.localisation.initial_pose = Some(PoseSpec { x: wall.x, y: wall.y, ..start });
    let summary = run(&scenario, 1.0 / 24.0);
    assert_eq!(summary.visits_reached, summary.visits_planned, "{:?}", summary.unreachable);
    assert!(summary.recoveries >= 1, "the first plan cannot have started in a wall without one");
    // No more contacts than the same hour told the truth has (tiny_rooms' robot grazes a wall
    // on its way to the switch whatever it is told: 6 times in this hour told the truth): the
    // search happens on the spot.
    let mut told_truth = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    told_truth.file.localisation.initial_pose = None;
    assert!(summary.wall_contacts <= run(&told_truth, 1.0 / 24.0).wall_contacts, "{summary:?}");
    // Found: the estimate ends within the goal tolerance of the truth.
    let dock = scenario.file.dock;
    assert!((summary.end_pose[0] - dock.x).hypot(summary.end_pose[1] - dock.y) < 0.1, "{:?}", summary.end_pose);
}
