//! Criterion benchmarks of learning: the max-margin solve beside libsvm, and a whole learn at
//! the size of a week, a month, a quarter and a year of patrols. Results: docs/PERFORMANCE.md.
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmarks fail loudly on unexpected errors")]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use habitbot::habits::{LearnConfig, Learner, Method, Posed, Solver, max_margin_with};
use habitbot::household::{Cues, Habit, HomeState};
use habitbot::obslog::{ObservationLog, ObservationRecord, Percept};
use habitbot::seed::{Stream, rng_for};
use habitbot::vocab::{DoorState, ObjectKind, ObjectState, OutdoorState};
use rand::Rng;

/// The allocator `habitbot` runs with (src/main.rs), so that the learn times are the command's.
#[global_allocator]
static ALLOCATOR: commonware_allocator::mimalloc::MiMalloc =
    commonware_allocator::mimalloc::MiMalloc::new(habitbot::ALLOCATOR);

/// The max-margin problem at the size habit learning will pose: 64 basis functions, 1,000
/// comparisons (goal: no slower than libsvm at its default tolerance, in the same run).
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
    // The default (the coordinate descent on a working set), and the other two beside it.
    c.bench_function("irl/max_margin_d64_k1000", |b| b.iter(|| habitbot::habits::max_margin(black_box(&diffs))));
    let posed = vec![Posed::default(); diffs.len()];
    for solver in [Solver::Clarabel, Solver::ClarabelWorkingSet] {
        c.bench_function(&format!("irl/max_margin_d64_k1000_{}", solver.name()), |b| {
            b.iter(|| max_margin_with(black_box(&diffs), &posed, solver))
        });
    }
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
    let irl = report.irl().unwrap();
    println!(
        "learning 1,000 samples: {} basis functions, {} comparisons, soft margin {}, solve {:.1} ms",
        irl.weights.len(),
        irl.comparisons,
        irl.soft_margin,
        irl.solve_secs * 1e3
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
    let reference = max_margin_with(diffs, &vec![Posed::default(); diffs.len()], Solver::Clarabel).unwrap();
    println!(
        "irl/max_margin_d64_k1000: margin {:.9} (clarabel on every comparison: {:.9})",
        ours.margin, reference.margin
    );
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

/// `days` of 30-minute patrols of the shipped house (48 rows a day: its weather cues, the
/// derived cues of the clock and of presence, its door, two switches and thermometer), the
/// occupant following `cool_and_airy` while at home (evenings and weekends).
fn log_of_days(days: i64) -> (Vec<String>, Vec<ObservationRecord>) {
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
    let records: Vec<ObservationRecord> = (0..days * 48)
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
    (names, records)
}

/// A whole learn (the derived-cue choice's four models and the chosen one) of a week, a month,
/// a quarter and a year of patrols, by the coordinate descent (the default), with clarabel in
/// the same run up to 90 days. Goals: 90 days ≤ 1 s, 365 days ≤ 5 s.
fn learning_at_scale(c: &mut Criterion) {
    let mut group = c.benchmark_group("learn");
    group.sample_size(10);
    // HABITBOT_BENCH_DAYS=90 (say) learns one size only, to profile it.
    let only: Option<i64> = std::env::var("HABITBOT_BENCH_DAYS").ok().and_then(|d| d.parse().ok());
    for days in [7, 30, 90, 365].into_iter().filter(|d| only.is_none_or(|o| o == *d)) {
        let (names, records) = log_of_days(days);
        // HABITBOT_BENCH_LOGS=DIR writes each log out too, to profile `habitbot learn` on it.
        if let Some(dir) = std::env::var_os("HABITBOT_BENCH_LOGS") {
            let mut log = ObservationLog::create(&Path::new(&dir).join(format!("{days}_days.csv")), &names).unwrap();
            records.iter().for_each(|r| log.append(r).unwrap());
        }
        let mut learner = Learner::new(&names);
        learner.observe(&records);
        // The default solver, the coordinate descent (clarabel is the reference below).
        let config = LearnConfig { solver: Solver::CoordinateDescent, ..LearnConfig::default() };
        let started = Instant::now();
        let report = learner.learn(Method::Irl, &config).unwrap();
        let irl = report.irl().unwrap();
        println!(
            "learning {days} days ({} rows): {:.3} s; {} samples, cues {:?}, {} basis functions, {} comparisons, \
             soft margin {}, the last solve {:.1} ms",
            records.len(),
            started.elapsed().as_secs_f64(),
            report.samples.kept,
            report.cues,
            irl.weights.len(),
            irl.comparisons,
            irl.soft_margin,
            irl.solve_secs * 1e3
        );
        // The reference beside it, in the same run: the same learn with clarabel on every
        // comparison (the solver before issue 29); a year of it would take many minutes.
        if days <= 90 && std::env::var_os("HABITBOT_BENCH_NO_REFERENCE").is_none() {
            let reference = LearnConfig { solver: Solver::Clarabel, ..LearnConfig::default() };
            let started = Instant::now();
            let old = learner.learn(Method::Irl, &reference).unwrap();
            let old = old.irl().unwrap();
            let cosine: f64 = old.weights.iter().zip(&irl.weights).map(|(a, b)| a * b).sum();
            println!(
                "learning {days} days with clarabel on every comparison: {:.3} s; margin {:.9} against {:.9}, cosine 1 − {:.1e}",
                started.elapsed().as_secs_f64(),
                old.margin,
                irl.margin,
                1.0 - cosine
            );
            group.bench_function(format!("irl_{days}_days_{}_rows", records.len()), |b| {
                b.iter(|| learner.learn(Method::Irl, black_box(&config)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, irl, learning_at_scale);
criterion_main!(benches);
