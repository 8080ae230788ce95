//! The filter's beams (which it skips, which it asks for, when a scan is too weak to judge by), when
//! it finds itself lost, and which of its hypotheses it reports.

use rand::SeedableRng;
use rapier2d::math::Vector;

use super::*;
use crate::map::{MapMetadata, OCCUPIED, OccupancyGrid};

/// A 4 × 4 m room of 0.05 m cells walled all round, one cell thick (the walls' inner faces
/// at 0.05 and 3.95 m), in a map a metre wider all round of unknown space: an end point a
/// little beyond a wall stays on the map.
fn room() -> crate::map::Map {
    let n = 120u32;
    let cells = (0..n * n)
        .map(|i| {
            let (col, row) = (i % n, i / n);
            let wall = |k: u32| k == 20 || k == 99;
            let inside = |k: u32| (20..=99).contains(&k);
            if (wall(col) && inside(row)) || (wall(row) && inside(col)) {
                OCCUPIED
            } else if inside(col) && inside(row) {
                0
            } else {
                crate::map::UNKNOWN
            }
        })
        .collect();
    let grid = OccupancyGrid::new(n, n, 0.05, Vector::new(-1.0, -1.0), cells);
    let yaml = "image: room.pgm\nresolution: 0.05\norigin: [-1.0, -1.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let metadata = MapMetadata::from_yaml_str(yaml, std::path::Path::new("room.yaml")).unwrap();
    crate::map::Map::from_grid("room.yaml".into(), metadata, grid)
}

/// The range from (x, y) along `angle` to the room's inner faces, by hand.
fn to_wall(x: f32, y: f32, angle: f32) -> f32 {
    let (s, c) = angle.sin_cos();
    let along = |p: f32, d: f32| {
        if d > 1e-6 {
            (3.95 - p) / d
        } else if d < -1e-6 {
            (0.05 - p) / d
        } else {
            f32::INFINITY
        }
    };
    along(x, c).min(along(y, s))
}

/// 360 beams from `pose`; those less than `hidden_deg` from straight ahead end 0.5 m out,
/// on something the map does not have.
fn scan(pose: Pose, hidden_deg: f32) -> Scan {
    let increment = 1f32.to_radians();
    let ranges_m = (0..360)
        .map(|i| {
            let beam = i as f32 * increment;
            let hidden = wrap_angle(beam).abs().to_degrees() < hidden_deg;
            if hidden { 0.5 } else { to_wall(pose.x, pose.y, pose.yaw_rad + beam) }
        })
        .collect();
    Scan { time_secs: 0.0, pose, angle_increment_rad: increment, ranges_m }
}

#[test]
fn beams_the_map_cannot_explain_are_skipped_unless_almost_all_are() {
    // All 60 beams asked for however sure the filter is.
    let config = LocalisationConfig { confident_beams: 60, ..LocalisationConfig::default() };
    let map = room();
    let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
    let truth = Pose::new(1.5, 2.0, 0.0);
    let mut filter = ParticleFilter::around(config, truth, ChaCha8Rng::seed_from_u64(1));
    // The occupant 0.5 m ahead hides the beams within 31° of straight ahead: of the 60
    // beams used (every sixth degree, 0°, 6°, … 354°), 0°…30° and 330°…354°, 11.
    assert_eq!(filter.correct(&scan(truth, 31.0), &field), 60 - 11);
    // The walls all 0.5 m off (a kidnap, or a map of another home): every beam is
    // unexplained, so the filter, not the world, is wrong; none is skipped.
    assert_eq!(filter.correct(&scan(truth, 181.0), &field), 60);
    // Off, every beam counts.
    let off = LocalisationConfig { beam_skip: false, ..config };
    let mut filter = ParticleFilter::around(off, truth, ChaCha8Rng::seed_from_u64(1));
    assert_eq!(filter.correct(&scan(truth, 31.0), &field), 60);
}

#[test]
fn a_scan_that_sees_too_little_of_the_map_neither_judges_the_filter_nor_draws_new_particles() {
    let config = LocalisationConfig { confident_beams: 60, ..LocalisationConfig::default() };
    let map = room();
    let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
    let truth = Pose::new(2.0, 2.0, 0.0);
    let mut filter = ParticleFilter::around(config, truth, ChaCha8Rng::seed_from_u64(2));
    filter.correct(&scan(truth, 0.0), &field);
    let (slow, fast) = (filter.w_slow, filter.w_fast);
    // The filter as if it had been doing badly: it asks for new particles.
    filter.w_fast = slow / 2.0;
    assert!(filter.injection(&field) > 0.4);
    // Only the beams within 20° of straight ahead return (0°, ±6°, ±12°, ±18°: 7 of the 60
    // used, under 15).
    let mut sparse = scan(truth, 0.0);
    for (i, range) in sparse.ranges_m.iter_mut().enumerate() {
        if wrap_angle((i as f32).to_radians()).abs().to_degrees() > 20.0 {
            *range = f32::INFINITY;
        }
    }
    assert_eq!(filter.correct(&sparse, &field), 7);
    assert_eq!((filter.w_slow, filter.w_fast), (slow, slow / 2.0), "the averages stay");
    assert_eq!(filter.injection(&field), 0.0);
    assert!(fast > 0.0);
}

#[test]
fn the_likelihoods_wobble_draws_no_new_particle_and_a_real_drop_does() {
    let config = LocalisationConfig::default();
    let map = room();
    let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
    let truth = Pose::new(2.0, 2.0, 0.0);
    let mut filter = ParticleFilter::around(config, truth, ChaCha8Rng::seed_from_u64(3));
    filter.correct(&scan(truth, 0.0), &field);
    let slow = filter.w_slow;
    // The fast average 8 % below the slow one, as when the ipa apartment's week lost itself:
    // augmented MCL would ask for 8 % new particles, and none is drawn.
    filter.w_fast = 0.92 * slow;
    assert_eq!(filter.injection(&field), 0.0);
    // 30 % below: the share augmented MCL asks for, 1 − w_fast/w_slow.
    filter.w_fast = 0.7 * slow;
    assert!((filter.injection(&field) - 0.3).abs() < 1e-9, "{}", filter.injection(&field));
    // While searching, the search's own share still holds.
    filter.w_fast = slow;
    filter.searching = 1;
    assert_eq!(filter.injection(&field), SEARCH_INJECTION);
}

#[test]
fn a_filter_sure_of_itself_weighs_on_the_confident_beams_and_one_that_is_not_on_all() {
    let config = LocalisationConfig::default();
    let map = room();
    let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
    let truth = Pose::new(2.0, 2.0, 0.3);
    // Started σ 0.1 m and 5° about the truth: not sure (σ above 5 cm), every beam.
    let mut filter = ParticleFilter::around(config, truth, ChaCha8Rng::seed_from_u64(3));
    assert_eq!(filter.correct(&scan(truth, 0.0), &field), config.beams);
    // Started within a millimetre and 0.1°: sure, the confident beams.
    let tight = LocalisationConfig { initial_stddev_m: 0.001, initial_stddev_deg: 0.1, ..config };
    let mut filter = ParticleFilter::around(tight, truth, ChaCha8Rng::seed_from_u64(3));
    assert_eq!(filter.correct(&scan(truth, 0.0), &field), config.confident_beams);
    // Told to search again about a pose: not sure any more.
    filter.widen(truth, 1.0, 0.5);
    assert_eq!(filter.correct(&scan(truth, 0.0), &field), config.beams);
}

#[test]
fn a_filter_sure_of_the_wrong_place_finds_itself_lost_although_beam_skipping_hides_the_misfit() {
    let config = LocalisationConfig { confident_beams: 60, ..LocalisationConfig::default() };
    let map = room();
    let field = LikelihoodField::new(&map, &config, 0.105, 3.5);
    let believed = Pose::new(1.5, 2.0, 0.0);
    let mut filter = ParticleFilter::around(config, believed, ChaCha8Rng::seed_from_u64(4));
    for _ in 0..5 {
        filter.correct(&scan(believed, 0.0), &field);
    }
    assert!(!filter.asks_much());
    // The robot is 1 m further along x than the filter believes. Seen from where it believes,
    // the beams that end on the walls along x still end on them, 1 m along; those that end on
    // the walls across x end 1 m off a wall, more than beam skipping's 0.5 m, and are skipped.
    let truth = Pose::new(2.5, 2.0, 0.0);
    let kept = filter.correct(&scan(truth, 0.0), &field);
    assert!(kept > 6 && kept < 60, "some beams, not almost all, skipped: {kept} kept");
    // The kept beams fit as well as ever: judged by their likelihood alone the filter would
    // stay sure. More than 40 % of the usable beams skipped, three scans in a row, it is lost.
    assert!(kept < 36, "{kept} of 60 kept: more than 40 % skipped");
    assert!(!filter.asks_much(), "one scan is not yet lost");
    for _ in 0..2 {
        filter.correct(&scan(truth, 0.0), &field);
    }
    assert!(filter.asks_much(), "asked for {:.3}", filter.injection(&field));
}

#[test]
fn the_estimate_is_the_heaviest_hypothesis_and_its_spread_says_there_are_two() {
    let config = LocalisationConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // 70 % of the weight about (1, 1) facing along x, on a bin's corner (the bins are 1 m),
    // 30 % about (11, 1) facing the other way: places alike, 10 m apart.
    let near = Pose::new(1.0, 1.0, 0.0);
    let far = Pose::new(11.0, 1.0, std::f32::consts::PI);
    let mut particles = draw_around(140, near, 0.05, 0.02, &mut rng);
    particles.extend(draw_around(60, far, 0.05, 0.02, &mut rng));
    for (k, p) in particles.iter_mut().enumerate() {
        p.weight = if k < 140 { 0.7 / 140.0 } else { 0.3 / 60.0 };
    }
    let filter = ParticleFilter::with(config, particles, rng);
    let estimate = filter.estimate();
    // The mean of the whole cloud would be x = 0.7·1 + 0.3·11 = 4 m; the heavier hypothesis's
    // mean is within a few σ/√140 ≈ 4 mm of (1, 1).
    assert!((estimate.pose.position() - near.position()).length() < 0.02, "{:?}", estimate.pose);
    assert!(estimate.pose.yaw_rad.abs() < 0.01);
    // About it, the other hypothesis spreads x by 0.3·10² = 30 m²: not converged.
    assert!(estimate.covariance[0][0] > 25.0 && !estimate.converged());
}
