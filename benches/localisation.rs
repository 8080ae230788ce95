//! Criterion benchmarks of the particle filter (issue 15), on the small house. Results:
//! docs/PERFORMANCE.md. `cargo bench --features bench --bench localisation`.
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmarks fail loudly on unexpected errors")]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use habitbot::geometry::Pose;
use habitbot::localisation::{LikelihoodField, LocalisationConfig, ParticleFilter};
use habitbot::map::Map;
use habitbot::seed::{Stream, rng_for};
use habitbot::sim::{Lidar, LidarSpec, MotionSplit, RobotModel, WallCaster, World};

fn update(c: &mut Criterion) {
    let map = Map::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/small_house/map.yaml"))).unwrap();
    // The dock of the shipped scenario, in the hall.
    let pose = Pose::new(0.5, -4.4, 1.57);
    let world = World::new(&map, RobotModel::Burger.spec(), pose, 0.05);
    let mut lidar = Lidar::new(LidarSpec::default(), rng_for(1, Stream::Lidar));
    let scan = lidar.scan(&WallCaster::new(&map), &world, pose, 0.0);
    let mut group = c.benchmark_group("localisation");
    for particles in [2_000usize, 10_000] {
        // The particle count held fixed (min = max), so every update weighs the same number.
        let config = LocalisationConfig { min_particles: particles, max_particles: particles, ..Default::default() };
        let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
        let broad = LikelihoodField::broad(&map, &config, 0.105, 3.5);
        let mut filter = ParticleFilter::around(config, pose, rng_for(1, Stream::Localisation));
        // A 0.25 m step forward, then back: the cloud stays where the scan was taken.
        let steps =
            [MotionSplit { rot1: 0.0, trans: 0.25, rot2: 0.0 }, MotionSplit { rot1: 0.0, trans: -0.25, rot2: 0.0 }];
        let mut k = 0;
        group.throughput(Throughput::Elements((particles * config.beams) as u64));
        group.bench_function(format!("update_{particles}_particles_60_beams"), |b| {
            b.iter(|| {
                filter.predict(steps[k % 2]);
                k += 1;
                black_box(filter.correct(&scan, &field));
                black_box(filter.resample(&field, &broad));
            });
        });
        group.bench_function(format!("weigh_{particles}_particles_60_beams"), |b| {
            b.iter(|| black_box(filter.correct(&scan, &field)));
        });
    }
    group.finish();
}

criterion_group!(benches, update);
criterion_main!(benches);
