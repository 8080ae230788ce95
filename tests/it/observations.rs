//! What the robot perceives: the person detector finds the occupant in the lidar and nothing
//! where nobody is, and the observation log holds one row per patrol of perceived states that
//! agree with the truth.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use habitbot::geometry::Pose;
use habitbot::obslog::read_observations;
use habitbot::perception::PersonDetector;
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, WallCaster, World};
use habitbot::{PatrolOptions, Scenario, run_patrol};
use rapier2d::math::Vector;

use crate::support::repo;

#[test]
fn the_detector_finds_a_person_over_two_scans_and_nobody_in_an_empty_room() {
    let scenario = Scenario::load(&repo("tests/fixtures/scenarios/door_opened_by_occupant.toml")).unwrap();
    let pose = Pose::new(0.6, 1.25, 0.0);
    let mut world = World::new(&scenario.map, RobotModel::Burger.spec(), pose, 0.05);
    world.add_occupant(0.2);
    let caster = WallCaster::new(&scenario.map);
    let spec = LidarSpec::default();
    let mut lidar = Lidar::new(spec, rng_for(2, Stream::Lidar));
    let mut detector = PersonDetector::new(Vec::new());
    // Nobody: a second of scans of the bare room shows no one.
    for k in 0..5 {
        let scan = lidar.scan(&caster, &world, pose, f64::from(k) * 0.2);
        assert!(detector.update(&scenario.map, &scan, &spec).is_none());
    }
    // Someone 1 m ahead and 0.3 m to the left: the first scan is a candidate, the second
    // confirms it, about where they stand.
    let person = Vector::new(1.6, 1.55);
    world.place_occupant(Some(person));
    let first = lidar.scan(&caster, &world, pose, 1.0);
    assert!(detector.update(&scenario.map, &first, &spec).is_none(), "one scan is not enough");
    let second = lidar.scan(&caster, &world, pose, 1.2);
    let sighting = detector.update(&scenario.map, &second, &spec).unwrap();
    assert!((sighting.position - person).length() < 0.15, "{:?}", sighting.position);
}

#[test]
fn a_patrol_logs_what_it_perceived_one_row_per_patrol() {
    let dir = crate::support::tempdir().unwrap();
    let csv = dir.path().join("observations.csv");
    let scenario = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    let options = PatrolOptions {
        days: 0.125,
        recording: None,
        progress: false,
        observations: Some(csv.clone()),
        ..Default::default()
    };
    let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..9],
        [
            "time_secs",
            "local_time",
            "outdoor_c",
            "humidity_pct",
            "wind_mps",
            "rain_mm",
            "occupant_seen",
            "occupant_x_m",
            "occupant_y_m"
        ]
    );
    assert_eq!(header[9], "robot_changes");
    assert_eq!(header[10..].len(), 2 * scenario.file.objects.len());
    let rows: Vec<BTreeMap<&str, &str>> = lines.map(|l| header.iter().copied().zip(l.split(',')).collect()).collect();
    // Three hours from midnight: 6 patrols, every object seen, readings agreeing with the truth.
    assert_eq!(rows.len(), 6);
    assert_eq!(summary.perception.observations, 24);
    assert!(summary.perception.agreeing >= 23, "{:?}", summary.perception);
    // The weather feed at the first patrol: the file's row "JFK,2013,7,8,0,78.98,…,66.58,250,
    // 10.35702,…": (78.98 − 32)·5/9 = 26.1 °C, 66.58 %, 10.35702 mph · 0.44704 = 4.63 m/s.
    assert_eq!(rows[0]["local_time"], "2013-07-08T00:00:00");
    assert_eq!((rows[0]["outdoor_c"], rows[0]["humidity_pct"], rows[0]["wind_mps"]), ("26.100", "66.580", "4.630"));
    assert_eq!(rows[1]["time_secs"], "1800.0");
    for row in &rows {
        assert_eq!(row["robot_changes"], "", "a robot that only observes changes nothing");
        assert!(["closed", "half_open", "open"].contains(&row["front_door"]), "{row:?}");
        assert!(["on", "off"].contains(&row["living_room_ac"]));
        let reading: f64 = row["thermometer"].parse().unwrap();
        assert!((15.0..40.0).contains(&reading));
    }
    // The occupant is home on Monday night: seen on some patrol, never where nobody is.
    assert!(rows.iter().any(|r| r["occupant_seen"] == "1"));
    assert_eq!(summary.perception.false_detections, 0);

    // The log reads back as it was written.
    let (names, records) = read_observations(&csv).unwrap();
    let expected: Vec<String> = scenario.file.objects.iter().map(|o| o.name.clone()).collect();
    assert_eq!(names, expected);
    assert_eq!(records.len(), rows.len());
    for (record, row) in records.iter().zip(&rows) {
        assert_eq!(format!("{:.1}", record.time_secs), row["time_secs"]);
        assert_eq!(format!("{:.3}", record.weather.outdoor_c.unwrap()), row["outdoor_c"]);
        assert_eq!(record.occupant.is_some(), row["occupant_seen"] == "1");
        for (name, percept) in &record.objects {
            assert_eq!(percept.unwrap().text(), row[name.as_str()], "{name}");
        }
    }
}

#[test]
fn a_malformed_observation_log_names_the_row_and_column() {
    let err = read_observations(&repo("tests/fixtures/observations/bad_state.csv")).unwrap_err().to_string();
    assert!(
        err.ends_with("bad_state.csv: row 3, column door: \"ajar\" is not a door, switch or thermometer reading"),
        "{err}"
    );
    let err = read_observations(&repo("tests/fixtures/observations/bad_header.csv")).unwrap_err().to_string();
    assert!(err.contains("bad_header.csv: column 1 must be \"time_secs\""), "{err}");
}

#[test]
fn an_unsure_reading_sends_the_robot_closer_for_a_second_look() {
    // Every reading counts as unsure: each object is looked at twice, the second time from 40 %
    // closer, and the patrol still reaches everything.
    let mut scenario = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    scenario.file.patrol.look_again_below = 1.01;
    let options =
        PatrolOptions { days: 0.02, recording: None, progress: false, observations: None, ..Default::default() };
    let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.patrols, 1);
    assert_eq!((summary.perception.observations, summary.perception.second_looks), (4, 4));
    assert!(summary.unreachable.is_empty(), "{:?}", summary.unreachable);
    assert_eq!(summary.wall_contacts, 0);
}

#[test]
fn a_confidence_outside_0_to_1_and_a_number_too_large_are_refused_by_name() {
    let dir = crate::support::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("tests/fixtures/observations/two_days.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // The log with the second row's (line 3's) field `name` set to `value`.
    let read_with = |name: &str, value: &str| {
        let lines: Vec<String> = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let mut fields: Vec<&str> = l.split(',').collect();
                if i == 2 {
                    fields[column(name)] = value;
                }
                fields.join(",")
            })
            .collect();
        let path = dir.path().join("log.csv");
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
        read_observations(&path).map(|_| ()).map_err(|e| e.to_string())
    };
    assert_eq!(read_with("front_door_confidence", "0.5"), Ok(()));
    let err = read_with("front_door_confidence", "7").unwrap_err();
    assert!(
        err.ends_with("log.csv: row 3, column front_door_confidence: 7 is out of range: a confidence lies in 0–1"),
        "{err}"
    );
    assert!(read_with("thermometer_confidence", "-0.1").is_err());
    // 1e308 is a number, too large for the 32 bits the log's values are read into; "warm" is none.
    let err = read_with("outdoor_c", "1e308").unwrap_err();
    assert!(
        err.ends_with("row 3, column outdoor_c: 1e308 is out of range: a number here lies within ±3.4e38"),
        "{err}"
    );
    let err = read_with("outdoor_c", "warm").unwrap_err();
    assert!(err.ends_with("row 3, column outdoor_c: \"warm\" is not a number"), "{err}");
    let err = read_with("thermometer", "1e39").unwrap_err();
    assert!(err.contains("column thermometer: 1e39 is out of range"), "{err}");
}
