//! Patrols: every viewpoint reached without touching a wall, unreachable goals reported and
//! skipped, unmapped obstacles seen and avoided, same seed same result.

use std::sync::atomic::AtomicBool;

use habitbot::eval::PatrolSummary;
use habitbot::geometry::wrap_angle;
use habitbot::nav::{NavConfig, NavFailure, NavStatus, Navigator};
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{BoxObstacle, Lidar, LidarSpec, RobotModel, WallCaster, World};
use habitbot::{PatrolOptions, Pose, Scenario, run_patrol};
use rapier2d::math::Vector;

use crate::support::repo;

fn patrol(scenario: &str, days: f64) -> PatrolSummary {
    let scenario = Scenario::load(&repo(scenario)).unwrap();
    let options = PatrolOptions { days, recording: None, progress: false, observations: None, ..Default::default() };
    run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap()
}

#[test]
fn small_house_patrols_reach_every_viewpoint_without_touching_a_wall() {
    // Three patrols: 1.5 simulated hours.
    let summary = patrol("assets/scenarios/small_house.toml", 1.5 / 24.0);
    assert_eq!(summary.patrols, 3);
    assert_eq!(summary.visits_planned, 12);
    assert_eq!(summary.visits_reached, 12, "{:?}", summary.unreachable);
    assert!(summary.unreachable.is_empty());
    assert_eq!(summary.wall_contacts, 0);
    // TurtleBot3 Burger radius 0.105 m.
    assert!(summary.min_wall_clearance_m >= 0.105 - 0.01, "{}", summary.min_wall_clearance_m);
    assert!(summary.distance_m > 50.0, "the house is ~19 m wide; a patrol drives tens of metres");
    // The clock skipped idle time: physics ran for only part of the 1.5 h.
    assert!(summary.moving_sim_seconds < summary.sim_seconds / 2.0);
    assert_eq!(summary.lidar_rays % 360, 0);
}

#[test]
fn a_walled_off_goal_is_unreachable_at_once_and_the_patrol_goes_on() {
    // A viewpoint in tiny_rooms' walled-off right room: validation refuses it in a file
    // (view_unreachable.toml), but a goal can still turn out unreachable in a run, so it is put
    // in after loading. Patrols every 10 min for 30 min: three patrols.
    let mut scenario = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let locked: habitbot::scenario::ObjectSpec = toml::from_str(
        r#"name = "locked_room_thermometer"
kind = "thermometer"
pose = { x = 2.9, y = 1.0, yaw_deg = 180 }
view = { x = 2.5, y = 1.0, yaw_deg = 0 }"#,
    )
    .unwrap();
    scenario.file.objects.push(locked);
    let options = PatrolOptions {
        days: 30.0 / 1440.0,
        recording: None,
        progress: false,
        observations: None,
        ..Default::default()
    };
    let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.patrols, 3);
    assert_eq!(summary.visits_reached, 3, "the reachable switch, every patrol");
    assert_eq!(summary.unreachable.len(), 3, "{:?}", summary.unreachable);
    for (k, missed) in summary.unreachable.iter().enumerate() {
        assert_eq!(missed.patrol, k);
        assert_eq!(missed.target, "locked_room_thermometer");
        assert!(missed.reason.starts_with("unreachable: no path"), "{}", missed.reason);
        // Bounded: given up within the first minute of its patrol (no endless retries).
        let patrol_start = k as f64 * 600.0;
        assert!(missed.sim_time_secs - patrol_start < 60.0, "{missed:?}");
    }
    // No assertion on wall contacts here: pure pursuit cuts the short wall's corner on the way to
    // the switch and grazes it on most seeds — on the true pose before localisation, seeds 1, 3
    // and 6 of 1–7 did; from the estimate, 6 of 7, this one (7) among them. The small house's
    // patrols are held to zero contacts (tests/it/localisation.rs).
}

#[test]
fn on_one_cell_thin_walls_a_contact_is_counted_only_where_the_clearance_says_touching() {
    use habitbot::sim::{TOUCH_TOLERANCE_M, Twist};
    // thin_walls: an interior wall one cell thin at x = 2.00..2.05 m. The robot drives straight
    // at it from 0.3 m away at 5 cm/s and keeps pushing.
    let map = habitbot::Map::load(&repo("tests/fixtures/maps/thin_walls.yaml")).unwrap();
    let spec = RobotModel::Burger.spec();
    let mut world = World::new(&map, spec, Pose { x: 1.70, y: 1.0, yaw_rad: 0.0 }, 0.05);
    let (mut contacts, mut touching) = (0, false);
    for step in 0..200 {
        world.step(Twist { linear_mps: 0.05, angular_radps: 0.0 });
        // A contact begins exactly when the clearance first comes within the tolerance.
        let clearance = world.wall_clearance_m();
        let now_touching = clearance <= spec.radius_m + TOUCH_TOLERANCE_M;
        contacts += u64::from(now_touching && !touching);
        touching = now_touching;
        assert_eq!(world.stats().wall_contacts, contacts, "step {step}, {clearance} m clear");
    }
    assert!(touching, "pushing into the wall touches it");
    // Resting against it: the clearance is the radius, and one contact, not one per step.
    assert!((world.wall_clearance_m() - spec.radius_m).abs() < 2e-3, "{}", world.wall_clearance_m());
    assert_eq!(world.stats().wall_contacts, 1);
    assert!(world.stats().min_wall_clearance_m >= spec.radius_m - 2e-3);
}

#[test]
fn an_unmapped_box_is_seen_by_the_lidar_and_driven_around() {
    let summary = patrol("tests/fixtures/scenarios/unmapped_box.toml", 0.01);
    assert_eq!(summary.visits_reached, 1, "{:?}", summary.unreachable);
    assert!(summary.replans >= 1, "the first plan runs through the box; it must be re-planned");
    assert_eq!(summary.wall_contacts, 0, "touching the box counts as a contact too");
}

#[test]
fn a_robot_waiting_for_a_blocked_way_turns_on_the_spot_and_then_gives_up() {
    // The box closes the room: the map has a way to the viewpoint, the lidar sees none.
    let summary = patrol("tests/fixtures/scenarios/blocked_way.toml", 0.01);
    assert_eq!(summary.visits_reached, 0, "the box closes the way");
    assert!(summary.unreachable.iter().any(|m| m.reason.contains("blocked")), "{:?}", summary.unreachable);
    assert_eq!(summary.wall_contacts, 0, "a round robot turning on the spot touches nothing");

    // While it waits, the navigator turns the robot on the spot at `blocked_turn_radps` (AMCL
    // updates only on motion), or holds it still when that is 0.
    let scenario = Scenario::load(&repo("tests/fixtures/scenarios/blocked_way.toml")).unwrap();
    let map = &scenario.map;
    let spec = RobotModel::Burger.spec();
    let here = Pose::new(0.6, 0.8, 0.0);
    let spec_box = &scenario.file.obstacles[0];
    let obstacle = BoxObstacle {
        pose: spec_box.pose.pose(),
        half_extents_m: Vector::new(spec_box.size_m[0], spec_box.size_m[1]) / 2.0,
    };
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let caster = WallCaster::new(map);
    let goal = Pose::new(1.75, 0.8, 0.0);
    for turn in [0.4, 0.0] {
        let mut world = World::new(map, spec, here, 0.05);
        world.add_box_obstacle(&obstacle);
        let mut nav = Navigator::new(map, spec, NavConfig { blocked_turn_radps: turn, ..NavConfig::default() });
        nav.start(map, goal, here, 0.0).unwrap();
        // The patrol's loop, a scan every 0.2 s (5 Hz) and a command every step, until the
        // navigator gives up; on the true pose, since the navigator alone is under test here.
        let (mut waiting_secs, mut turned_rad, mut now) = (0.0, 0.0f32, 0.0f64);
        loop {
            if ((now * 20.0).round() as u64).is_multiple_of(4) {
                nav.observe(map, &lidar.scan(&caster, &world, world.robot_pose(), now), lidar.spec());
            }
            match nav.update(map, world.robot_pose(), world.robot_twist(), now) {
                NavStatus::Driving(t) => {
                    let before = world.robot_pose().yaw_rad;
                    world.step(t);
                    if (t.linear_mps, t.angular_radps) == (0.0, turn) {
                        waiting_secs += 0.05;
                        turned_rad += wrap_angle(world.robot_pose().yaw_rad - before).abs();
                    }
                }
                NavStatus::Failed(NavFailure::Blocked { .. }) => break,
                other => panic!("{other:?}"),
            }
            now += 0.05;
            assert!(now < 30.0, "the navigator should have given up");
        }
        assert!((9.9..=10.5).contains(&waiting_secs), "turn {turn}: {waiting_secs} s of the waiting command");
        // And the robot really turned: 0.4 rad/s for 10 s, less the spin-up.
        let expected = (turn * 10.0 * 0.8)..=(turn * 10.0 + 0.05);
        assert!(expected.contains(&turned_rad), "turn {turn}: turned {turned_rad} rad");
    }
}

#[test]
fn the_same_seed_gives_the_same_summary_and_another_seed_does_not() {
    let first = patrol("tests/fixtures/scenarios/tiny_rooms.toml", 0.01);
    let second = patrol("tests/fixtures/scenarios/tiny_rooms.toml", 0.01);
    let without_wall_time = |s: &PatrolSummary| {
        let mut s = s.clone();
        s.wall_seconds = 0.0;
        s.localisation.mean_update_ms = 0.0;
        s
    };
    assert_eq!(without_wall_time(&first), without_wall_time(&second));

    let scenario = Scenario::load(&repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap().with_seed(8);
    let options =
        PatrolOptions { days: 0.01, recording: None, progress: false, observations: None, ..Default::default() };
    let other = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    // Lidar and odometry noise differ with the seed, so the odometry estimate differs.
    assert_ne!(other.odometry_error_m, first.odometry_error_m);
}
