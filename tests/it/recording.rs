//! Recordings: readable by rerun's own tool, identical for the same seed, and still readable
//! after Ctrl-C.

use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::support::{habitbot, repo, rerun_cli};

fn record(scenario: &str, days: &str, rrd: &std::path::Path) {
    let status = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo(scenario))
        .args(["--days", days, "--rrd"])
        .arg(rrd)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn the_same_seed_gives_recordings_rerun_calls_equal() {
    let dir = crate::support::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    record("tests/fixtures/scenarios/unmapped_box.toml", "0.01", &a);
    record("tests/fixtures/scenarios/unmapped_box.toml", "0.01", &b);
    let verify = rerun_cli().args(["rrd", "verify"]).arg(&a).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stderr));
    let compare = rerun_cli().args(["rrd", "compare"]).arg(&a).arg(&b).output().unwrap();
    assert!(compare.status.success(), "{}", String::from_utf8_lossy(&compare.stderr));
}

#[test]
fn the_household_and_its_occupant_record_the_same_for_the_same_seed() {
    let dir = crate::support::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    // Three patrols of the small house on Monday night: the occupant is home and busy.
    record("assets/scenarios/small_house.toml", "0.05", &a);
    record("assets/scenarios/small_house.toml", "0.05", &b);
    let compare = rerun_cli().args(["rrd", "compare"]).arg(&a).arg(&b).output().unwrap();
    assert!(compare.status.success(), "{}", String::from_utf8_lossy(&compare.stderr));
}

#[test]
fn another_seed_gives_a_different_recording() {
    let dir = crate::support::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    record("tests/fixtures/scenarios/unmapped_box.toml", "0.01", &a);
    let status = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo("tests/fixtures/scenarios/unmapped_box.toml"))
        .args(["--days", "0.01", "--seed", "12", "--rrd"])
        .arg(&b)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let compare = rerun_cli().args(["rrd", "compare"]).arg(&a).arg(&b).output().unwrap();
    assert!(!compare.status.success(), "the comparison must be able to fail");
}

#[test]
fn an_interrupted_run_leaves_a_readable_recording() {
    let dir = crate::support::tempdir().unwrap();
    let rrd = dir.path().join("interrupted.rrd");
    let summary = dir.path().join("summary.json");
    let mut child = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo("assets/scenarios/small_house.toml"))
        .args(["--days", "20", "--rrd"])
        .arg(&rrd)
        .arg("--summary")
        .arg(&summary)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Let it write for a while, then Ctrl-C.
    let started = Instant::now();
    while std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0) < 100_000 && started.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(100));
    }
    let kill = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["interrupted"], true);
    assert!(json["sim_seconds"].as_f64().unwrap() < 20.0 * 86_400.0);
    let verify = rerun_cli().args(["rrd", "verify"]).arg(&rrd).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stderr));
}

#[test]
fn the_recording_holds_map_robot_lidar_path_objects_and_events() {
    let dir = crate::support::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    record("tests/fixtures/scenarios/unmapped_box.toml", "0.01", &rrd);
    let out = rerun_cli().args(["rrd", "print"]).arg(&rrd).output().unwrap();
    assert!(out.status.success());
    let listing = String::from_utf8_lossy(&out.stdout);
    for (entity, column) in [
        ("/world/map/grid", "GridMap:data"),
        ("/world/map/walls", "Boxes3D:half_sizes"),
        ("/world/obstacles", "Boxes3D:centers"),
        ("/world/robot", "Transform3D:translation"),
        ("/world/lidar", "Points3D:positions"),
        ("/world/estimate", "Transform3D:translation"),
        ("/world/localisation/particles", "Points3D:positions"),
        ("/world/localisation/covariance", "LineStrips3D:strips"),
        ("/world/trail", "LineStrips3D:strips"),
        ("/world/nav/path", "LineStrips3D:strips"),
        ("/world/objects/switch", "Points3D:labels"),
        ("/world/objects/switch/view", "Arrows3D:vectors"),
        ("/world/dock", "Arrows3D:vectors"),
        ("/events", "TextLog:text"),
    ] {
        let found = listing.lines().any(|line| line.contains(&format!(" - {entity} - ")) && line.contains(column));
        assert!(found, "{entity} with {column} missing from the recording");
    }
}

#[test]
fn the_recording_holds_the_weather_and_indoor_climate_series() {
    let dir = crate::support::tempdir().unwrap();
    let rrd = dir.path().join("house.rrd");
    record("assets/scenarios/small_house.toml", "0.02", &rrd);
    let out = rerun_cli().args(["rrd", "print"]).arg(&rrd).output().unwrap();
    let listing = String::from_utf8_lossy(&out.stdout);
    for entity in [
        "/household/outdoor/temperature_c",
        "/household/outdoor/humidity_pct",
        "/household/outdoor/wind_mps",
        "/household/outdoor/rain_mm",
        "/household/indoor/temperature_c",
        "/household/indoor/humidity_pct",
    ] {
        let found = listing.lines().any(|line| line.contains(&format!(" - {entity} - ")) && line.contains("Scalars"));
        assert!(found, "{entity} missing from the recording");
    }
}

#[test]
fn a_run_that_learns_records_the_weights_clusters_and_margin() {
    let dir = crate::support::tempdir().unwrap();
    let rrd = dir.path().join("learned.rrd");
    let out = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo("assets/scenarios/small_house.toml"))
        .args(["--days", "0.25", "--learn", "--rrd"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let habit = &summary["habit"];
    assert!(habit["error"].is_null() && habit["basis_functions"].as_u64() > Some(0), "{habit}");
    let listing = rerun_cli().args(["rrd", "print"]).arg(&rrd).output().unwrap();
    let listing = String::from_utf8_lossy(&listing.stdout);
    for (entity, column) in [
        ("/habit/weights", "BarChart:values"),
        ("/habit/margin", "Scalars"),
        ("/habit/clusters", "TextDocument:text"),
        ("/habit/basis", "TextDocument:text"),
    ] {
        let found = listing.lines().any(|line| line.contains(&format!(" - {entity} - ")) && line.contains(column));
        assert!(found, "{entity} with {column} missing from the recording");
    }
}

#[test]
fn a_robot_that_learns_on_records_each_habit_it_acts_on() {
    let dir = crate::support::tempdir().unwrap();
    let rrd = dir.path().join("learning_on.rrd");
    // Acting from 6 h, learning again every 6 h of one day: habits at 6, 12 and 18 h.
    let out = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo("assets/scenarios/small_house.toml"))
        .args(["--days", "1", "--act-after-days", "0.25", "--relearn-every-days", "0.25", "--rrd"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let printed = rerun_cli().args(["rrd", "print", "-vvv"]).arg(&rrd).output().unwrap();
    let text = String::from_utf8_lossy(&printed.stdout);
    // Each learning is logged with how many patrols it learned from: 12, 24 and 36 (one every
    // 30 min before it).
    let learned: Vec<&str> = text.lines().filter(|l| l.contains("robot: learned the habit (irl) from")).collect();
    assert_eq!(learned.len(), 3, "{learned:?}");
    for (line, patrols) in learned.iter().zip([12, 24, 36]) {
        assert!(line.contains(&format!("from {patrols} patrols")), "{line}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary["actions"]["patrols_judged"].as_u64() == Some(36), "{}", summary["actions"]);
}

/// The entity path of each chunk `rerun rrd print` lists.
fn chunk_entities(listing: &str) -> Vec<&str> {
    listing
        .lines()
        .filter(|line| line.starts_with("Chunk("))
        .filter_map(|line| line.split(" - ").nth(1))
        .map(str::trim)
        .collect()
}

#[test]
fn the_recording_opens_with_a_layout_whose_views_show_what_it_holds() {
    let dir = crate::support::tempdir().unwrap();
    let (with, without) = (dir.path().join("with.rrd"), dir.path().join("without.rrd"));
    for (rrd, extra) in [(&with, None), (&without, Some("--no-blueprint"))] {
        let status = habitbot()
            .args(["patrol", "--days", "0.25", "--learn", "--rrd"])
            .arg(rrd)
            .args(extra)
            .stdout(Stdio::null())
            .status()
            .unwrap();
        assert!(status.success());
    }
    let print = |rrd: &std::path::Path, verbose: &[&str]| {
        let out = rerun_cli().args(["rrd", "print"]).args(verbose).arg(rrd).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let listing = print(&with, &[]);
    let entities = chunk_entities(&listing);
    assert!(entities.contains(&"/viewport"), "no blueprint store in the recording");
    assert!(!chunk_entities(&print(&without, &[])).contains(&"/viewport"), "--no-blueprint sent one");
    // Each view (a chunk at /view/<id>) names its origin in its row's last column.
    let table = print(&with, &["-vvv"]);
    let (mut view, mut origins, mut views) = (None, Vec::new(), Vec::new());
    for line in table.lines() {
        if line.starts_with("Chunk(") {
            let entity = line.split(" - ").nth(1).unwrap_or("").trim();
            view = (entity.starts_with("/view/") && entity.matches('/').count() == 2).then_some(entity);
        } else if let Some(entity) = view.filter(|_| line.contains("row_")) {
            let last = line.rsplit('[').next().and_then(|s| s.split(']').next()).unwrap_or("");
            origins.push(last.to_string());
            views.push((entity, last.to_string()));
        }
    }
    // The home's 3-D view (origin /world) carries where its eye starts, a property logged beside
    // the blueprint rerun's Rust API writes, under that view's id.
    let eyes: Vec<&&str> = entities.iter().filter(|e| e.ends_with("/EyeControls3D")).collect();
    assert_eq!(eyes.len(), 1, "{eyes:?}");
    let eye_view = eyes[0].trim_end_matches("/EyeControls3D");
    assert!(views.iter().any(|(v, origin)| *v == eye_view && origin == "/world"), "{eye_view} is not the home's view");
    assert!(origins.len() >= 14, "views: {origins:?}");
    for origin in &origins {
        let holds = entities.iter().any(|e| e == origin || e.starts_with(&format!("{origin}/")));
        assert!(holds, "the view of {origin} shows nothing the recording holds");
    }
    for expected in ["/world", "/perception/front_door/patch", "/household/comfort"] {
        assert!(origins.iter().any(|o| o == expected), "no view of {expected}: {origins:?}");
    }
}
