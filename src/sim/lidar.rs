//! The 2-D lidar: an LDS-01 by default (360 beams at 1°, 0.12–3.5 m, 5 Hz).
//!
//! Beams are cast against the map with [`WallCaster`] and against every body the map does not
//! show with parry's exact ray tests; the nearer hit is the range.
//!
//! Range noise is Gaussian with σ = accuracy / 2, reading the datasheet's accuracy (±15 mm below
//! 0.5 m, ±5 % from 0.5 to 3.5 m) as a two-sigma bound.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier2d::math::Vector;
use rapier2d::prelude::Ray;
use serde::{Deserialize, Serialize};

use super::raycast::WallCaster;
use super::world::World;
use crate::checks::{FieldProblem, non_negative, positive};
use crate::geometry::Pose;

/// Lidar parameters. Defaults are the LDS-01 on TurtleBot3 (ROBOTIS e-Manual).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LidarSpec {
    /// Beams per revolution, evenly spaced over 360°.
    pub beams: u32,
    /// Shortest measurable range \[m\].
    pub min_range_m: f32,
    /// Longest measurable range \[m\].
    pub max_range_m: f32,
    /// Revolutions per second \[Hz\].
    pub rate_hz: f32,
    /// Accuracy below `near_limit_m` \[m\].
    pub near_accuracy_m: f32,
    /// Range up to which `near_accuracy_m` applies \[m\].
    pub near_limit_m: f32,
    /// Accuracy beyond `near_limit_m`, as a fraction of the range.
    pub far_accuracy_fraction: f32,
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            beams: 360,
            min_range_m: 0.12,
            max_range_m: 3.5,
            rate_hz: 5.0,
            near_accuracy_m: 0.015,
            near_limit_m: 0.5,
            far_accuracy_fraction: 0.05,
        }
    }
}

impl LidarSpec {
    /// The datasheet accuracy at a range \[m\].
    pub fn accuracy_m(&self, range_m: f32) -> f32 {
        if range_m < self.near_limit_m { self.near_accuracy_m } else { self.far_accuracy_fraction * range_m }
    }

    /// Angle between beams \[rad\].
    pub fn angle_increment_rad(&self) -> f32 {
        std::f32::consts::TAU / self.beams as f32
    }
}

/// One revolution of ranges. Beam i points at `pose.yaw_rad + i · angle_increment_rad`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// Sim time of the scan \[s\].
    pub time_secs: f64,
    /// Where the sensor was (the robot's centre and heading).
    pub pose: Pose,
    /// Angle between beams \[rad\].
    pub angle_increment_rad: f32,
    /// Ranges \[m\]: `f32::INFINITY` where nothing was within range, `f32::NAN` where an object
    /// was closer than the minimum range (as a real sensor, no valid reading).
    pub ranges_m: Vec<f32>,
}

impl Scan {
    /// The angle of beam `i` in the sensor frame \[rad\].
    pub fn beam_angle_rad(&self, i: usize) -> f32 {
        i as f32 * self.angle_increment_rad
    }

    /// Valid returns in the map frame: beam index, range \[m\] and point \[m\]. Beam
    /// directions are rotated on from one to the next, which saves two trigonometric calls a
    /// beam.
    pub fn returns_world(&self) -> impl Iterator<Item = (usize, f32, Vector)> + '_ {
        let (step_sin, step_cos) = self.angle_increment_rad.sin_cos();
        let origin = self.pose.position();
        let mut direction = self.pose.heading();
        self.ranges_m.iter().enumerate().filter_map(move |(i, &range)| {
            let beam = direction;
            direction = Vector::new(beam.x * step_cos - beam.y * step_sin, beam.x * step_sin + beam.y * step_cos);
            range.is_finite().then(|| (i, range, origin + beam * range))
        })
    }

    /// Valid returns as points in the sensor frame (x forward, y left) \[m\].
    pub fn points_local(&self) -> impl Iterator<Item = Vector> + '_ {
        self.ranges_m.iter().enumerate().filter(|(_, r)| r.is_finite()).map(|(i, &r)| {
            let a = self.beam_angle_rad(i);
            Vector::new(a.cos(), a.sin()) * r
        })
    }
}

/// The lidar on the robot: a spec, its noise stream, and a buffer of beam directions.
pub struct Lidar {
    spec: LidarSpec,
    rng: ChaCha8Rng,
    /// (cos, sin) of each beam's angle in the sensor frame.
    beam_directions: Vec<(f32, f32)>,
    /// The beams' directions in the map frame for the current scan (a reused buffer).
    directions: Vec<Vector>,
    rays_cast: u64,
}

impl Lidar {
    /// A lidar drawing its noise from `rng`.
    pub fn new(spec: LidarSpec, rng: ChaCha8Rng) -> Self {
        let beam_directions =
            (0..spec.beams).map(|i| (i as f32 * spec.angle_increment_rad()).sin_cos()).map(|(s, c)| (c, s)).collect();
        Self { spec, rng, beam_directions, directions: Vec::new(), rays_cast: 0 }
    }

    /// The spec.
    pub fn spec(&self) -> &LidarSpec {
        &self.spec
    }

    /// Rays cast so far.
    pub fn rays_cast(&self) -> u64 {
        self.rays_cast
    }

    /// True ranges \[m\] from `pose` against the map and the world's unmapped bodies:
    /// `None` where nothing lies within the maximum range.
    pub fn true_ranges(&mut self, caster: &WallCaster, world: &World, pose: Pose, out: &mut Vec<Option<f32>>) {
        out.clear();
        let (s, c) = pose.yaw_rad.sin_cos();
        let origin = pose.position();
        let max = self.spec.max_range_m;
        self.directions.clear();
        self.directions
            .extend(self.beam_directions.iter().map(|&(bc, bs)| Vector::new(c * bc - s * bs, s * bc + c * bs)));
        caster.cast_scan(origin, pose.yaw_rad, &self.directions, max, out);
        for collider in world.unmapped_colliders() {
            for (range, &direction) in out.iter_mut().zip(&self.directions) {
                let limit = range.unwrap_or(max);
                if let Some(hit) =
                    collider.shape().cast_ray(collider.position(), &Ray::new(origin, direction), limit, true)
                {
                    *range = Some(hit);
                }
            }
        }
        self.rays_cast += self.beam_directions.len() as u64;
    }

    /// One noisy revolution from the robot's pose.
    pub fn scan(&mut self, caster: &WallCaster, world: &World, pose: Pose, time_secs: f64) -> Scan {
        let mut truth = Vec::with_capacity(self.beam_directions.len());
        self.true_ranges(caster, world, pose, &mut truth);
        let ranges_m = truth.into_iter().map(|range| self.measure(range)).collect();
        Scan { time_secs, pose, angle_increment_rad: self.spec.angle_increment_rad(), ranges_m }
    }

    /// What the sensor reports for a true range.
    fn measure(&mut self, true_range_m: Option<f32>) -> f32 {
        let Some(range) = true_range_m else { return f32::INFINITY };
        if range < self.spec.min_range_m {
            return f32::NAN;
        }
        let z: f32 = self.rng.sample(StandardNormal);
        let measured = range + z * self.spec.accuracy_m(range) / 2.0;
        if measured > self.spec.max_range_m { f32::INFINITY } else { measured.max(self.spec.min_range_m) }
    }
}

impl LidarSpec {
    /// Checks the lidar's numbers, naming the field within `lidar`.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        if self.beams == 0 {
            return Err(FieldProblem::new("beams", "must be at least 1, got 0"));
        }
        if !(self.min_range_m >= 0.0 && self.min_range_m < self.max_range_m) {
            return Err(FieldProblem::new(
                "min_range_m",
                format!("must be >= 0 and below max_range_m {}, got {}", self.max_range_m, self.min_range_m),
            ));
        }
        positive("rate_hz", f64::from(self.rate_hz))?;
        non_negative("near_accuracy_m", f64::from(self.near_accuracy_m))?;
        non_negative("near_limit_m", f64::from(self.near_limit_m))?;
        non_negative("far_accuracy_fraction", f64::from(self.far_accuracy_fraction))
    }
}
