//! The learner's commands, which build without the simulator: `learn`, `score` and `irl solve`
//! on files, their bad input named, and numbers on the command line checked.

use crate::support::{habitbot, repo, run};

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
    let dir = crate::support::tempdir().unwrap();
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
    // The baseline and the tree learn from the same log, and their files hold their own report
    // only: no program, so no margin, weights or solver status; `score` reads them back.
    for (method, its_own) in [("baseline-nearest", "matching"), ("decision-tree", "labels")] {
        let (code, stderr) = run(&["learn", "--log", log, "--out", model_text, "--method", method]);
        assert_eq!(code, Some(0), "{stderr}");
        let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
        assert_eq!(report["method"].as_str(), Some(method));
        assert!(!report["model"][its_own].is_null(), "{method}: no {its_own} in {report}");
        for field in ["basis", "weights", "margin", "soft_margin", "status", "decision_gain", "solve_secs"] {
            assert!(report[field].is_null(), "{method}: {field} in {report}");
        }
        let (code, stderr) = run(&["score", "--model", model_text, "--log", log, "--from-day", "1"]);
        assert_eq!(code, Some(0), "{method}: {stderr}");
    }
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
    let with_config = |config: &str| {
        run(&["learn", "--out", out, "--log", "tests/fixtures/observations/two_days.csv", "--config", config])
    };
    let (_, stderr) = with_config("tests/fixtures/learn/unknown_field.toml");
    assert!(stderr.contains("spread"), "the unknown field is named: {stderr}");
    let (code, stderr) = with_config("tests/fixtures/learn/raw_cut_gain_above_one.toml");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("raw_cut_gain") && stderr.contains("from 0 to 1, got 1.5"), "{stderr}");
}

#[test]
fn score_names_a_habit_that_does_not_fit_the_logs() {
    let dir = crate::support::tempdir().unwrap();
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

/// Issue 12: a number of days that is not one is refused before anything runs, naming the option.
#[test]
fn days_that_are_not_a_number_of_days_are_refused() {
    let log = "tests/fixtures/observations/two_days.csv";
    let out = "/tmp/habitbot-never-written-days.json";
    for (days, expected) in [
        ("inf", "--days: inf is not a finite number of days"),
        ("NaN", "--days: NaN is not a finite number of days"),
        ("-1", "--days: -1 days; it must be 0 or more"),
    ] {
        let (code, stderr) = run(&["learn", "--log", log, "--out", out, &format!("--days={days}")]);
        assert_eq!(code, Some(2), "{days}: {stderr}");
        assert_eq!(stderr.trim(), format!("habitbot: error: {expected}"), "{days}");
        assert!(!std::path::Path::new(out).exists());
    }
    let (code, stderr) = run(&[
        "score",
        "--model",
        log,
        "--log",
        log,
        "--truth",
        log,
        "--habit",
        "assets/habits/cool_and_airy.toml",
        "--from-day=inf",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stderr.trim(), "habitbot: error: --from-day: inf is not a finite number of days");
}
