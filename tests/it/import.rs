//! `habitbot import`: a home's own history (Home Assistant, CASAS events) as an observation log
//! the learner reads; every change kept, and each bad input refused by name.

use std::collections::HashMap;

use habitbot::obslog::read_observations;

use crate::support::{habitbot, repo, tempdir};

/// Runs `habitbot import` in the repository: (exit code, stdout, stderr).
fn import(args: &[&str]) -> (Option<i32>, String, String) {
    let out = habitbot().arg("import").args(args).current_dir(repo("")).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The log's rows as maps of column → cell.
fn rows(path: &std::path::Path) -> Vec<HashMap<String, String>> {
    csv::Reader::from_path(path).unwrap().deserialize().map(Result::unwrap).collect()
}

#[test]
fn a_home_assistant_history_becomes_a_log_with_a_row_at_each_change() {
    let dir = tempdir().unwrap();
    let out = dir.path().join("obs.csv");
    let (code, stdout, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        "tests/fixtures/import/home_assistant.toml",
        "--every",
        "30m",
        "--out",
        out.to_str().unwrap(),
        "tests/fixtures/import/home_assistant.csv",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // By hand from the fixture: changes 06:00–13:40 UTC; the grid 06:00, 06:30, … 14:00 (17
    // rows); the door changes twice between 08:00 and 08:30 (08:10, 08:20): a row at each, 19
    // rows. Its other changes (12:05, 13:00, 13:40) and the AC's (09:15, 11:45) are one to an
    // interval, and show between the grid's rows. light.hall is not mapped.
    assert_eq!(report["grid_rows"], 17);
    assert_eq!(report["rows"], 19);
    assert_eq!(report["entities_not_mapped"], 1);
    assert_eq!(report["changes_read"], 18);
    // The door: off, on 08:10, off 08:20, on 12:05, unavailable 13:00, on 13:40 — three changes
    // (unavailable is no state); the grid alone sees one (off at 12:00, on at 12:30; unknown at
    // 13:00 and 13:30, on at 14:00): the flip between 08:00 and 08:30 is the two it would lose.
    let door = &report["objects"][0];
    assert_eq!(door["name"], "front_door");
    assert_eq!((door["changes"].as_u64(), door["between_grid_instants"].as_u64()), (Some(3), Some(2)));
    assert_eq!(door["shortest_gap_secs"], 600.0);
    assert!(stderr.contains("front_door: 2 of its 3 changes fall between two instants of the 30m grid"), "{stderr}");
    let ac = &report["objects"][1];
    assert_eq!((ac["changes"].as_u64(), ac["between_grid_instants"].as_u64()), (Some(2), Some(0)));

    let log = rows(&out);
    assert_eq!(log.len(), 19);
    let at = |secs: &str| log.iter().find(|r| r["time_secs"] == secs).unwrap_or_else(|| panic!("no row at {secs}"));
    // 08:10 UTC, 2 h 10 min after the first row: the door open, read for certain; Berlin's
    // summer clock is UTC + 2.
    let opened = at("7800.000");
    assert_eq!((opened["front_door"].as_str(), opened["front_door_confidence"].as_str()), ("open", "1.000"));
    assert_eq!(opened["local_time"], "2024-07-01T10:10:00");
    assert_eq!((opened["outdoor_c"].as_str(), opened["occupant_seen"].as_str()), ("21.5", "1"));
    assert_eq!(opened["cue:co2_ppm"], "612");
    assert_eq!(at("8400.000")["front_door"], "closed");
    // The climate entity's mode `cool` is the AC on; `unknown` and `unavailable` are missing.
    assert_eq!(at("12600.000")["living_room_ac"], "on"); // 09:30
    assert_eq!(at("14400.000")["outdoor_c"], ""); // 10:00
    assert_eq!(at("16200.000")["occupant_seen"], "0"); // 10:30, at work
    let gone = at("25200.000"); // 13:00
    assert_eq!((gone["front_door"].as_str(), gone["front_door_confidence"].as_str()), ("", ""));
    assert_eq!(at("28800.000")["front_door"], "open"); // 14:00, the last state in a row
    // The learner reads it as it reads a patrol's log.
    let (objects, records) = read_observations(&out).unwrap();
    assert_eq!(objects, ["front_door", "living_room_ac"]);
    assert_eq!(records.len(), 19);
    assert!(records.windows(2).all(|w| w[0].time_secs < w[1].time_secs));
}

#[test]
fn local_time_is_the_home_s_clock_across_the_change_to_summer_time() {
    // Berlin goes from UTC + 1 to UTC + 2 at 01:00 UTC on 31 March 2024 (02:00 → 03:00 local).
    let dir = tempdir().unwrap();
    let history = dir.path().join("h.csv");
    std::fs::write(
        &history,
        "entity_id,state,last_changed\nswitch.fan,on,2024-03-31T00:30:00Z\nswitch.fan,off,2024-03-31T02:00:00Z\n",
    )
    .unwrap();
    let mapping = dir.path().join("m.toml");
    std::fs::write(&mapping, "time_zone = \"Europe/Berlin\"\n[objects]\nfan = \"switch.fan\"\n").unwrap();
    let out = dir.path().join("obs.csv");
    let (code, _, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        mapping.to_str().unwrap(),
        "--every",
        "30m",
        "--out",
        out.to_str().unwrap(),
        history.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let log = rows(&out);
    let local: Vec<&str> = log.iter().map(|r| r["local_time"].as_str()).collect();
    // 00:30, 01:00, 01:30 and 02:00 UTC: 01:30 in winter, then 03:00, 03:30, 04:00 in summer.
    assert_eq!(local, ["2024-03-31T01:30:00", "2024-03-31T03:00:00", "2024-03-31T03:30:00", "2024-03-31T04:00:00"]);
    let secs: Vec<&str> = log.iter().map(|r| r["time_secs"].as_str()).collect();
    assert_eq!(secs, ["0.000", "1800.000", "3600.000", "5400.000"]);
}

#[test]
fn the_json_history_s_attributes_and_casas_events_are_read() {
    let dir = tempdir().unwrap();
    let out = dir.path().join("obs.csv");
    let (code, _, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        "tests/fixtures/import/home_assistant_json.toml",
        "--every",
        "1h",
        "--out",
        out.to_str().unwrap(),
        "tests/fixtures/import/home_assistant.json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let log = rows(&out);
    // 06:00 … 09:00 on the grid (the AC's one change to cool, at 07:40, shows at 08:00).
    assert_eq!(log.len(), 4);
    assert_eq!(log[1]["living_room_thermometer"], "27.00"); // 07:00: the attribute changed
    assert_eq!((log[2]["living_room_ac"].as_str(), log[2]["living_room_thermometer"].as_str()), ("on", "27.50"));
    // The weather's 08:00 state (minimal_response) has no attributes: the last ones hold until
    // the 09:00 state gives new ones.
    assert_eq!((log[2]["outdoor_c"].as_str(), log[2]["humidity_pct"].as_str()), ("24.1", "61"));
    assert_eq!((log[3]["outdoor_c"].as_str(), log[3]["humidity_pct"].as_str()), ("19.5", "88"));

    let out = dir.path().join("casas.csv");
    let (code, _, stderr) = import(&[
        "--from",
        "events",
        "--mapping",
        "tests/fixtures/import/casas.toml",
        "--every",
        "30m",
        "--out",
        out.to_str().unwrap(),
        "tests/fixtures/import/casas.txt",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let log = rows(&out);
    let door: Vec<(&str, &str)> = log
        .iter()
        .map(|r| (r["local_time"].as_str(), r["front_door"].as_str()))
        .filter(|(_, d)| !d.is_empty())
        .collect();
    // The events are the home's clock (Pacific, UTC − 7 in November before the 7th): read back
    // as written.
    // Opened and shut within one interval: a row at each; then the grid to 09:00 (the last
    // event, 08:45, is the hall's temperature).
    assert_eq!(
        door,
        [
            ("2010-11-04T08:01:12", "open"),
            ("2010-11-04T08:01:40", "closed"),
            ("2010-11-04T08:30:00", "closed"),
            ("2010-11-04T09:00:00", "closed")
        ]
    );
}

#[test]
fn the_suggested_mapping_maps_the_history_s_objects_and_presence_and_imports() {
    let (code, stdout, stderr) =
        import(&["--from", "home-assistant", "--suggest-mapping", "tests/fixtures/import/home_assistant.csv"]);
    assert_eq!(code, Some(0), "{stderr}");
    let mapping: toml::Value = toml::from_str(&stdout).unwrap();
    assert_eq!(mapping["objects"]["front_door"].as_str(), Some("binary_sensor.front_door"));
    assert_eq!(mapping["objects"]["living_room"].as_str(), Some("climate.living_room"));
    assert_eq!(mapping["columns"]["occupant_seen"].as_str(), Some("person.alice"));
    assert_eq!(mapping["columns"]["outdoor_c"].as_str(), Some("sensor.outdoor_temperature"));
    assert_eq!(mapping["columns"]["cue:kitchen_co2"].as_str(), Some("sensor.kitchen_co2"));
    // As printed, it imports.
    let dir = tempdir().unwrap();
    let path = dir.path().join("m.toml");
    std::fs::write(&path, &stdout).unwrap();
    let out = dir.path().join("obs.csv");
    let (code, _, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "tests/fixtures/import/home_assistant.csv",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
}

/// Imports the fixture's history with `history` (its text) and `mapping` in place of the
/// fixture's: the exit code and stderr, and whether `out`, written before, is as it was.
fn refused(history: &str, mapping: &str) -> (Option<i32>, String, bool) {
    let dir = tempdir().unwrap();
    let (h, m, out) = (dir.path().join("history.csv"), dir.path().join("mapping.toml"), dir.path().join("obs.csv"));
    std::fs::write(&h, history).unwrap();
    std::fs::write(&m, mapping).unwrap();
    std::fs::write(&out, "an earlier log\n").unwrap();
    let (code, _, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        m.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        h.to_str().unwrap(),
    ]);
    let kept = std::fs::read_to_string(&out).unwrap() == "an earlier log\n";
    let partial = dir.path().join("obs.csv.partial").exists();
    (code, stderr, kept && !partial)
}

#[test]
fn each_bad_input_is_refused_in_one_line_naming_file_line_and_entity() {
    let header = "entity_id,state,last_changed\n";
    let door = "time_zone = \"UTC\"\n[objects]\nfront_door = \"binary_sensor.front_door\"\n";
    let good = format!("{header}binary_sensor.front_door,off,2024-07-01T06:00:00Z\n");
    let cases: [(String, String, &str); 6] = [
        // An entity the mapping names that the history lacks.
        (
            good.clone(),
            format!("{door}back_door = \"binary_sensor.back_door\"\n"),
            "mapping.toml: back_door reads binary_sensor.back_door, which the history does not hold (1 entities: binary_sensor.front_door)",
        ),
        // A state no rule reads.
        (
            format!("{good}binary_sensor.front_door,jammed,2024-07-01T07:00:00Z\n"),
            door.into(),
            "history.csv: line 3: binary_sensor.front_door: state \"jammed\" is not one a door reads",
        ),
        // Times out of order within an entity.
        (
            format!("{good}binary_sensor.front_door,on,2024-07-01T05:00:00Z\n"),
            door.into(),
            "history.csv: line 3: binary_sensor.front_door: 2024-07-01T05:00:00+00:00 is before its change at 2024-07-01T06:00:00+00:00 (line 2",
        ),
        // A time without a zone.
        (
            format!("{header}binary_sensor.front_door,on,2024-07-01 06:00:00\n"),
            door.into(),
            "history.csv: line 2: binary_sensor.front_door: \"2024-07-01 06:00:00\" has no zone",
        ),
        // A file that is not the format named.
        (
            "time,door\n06:00,open\n".into(),
            door.into(),
            "history.csv: not a Home Assistant history CSV: its header must name entity_id, state and last_changed",
        ),
        // A time zone that is none.
        (
            good.clone(),
            door.replace("UTC", "Mars/Olympus"),
            "mapping.toml: time_zone: \"Mars/Olympus\" is not an IANA time zone",
        ),
    ];
    for (history, mapping, expected) in cases {
        let (code, stderr, kept) = refused(&history, &mapping);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains(expected), "expected {expected:?} in {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
        assert!(kept, "the earlier log must stay as it was: {expected}");
    }
}

#[test]
fn the_commented_example_mapping_loads() {
    let mapping = habitbot::obslog::import::Mapping::load(&repo("assets/import/home_assistant_mapping.toml")).unwrap();
    let names: Vec<&str> = mapping.columns.iter().map(|(name, _, _)| name.as_str()).collect();
    // The fixed columns in the log's order, the cues, then the objects by name.
    assert_eq!(
        names,
        [
            "outdoor_c",
            "humidity_pct",
            "occupant_seen",
            "cue:co2_ppm",
            "bedroom_window",
            "front_door",
            "living_room_ac",
            "living_room_thermometer"
        ]
    );
}

/// Writes `records` (a log's rows, objects named `objects`) as a Home Assistant history CSV: each
/// column an entity, a line wherever its value changes, at the row's local time in New York as
/// UTC; an empty cell is `unavailable`.
#[cfg(feature = "sim")]
fn as_home_assistant(objects: &[String], records: &[habitbot::obslog::ObservationRecord], path: &std::path::Path) {
    use chrono::TimeZone;
    let mut last: HashMap<String, String> = HashMap::new();
    let mut lines = vec!["entity_id,state,last_changed".to_string()];
    for record in records {
        let local = record.local_time.unwrap();
        let utc =
            chrono_tz::America::New_York.from_local_datetime(&local).single().unwrap().with_timezone(&chrono::Utc);
        let number = |v: Option<f32>| v.map_or("unavailable".to_string(), |v| format!("{v}"));
        let mut states: Vec<(String, String)> = habitbot::obslog::Weather::COLUMNS
            .iter()
            .enumerate()
            .map(|(i, name)| (format!("sensor.{name}"), number(record.weather.value(i))))
            .collect();
        states.push(("person.occupant".into(), if record.occupant.is_some() { "home" } else { "not_home" }.into()));
        for (name, percept) in &record.objects {
            debug_assert!(objects.contains(name));
            let state = percept.as_ref().map_or("unavailable".to_string(), |p| p.text());
            states.push((
                format!("{}.{name}", if state.parse::<f32>().is_ok() { "sensor" } else { "input_select" }),
                state,
            ));
        }
        for (entity, state) in states {
            if last.get(&entity) != Some(&state) {
                lines.push(format!("{entity},{state},{}", utc.format("%Y-%m-%dT%H:%M:%S%.3fZ")));
                last.insert(entity, state);
            }
        }
    }
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[cfg(feature = "sim")]
#[test]
fn a_simulated_home_written_as_a_home_assistant_history_imports_back_to_its_own_log_and_habit() {
    use habitbot::{PatrolOptions, Scenario, run_patrol};
    let dir = tempdir().unwrap();
    let truth = dir.path().join("truth.csv");
    let scenario = Scenario::load(&repo("assets/scenarios/small_house.toml")).unwrap();
    let options =
        PatrolOptions { days: 3.0, recording: None, progress: false, truth: Some(truth.clone()), ..Default::default() };
    run_patrol(&scenario, &options, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let (objects, records) = read_observations(&truth).unwrap();
    let history = dir.path().join("history.csv");
    as_home_assistant(&objects, &records, &history);
    // The door's states are the log's own words (an input_select); the thermometer a sensor.
    let mut mapping = String::from("time_zone = \"America/New_York\"\n[objects]\n");
    for name in &objects {
        let (domain, kind) = if name == "thermometer" {
            ("sensor", "thermometer")
        } else if name.contains("door") {
            ("input_select", "door")
        } else {
            ("input_select", "switch")
        };
        mapping.push_str(&format!("{name} = {{ entity = \"{domain}.{name}\", kind = \"{kind}\" }}\n"));
    }
    mapping.push_str("[columns]\noccupant_seen = \"person.occupant\"\n");
    for name in habitbot::obslog::Weather::COLUMNS {
        mapping.push_str(&format!("{name} = \"sensor.{name}\"\n"));
    }
    let mapping_path = dir.path().join("mapping.toml");
    std::fs::write(&mapping_path, mapping).unwrap();
    let imported = dir.path().join("imported.csv");
    let (code, _, stderr) = import(&[
        "--from",
        "home-assistant",
        "--mapping",
        mapping_path.to_str().unwrap(),
        "--every",
        "30m",
        "--out",
        imported.to_str().unwrap(),
        history.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let (imported_objects, back) = read_observations(&imported).unwrap();
    let mut sorted = objects.clone();
    sorted.sort();
    assert_eq!(imported_objects, sorted);
    // The patrols start every 30 minutes on the home's clock, so the grid is theirs: row for row
    // the same times, states and weather (the history changes only at a row, so no row of its
    // own). Only the occupant's place is not in a history: seen, place unknown.
    assert_eq!(back.len(), records.len(), "the grid's rows against the patrols'");
    for (a, b) in records.iter().zip(&back) {
        assert_eq!(a.local_time, b.local_time);
        assert_eq!(a.time_secs - records[0].time_secs, b.time_secs);
        assert_eq!(a.weather, b.weather, "{:?}", a.local_time);
        assert_eq!(a.occupant.is_some(), b.occupant.is_some(), "{:?}", a.local_time);
        for (name, percept) in &a.objects {
            let other = b.objects.iter().find(|(n, _)| n == name).unwrap();
            assert_eq!(
                percept.as_ref().map(|p| p.text()),
                other.1.as_ref().map(|p| p.text()),
                "{name} at {:?}",
                a.local_time
            );
        }
    }
    // Learned from either, the habit decides the same at every row of the last day.
    let decide = |log: &std::path::Path, name: &str| -> String {
        let model = dir.path().join(format!("{name}.json"));
        let out =
            habitbot().args(["learn", "--log"]).arg(log).args(["--days", "2", "--out"]).arg(&model).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let out = habitbot()
            .args(["decide", "--model"])
            .arg(&model)
            .arg("--log")
            .arg(log)
            .args(["--from-day", "2"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let (own, from_history) = (decide(&truth, "own"), decide(&imported, "imported"));
    assert!(own.lines().count() >= 40, "{own}");
    assert_eq!(own.lines().count(), from_history.lines().count());
    // The same decisions; the gains to the solver's rounding (the logs' columns come in another
    // order, so its sums run in another order).
    for (a, b) in own.lines().zip(from_history.lines()) {
        let (a, b): (serde_json::Value, serde_json::Value) =
            (serde_json::from_str(a).unwrap(), serde_json::from_str(b).unwrap());
        assert_eq!(
            (&a["time_secs"], &a["agreeable"], &a["changes"]),
            (&b["time_secs"], &b["agreeable"], &b["changes"])
        );
        assert!((a["gain"].as_f64().unwrap() - b["gain"].as_f64().unwrap()).abs() < 1e-6, "{a} against {b}");
    }
}
