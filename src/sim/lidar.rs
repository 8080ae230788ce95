//! The 2-D lidar: an LDS-01 by default (360 beams at 1°, 0.12–3.5 m, 5 Hz).
//!
//! Beams are cast against the map by stepping along the distance field, and against every body
//! the map does not show with parry's exact ray tests. Along a beam, a point inside a cell whose
//! centre lies D cells from the nearest occupied centre is at least D − √2 cells from any occupied
//! cell's square (half a diagonal for the point's offset in its cell, half for the square), so the
//! beam may jump that far without missing a wall. Near walls, where the jump would be less than a
//! cell, an exact cell walk (Amanatides & Woo, "A Fast Voxel Traversal Algorithm", 1987) takes
//! over; the range is the entry into the first occupied cell, which is exactly where the wall
//! rectangles of the physics world begin.
//!
//! Range noise is Gaussian with σ = accuracy / 2, reading the datasheet's accuracy (±15 mm below
//! 0.5 m, ±5 % from 0.5 to 3.5 m) as a two-sigma bound.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier2d::math::Vector;
use rapier2d::prelude::Ray;
use serde::{Deserialize, Serialize};

use crate::geometry::Pose;
use crate::map::{DistanceField, OccupancyGrid};

use super::world::World;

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

    /// Valid returns as points in the sensor frame (x forward, y left) \[m\].
    pub fn points_local(&self) -> impl Iterator<Item = Vector> + '_ {
        self.ranges_m.iter().enumerate().filter(|(_, r)| r.is_finite()).map(|(i, &r)| {
            let a = self.beam_angle_rad(i);
            Vector::new(a.cos(), a.sin()) * r
        })
    }

    /// Valid returns as points in the map frame \[m\].
    pub fn points_world(&self) -> impl Iterator<Item = Vector> + '_ {
        self.points_local().map(|p| self.pose.world_from_local(p))
    }
}

/// Casts rays against the map's occupied cells.
#[derive(Debug, Clone, Copy)]
pub struct GridRayCaster<'a> {
    grid: &'a OccupancyGrid,
    field: &'a DistanceField,
}

/// The walk hands back to distance-field steps once a cell is this far from any wall \[cells\],
/// so the next step is at least 2 cells long.
const WALK_UNTIL_CELLS: f32 = 2.0 + std::f32::consts::SQRT_2;

impl<'a> GridRayCaster<'a> {
    /// A caster over a grid and its distance field.
    pub fn new(grid: &'a OccupancyGrid, field: &'a DistanceField) -> Self {
        Self { grid, field }
    }

    /// Distance \[m\] along the unit vector `direction` from `origin_m` to the first occupied cell,
    /// or `None` if there is none within `max_range_m` (or the beam leaves the map).
    pub fn cast(&self, origin_m: Vector, direction: Vector, max_range_m: f32) -> Option<f32> {
        self.cast_from(origin_m, direction, max_range_m, 0.0)
    }

    /// How far every beam from `origin_m` may jump before its first look \[cells\]: beams of one
    /// scan share it, so a scan computes it once.
    pub fn clear_radius_cells(&self, origin_m: Vector) -> f32 {
        self.grid.cell_at(origin_m).map_or(0.0, |c| (self.field.at(c.col, c.row) - std::f32::consts::SQRT_2).max(0.0))
    }

    /// As [`Self::cast`], skipping the first `start_cells` of the beam, known to be clear.
    pub fn cast_from(&self, origin_m: Vector, direction: Vector, max_range_m: f32, start_cells: f32) -> Option<f32> {
        let frame = Frame::new(self, origin_m, max_range_m);
        let mut t = start_cells;
        loop {
            match self.advance(&frame, direction, t) {
                Step::Continue(t_next) => t = t_next,
                Step::Done(range) => return range,
            }
        }
    }

    /// Every beam of a scan from `origin_m` at once: `out[i]` is the range along `directions[i]`.
    ///
    /// Beams advance in groups of [`LANES`], one step each in turn, so the processor overlaps the
    /// memory reads of independent beams instead of waiting on each; and every beam starts at the
    /// origin's clear radius, which they share.
    pub fn cast_scan(&self, origin_m: Vector, directions: &[Vector], max_range_m: f32, out: &mut Vec<Option<f32>>) {
        out.clear();
        out.resize(directions.len(), None);
        let frame = Frame::new(self, origin_m, max_range_m);
        let start = self.clear_radius_cells(origin_m);
        for (group, beams) in directions.chunks(LANES).enumerate() {
            let mut t = [start; LANES];
            let mut active = [false; LANES];
            active[..beams.len()].fill(true);
            let mut remaining = beams.len();
            while remaining > 0 {
                for (k, &direction) in beams.iter().enumerate() {
                    if !active[k] {
                        continue;
                    }
                    match self.advance(&frame, direction, t[k]) {
                        Step::Continue(t_next) => t[k] = t_next,
                        Step::Done(range) => {
                            out[group * LANES + k] = range;
                            active[k] = false;
                            remaining -= 1;
                        }
                    }
                }
            }
        }
    }

    /// One step of a beam at ray parameter `t` [cells]: a distance-field jump, or a cell walk
    /// that ends at a wall, the beam's end, or open space again.
    #[inline(always)]
    fn advance(&self, frame: &Frame<'_>, direction: Vector, t: f32) -> Step {
        if t > frame.max_t {
            return Step::Done(None);
        }
        let p = frame.start + direction * t;
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x < frame.width && p.y < frame.height) {
            return Step::Done(None);
        }
        let safe_step = frame.field[p.y as usize * frame.stride + p.x as usize] - std::f32::consts::SQRT_2;
        if safe_step >= 1.0 {
            return Step::Continue(t + safe_step);
        }
        match self.walk(p, direction, t, frame.max_t) {
            Walk::Hit(t_hit) => Step::Done(Some(t_hit * self.grid.resolution_m())),
            Walk::Miss => Step::Done(None),
            // A nudge past the cell boundary, so rounding cannot put the beam back a cell.
            Walk::Continue(t_next) => Step::Continue(t_next + 1e-3),
        }
    }

    /// Walks cell by cell from `p` (at ray parameter `t`, in cells) until a wall, the end of the
    /// beam, or a cell far enough from walls for distance-field steps again.
    fn walk(&self, p: Vector, direction: Vector, t: f32, max_t: f32) -> Walk {
        let (width, height) = (self.grid.width() as i32, self.grid.height() as i32);
        let field = self.field.values();
        let (mut col, mut row) = (p.x as i32, p.y as i32);
        let axis = |pos: f32, cell: i32, dir: f32| -> (i32, f32, f32) {
            if dir > 0.0 {
                (1, t + (cell as f32 + 1.0 - pos) / dir, 1.0 / dir)
            } else if dir < 0.0 {
                (-1, t + (cell as f32 - pos) / dir, -1.0 / dir)
            } else {
                (0, f32::INFINITY, f32::INFINITY)
            }
        };
        let (step_x, mut next_x, delta_x) = axis(p.x, col, direction.x);
        let (step_y, mut next_y, delta_y) = axis(p.y, row, direction.y);
        let mut t_entry = t;
        let mut first = true;
        loop {
            let distance = field[row as usize * width as usize + col as usize];
            if distance == 0.0 {
                return Walk::Hit(t_entry);
            }
            if !first && distance >= WALK_UNTIL_CELLS {
                return Walk::Continue(t_entry);
            }
            first = false;
            if next_x < next_y {
                col += step_x;
                t_entry = next_x;
                next_x += delta_x;
            } else {
                row += step_y;
                t_entry = next_y;
                next_y += delta_y;
            }
            if t_entry > max_t || col < 0 || row < 0 || col >= width || row >= height {
                return Walk::Miss;
            }
        }
    }
}

/// Beams a scan advances together in [`GridRayCaster::cast_scan`].
pub const LANES: usize = 4;

/// A beam's origin and limits in grid coordinates (cells).
struct Frame<'a> {
    start: Vector,
    max_t: f32,
    width: f32,
    height: f32,
    stride: usize,
    field: &'a [f32],
}

impl<'a> Frame<'a> {
    fn new(caster: &GridRayCaster<'a>, origin_m: Vector, max_range_m: f32) -> Self {
        let inv_res = 1.0 / caster.grid.resolution_m();
        Self {
            start: (origin_m - caster.grid.origin_m()) * inv_res,
            max_t: max_range_m * inv_res,
            width: caster.grid.width() as f32,
            height: caster.grid.height() as f32,
            stride: caster.grid.width() as usize,
            field: caster.field.values(),
        }
    }
}

enum Step {
    Continue(f32),
    Done(Option<f32>),
}

enum Walk {
    Hit(f32),
    Miss,
    Continue(f32),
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
    pub fn true_ranges(&mut self, caster: &GridRayCaster<'_>, world: &World, pose: Pose, out: &mut Vec<Option<f32>>) {
        out.clear();
        let (s, c) = pose.yaw_rad.sin_cos();
        let origin = pose.position();
        let max = self.spec.max_range_m;
        self.directions.clear();
        self.directions
            .extend(self.beam_directions.iter().map(|&(bc, bs)| Vector::new(c * bc - s * bs, s * bc + c * bs)));
        caster.cast_scan(origin, &self.directions, max, out);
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
    pub fn scan(&mut self, caster: &GridRayCaster<'_>, world: &World, pose: Pose, time_secs: f64) -> Scan {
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
