//! `habitbot scenario new`: a scenario proposed for a map runs as it is written.

use std::sync::atomic::AtomicBool;

use habitbot::{PatrolOptions, Scenario, run_patrol};

use crate::support::{run, tempdir};

/// Writes a scenario for `map` with `seed` into `dir`; returns its path.
fn propose(map: &str, seed: u64, dir: &std::path::Path, name: &str) -> std::path::PathBuf {
    let out = dir.join(format!("{name}.toml"));
    let (code, stderr) =
        run(&["scenario", "new", "--map", map, "--out", out.to_str().unwrap(), "--seed", &seed.to_string()]);
    assert_eq!(code, Some(0), "{stderr}");
    out
}

#[test]
fn a_proposed_scenario_runs_and_reaches_every_view_without_touching_a_wall() {
    let dir = tempdir().unwrap();
    for map in ["tests/fixtures/maps/tiny_rooms.yaml", "tests/fixtures/maps/doorway.yaml"] {
        let stem = std::path::Path::new(map).file_stem().unwrap().to_str().unwrap();
        let out = propose(map, 4, dir.path(), stem);
        let scenario = Scenario::load(&out).unwrap();
        // What was asked for by default: a door, two switches and a thermometer, and an occupant
        // whose habit names them.
        let kinds: Vec<_> = scenario.file.objects.iter().map(|o| o.kind.word()).collect();
        assert_eq!(kinds, ["door", "ac_switch", "ac_switch", "thermometer"], "{map}");
        assert!(scenario.habit.is_some(), "{map}");
        assert_eq!(scenario.file.seed, 4);
        // Two patrols (an hour at one every 30 min): every view reached, nothing touched.
        let options = PatrolOptions {
            days: 1.0 / 24.0,
            recording: None,
            progress: false,
            observations: None,
            ..Default::default()
        };
        let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
        assert_eq!(summary.visits_planned, 2 * 4, "{map}");
        assert_eq!(summary.visits_reached, summary.visits_planned, "{map}: {:?}", summary.unreachable);
        assert_eq!(summary.wall_contacts, 0, "{map}");
    }
}

/// The real SLAM maps shipped in `maps/real/` (each folder one building: its YAML, image,
/// source and licence).
fn real_maps() -> Vec<std::path::PathBuf> {
    let mut maps: Vec<_> = std::fs::read_dir("maps/real")
        .unwrap()
        .filter_map(|entry| {
            let folder = entry.ok()?.path();
            std::fs::read_dir(&folder)
                .ok()?
                .filter_map(|f| f.ok().map(|f| f.path()))
                .find(|p| p.extension().is_some_and(|e| e == "yaml"))
        })
        .collect();
    maps.sort();
    maps
}

#[test]
fn scenario_new_proposes_a_scenario_that_loads_on_every_real_slam_map() {
    let dir = tempdir().unwrap();
    let maps = real_maps();
    assert_eq!(maps.len(), 7, "{maps:?}");
    for map in &maps {
        for seed in [1, 7] {
            let name = format!("{}_{seed}", map.parent().unwrap().file_name().unwrap().to_str().unwrap());
            let out = propose(map.to_str().unwrap(), seed, dir.path(), &name);
            let scenario = Scenario::load(&out).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(scenario.file.objects.len(), 4, "{name}");
            // Each object hangs on what the simulator has as a wall: an occupied cell within
            // the ragged band (0.1 m) and a cell of the point it hangs at.
            let grid = &scenario.map.grid;
            for object in &scenario.file.objects {
                let at = object.pose.pose().position();
                let reach = (0.1 / grid.resolution_m()).ceil() as i64 + 1;
                let centre = grid.cell_at(at).unwrap();
                let on_wall = (-reach..=reach).any(|dr| {
                    (-reach..=reach).any(|dc| {
                        let (col, row) = (i64::from(centre.col) + dc, i64::from(centre.row) + dr);
                        let cell = habitbot::map::Cell { col: col as u32, row: row as u32 };
                        col >= 0
                            && row >= 0
                            && grid.cell_at(grid.center_of(cell)) == Some(cell)
                            && grid.is_occupied(cell)
                            && (grid.center_of(cell) - at).length() <= 0.1 + grid.resolution_m()
                    })
                });
                assert!(on_wall, "{name}: {} at {at:?} is on no wall", object.name);
            }
        }
    }
}

#[test]
fn the_same_seed_writes_the_same_files_and_paths_are_relative_to_the_scenario() {
    let dir = tempdir().unwrap();
    let nested = dir.path().join("homes/mine");
    let map = "tests/fixtures/maps/tiny_rooms.yaml";
    let a = std::fs::read_to_string(propose(map, 9, &nested, "a")).unwrap();
    let b = std::fs::read_to_string(propose(map, 9, &nested, "b")).unwrap();
    // Only the name differs (and the habit file named after it).
    assert_eq!(a.replace("\"a\"", "\"b\"").replace("a_habit.toml", "b_habit.toml"), b);
    // The map's path goes up out of the temporary folder to the repository: relative, not
    // absolute, so the folder can move with the maps beside it.
    let map_line = a.lines().find(|l| l.starts_with("map = ")).unwrap();
    assert!(map_line.contains("tests/fixtures/maps/tiny_rooms.yaml") && !map_line.contains("= \"/"), "{map_line}");
    assert!(nested.join("a_habit.toml").is_file());
    // Another seed hangs the first object elsewhere (among a few seeds: on a small map two may agree).
    let others: Vec<String> =
        (10..14).map(|s| std::fs::read_to_string(propose(map, s, &nested, &format!("c{s}"))).unwrap()).collect();
    let first_pose = |text: &str| text.lines().find(|l| l.starts_with("pose = ")).map(str::to_string);
    assert!(others.iter().any(|o| first_pose(o) != first_pose(&a)));
}

#[test]
fn scenario_new_refuses_to_overwrite_and_says_when_a_map_has_no_room() {
    let dir = tempdir().unwrap();
    let out = propose("tests/fixtures/maps/tiny_rooms.yaml", 1, dir.path(), "home");
    let before = std::fs::read_to_string(&out).unwrap();
    let (code, stderr) =
        run(&["scenario", "new", "--map", "tests/fixtures/maps/doorway.yaml", "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--out") && stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before, "nothing already written is lost");
    // A 1.2 m closet: a door's viewing pose, 0.9–1.2 m from its wall and 0.375 m clear of the
    // others, fits nowhere.
    let other = dir.path().join("closet.toml");
    let (code, stderr) = run(&[
        "scenario",
        "new",
        "--map",
        "tests/fixtures/maps/closet.yaml",
        "--out",
        other.to_str().unwrap(),
        "--objects",
        "door",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("closet.yaml: cannot propose a scenario") && stderr.contains("objects[0]"), "{stderr}");
    // … and how much room there is: the closet's 1.2 × 1.2 m less the robot's centre's
    // clearance of 0.22 m all round leaves 0.76 m a side, a cell more counted whole: at most
    // 0.81² = 0.66 m².
    let area: f32 = stderr
        .split("the largest region the robot can reach is ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(area > 0.0 && area <= 0.66, "{stderr}");
    assert!(!other.exists());
}

#[test]
fn the_occupant_comes_in_away_from_every_view() {
    // In tiny_rooms (2 × 2 m rooms) seed 2 once put a switch's view 0.18 m from the spot in front
    // of the door where the occupant comes in: whenever they arrived the robot waited there 10 s
    // and gave up (4 views missed a day, two of them in the first hour).
    let dir = tempdir().unwrap();
    for seed in 1..=6 {
        let out = propose("tests/fixtures/maps/tiny_rooms.yaml", seed, dir.path(), &format!("tiny_{seed}"));
        let scenario = Scenario::load(&out).unwrap();
        let occupant = scenario.file.household.as_ref().and_then(|h| h.occupant.as_ref()).unwrap();
        for object in &scenario.file.objects {
            let view = object.view.pose();
            let gap = ((view.x - occupant.entrance.x).powi(2) + (view.y - occupant.entrance.y).powi(2)).sqrt();
            assert!(gap >= 0.6, "seed {seed}: {}'s view is {gap:.2} m from the entrance", object.name);
        }
        if seed == 2 {
            let options = PatrolOptions { days: 1.0 / 24.0, progress: false, ..Default::default() };
            let summary = run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap();
            assert_eq!(summary.visits_reached, 2 * 4, "{:?}", summary.unreachable);
        }
    }
}
