//! Bad input: one clear message naming the file and the field, exit code 2, no panic.

use crate::support::{habitbot, repo, run};

fn assert_map_error(fixture: &str, expected: &[&str]) {
    let path = format!("tests/fixtures/maps/{fixture}");
    let (code, stderr) = run(&["map", "info", &path]);
    assert_eq!(code, Some(2), "{fixture}: {stderr}");
    assert!(stderr.starts_with(&format!("habitbot: error: {path}: ")), "{fixture}: {stderr}");
    for part in expected {
        assert!(stderr.contains(part), "{fixture}: expected {part:?} in {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn assert_scenario_error(fixture: &str, expected: &[&str]) {
    assert_error_in(fixture, &format!("tests/fixtures/scenarios/{fixture}"), expected);
}

/// Runs a patrol of scenario `fixture` and expects one message about `file` (the scenario or a
/// file it names) containing every part of `expected`.
fn assert_error_in(fixture: &str, file: &str, expected: &[&str]) {
    assert_patrol_error(fixture, &format!("tests/fixtures/scenarios/{fixture}"), file, expected);
}

/// Runs a patrol of the scenario at `scenario` and expects exit 2 and one message about `file`
/// containing every part of `expected` (`label` names the case in failures).
fn assert_patrol_error(label: &str, scenario: &str, file: &str, expected: &[&str]) {
    let (code, stderr) = run(&["patrol", "--scenario", scenario, "--days", "0.01", "--rrd", "/dev/null"]);
    assert_eq!(code, Some(2), "{label}: {stderr}");
    assert!(stderr.starts_with(&format!("habitbot: error: {file}: ")), "{label}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one message: {stderr}");
    for part in expected {
        assert!(stderr.contains(part), "{label}: expected {part:?} in {stderr}");
    }
}

#[test]
fn missing_image() {
    assert_map_error("missing_image.yaml", &["image", "does_not_exist.pgm", "cannot open"]);
}

#[test]
fn truncated_pgm() {
    assert_map_error("truncated_image.yaml", &["image", "truncated.pgm", "cannot decode"]);
}

#[test]
fn unknown_mode() {
    assert_map_error("unknown_mode.yaml", &["mode must be trinary, scale or raw, got \"fancy\""]);
}

#[test]
fn resolution_not_positive() {
    assert_map_error("negative_resolution.yaml", &["resolution must be > 0, got -0.05"]);
}

#[test]
fn threshold_out_of_range() {
    assert_map_error("threshold_out_of_range.yaml", &["occupied_thresh must be in 0..1, got 1.65"]);
}

#[test]
fn thresholds_crossed() {
    assert_map_error("thresholds_crossed.yaml", &["free_thresh must be below occupied_thresh", "0.7", "0.65"]);
}

#[test]
fn origin_of_wrong_length() {
    assert_map_error("origin_wrong_length.yaml", &["origin must have 3 values", "got 2"]);
}

#[test]
fn missing_map_file() {
    let (code, stderr) = run(&["map", "info", "tests/fixtures/maps/no_such_map.yaml"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("no_such_map.yaml: cannot read"), "{stderr}");
}

#[test]
fn scenario_pose_inside_a_wall() {
    assert_scenario_error("start_in_wall.toml", &["robot.start", "(0.02, 1)", "inside a wall"]);
}

#[test]
fn scenario_pose_off_the_map() {
    assert_scenario_error("view_off_map.toml", &["objects[0].view", "(5, 1)", "off the map"]);
}

#[test]
fn scenario_view_that_cannot_be_reached() {
    assert_scenario_error(
        "view_unreachable.toml",
        &["objects[1].view", "(2.5, 1)", "cannot be reached from robot.start (0.4, 0.4)"],
    );
}

/// Writes `text`, a fixture scenario's (its paths relative to the fixtures' folder made
/// absolute), to a temporary file, runs a patrol of it and expects one message naming it and
/// every part of `expected`.
fn assert_written_scenario_error(name: &str, text: &str, expected: &[&str]) {
    let dir = crate::support::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    let fixtures = repo("tests/fixtures/scenarios");
    std::fs::write(&path, text.replace("\"../", &format!("\"{}/../", fixtures.display()))).unwrap();
    let file = path.to_str().unwrap();
    assert_patrol_error(name, file, file, expected);
}

#[test]
fn scenario_numbers_that_are_not_finite() {
    let tiny = std::fs::read_to_string(repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let nan_pose = tiny.replace("pose = { x = 1.0, y = 1.97", "pose = { x = nan, y = 1.97");
    assert_written_scenario_error("nan", &nan_pose, &["objects[0].pose.x", "NaN is not a finite number"]);
    let infinite_start = tiny.replace("start = { x = 0.4,", "start = { x = inf,");
    assert_written_scenario_error("inf", &infinite_start, &["robot.start.x", "inf is not a finite number"]);
    let infinite_step = tiny.replace("period_min = 10", "period_min = -inf");
    assert_written_scenario_error("step", &infinite_step, &["patrol.period_min", "-inf is not a finite number"]);
}

#[test]
fn scenario_with_two_objects_of_one_name_and_a_household() {
    // The habit names the door; with two "door"s the error is the duplicate, not the habit's.
    let text = std::fs::read_to_string(repo("tests/fixtures/scenarios/habit_unknown_object.toml")).unwrap();
    let twice = text.replace("name = \"east_thermometer\"", "name = \"door\"");
    assert_written_scenario_error("twice", &twice, &["objects[1].name", "\"door\" is used twice"]);
}

#[test]
fn scenario_on_a_map_smaller_than_the_robot() {
    // A one-pixel map of 0.05 m, every pose on its one cell: the robot (0.21 m across) does
    // not fit.
    let dir = crate::support::tempdir().unwrap();
    std::fs::write(dir.path().join("pixel.pgm"), b"P5\n1 1\n255\n\xfe").unwrap();
    let yaml = "image: pixel.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::fs::write(dir.path().join("pixel.yaml"), yaml).unwrap();
    let map = dir.path().join("pixel.yaml");
    let text = format!(
        "name = \"pixel\"\nseed = 1\nmap = {map:?}\n[robot]\nstart = {{ x = 0.02, y = 0.02, yaw_deg = 0 }}\n[dock]\nx = 0.02\ny = 0.02\n"
    );
    assert_written_scenario_error(
        "pixel",
        &text,
        &["map", "spans 0.050 × 0.050 m, smaller than the robot (0.21 m across)"],
    );
}

#[test]
fn scenario_field_of_wrong_type() {
    assert_scenario_error("wrong_type.toml", &["line 3", "seed = \"seven\"", "invalid type", "expected u64"]);
}

#[test]
fn scenario_unknown_field() {
    assert_scenario_error("unknown_field.toml", &["period_hours", "unknown field"]);
}

#[test]
fn every_command_has_help() {
    for args in [
        vec!["--help"],
        vec!["map", "info", "--help"],
        vec!["weather", "info", "--help"],
        vec!["patrol", "--help"],
        vec!["demo", "--help"],
        vec!["learn", "--help"],
        vec!["score", "--help"],
    ] {
        let out = habitbot().args(&args).output().unwrap();
        assert!(out.status.success(), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"), "{args:?}");
    }
}

#[test]
fn scenario_household_start_outside_the_weather() {
    assert_scenario_error("start_after_weather.toml", &["household.start", "2013-08-08", "outside the weather file"]);
}

#[test]
fn habit_naming_an_object_the_scenario_lacks() {
    assert_error_in(
        "habit_unknown_object.toml",
        "tests/fixtures/scenarios/../habits/unknown_object.toml",
        &["rules[1].object \"window\" is not an object of the scenario (door, east_thermometer)"],
    );
}

#[test]
fn habit_file_missing() {
    assert_error_in("habit_missing.toml", "tests/fixtures/scenarios/../habits/missing.toml", &["cannot read"]);
}

#[test]
fn occupant_place_inside_a_wall() {
    assert_scenario_error(
        "occupant_place_in_wall.toml",
        &["household.occupant.places[1] (in_the_wall)", "(2.00, 0.30)", "not where a person of radius 0.2 m can stand"],
    );
}

#[test]
fn classify_reports_each_bad_image_and_goes_on() {
    let dir = crate::support::tempdir().unwrap();
    let empty = dir.path().join("empty.png");
    std::fs::write(&empty, b"").unwrap();
    let garbage = dir.path().join("garbage.png");
    std::fs::write(&garbage, b"not a png").unwrap();
    let good = repo("tests/fixtures/perception/ac_switch_0000.png");
    let out = habitbot()
        .args(["classify", "--kind", "switch"])
        .arg(&empty)
        .arg(&good)
        .arg(&garbage)
        .arg(repo("maps/small_house/map.pgm"))
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stdout.lines().count(), 1, "the good file is still classified: {stdout}");
    assert!(stdout.contains("ac_switch_0000.png") && stdout.contains("\"kind\":\"switch\""), "{stdout}");
    assert!(stderr.contains("empty.png: cannot read the image"), "{stderr}");
    assert!(stderr.contains("garbage.png: cannot read the image"), "{stderr}");
    assert!(stderr.contains("map.pgm: the patch is 500×500 px; the camera's patches are 96×96"), "{stderr}");
    assert!(stderr.contains("3 of 4 images could not be classified") && !stderr.contains("panicked"), "{stderr}");
}

/// Issue 12: `--days inf` used to grow the patrol schedule without bound; every number of days
/// that is not one is refused with one line naming the option, before the run starts.
#[test]
fn patrol_days_that_are_not_a_number_of_days_are_refused() {
    for (days, expected) in [
        ("inf", "--days: inf is not a finite number of days"),
        ("NaN", "--days: NaN is not a finite number of days"),
        ("-0.5", "--days: -0.5 days; it must be 0 or more"),
        ("1e9", "--days: 1000000000 days is more than the 36525 an option may give"),
    ] {
        let (code, stderr) = run(&["patrol", &format!("--days={days}"), "--rrd", "/dev/null"]);
        assert_eq!(code, Some(2), "{days}: {stderr}");
        assert_eq!(stderr.trim(), format!("habitbot: error: {expected}"), "{days}");
    }
    let (code, stderr) =
        run(&["patrol", "--days", "1", "--act-after-days", "0.5", "--relearn-every-days=-1", "--rrd", "/dev/null"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stderr.trim(), "habitbot: error: --relearn-every-days: -1 days; it must be 0 or more");
}

/// Issue 12: an experiment whose seeds run past the largest seed is refused, naming the field.
#[test]
fn an_experiment_seed_range_that_overflows_is_refused() {
    let dir = crate::support::tempdir().unwrap();
    let tiny = std::fs::read_to_string(repo("tests/fixtures/experiments/tiny.toml")).unwrap();
    let config = dir.path().join("overflow.toml");
    let overflowing = tiny
        .replace("../../../", &format!("{}/", repo("").display()))
        .replace("seeds = 2\n", &format!("seeds = 2\nfirst_seed = {}\n", i64::MAX));
    std::fs::write(&config, overflowing).unwrap();
    let config = config.to_str().unwrap();
    let (code, stderr) = run(&["experiment", "--config", config, "--out", dir.path().to_str().unwrap()]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(
        stderr.starts_with(&format!("habitbot: error: {config}: seeds: 2 seeds from first_seed {}", i64::MAX)),
        "{stderr}"
    );
    assert!(!dir.path().join("runs").exists(), "nothing ran");
}

/// Issue 12: each stage checks its own section, and the scenario names the field.
#[test]
fn sections_nobody_checked_are_checked_by_their_stage() {
    assert_scenario_error("controller_lookahead.toml", &["nav.controller.min_lookahead_m must be > 0, got -1"]);
    assert_scenario_error("odometry_slip.toml", &["robot.odometry.alpha3 must be in 0..1, got 3"]);
}
