//! The occupant: seen by the lidar and solid in the physics world, opens doors the robot then
//! passes, and over a simulated week follows their habit with the configured share of
//! irregular changes; the same seed gives the same doings.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use habitbot::geometry::Pose;
use habitbot::household::{Household, OccupantAction};
use habitbot::run::build_household;
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, Twist, WallCaster, World};
use habitbot::vocab::{DoorState, ObjectKind, ObjectState};
use habitbot::{PatrolOptions, Scenario, run_patrol};
use rapier2d::math::Vector;

use crate::support::repo;

/// The small house as shipped (from Monday 8 July 2013) with `seed`.
fn house(seed: u64) -> Scenario {
    Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap().with_seed(seed)
}

/// The household alone (robot docked) advanced over `days`.
fn live(scenario: &Scenario, days: f64) -> Household {
    let file = &scenario.file;
    let mut world = World::new(&scenario.map, file.robot.model.spec(), file.robot.start.pose(), file.dt_secs);
    let mut household = build_household(scenario, &mut world, BTreeMap::new(), days * 86_400.0).unwrap();
    household.advance_to(days * 86_400.0, &mut world);
    household
}

/// The default habit (assets/habits/cool_and_airy.toml) restated by hand from the file, not
/// through the oracle: the state the rule list asks for, if any.
fn cool_and_airy_wants(action: &OccupantAction) -> Option<ObjectState> {
    let cues = &action.before.cues;
    let (t, h, w) = (cues.outdoor.temperature_c, cues.outdoor.humidity_pct, cues.outdoor.wind_mps);
    let rain = cues.outdoor.rain_mm.is_some_and(|r| r > 0.0);
    let door = |state| Some(ObjectState::Door(state));
    let switch = |on| Some(ObjectState::Switch { on });
    match action.object.as_str() {
        "front_door" if rain || w > 7.0 || h > 88.0 => door(DoorState::Closed),
        "front_door" if t > 18.0 && t < 27.0 && h < 80.0 => door(DoorState::Open),
        "front_door" if t > 29.0 => door(DoorState::Closed),
        "living_room_ac" if cues.indoor_c > 26.5 => switch(true),
        "living_room_ac" if cues.indoor_c < 25.0 => switch(false),
        "bedroom_ac" if cues.indoor_c > 28.0 && h > 60.0 => switch(true),
        "bedroom_ac" if cues.indoor_c < 25.5 => switch(false),
        _ => None,
    }
}

/// A week of the household with the robot docked: the occupant's doings do not need the
/// patrol's physics, so the whole week runs in well under a second.
#[test]
fn over_a_week_the_occupant_follows_the_habit_with_the_configured_irregular_share() {
    let scenario = house(20150901);
    let household = live(&scenario, 7.0);
    let occupant = household.occupant().unwrap();
    let actions = occupant.actions();
    let regular: Vec<&OccupantAction> = actions.iter().filter(|a| a.regular).collect();
    assert!(regular.len() >= 25, "a week gives footprints: {} regular changes", regular.len());

    // The oracle agrees with (at least 95 % of) the regular actions, and so does the habit
    // restated by hand.
    let oracle = scenario.habit.as_ref().unwrap();
    let agreed = regular
        .iter()
        .filter(|a| oracle.verdict(&a.before).changes.iter().any(|(o, s)| *o == a.object && *s == a.new))
        .count();
    assert!(agreed as f64 >= 0.95 * regular.len() as f64, "oracle agrees with {agreed} of {}", regular.len());
    let by_hand = regular.iter().filter(|a| cool_and_airy_wants(a) == Some(a.new)).count();
    assert!(by_hand as f64 >= 0.95 * regular.len() as f64, "habit by hand: {by_hand} of {}", regular.len());

    // The irregular share is within 5 points of the scenario's 10 %.
    let share = (actions.len() - regular.len()) as f64 / actions.len() as f64;
    assert!((share - 0.10).abs() <= 0.05, "irregular share {share:.3} of {} changes", actions.len());

    // Door and AC are both used, every action is a logged change by the occupant at its time.
    let kinds: Vec<ObjectKind> = actions.iter().map(|a| a.new.kind()).collect();
    assert!(kinds.contains(&ObjectKind::Door) && kinds.contains(&ObjectKind::AcSwitch), "{kinds:?}");
    let events = household.objects().events();
    assert_eq!(events.len(), actions.len());
    for (event, action) in events.iter().zip(actions) {
        assert_eq!((event.time_secs, &event.object, event.new), (action.time_secs, &action.object, action.new));
    }
    // Home on Monday morning, back on five weekday evenings and two weekend afternoons.
    assert_eq!(occupant.stats().arrivals, 8);
}

#[test]
fn the_same_seed_gives_the_same_doings_and_another_seed_others() {
    let times = |seed| -> Vec<(f64, String)> {
        live(&house(seed), 1.0).occupant().unwrap().actions().iter().map(|a| (a.time_secs, a.object.clone())).collect()
    };
    let first = times(7);
    assert!(!first.is_empty());
    assert_eq!(first, times(7));
    assert_ne!(first, times(8));
}

/// The doorway world with the robot at `pose` and the occupant's body added.
fn doorway_world(pose: Pose) -> (Scenario, World) {
    let scenario = Scenario::load(&repo("tests/fixtures/scenarios/door_opened_by_occupant.toml")).unwrap();
    let mut world = World::new(&scenario.map, RobotModel::Burger.spec(), pose, 0.05);
    world.add_occupant(0.2);
    (scenario, world)
}

#[test]
fn the_lidar_sees_the_occupant_only_while_they_are_home() {
    let pose = Pose::new(0.6, 1.25, 0.0);
    let (scenario, mut world) = doorway_world(pose);
    let caster = WallCaster::new(&scenario.map);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let mut ranges = Vec::new();
    world.place_occupant(Some(Vector::new(1.6, 1.25)));
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    // Beam 0 points +x at a 0.2 m disc centred 1.0 m away: 0.8 m.
    assert!((ranges[0].unwrap() - 0.8).abs() < 1e-4, "{:?}", ranges[0]);
    world.place_occupant(None);
    lidar.true_ranges(&caster, &world, pose, &mut ranges);
    // Without them beam 0 runs through the doorway (this world has no door leaf) to the east
    // wall's face at x = 3.95 m: 3.35 m.
    assert!((ranges[0].unwrap() - 3.35).abs() < 1e-4, "{:?}", ranges[0]);
    assert_eq!(world.occupant_position(), None);
}

#[test]
fn a_robot_driven_at_the_occupant_stops_at_them_and_the_contact_is_counted() {
    let (_, mut world) = doorway_world(Pose::new(0.6, 1.25, 0.0));
    world.place_occupant(Some(Vector::new(1.5, 1.25)));
    for _ in 0..200 {
        world.step(Twist::new(0.2, 0.0));
    }
    let x = world.robot_pose().x;
    // Disc against disc: the robot's centre stops 0.2 + 0.105 m short of the occupant's.
    assert!(x < 1.5 - 0.305 + 0.01 && x > 1.1, "x = {x}");
    assert!(world.stats().occupant_contacts >= 1, "pushing a person is a contact");
    assert_eq!(world.stats().wall_contacts, 0, "a person is not a wall");
}

#[test]
fn the_occupant_opens_the_closed_door_and_then_the_robot_gets_through() {
    let scenario = Scenario::load(&repo("tests/fixtures/scenarios/door_opened_by_occupant.toml")).unwrap();
    let options =
        PatrolOptions { days: 0.005, recording: None, progress: false, observations: None, ..Default::default() };
    let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    let occupant = summary.occupant.as_ref().unwrap();
    assert_eq!((occupant.regular_changes, occupant.irregular_changes), (1, 0), "{occupant:?}");
    // door_closed's robot cannot reach the east room (tests/it/door.rs); here it can.
    assert_eq!(summary.visits_reached, 2, "{:?}", summary.unreachable);
    assert_eq!((summary.wall_contacts, summary.occupant_contacts), (0, 0));
}
