//! Criterion benchmarks of the hot paths, on the small house. Results: docs/PERFORMANCE.md.
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmarks fail loudly on unexpected errors")]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use habitbot::geometry::Pose;
use habitbot::habits::{LearnConfig, Learner, Method};
use habitbot::household::{Cues, Habit, HomeState};
use habitbot::map::{INSCRIBED, InflationConfig, Map};
use habitbot::nav::GridPlanner;
use habitbot::obslog::{ObservationRecord, Percept};
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, RobotModel, Twist, WallCaster, World};
use habitbot::vocab::{DoorState, ObjectKind, ObjectState, OutdoorState};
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
    peer_on(&diffs);

    // Learning at about that size: 1,000 samples of a home with two switches, three weather
    // cues, dry weather and a thermometer of 3 readings (4 levels × the cue bins the samples
    // support: 44 basis functions since the bins' edges go where the answers change); the
    // occupant switches the AC for the heat and the fan for a mild, calm day. Identical
    // comparisons are posed once, so the solver sees far fewer than 1,000.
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
                }
                .into(),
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
    println!(
        "learning 1,000 samples: {} basis functions, {} comparisons, soft margin {}, solve {:.1} ms",
        report.weights.len(),
        report.comparisons,
        report.soft_margin,
        report.solve_secs * 1e3
    );
    c.bench_function("irl/learn_1000_samples_d64", |b| b.iter(|| learner.learn(Method::Irl, black_box(&config))));
}

/// libsvm on the same comparisons, timed now on this machine (`benches/svm_peer.py` makes its
/// own virtual environment with scikit-learn): the solver's figure counts beside it.
fn peer_on(diffs: &[Vec<f64>]) {
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let path = Path::new(&target).join("irl_bench_diffs.csv");
    let text: String =
        diffs.iter().map(|d| d.iter().map(|v| format!("{v:.17e}")).collect::<Vec<_>>().join(",") + "\n").collect();
    std::fs::write(&path, text).unwrap();
    let ours = habitbot::habits::max_margin(diffs).unwrap();
    match std::process::Command::new("python3").arg("benches/svm_peer.py").arg(&path).output() {
        Ok(out) if out.status.success() => println!(
            "irl/max_margin_d64_k1000 peer: {} (ours: margin {:.6})",
            String::from_utf8_lossy(&out.stdout).trim(),
            ours.margin
        ),
        Ok(out) => println!("the libsvm peer failed: {}", String::from_utf8_lossy(&out.stderr).trim()),
        Err(error) => println!("the libsvm peer could not start (python3): {error}"),
    }
}

/// Learning from 90 days of 30-minute patrols of the shipped house (4,320 rows: its weather
/// cues, the derived cues of the clock and of presence, its door, two switches and thermometer),
/// the occupant following `cool_and_airy` while at home (evenings and weekends). Goal ≤ 1 s.
fn learning_at_scale(c: &mut Criterion) {
    let names: Vec<String> = ["front_door", "living_room_ac", "bedroom_ac", "thermometer"].map(String::from).to_vec();
    let kinds = [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::AcSwitch, ObjectKind::Thermometer];
    let objects: Vec<(String, ObjectKind)> = names.iter().cloned().zip(kinds).collect();
    let habit = Habit::load(Path::new("assets/habits/cool_and_airy.toml"), &objects).unwrap();
    let mut rng = rng_for(11, Stream::Camera);
    let start = chrono::NaiveDate::from_ymd_opt(2013, 7, 1).unwrap().and_hms_opt(0, 0, 0).unwrap();
    let mut states: BTreeMap<String, ObjectState> = BTreeMap::from([
        ("front_door".into(), ObjectState::Door(DoorState::Closed)),
        ("living_room_ac".into(), ObjectState::Switch { on: false }),
        ("bedroom_ac".into(), ObjectState::Switch { on: false }),
    ]);
    let (mut indoor_c, mut day_c) = (26.0, 0.0);
    let records: Vec<ObservationRecord> = (0..90 * 48)
        .map(|k| {
            let time = start + chrono::TimeDelta::minutes(30 * k);
            let hour = f64::from(chrono::Timelike::num_seconds_from_midnight(&time.time())) / 3600.0;
            let weekend = matches!(chrono::Datelike::weekday(&time), chrono::Weekday::Sat | chrono::Weekday::Sun);
            let home = weekend || !(8.0..18.0).contains(&hour);
            if k % 48 == 0 {
                day_c = rng.random_range(-3.0..3.0);
            }
            let outdoor = OutdoorState {
                temperature_c: (25.0 + day_c + 5.0 * (std::f64::consts::TAU * (hour - 9.0) / 24.0).sin()) as f32
                    + rng.random_range(-1.0..1.0),
                humidity_pct: rng.random_range(45.0..95.0),
                wind_mps: rng.random_range(0.0..9.0),
                rain_mm: Some(if rng.random_bool(0.08) { 0.5 } else { 0.0 }),
            };
            let cooling = [("living_room_ac", 0.8), ("bedroom_ac", 0.5)]
                .iter()
                .filter(|(ac, _)| states[*ac] == ObjectState::Switch { on: true })
                .map(|(_, rate)| rate)
                .sum::<f64>();
            indoor_c += 0.15 * (f64::from(outdoor.temperature_c) + 2.0 - indoor_c) - cooling;
            let mut all = states.clone();
            all.insert("thermometer".into(), ObjectState::Thermometer { reading_c: indoor_c });
            let record = ObservationRecord {
                time_secs: k as f64 * 1800.0,
                local_time: Some(time),
                weather: outdoor.into(),
                cues: Vec::new(),
                objects: names.iter().map(|n| (n.clone(), Some(Percept::certain(all[n])))).collect(),
                occupant: home.then(|| habitbot::vocab::Point::new(0.0, 0.0)),
                robot_changes: Vec::new(),
            };
            if home {
                let cues = Cues { outdoor, indoor_c, hour: Some(hour), home: Some(true) };
                for (object, state) in habit.verdict(&HomeState { cues, objects: all }).changes {
                    states.insert(object, state);
                }
            }
            record
        })
        .collect();
    let mut learner = Learner::new(&names);
    learner.observe(&records);
    let config = LearnConfig::default();
    let started = std::time::Instant::now();
    let report = learner.learn(Method::Irl, &config).unwrap();
    println!(
        "learning 90 days: {:.1} s; {} samples, cues {:?}, {} basis functions, {} comparisons, soft margin {}, \
         the last solve {:.1} ms",
        started.elapsed().as_secs_f64(),
        report.samples.kept,
        report.cues,
        report.weights.len(),
        report.comparisons,
        report.soft_margin,
        report.solve_secs * 1e3
    );
    let mut group = c.benchmark_group("learn");
    group.sample_size(10);
    group.bench_function("irl_90_days_4320_rows", |b| b.iter(|| learner.learn(Method::Irl, black_box(&config))));
    group.finish();
}

criterion_group!(benches, map_load, lidar, planner, physics, patrol, perception, irl, learning_at_scale);
criterion_main!(benches);
