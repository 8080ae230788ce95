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

#[test]
fn the_robot_opens_a_door_by_itself_and_then_gets_through() {
    use habitbot::habits::{LearnConfig, Learner, Method};
    use habitbot::obslog::{ObservationRecord, Percept};
    use habitbot::vocab::OutdoorState;
    // A remembered footprint: someone opened the closed door. The nearest-cue baseline replays
    // it whatever the weather.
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
    let model = learner.learn(Method::BaselineNearest, &config).unwrap().model;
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
