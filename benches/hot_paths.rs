//! Criterion benchmarks of the hot paths, on the small house. Results: docs/PERFORMANCE.md.
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmarks fail loudly on unexpected errors")]

use std::hint::black_box;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use habitbot::geometry::Pose;
use habitbot::habits::{LearnConfig, Learner, Method};
use habitbot::map::{INSCRIBED, InflationConfig, Map};
use habitbot::nav::GridPlanner;
use habitbot::obslog::{ObservationRecord, Percept};
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, Twist, WallCaster, World};
use habitbot::vocab::OutdoorState;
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

/// The max-margin problem at the size habit learning will pose: 64 basis functions, 1,000
/// comparisons (goal ≤ 10 ms).
fn irl(c: &mut Criterion) {
    let mut rng = rng_for(9, Stream::Camera);
    let normal: Vec<f64> = (0..64).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut diffs = Vec::new();
    while diffs.len() < 1000 {
        let d: Vec<f64> = (0..64).map(|_| rng.random_range(-1.0..1.0)).collect();
        if d.iter().zip(&normal).map(|(a, b)| a * b).sum::<f64>() > 0.5 {
            diffs.push(d);
        }
    }
    c.bench_function("irl/max_margin_d64_k1000", |b| b.iter(|| habitbot::habits::max_margin(black_box(&diffs))));

    // The same size as learning poses it: 1,000 samples of a home with two switches, three
    // weather cues of 4 bins, dry weather and a thermometer of 3 readings — 4 levels × 16 bins =
    // 64 basis functions; the occupant switches the AC for the heat and the fan for a mild,
    // calm day. Identical comparisons are posed once, so the solver sees far fewer than 1,000.
    let mut rng = rng_for(10, Stream::Camera);
    let (mut ac, mut fan) = (false, false);
    let records: Vec<ObservationRecord> = (0..1001)
        .map(|k| {
            let weather = [rng.random_range(15.0..35.0), rng.random_range(30.0..95.0), rng.random_range(0.0..10.0)];
            let indoor = [22.0, 26.0, 30.0][rng.random_range(0..3)];
            let record = ObservationRecord {
                time_secs: k as f64 * 1800.0,
                local_time: None,
                weather: OutdoorState {
                    temperature_c: weather[0],
                    humidity_pct: weather[1],
                    wind_mps: weather[2],
                    rain_mm: Some(0.0),
                }.into(),
                cues: Vec::new(),
                objects: vec![
                    ("ac".into(), Some(Percept::Switch { on: ac, confidence: 1.0 })),
                    ("fan".into(), Some(Percept::Switch { on: fan, confidence: 1.0 })),
                    ("thermometer".into(), Some(Percept::Thermometer { reading_c: indoor, confidence: 1.0 })),
                ],
                occupant: Some(habitbot::vocab::Point::new(0.0, 0.0)),
                robot_changes: Vec::new(),
            };
            ac = indoor > 27.0;
            fan = (20.0..28.0).contains(&weather[0]) && weather[2] < 6.0;
            record
        })
        .collect();
    let mut learner = Learner::new(&["ac".to_string(), "fan".to_string(), "thermometer".to_string()]);
    learner.observe(&records);
    let config = LearnConfig::default();
    let report = learner.learn(Method::Irl, &config).unwrap();
    assert_eq!(report.weights.len(), 64, "{:?}", report.clusters);
    println!(
        "learning 1,000 samples: {} comparisons, soft margin {}, solve {:.1} ms",
        report.comparisons,
        report.soft_margin,
        report.solve_secs * 1e3
    );
    c.bench_function("irl/learn_1000_samples_d64", |b| b.iter(|| learner.learn(Method::Irl, black_box(&config))));
}

criterion_group!(benches, map_load, lidar, planner, physics, patrol, perception, irl);
criterion_main!(benches);
