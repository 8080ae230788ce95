//! Bad input: one clear message naming the file and the field, exit code 2, no panic.

use crate::support::{habitbot, repo};

/// Runs the CLI and returns (exit code, stderr).
fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = habitbot().args(args).current_dir(repo("")).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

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
    let path = format!("tests/fixtures/scenarios/{fixture}");
    let (code, stderr) = run(&["patrol", "--scenario", &path, "--days", "0.01", "--rrd", "/dev/null"]);
    assert_eq!(code, Some(2), "{fixture}: {stderr}");
    assert!(stderr.starts_with(&format!("habitbot: error: {file}: ")), "{fixture}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one message: {stderr}");
    for part in expected {
        assert!(stderr.contains(part), "{fixture}: expected {part:?} in {stderr}");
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
    let dir = tempfile::tempdir().unwrap();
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

#[test]
fn irl_solve_prints_weights_and_names_a_bad_cell() {
    let (code, stderr) = run(&["irl", "solve", "--diffs", "tests/fixtures/irl/not_a_number.csv"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(
        stderr.trim(),
        "habitbot: error: tests/fixtures/irl/not_a_number.csv: row 2, column 2: \"warm\" is not a number"
    );
    let out = habitbot()
        .args(["irl", "solve", "--diffs", "tests/fixtures/irl/separable.csv"])
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["weights"].as_array().map(Vec::len), Some(3), "the header row is skipped: {json}");
    assert_eq!(json["soft_margin"], false);
    assert!(json["margin"].as_f64().is_some_and(|t| t > 0.0) && json["status"] == "Solved");
}

#[test]
fn learn_writes_the_model_and_score_reads_it_back() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("habit.json");
    let model_text = model.to_str().unwrap();
    let log = "tests/fixtures/observations/two_days.csv";
    let (code, stderr) = run(&["learn", "--log", log, "--out", model_text, "--days", "1"]);
    assert_eq!(code, Some(0), "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    let weights = report["weights"].as_array().unwrap();
    assert_eq!(weights.len(), report["basis"].as_array().unwrap().len());
    assert!(!weights.is_empty() && weights.iter().all(|w| w.as_f64().is_some_and(f64::is_finite)));
    assert!(report["clusters"].as_array().is_some_and(|c| c.iter().any(|c| c["name"] == "front_door")));
    assert_eq!(report["kept"].as_array().map(Vec::len), report["samples"]["kept"].as_u64().map(|n| n as usize));
    for field in ["margin", "soft_margin", "status", "samples", "dropped", "behaviours", "model"] {
        assert!(!report[field].is_null(), "{field} in {report}");
    }
    // The first day has 48 patrols; the rest (day 2) is held out and scored.
    assert_eq!(report["samples"]["patrols"], 48);
    let out = habitbot()
        .args(["score", "--model", model_text, "--log", log])
        .args(["--truth", "tests/fixtures/observations/two_days_truth.csv"])
        .args(["--habit", "assets/habits/cool_and_airy.toml", "--from-day", "1"])
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let score: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(score["states"], 48);
    let (correct, r_a) = (score["correct"].as_f64().unwrap(), score["r_a"].as_f64().unwrap());
    assert!(
        (r_a - correct / 48.0).abs() < 1e-12 && score["mistakes"].as_array().unwrap().len() == 48 - correct as usize
    );
    // The baseline learns from the same log.
    let (code, stderr) = run(&["learn", "--log", log, "--out", model_text, "--method", "baseline-nearest"]);
    assert_eq!(code, Some(0), "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(
        (report["method"].as_str(), report["model"]["matching"].as_str()),
        (Some("baseline-nearest"), Some("nearest"))
    );
}

#[test]
fn learn_names_the_file_and_the_field_of_bad_input() {
    let out = "/tmp/habitbot-never-written.json";
    let cases: [(&[&str], &str); 4] = [
        (
            &["--log", "tests/fixtures/observations/bad_state.csv"],
            "tests/fixtures/observations/bad_state.csv: row 3, column door: \"ajar\" is not a door, switch or thermometer reading",
        ),
        (&["--log", "tests/fixtures/observations/bad_header.csv"], "bad_header.csv: column 1 must be \"time_secs\""),
        (
            &["--log", "tests/fixtures/observations/header_only.csv"],
            "header_only.csv: no patrol in the log saw every object and the weather",
        ),
        (
            &[
                "--log",
                "tests/fixtures/observations/two_days.csv",
                "--config",
                "tests/fixtures/learn/unknown_field.toml",
            ],
            "tests/fixtures/learn/unknown_field.toml: ",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["learn", "--out", out];
        all.extend_from_slice(args);
        let (code, stderr) = run(&all);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "one message: {stderr}");
        assert!(stderr.starts_with("habitbot: error: ") && stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!std::path::Path::new(out).exists());
    }
    let (_, stderr) = run(&[
        "learn",
        "--out",
        out,
        "--log",
        "tests/fixtures/observations/two_days.csv",
        "--config",
        "tests/fixtures/learn/unknown_field.toml",
    ]);
    assert!(stderr.contains("spread"), "the unknown field is named: {stderr}");
}

#[test]
fn score_names_a_habit_that_does_not_fit_the_logs() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("habit.json");
    let log = "tests/fixtures/observations/two_days.csv";
    let (code, stderr) = run(&["learn", "--log", log, "--out", model.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stderr}");
    let (code, stderr) = run(&[
        "score",
        "--model",
        model.to_str().unwrap(),
        "--log",
        log,
        "--truth",
        "tests/fixtures/observations/two_days_truth.csv",
        "--habit",
        "tests/fixtures/habits/unknown_object.toml",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(
        stderr.trim(),
        "habitbot: error: tests/fixtures/habits/unknown_object.toml: rules[0].object \"door\" is not an object of \
         the scenario (front_door, living_room_ac, bedroom_ac, thermometer)"
    );
    // A model file that is not one.
    let (code, stderr) = run(&[
        "score",
        "--model",
        log,
        "--log",
        log,
        "--truth",
        "tests/fixtures/observations/two_days_truth.csv",
        "--habit",
        "assets/habits/cool_and_airy.toml",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.starts_with(&format!("habitbot: error: {log}: not a learned habit")), "{stderr}");
}
