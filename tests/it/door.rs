//! A door is a body in the world: closed it blocks the lidar, the robot and its navigation;
//! open it does not.

use std::sync::atomic::AtomicBool;

use habitbot::geometry::Pose;
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, Twist, WallCaster, World};
use habitbot::vocab::DoorState;
use habitbot::{PatrolOptions, Scenario, run_patrol};

use crate::support::repo;

fn scenario(name: &str) -> Scenario {
    Scenario::load(&repo(&format!("tests/fixtures/scenarios/{name}.toml"))).unwrap()
}

/// The world of the doorway scenario with its door, the robot at `pose`.
fn world_with_door(pose: Pose) -> (Scenario, World) {
    let scenario = scenario("door_closed");
    let mut world = World::new(&scenario.map, RobotModel::Burger.spec(), pose, 0.05);
    world.add_door(scenario.file.objects[0].door.unwrap());
    (scenario, world)
}

#[test]
fn the_lidar_sees_a_closed_door_and_through_an_open_one() {
    let pose = Pose::new(1.3, 1.25, 0.0);
    let (scenario, mut world) = world_with_door(pose);
    let caster = WallCaster::new(&scenario.map);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let mut ranges = Vec::new();
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    // Beam 0 points +x: the leaf's face is at x = 2.025 − 0.02 = 2.005 m, 0.705 m away.
    assert!((ranges[0].unwrap() - 0.705).abs() < 1e-4, "{:?}", ranges[0]);
    world.set_door(0, DoorState::Open);
    assert_eq!(world.door_state(0), DoorState::Open);
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    // Through the doorway to the east wall's face at x = 3.95 m: 2.65 m.
    assert!((ranges[0].unwrap() - 2.65).abs() < 1e-4, "{:?}", ranges[0]);
}

#[test]
fn a_robot_driven_at_a_closed_door_stops_at_it() {
    let (_, mut world) = world_with_door(Pose::new(1.3, 1.25, 0.0));
    for _ in 0..400 {
        world.step(Twist::new(0.2, 0.0));
    }
    let x = world.robot_pose().x;
    // The leaf's face is at 2.005 m and the Burger's radius 0.105 m: it cannot get past 1.9 m.
    assert!(x < 1.9 + 0.01, "x = {x}");
    assert!(x > 1.8, "it did drive up to the door: x = {x}");
    assert!(world.stats().wall_contacts >= 1, "pushing a door that does not yield is a contact");
}

#[test]
fn a_closed_door_blocks_the_patrol_and_an_open_one_does_not() {
    let options =
        PatrolOptions { days: 0.005, recording: None, progress: false, observations: None, ..Default::default() };
    let closed = run_patrol(&scenario("door_closed"), &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(closed.visits_reached, 1, "the door's own viewpoint, this side of it");
    assert_eq!(closed.unreachable.len(), 1, "{:?}", closed.unreachable);
    assert_eq!(closed.unreachable[0].target, "east_thermometer");
    assert!(closed.unreachable[0].reason.starts_with("blocked"), "{}", closed.unreachable[0].reason);
    assert_eq!(closed.wall_contacts, 0, "the navigator stops before the door");

    let open = run_patrol(&scenario("door_open"), &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(open.visits_reached, 2, "{:?}", open.unreachable);
    assert_eq!(open.wall_contacts, 0);
}

/// A learned habit that opens the door whatever the weather: from one remembered footprint
/// (someone opened the closed door), which the nearest-cue baseline replays.
fn opens_the_door() -> habitbot::habits::Learned {
    use habitbot::habits::{LearnConfig, Learner, Method};
    use habitbot::obslog::{ObservationRecord, Percept};
    use habitbot::vocab::OutdoorState;
    let record = |door: DoorState| ObservationRecord {
        time_secs: 0.0,
        local_time: None,
        weather: OutdoorState { temperature_c: 25.0, humidity_pct: 60.0, wind_mps: 3.0, rain_mm: Some(0.0) }.into(),
        cues: Vec::new(),
        objects: vec![
            ("door".into(), Some(Percept::Door { state: door, angle_deg: 0.0, confidence: 1.0 })),
            ("east_thermometer".into(), Some(Percept::Thermometer { reading_c: 25.0, confidence: 1.0 })),
        ],
        occupant: None,
        robot_changes: Vec::new(),
    };
    let mut learner = Learner::new(&["door".to_string(), "east_thermometer".to_string()]);
    learner.observe(&[record(DoorState::Closed), record(DoorState::Open)]);
    let config = LearnConfig { filter: false, ..LearnConfig::default() };
    learner.learn(Method::BaselineNearest, &config).unwrap().model
}

#[test]
fn the_robot_opens_a_door_by_itself_and_then_gets_through() {
    let model = opens_the_door();
    // Two patrols of the closed-door home: on the first the east room is out of reach and the
    // robot opens the door before going home; on the second it gets in.
    let dir = crate::support::tempdir().unwrap();
    let log = dir.path().join("observations.csv");
    let rrd = dir.path().join("door.rrd");
    let options = PatrolOptions {
        days: 0.03,
        act_with: Some(model),
        observations: Some(log.clone()),
        recording: Some(habitbot::log::RecordingTarget::File(rrd.clone())),
        ..Default::default()
    };
    let summary = run_patrol(&scenario("door_robot"), &options, &AtomicBool::new(false)).unwrap();
    let actions = summary.actions.unwrap();
    assert_eq!((actions.decided, actions.made, actions.confirmed), (1, 1, 1), "{actions:?}");
    assert_eq!(summary.patrols, 2);
    assert_eq!(summary.visits_reached, 3, "1 on the first patrol, 2 on the second: {:?}", summary.unreachable);
    assert_eq!(summary.wall_contacts, 0);
    let robot_changes: usize = summary
        .object_changes
        .iter()
        .filter(|c| c.actor == habitbot::household::Actor::Robot && c.kind == habitbot::vocab::ObjectKind::Door)
        .map(|c| c.count)
        .sum();
    assert_eq!(robot_changes, 1);
    // The log says the robot opened it (learning then does not take the change for the
    // occupant's: `habits::footprints`), and the next patrol sees it open.
    let (_, records) = habitbot::obslog::read_observations(&log).unwrap();
    assert_eq!(records[0].robot_changes, vec![("door".to_string(), "open".to_string())]);
    assert_eq!(records[1].objects[0].1.map(|p| p.text()).as_deref(), Some("open"));
    // Every step is on the recording, in order: the decision, the change, the confirming look.
    let printed = crate::support::rerun_cli().args(["rrd", "print", "-vvv"]).arg(&rrd).output().unwrap();
    assert!(printed.status.success(), "{}", String::from_utf8_lossy(&printed.stderr));
    let text = String::from_utf8_lossy(&printed.stdout);
    let time_of = |event: &str| -> f64 {
        let line =
            text.lines().find(|l| l.contains(event)).unwrap_or_else(|| panic!("no \"{event}\" on the recording"));
        // Rows print their sim_time as an ISO 8601 duration, `PT123.45S`.
        let at = line.find("PT").unwrap() + 2;
        line[at..].split('S').next().unwrap().parse().unwrap()
    };
    let (decided, set, confirmed) =
        (time_of("robot: to set door open"), time_of("robot: set door open"), time_of("robot: confirmed door is open"));
    assert!(decided < set && set < confirmed, "{decided} {set} {confirmed}");
}

#[test]
fn a_door_declared_in_a_solid_wall_is_cut_out_of_it_and_its_leaf_closes_the_way() {
    // The walled-up map has no way between its rooms; the door declared in its wall cuts one:
    // the 16 wall cells from y = 0.85 to 1.65 m at x = 2.0–2.05 m, and no other.
    let walled = habitbot::Map::load(&repo("tests/fixtures/maps/walled.yaml")).unwrap();
    let scenario = scenario("door_robot_walled");
    let in_doorway = |p: rapier2d::math::Vector| (p.x - 2.025).abs() < 0.03 && p.y > 0.85 && p.y < 1.65;
    let mut cut = 0;
    for i in 0..walled.grid.len() {
        let cell = walled.grid.cell_of_index(i);
        let (before, after) = (walled.grid.is_occupied(cell), scenario.map.grid.is_occupied(cell));
        if in_doorway(walled.grid.center_of(cell)) {
            assert!(before && !after, "{cell:?}");
            cut += 1;
        } else {
            assert_eq!(before, after, "{cell:?} changed outside the doorway");
        }
    }
    assert_eq!(cut, 16);
    assert_eq!(walled.info(0.115).robot_regions.count, 2, "two rooms, no way between them");
    assert_eq!(scenario.map.info(0.115).robot_regions.count, 1, "one way through the doorway");

    // Closed, the leaf blocks the way: the east room is out of reach, nothing touched.
    let options =
        PatrolOptions { days: 0.005, recording: None, progress: false, observations: None, ..Default::default() };
    let closed = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(closed.visits_reached, 1, "{:?}", closed.unreachable);
    assert!(closed.unreachable[0].reason.starts_with("blocked"), "{}", closed.unreachable[0].reason);
    assert_eq!(closed.wall_contacts, 0);
    // Acting on a habit that opens it: the first patrol opens it, the next drives through.
    let options = PatrolOptions { days: 0.03, act_with: Some(opens_the_door()), recording: None, ..Default::default() };
    let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.actions.unwrap().made, 1);
    assert_eq!(summary.patrols, 2);
    assert_eq!(summary.visits_reached, 3, "1 on the first patrol, 2 on the second: {:?}", summary.unreachable);
    assert_eq!(summary.wall_contacts, 0);
}

#[test]
fn the_small_house_front_door_is_a_leaf_in_its_outer_wall() {
    // The shipped map shows a wall where the front door is; the scenario cuts the doorway (x
    // −1.6…−0.8 m, y −5.6…−5.4 m) and the leaf, hinged at (−1.6, −5.5), closes it.
    let shipped = habitbot::Map::load(&repo("maps/small_house/map.yaml")).unwrap();
    let scenario = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    // The outline the map shows across the doorway (its inner edge, y −5.45…−5.4).
    let wall = rapier2d::math::Vector::new(-1.3, -5.425);
    let cell = shipped.grid.cell_at(wall).unwrap();
    assert!(shipped.grid.is_occupied(cell) && !scenario.map.grid.is_occupied(cell));
    let front_door = scenario.file.objects.iter().position(|o| o.name == "front_door").unwrap();
    let leaf = scenario.file.objects[front_door].door.unwrap();
    // From the door's viewing pose (−1.2, −4.4), facing it: beam 0 along the heading.
    let pose = Pose::new(-1.2, -4.4, -std::f32::consts::FRAC_PI_2);
    let mut world = World::new(&scenario.map, RobotModel::Burger.spec(), pose, 0.05);
    world.add_door(leaf);
    let caster = WallCaster::new(&scenario.map);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let mut ranges = Vec::new();
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    // Closed: the leaf's inner face at y = −5.5 + 0.02, 1.08 m away.
    assert!((ranges[0].unwrap() - 1.08).abs() < 1e-3, "{:?}", ranges[0]);
    // On the map as shipped the same beam stopped at that outline (y −5.4): the door is what
    // closes the doorway now.
    let shipped_caster = WallCaster::new(&shipped);
    let shipped_world = World::new(&shipped, RobotModel::Burger.spec(), pose, 0.05);
    lidar.true_ranges(&shipped_caster, &shipped_world, pose, &mut ranges);
    assert!(ranges[0].unwrap() < 1.05, "{:?}", ranges[0]);
    // Open, the beam goes out through the doorway: past the wall, into the unmapped outdoors.
    world.set_door(0, DoorState::Open);
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    assert!(ranges[0].is_none_or(|r| r > 1.3), "{:?}", ranges[0]);
    // And the interior door stands open in the bedroom's west doorway.
    assert_eq!(scenario.file.doors.len(), 1);
    assert_eq!(scenario.file.doors[0].leaf.state, DoorState::Open);
}

#[test]
fn a_door_that_would_clear_a_room_or_stand_on_the_dock_is_refused() {
    let base = std::fs::read_to_string(repo("tests/fixtures/scenarios/door_robot_walled.toml")).unwrap();
    let path = repo("tests/fixtures/scenarios/door_robot_walled.toml");
    let refused = |extra: &str| match Scenario::from_toml_str(&format!("{base}\n{extra}"), &path) {
        Ok(_) => panic!("accepted: {extra}"),
        Err(error) => error.to_string(),
    };
    // A wall 2 m deep would clear every wall within 1 m of the leaf.
    let deep = "[[doors]]\nname = \"hall\"\nleaf = { hinge_m = [1.0, 0.05], length_m = 0.8, closed_yaw_deg = 0, open_yaw_deg = 90, wall_depth_m = 2.0 }";
    let error = refused(deep);
    assert!(error.contains("doors[0].leaf") && error.contains("wall_depth_m"), "{error}");
    // A closed leaf across the dock (0.6, 1.25): the map knows its doorway as free, the robot
    // could not stand there.
    let on_dock = "[[doors]]\nname = \"hall\"\nleaf = { hinge_m = [0.2, 1.25], length_m = 0.8, closed_yaw_deg = 0, open_yaw_deg = 90 }";
    let error = refused(on_dock);
    assert!(error.contains("robot.start") && error.contains("leaf of door hall"), "{error}");
    let named_dock = "[[doors]]\nname = \"dock\"\nleaf = { hinge_m = [1.0, 0.05], length_m = 0.8, closed_yaw_deg = 0, open_yaw_deg = 90 }";
    assert!(refused(named_dock).contains("doors[0].name"));
}
