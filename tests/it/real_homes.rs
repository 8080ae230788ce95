//! A real home's log: any weather column missing, cues of its own, the derived cues of the
//! clock and of presence, rows at any spacing, and scoring on what the occupant did next.

use std::f64::consts::TAU;

use habitbot::habits::basis::DiscountConfig;
use habitbot::habits::state::DerivedCues;
use habitbot::habits::{LearnConfig, LearnReport, Learner, Method, Pairs, score_on_behaviour};
use habitbot::obslog::read_observations;

use crate::support::{habitbot, tempdir};

/// A deterministic stream of numbers in 0 … 1 (a linear congruential generator), so the logs
/// are the same on every machine without a seeded crate.
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One row of a home's log, by column name.
type Row = Vec<(&'static str, String)>;

/// Writes `rows` under the columns `header` (a cell a row does not give is empty).
fn write_log(dir: &std::path::Path, name: &str, header: &[&str], rows: &[Row]) -> std::path::PathBuf {
    let mut text = header.join(",") + "\n";
    for row in rows {
        let cells: Vec<String> =
            header.iter().map(|h| row.iter().find(|(c, _)| c == h).map_or(String::new(), |(_, v)| v.clone())).collect();
        text += &(cells.join(",") + "\n");
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `days` of rows `step_min` apart from Monday 8 July 2013, 00:00, with a switch `ac` that the
/// occupant (seen on every other row) sets as `rule` says of the row before — its hour and its
/// outdoor temperature — and some weather that has nothing to do with it except the temperature.
fn home_log(days: usize, step_min: usize, seed: u64, rule: impl Fn(f64, f64) -> Option<bool>) -> Vec<Row> {
    let mut noise = Noise(seed);
    let mut ac = false;
    let start = chrono::NaiveDate::from_ymd_opt(2013, 7, 8).unwrap().and_hms_opt(0, 0, 0).unwrap();
    let mut rows = Vec::new();
    let mut day_offset = 0.0;
    for k in 0..days * 24 * 60 / step_min {
        let secs = (k * step_min * 60) as f64;
        let time = start + chrono::TimeDelta::seconds(secs as i64);
        let hour = f64::from(chrono::Timelike::num_seconds_from_midnight(&time.time())) / 3600.0;
        // A warm afternoon and a cool night, a little warmer or cooler each day.
        if k % (24 * 60 / step_min) == 0 {
            day_offset = 4.0 * (noise.next() - 0.5);
        }
        let outdoor_c = 24.0 + day_offset + 6.0 * (TAU * (hour - 9.0) / 24.0).sin() + 2.0 * (noise.next() - 0.5);
        let seen = k % 2 == 0;
        rows.push(vec![
            ("time_secs", format!("{secs:.1}")),
            ("local_time", time.format("%Y-%m-%dT%H:%M:%S").to_string()),
            ("outdoor_c", format!("{outdoor_c:.2}")),
            ("humidity_pct", format!("{:.1}", 40.0 + 50.0 * noise.next())),
            ("wind_mps", format!("{:.2}", 8.0 * noise.next())),
            ("rain_mm", if noise.next() < 0.1 { "0.4".into() } else { "0".into() }),
            ("occupant_seen", u8::from(seen).to_string()),
            ("occupant_x_m", if seen { "1.0".into() } else { String::new() }),
            ("occupant_y_m", if seen { "2.0".into() } else { String::new() }),
            ("ac", if ac { "on".into() } else { "off".into() }),
            ("ac_confidence", "1.0".into()),
            ("cue:co2_ppm", format!("{:.0}", 400.0 + 600.0 * noise.next())),
        ]);
        if let Some(on) = rule(hour, outdoor_c) {
            ac = on;
        }
    }
    rows
}

/// The AC by the weather: on above 27 °C outside, off below 22 °C.
fn by_the_weather(_hour: f64, outdoor_c: f64) -> Option<bool> {
    if outdoor_c > 27.0 {
        Some(true)
    } else if outdoor_c < 22.0 {
        Some(false)
    } else {
        None
    }
}

const ALL: [&str; 12] = [
    "time_secs",
    "local_time",
    "outdoor_c",
    "humidity_pct",
    "wind_mps",
    "rain_mm",
    "occupant_seen",
    "occupant_x_m",
    "occupant_y_m",
    "ac",
    "ac_confidence",
    "cue:co2_ppm",
];

fn learn(path: &std::path::Path, method: Method, config: &LearnConfig) -> LearnReport {
    let (names, records) = read_observations(path).unwrap();
    let mut learner = Learner::new(&names);
    learner.observe(&records);
    learner.learn(method, config).unwrap()
}

fn cluster_names(report: &LearnReport) -> Vec<String> {
    report.clusters.iter().filter(|c| c.kind == "cue").flat_map(|c| c.members.clone()).collect()
}

#[test]
fn every_weather_column_is_optional_and_each_missing_one_is_said() {
    let dir = tempdir().unwrap();
    let rows = home_log(6, 30, 1, by_the_weather);
    let always_all =
        LearnConfig { cues: DerivedCues { select: false, ..DerivedCues::default() }, ..LearnConfig::default() };
    for (name, dropped) in [
        ("no_wind.csv", vec!["wind_mps"]),
        ("no_rain.csv", vec!["rain_mm"]),
        ("temperature_only.csv", vec!["humidity_pct", "wind_mps", "rain_mm", "cue:co2_ppm"]),
    ] {
        let header: Vec<&str> = ALL.iter().copied().filter(|c| !dropped.contains(c)).collect();
        let path = write_log(dir.path(), name, &header, &rows);
        let report = learn(&path, Method::Irl, &always_all);
        let clusters = cluster_names(&report);
        let cues = ["outdoor_c", "humidity_pct", "wind_mps", "rain_mm", "cue:co2_ppm"];
        for cue in header.iter().filter(|c| cues.contains(c)) {
            let cue = cue.trim_start_matches("cue:");
            assert!(report.cues.iter().any(|c| c == cue), "{name}: {cue} in {:?}", report.cues);
            assert!(clusters.iter().any(|c| c == cue), "{name}: a cluster of {cue} in {clusters:?}");
        }
        for gone in dropped.iter().filter(|c| !c.starts_with("cue:")) {
            assert!(!report.cues.iter().any(|c| c == gone), "{name}: {gone} learned from nothing");
            assert!(
                report.warnings.iter().any(|w| w.starts_with(&format!("{gone}: no value"))),
                "{name}: a warning about {gone} in {:?}",
                report.warnings
            );
        }
        // The outdoor temperature decides this occupant: the model has cuts in it.
        let outdoor = report.clusters.iter().find(|c| c.name == "outdoor_c").unwrap();
        assert!(!outdoor.edges.is_empty(), "{name}: {outdoor:?}");
    }
    // A column given but empty throughout is warned about too.
    let mut empty = rows.clone();
    for row in &mut empty {
        row.retain(|(c, _)| *c != "wind_mps");
    }
    let path = write_log(dir.path(), "empty_wind.csv", &ALL, &empty);
    let output =
        habitbot().args(["learn", "--log"]).arg(&path).arg("--out").arg(dir.path().join("m.json")).output().unwrap();
    assert!(output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("warning") && stderr.contains("wind_mps: no value in any row"), "{stderr}");
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("m.json")).unwrap()).unwrap();
    assert!(written["warnings"].to_string().contains("wind_mps"), "{}", written["warnings"]);
}

#[test]
fn cue_columns_and_derived_cues_are_learned_from_and_can_be_switched_off() {
    let dir = tempdir().unwrap();
    // The CO₂ column between the fixed columns and the object's.
    let header = [&ALL[..9], &["cue:co2_ppm", "ac", "ac_confidence"]].concat();
    let path = write_log(dir.path(), "home.csv", &header, &home_log(6, 30, 2, by_the_weather));
    let all = LearnConfig { cues: DerivedCues { select: false, ..DerivedCues::default() }, ..LearnConfig::default() };
    let report = learn(&path, Method::Irl, &all);
    for cue in ["co2_ppm", "time_of_day_sin", "time_of_day_cos", "weekend", "occupant_seen"] {
        assert!(report.cues.iter().any(|c| c == cue), "{cue} in {:?}", report.cues);
        assert!(cluster_names(&report).iter().any(|c| c == cue), "{cue} clustered");
    }
    let off = DerivedCues { time_of_day: false, weekday: false, presence: false, select: false };
    let report = learn(&path, Method::Irl, &LearnConfig { cues: off, ..LearnConfig::default() });
    assert!(report.cues.iter().any(|c| c == "co2_ppm"));
    for cue in ["time_of_day_sin", "time_of_day_cos", "weekend", "occupant_seen"] {
        assert!(!report.cues.iter().any(|c| c == cue), "{cue} is off: {:?}", report.cues);
    }
}

#[test]
fn a_habit_of_the_clock_is_caught_with_the_derived_cues_and_missed_without() {
    // On from 19:00 until 07:00, whatever the weather.
    let by_the_clock = |hour: f64, _: f64| Some(!(7.0..19.0).contains(&hour));
    let dir = tempdir().unwrap();
    let path = write_log(dir.path(), "clock.csv", &ALL, &home_log(14, 30, 3, by_the_clock));
    let (names, records) = read_observations(&path).unwrap();
    let split = 10.0 * 86_400.0;
    let mut learner = Learner::new(&names);
    learner.observe(&records.iter().filter(|r| r.time_secs < split).cloned().collect::<Vec<_>>());
    let chosen = learner.learn(Method::Irl, &LearnConfig::default()).unwrap();
    let off = DerivedCues { time_of_day: false, weekday: false, presence: false, select: false };
    let weather_only = learner.learn(Method::Irl, &LearnConfig { cues: off, ..LearnConfig::default() }).unwrap();
    // The choice on the training days' last quarter took the clock.
    assert!(chosen.cues.iter().any(|c| c == "time_of_day_cos"), "{:?} from {:?}", chosen.cues, chosen.cue_choices);
    let with = score_on_behaviour(&chosen.model, &names, &records, split, Pairs::All).judge;
    let without = score_on_behaviour(&weather_only.model, &names, &records, split, Pairs::All).judge;
    // Four held-out days, two switches a day; the pairs from row 480 (day 10) to row 670: 191,
    // and 96 of them begin on a row that saw the occupant (every other row, the even ones).
    assert_eq!((with.changes, without.changes, with.pairs), (8, 8, 191));
    let seen = score_on_behaviour(&chosen.model, &names, &records, split, Pairs::OccupantSeen).judge;
    assert_eq!(seen.pairs, 96);
    assert!(with.caught >= 6, "{with:?}");
    assert!(with.balanced_accuracy >= 0.8, "{with:?}");
    assert!(
        without.balanced_accuracy < with.balanced_accuracy - 0.2,
        "weather only {without:?}, with the clock {with:?}"
    );
}

/// A log of a door that the occupant opens above 25 °C and shuts below, judged by hand.
fn door_log(temps_and_doors: &[(f64, &str)]) -> Vec<Row> {
    temps_and_doors
        .iter()
        .enumerate()
        .map(|(k, (outdoor_c, door))| {
            vec![
                ("time_secs", format!("{:.1}", k as f64 * 1800.0)),
                ("outdoor_c", format!("{outdoor_c:.1}")),
                ("occupant_seen", "1".into()),
                ("door", (*door).to_string()),
                ("door_confidence", "1.0".into()),
            ]
        })
        .collect()
}

#[test]
fn scoring_on_behaviour_and_deciding_need_no_truth() {
    let dir = tempdir().unwrap();
    let header = ["time_secs", "outdoor_c", "occupant_seen", "door", "door_confidence"];
    // Training: the door follows the temperature a patrol later, every way round, many times.
    let cycle = [(20.0, "closed"), (30.0, "closed"), (30.0, "open"), (30.0, "open"), (20.0, "open"), (20.0, "closed")];
    let training: Vec<(f64, &str)> = cycle.iter().copied().cycle().take(60).collect();
    let train = write_log(dir.path(), "train.csv", &header, &door_log(&training));
    // The held-out log, judged by hand (the tree opens above 25 °C and shuts below):
    // (0→1) 30 closed: disagreeable, opened — caught, the change right;
    // (1→2) 30 open: agreeable, kept; (2→3) 30 open: agreeable, kept (the weather turns);
    // (3→4) 20 open: disagreeable, but kept — a false alarm, a wrong change;
    // (4→5) 20 open: disagreeable, shut — caught, right; (5→6) 20 closed: agreeable, kept.
    let held_out = [
        (30.0, "closed"),
        (30.0, "open"),
        (30.0, "open"),
        (20.0, "open"),
        (20.0, "open"),
        (20.0, "closed"),
        (30.0, "closed"),
    ];
    let test = write_log(dir.path(), "test.csv", &header, &door_log(&held_out));
    let model = dir.path().join("tree.json");
    let learned = habitbot()
        .args(["learn", "--method", "decision-tree", "--log"])
        .arg(&train)
        .arg("--out")
        .arg(&model)
        .output()
        .unwrap();
    assert!(learned.status.success(), "{}", String::from_utf8_lossy(&learned.stderr));
    // It says what it grew, not an IRL margin: the door, the one setting, seen both ways.
    let said = String::from_utf8_lossy(&learned.stderr);
    assert!(said.contains("a tree for 1 of 1 setting clusters") && !said.contains("margin"), "{said}");
    let output = habitbot().args(["score", "--model"]).arg(&model).arg("--log").arg(&test).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let score: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let close = |v: &serde_json::Value, expected: f64| (v.as_f64().unwrap() - expected).abs() < 1e-12;
    let judge = &score["judge"];
    assert_eq!([&judge["pairs"], &judge["changes"], &judge["caught"], &judge["false_alarms"]], [6, 2, 2, 1]);
    // Right: 2 caught + 3 kept of 6; recalls 2/2 and 3/4.
    assert!(close(&judge["accuracy"], 5.0 / 6.0) && close(&judge["balanced_accuracy"], 0.875), "{judge}");
    let act = &score["act"];
    assert_eq!([&act["pairs"], &act["changes"], &act["changes_right"], &act["wrong_changes"]], [6, 2, 2, 1]);
    assert!(close(&act["accuracy"], 5.0 / 6.0) && close(&act["balanced_accuracy"], 0.875), "{act}");
    // Nothing changed on 4 of the 6 pairs, so the majority is "nothing", and so is persistence:
    // right on the 4 kept pairs, no change caught; recalls 0 and 1.
    for reference in ["majority", "persistence"] {
        for part in ["judge", "act"] {
            let r = &score["reference"][reference][part];
            assert!(close(&r["accuracy"], 4.0 / 6.0) && close(&r["balanced_accuracy"], 0.5), "{reference} {part}: {r}");
        }
        assert_eq!(score["reference"][reference]["judge"]["caught"], 0);
    }
    // decide: one line per row; the rows the pairs above found disagreeable, and what to do.
    let output = habitbot().args(["decide", "--model"]).arg(&model).arg("--log").arg(&test).output().unwrap();
    assert!(output.status.success());
    let lines: Vec<serde_json::Value> =
        String::from_utf8_lossy(&output.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 7);
    let agreeable: Vec<bool> = lines.iter().map(|l| l["agreeable"].as_bool().unwrap()).collect();
    assert_eq!(agreeable, [false, true, true, false, false, true, false]);
    assert_eq!(lines[0]["changes"], serde_json::json!([{ "object": "door", "state": "open" }]));
    assert_eq!(lines[3]["changes"], serde_json::json!([{ "object": "door", "state": "closed" }]));
    assert!(lines[0]["gain"].is_null(), "a tree ranks nothing");
    assert_eq!(lines[1]["time_secs"], 1800.0);
    assert!(!String::from_utf8_lossy(&output.stderr).contains("no value in any row"));
    // A log whose feed gives no temperature: the tree still answers, but says what it took as
    // usual instead of assuming it silently.
    let blind: Vec<Row> = door_log(&held_out)
        .into_iter()
        .map(|row| row.into_iter().map(|(c, v)| (c, if c == "outdoor_c" { String::new() } else { v })).collect())
        .collect();
    let blind = write_log(dir.path(), "blind.csv", &header, &blind);
    let output = habitbot().args(["decide", "--model"]).arg(&model).arg("--log").arg(&blind).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let said = String::from_utf8_lossy(&output.stderr);
    assert!(said.contains("outdoor_c: no value in any row; the habit reads it, taken as its usual"), "{said}");
    assert_eq!(String::from_utf8_lossy(&output.stdout).lines().count(), 7);
    // Without a pair to score, the error says why.
    let output = habitbot()
        .args(["score", "--model"])
        .arg(&model)
        .arg("--log")
        .arg(&test)
        .args(["--from-day", "5"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("no two consecutive rows from day 5"));
}

/// The schedule reference, worked by hand. Three rows a day (17:30, 18:00, 18:30) on Monday
/// 5 January 2026, Tuesday, Wednesday, Thursday and Saturday; the AC off at 17:30 and switched
/// on by 18:00, except on Thursday, when it stays off.
#[test]
fn the_schedule_reference_repeats_what_the_occupant_did_at_that_time_on_two_earlier_days() {
    let days = [(5, true), (6, true), (7, true), (8, false), (10, true)];
    let mut rows: Vec<Row> = Vec::new();
    for (day, switched) in days {
        for (k, (clock, on)) in [("17:30", false), ("18:00", switched), ("18:30", switched)].into_iter().enumerate() {
            let secs = f64::from(day - 5) * 86_400.0 + 63_000.0 + 1_800.0 * k as f64;
            rows.push(vec![
                ("time_secs", format!("{secs:.1}")),
                ("local_time", format!("2026-01-{day:02}T{clock}:00")),
                ("occupant_seen", "1".into()),
                ("ac", if on { "on" } else { "off" }.into()),
                ("ac_confidence", "1.0".into()),
            ]);
        }
    }
    let dir = tempdir().unwrap();
    let path =
        write_log(dir.path(), "ac.csv", &["time_secs", "local_time", "occupant_seen", "ac", "ac_confidence"], &rows);
    let (names, records) = read_observations(&path).unwrap();
    let mut learner = Learner::new(&names);
    learner.observe(&records[..6]);
    let model = learner.learn(Method::BaselineExact, &LearnConfig::default()).unwrap().model;
    // From Wednesday 17:30 on, 8 pairs, the occupant changing the AC across 3 of them.
    let score = score_on_behaviour(&model, &names, &records, 2.0 * 86_400.0 + 63_000.0, Pairs::All);
    let schedule = score.reference.schedule;
    // The schedule learned from the days before each pair's second row (weekdays and weekend
    // days apart; a change is in it once made on two such days within 30 minutes):
    // Wed 17:30→18:00: "on at 18:00" (Mon, Tue) — switches on: caught, the change right;
    // Wed 18:00→18:30: nothing scheduled in (18:00, 18:30] — kept, right;
    // Wed 18:30→Thu 17:30: "off at 17:30" (Tue, Wed) — switches off: caught, right;
    // Thu 17:30→18:00: "on at 18:00" (Mon–Wed), the occupant kept it off — a false alarm;
    // Thu 18:00→18:30: kept, right; Thu 18:30→Sat 17:30: no earlier weekend day — kept, right;
    // Sat 17:30→18:00: the occupant switched on, nothing scheduled yet — missed;
    // Sat 18:00→18:30: kept, right.
    assert_eq!(
        [schedule.judge.pairs, schedule.judge.changes, schedule.judge.caught, schedule.judge.false_alarms],
        [8, 3, 2, 1]
    );
    assert_eq!([schedule.act.changes_right, schedule.act.wrong_changes], [2, 1]);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // Right: 2 caught and 4 kept of 8; recalls 2/3 and 4/5.
    assert!(close(schedule.judge.accuracy, 0.75) && close(schedule.judge.balanced_accuracy, (2.0 / 3.0 + 0.8) / 2.0));
    assert!(close(schedule.act.accuracy, 0.75) && close(schedule.act.balanced_accuracy, (2.0 / 3.0 + 0.8) / 2.0));
    // Persistence on the same pairs catches nothing.
    assert_eq!(score.reference.persistence.judge.caught, 0);
    // Without local_time there is no time of day, and the schedule changes nothing.
    let no_clock: Vec<Row> = rows.iter().map(|r| r.iter().filter(|c| c.0 != "local_time").cloned().collect()).collect();
    let path = write_log(dir.path(), "no_clock.csv", &["time_secs", "occupant_seen", "ac", "ac_confidence"], &no_clock);
    let (names, records) = read_observations(&path).unwrap();
    let score = score_on_behaviour(&model, &names, &records, 2.0 * 86_400.0 + 63_000.0, Pairs::All);
    assert_eq!(score.reference.schedule, score.reference.persistence);
}

#[test]
fn the_discount_is_counted_in_time_whatever_the_rows_spacing() {
    let discount = DiscountConfig::default();
    // 0.81 per hour over 2 hours: 0.9 per half-hour patrol for 4, 0.81 per hourly reading for 2.
    let half = discount.per_step(0.5);
    assert!((half.gamma - 0.9).abs() < 1e-12 && half.horizon == 4, "{half:?}");
    let hourly = discount.per_step(1.0);
    assert!((hourly.gamma - 0.81).abs() < 1e-12 && hourly.horizon == 2, "{hourly:?}");
    let dir = tempdir().unwrap();
    let path = write_log(dir.path(), "hourly.csv", &ALL, &home_log(6, 60, 4, by_the_weather));
    let report = learn(&path, Method::Irl, &LearnConfig::default());
    let habitbot::habits::Learned::Irl(model) = &report.model else { panic!("IRL") };
    assert_eq!((model.discount.horizon, model.discount.step_hours), (2, 1.0));
}

#[test]
fn a_real_homes_header_is_checked_column_by_column() {
    let dir = tempdir().unwrap();
    for (header, row, message) in [
        ("time_secs,outdoor_c,outdoor_c,ac,ac_confidence", "0,20,20,on,1", "column \"outdoor_c\" appears twice"),
        ("time_secs,cue:,ac,ac_confidence", "0,1,on,1", "column 2 is \"cue:\" without a name"),
        (
            "time_secs,cue:co2_ppm,ac,ac_confidence",
            "0,lots,on,1",
            "row 2, column cue:co2_ppm: \"lots\" is not a number",
        ),
        ("time_secs,temperature,ac,ac_confidence", "0,20,on,1", "name it \"cue:temperature\""),
        ("time_secs,occupant_seen,ac,ac_confidence", "0,2,on,1", "column occupant_seen: \"2\" is not 0 or 1"),
    ] {
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, format!("{header}\n{row}\n")).unwrap();
        let output = habitbot()
            .args(["learn", "--log"])
            .arg(&path)
            .arg("--out")
            .arg(dir.path().join("m.json"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("bad.csv") && stderr.contains(message), "{message} in {stderr}");
    }
    for (header, rows, message) in [
        // Rows out of time order.
        ("time_secs,ac,ac_confidence", "0,on,1\n1800,on,1\n900,off,1", "row 4: time_secs 900 does not come after"),
        // A cue named like a derived cue, or like a fixed column: two dimensions of one name.
        ("time_secs,cue:weekend,ac,ac_confidence", "0,1,on,1", "column \"weekend\" appears twice"),
        ("time_secs,outdoor_c,cue:outdoor_c,ac,ac_confidence", "0,20,20,on,1", "column \"outdoor_c\" appears twice"),
    ] {
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, format!("{header}\n{rows}\n")).unwrap();
        let err = read_observations(&path).unwrap_err().to_string();
        assert!(err.contains("bad.csv") && err.contains(message), "{message} in {err}");
    }
    // A presence sensor says who is in, not where: seen without a place is seen, and a log of
    // it is learned from (the agreeable samples need the occupant seen).
    let rows: Vec<Row> = home_log(6, 30, 5, by_the_weather)
        .into_iter()
        .map(|row| row.into_iter().filter(|(c, _)| !c.starts_with("occupant_") || *c == "occupant_seen").collect())
        .collect();
    let header: Vec<&str> = ALL.iter().copied().filter(|c| *c != "occupant_x_m" && *c != "occupant_y_m").collect();
    let path = write_log(dir.path(), "presence.csv", &header, &rows);
    let (_, records) = read_observations(&path).unwrap();
    assert!(records[0].occupant.is_some() && records[1].occupant.is_none());
    let report = learn(&path, Method::Irl, &LearnConfig::default());
    assert!(report.samples.agreeable > 100, "{:?}", report.samples);
    // Places without an `occupant_seen` column: seen where a place is given.
    let header: Vec<&str> = ALL.iter().copied().filter(|c| *c != "occupant_seen").collect();
    let path = write_log(dir.path(), "places.csv", &header, &home_log(1, 30, 6, by_the_weather));
    let (_, records) = read_observations(&path).unwrap();
    assert!(records[0].occupant.is_some() && records[1].occupant.is_none());
}
