//! Criterion benchmarks of the hot paths, on the small house. Results: docs/PERFORMANCE.md.
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmarks fail loudly on unexpected errors")]

use std::hint::black_box;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use habitbot::geometry::Pose;
use habitbot::map::{INSCRIBED, InflationConfig, Map};
use habitbot::nav::GridPlanner;
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, Twist, WallCaster, World};
use habitbot::{PatrolOptions, Scenario, run_patrol};
use rand::Rng;

fn small_house() -> Map {
    Map::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/small_house/map.yaml"))).unwrap()
}

/// 100 free poses drawn from a fixed seed.
fn free_poses(map: &Map, count: usize) -> Vec<Pose> {
    let costmap = map.costmap(0.105, &InflationConfig::default());
    let mut rng = rng_for(2015, Stream::Lidar);
    let mut poses = Vec::new();
    while poses.len() < count {
        let i = rng.random_range(0..map.grid.len());
        if costmap.at_index(i) < INSCRIBED {
            let c = map.grid.center_of(map.grid.cell_of_index(i));
            poses.push(Pose::new(c.x, c.y, rng.random_range(-3.1..3.1)));
        }
    }
    poses
}

fn map_load(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/small_house/map.yaml"));
    c.bench_function("map_load_small_house", |b| b.iter(|| Map::load(black_box(path)).unwrap()));
}

fn lidar(c: &mut Criterion) {
    let map = small_house();
    let world = World::new(&map, RobotModel::Burger.spec(), Pose::new(0.5, -4.4, 0.0), 0.05);
    let caster = WallCaster::new(&map);
    let poses = free_poses(&map, 100);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let mut group = c.benchmark_group("lidar");
    group.throughput(Throughput::Elements(360 * poses.len() as u64));
    let mut ranges = Vec::new();
    group.bench_function("true_ranges_100_scans", |b| {
        b.iter(|| {
            for &pose in &poses {
                lidar.true_ranges(&caster, &world, pose, &mut ranges);
                black_box(&ranges);
            }
        });
    });
    // The reference: rapier's own ray query over the wall rectangles.
    let step = LidarSpec::default().angle_increment_rad();
    group.bench_function("rapier_query_100_scans", |b| {
        b.iter(|| {
            for &pose in &poses {
                for beam in 0..360 {
                    let angle = pose.yaw_rad + beam as f32 * step;
                    let direction = rapier2d::math::Vector::new(angle.cos(), angle.sin());
                    black_box(world.cast_ray_exact(pose.position(), direction, 3.5));
                }
            }
        });
    });
    group.bench_function("noisy_scans_100", |b| {
        b.iter(|| {
            for &pose in &poses {
                black_box(lidar.scan(&caster, &world, pose, 0.0));
            }
        });
    });
    group.finish();
}

fn planner(c: &mut Criterion) {
    let map = small_house();
    let costmap = map.costmap(0.105, &InflationConfig::default());
    let mut planner = GridPlanner::new(map.grid.width(), map.grid.height(), 2.0);
    // Room to room: the dock, the living room's north end, the west wing, the east wing, the west
    // wing's north side, the living room's south-east corner.
    let rooms = [
        ("dock", (0.5, -4.4)),
        ("living_north", (-1.7, 3.6)),
        ("west_wing", (-8.4, -2.0)),
        ("east_wing", (8.4, 2.3)),
        ("west_north", (-5.0, 0.0)),
        ("living_south_east", (3.0, -3.5)),
    ];
    let cell = |(x, y): (f32, f32)| map.grid.cell_at(rapier2d::math::Vector::new(x, y)).unwrap();
    let mut group = c.benchmark_group("plan");
    for pair in rooms.windows(2) {
        let (from, to) = (cell(pair[0].1), cell(pair[1].1));
        group.bench_function(format!("{}_to_{}", pair[0].0, pair[1].0), |b| {
            b.iter(|| black_box(planner.plan(costmap.costs(), from, to).unwrap()));
        });
    }
    group.finish();
}

fn physics(c: &mut Criterion) {
    let map = small_house();
    let mut world = World::new(&map, RobotModel::Burger.spec(), Pose::new(0.5, -4.4, 0.0), 0.05);
    let mut k = 0u32;
    c.bench_function("physics_step_robot_driving", |b| {
        b.iter(|| {
            // Drive in a slow circle in the open living room.
            k += 1;
            black_box(world.step(Twist::new(0.1, 0.3)));
        });
    });
}

fn patrol(c: &mut Criterion) {
    let scenario =
        Scenario::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/small_house.toml"))).unwrap();
    let options =
        PatrolOptions { days: 1.0 / 48.0, recording: None, progress: false, observations: None, ..Default::default() };
    let mut group = c.benchmark_group("patrol");
    group.sample_size(10);
    group.bench_function("one_patrol_small_house_unrecorded", |b| {
        b.iter(|| black_box(run_patrol(&scenario, &options, &AtomicBool::new(false)).unwrap()));
    });
    group.finish();
}

/// Classifying patches (the goal: 20,000 a second per core), and rendering them.
fn perception(c: &mut Criterion) {
    use habitbot::perception::{classify, random_shot, render};
    use habitbot::vocab::ObjectKind;
    let mut rng = rng_for(5, Stream::Camera);
    let mut group = c.benchmark_group("perception");
    for kind in [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::Thermometer] {
        let shots: Vec<_> = (0..100).map(|_| random_shot(kind, &mut rng)).collect();
        let patches: Vec<_> = shots.iter().map(|s| render(&s.shown, &s.view, &s.conditions, &mut rng)).collect();
        group.throughput(Throughput::Elements(patches.len() as u64));
        group.bench_function(format!("classify {kind:?}"), |b| {
            b.iter(|| patches.iter().map(|p| classify(kind, p).map_or(0.0, |p| p.confidence())).sum::<f32>())
        });
        group.bench_function(format!("render {kind:?}"), |b| {
            b.iter(|| shots.iter().map(|s| render(&s.shown, &s.view, &s.conditions, &mut rng).width()).sum::<u32>())
        });
    }
    group.finish();
}

criterion_group!(benches, map_load, lidar, planner, physics, patrol, perception);
criterion_main!(benches);
