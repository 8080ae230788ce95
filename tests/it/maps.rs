//! The shipped maps load with the right cell counts; walls, costs and lidar agree with them.

use habitbot::Map;
use habitbot::geometry::Pose;
use habitbot::map::{INSCRIBED, InflationConfig};
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, WallCaster, World};
use rand::Rng;

use crate::support::{habitbot, repo};

const MAPS: [&str; 4] =
    ["bookstore/map.yaml", "small_house/map.yaml", "turtlebot3_house/house.yaml", "turtlebot3_world/map.yaml"];

/// "cells occupied N, free N, unknown N" from a map's SOURCE.txt, counted by its publisher's
/// trinary rule independently of our reader.
fn source_counts(map: &str) -> (usize, usize, usize) {
    let folder = repo("maps").join(map).parent().unwrap().to_path_buf();
    let text = std::fs::read_to_string(folder.join("SOURCE.txt")).unwrap();
    let after = text.split("cells occupied ").nth(1).unwrap();
    let numbers: Vec<usize> = after
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .take(3)
        .map(|s| s.parse().unwrap())
        .collect();
    (numbers[0], numbers[1], numbers[2])
}

#[test]
fn every_shipped_map_matches_its_published_cell_counts() {
    for map in MAPS {
        let loaded = Map::load(&repo("maps").join(map)).unwrap();
        let counts = loaded.grid.counts();
        let (occupied, free, unknown) = source_counts(map);
        assert_eq!((counts.occupied, counts.free, counts.unknown), (occupied, free, unknown), "{map}");
    }
}

#[test]
fn map_info_prints_json_with_counts_and_colliders() {
    let out = habitbot().args(["map", "info"]).arg(repo("maps/small_house/map.yaml")).output().unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["width"], 500);
    assert_eq!(json["height"], 500);
    assert_eq!(json["resolution"], 0.05);
    assert_eq!(json["origin"][0], -12.5);
    assert_eq!(json["cells"]["occupied"], 3442);
    assert_eq!(json["cells"]["free"], 63021);
    assert_eq!(json["cells"]["unknown"], 183537);
    let colliders = json["wall_colliders"].as_u64().unwrap();
    // Merged: far fewer colliders than occupied cells.
    assert!(colliders > 0 && colliders < 3442 / 4, "{colliders}");
}

#[test]
fn map_info_gives_the_known_extent_and_the_regions_the_robot_can_move_in() {
    let info = |map: &str| -> serde_json::Value {
        let out = habitbot().args(["map", "info"]).arg(repo(map)).output().unwrap();
        assert!(out.status.success());
        serde_json::from_slice(&out.stdout).unwrap()
    };
    // tiny_rooms: 3 × 2 m with nothing unknown; a left room and a right room with no way in.
    let tiny = info("tests/fixtures/maps/tiny_rooms.yaml");
    assert_eq!(tiny["cells"]["unknown"], 0);
    assert_eq!(tiny["known_extent_m"], serde_json::json!([[0.0, 0.0], [3.0, 2.0]]));
    assert_eq!(tiny["robot_regions"]["count"], 2);
    // The Burger's 0.105 m and the planner's default 0.01 m footprint padding.
    assert!((tiny["robot_regions"]["inscribed_radius_m"].as_f64().unwrap() - 0.115).abs() < 1e-6);
    // The left room is 2 × 2 m inside its walls; the robot's centre keeps off them.
    let largest = tiny["robot_regions"]["largest_m2"].as_f64().unwrap();
    assert!(largest > 1.5 && largest < 4.0, "{largest}");
    // The small house: one region (every room has a way in), inside its known extent of about
    // 19 × 11 m in the middle of the 25 × 25 m grid.
    let house = info("maps/small_house/map.yaml");
    assert_eq!(house["robot_regions"]["count"], 1);
    let [[x0, y0], [x1, y1]]: [[f64; 2]; 2] = serde_json::from_value(house["known_extent_m"].clone()).unwrap();
    assert!(x0 > -12.5 && y0 > -12.5 && x1 < 12.5 && y1 < 12.5, "{:?}", house["known_extent_m"]);
    assert!((x1 - x0 - 19.0).abs() < 1.0 && (y1 - y0 - 11.0).abs() < 1.0, "{:?}", house["known_extent_m"]);
    assert!(house["robot_regions"]["largest_m2"].as_f64().unwrap() < house["free_area_m2"].as_f64().unwrap());
}

#[test]
fn wall_rectangles_cover_exactly_the_occupied_cells() {
    for map in MAPS {
        let loaded = Map::load(&repo("maps").join(map)).unwrap();
        let mut covered = vec![false; loaded.grid.len()];
        for rect in &loaded.walls {
            for row in rect.row..rect.row + rect.rows {
                for col in rect.col..rect.col + rect.cols {
                    let i = loaded.grid.index(habitbot::map::Cell { col, row });
                    assert!(!covered[i], "{map}: cell covered twice");
                    covered[i] = true;
                }
            }
        }
        for (i, &value) in loaded.grid.values().iter().enumerate() {
            assert_eq!(covered[i], value == 100, "{map}: cell {i}");
        }
    }
}

#[test]
fn every_cell_next_to_a_wall_is_impassable_for_the_robot() {
    let map = Map::load(&repo("maps/small_house/map.yaml")).unwrap();
    let costmap = map.costmap(0.105, &InflationConfig::default());
    let grid = &map.grid;
    for i in 0..grid.len() {
        let cell = grid.cell_of_index(i);
        if grid.value(cell) != 100 || cell.col == 0 || cell.row == 0 {
            continue;
        }
        for (dc, dr) in [(1i32, 0i32), (-1, 0), (0, 1), (0, -1), (2, 0), (0, 2)] {
            let (c, r) = (cell.col as i32 + dc, cell.row as i32 + dr);
            if c < grid.width() as i32 && r < grid.height() as i32 {
                let j = grid.index(habitbot::map::Cell { col: c as u32, row: r as u32 });
                // Two cells from a wall the centre is 0.075 m from its edge: inside 0.105 m.
                assert!(costmap.at_index(j) >= INSCRIBED, "cell {c},{r}");
            }
        }
    }
}

#[test]
fn lidar_ranges_equal_rapiers_own_ray_casts_on_the_small_house() {
    let map = Map::load(&repo("maps/small_house/map.yaml")).unwrap();
    let costmap = map.costmap(0.105, &InflationConfig::default());
    let world = World::new(&map, RobotModel::Burger.spec(), Pose::new(0.5, -4.4, 0.0), 0.05);
    let caster = WallCaster::new(&map);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let mut rng = rng_for(99, Stream::Lidar);
    let mut ranges = Vec::new();
    let mut compared = 0;
    while compared < 100 {
        let i = rng.random_range(0..map.grid.len());
        if costmap.at_index(i) >= INSCRIBED {
            continue;
        }
        let centre = map.grid.center_of(map.grid.cell_of_index(i));
        let pose = Pose::new(centre.x + 0.01, centre.y - 0.013, rng.random_range(-3.1..3.1));
        lidar.true_ranges(&caster, &world, pose, &mut ranges);
        for (beam, range) in ranges.iter().enumerate() {
            let angle = pose.yaw_rad + beam as f32 * LidarSpec::default().angle_increment_rad();
            let direction = rapier2d::math::Vector::new(angle.cos(), angle.sin());
            // The robot's own body is excluded by the exact caster; our grid caster never sees it.
            let exact = world.cast_ray_exact(pose.position(), direction, 3.5);
            match (*range, exact) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 2e-3, "pose {pose:?} beam {beam}: {a} vs {b}"),
                (None, None) => {}
                // Right at the maximum range f32 rounding may put one side just beyond it.
                (Some(r), None) | (None, Some(r)) if (3.5 - r).abs() < 2e-3 => {}
                (a, b) => panic!("pose {pose:?} beam {beam}: {a:?} vs {b:?}"),
            }
        }
        compared += 1;
    }
}
