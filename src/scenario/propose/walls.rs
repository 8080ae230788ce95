//! Straight walls for `scenario new` to hang objects on, found as a SLAM map draws them: at a
//! slant as steps, a few cells thick and ragged, with cells missing and furniture against them.

use rapier2d::math::Vector;

use super::Ground;
use crate::map::{Cell, OCCUPIED};

/// How far a straight wall's surface may stray from its fitted line \[m\]: a SLAM map's walls
/// are ragged by a cell or two (two at the 0.05 m cells most maps have).
pub(super) const RAGGED_M: f32 = 0.1;
/// The share of probes under an object that may miss its wall (a cell not drawn), meet it off
/// the line or meet unknown space rather than an occupied cell.
const WALL_GAPS: f32 = 0.15;
/// The least half length of wall a line is fitted over \[m\]: over a switch's 0.2 m, a cell of
/// raggedness turns the line by 15° and more.
const FIT_HALF_M: f32 = 0.4;
/// How far a wall may turn from its face's axis and still be fitted from it \[°\].
const WALL_TILT_DEG: f32 = 30.0;

/// A straight stretch of wall: the point on it an object hangs at, and its normal into the room.
#[derive(Debug, Clone, Copy)]
pub(super) struct Wall {
    pub on_wall: Vector,
    pub normal: Vector,
}

/// A wall cell whose face looks into free space: the cell and the outward direction in cells.
#[derive(Debug, Clone, Copy)]
pub(super) struct Face {
    cell: Cell,
    normal: (i32, i32),
}

impl Ground<'_> {
    /// Every wall cell with free space straight in front of it.
    pub(super) fn faces(&self) -> Vec<Face> {
        let mut faces = Vec::new();
        for row in 0..self.grid.height() {
            for col in 0..self.grid.width() {
                let cell = Cell { col, row };
                if self.grid.value(cell) != OCCUPIED {
                    continue;
                }
                for normal in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    if self.step(cell, normal, 1).is_some_and(|front| self.is_free(front)) {
                        faces.push(Face { cell, normal });
                    }
                }
            }
        }
        faces
    }

    /// The wall at `face` as a straight line, if it is one where an object `half_width_m` wide
    /// would hang: its surface probed straight in from the room at every half cell along it,
    /// over [`FIT_HALF_M`] each side (a longer base than a switch's width, so that a cell of
    /// raggedness does not turn the line), and a line fitted to where each probe first meets
    /// anything not free. A SLAM map draws a wall at a slant as steps, a few cells thick and
    /// ragged, with cells missing, and furniture stands against it; so the fit drops the probe
    /// farthest from its line until every one left is within [`RAGGED_M`], and the wall counts
    /// when half the base is left and, under the object itself, every probe met the line on an
    /// occupied cell (the simulator's wall: unknown space is no wall to it) but [`WALL_GAPS`] of
    /// them. A line turned more than [`WALL_TILT_DEG`] from the face's axis crosses a corner.
    pub(super) fn wall_at(&self, face: Face, half_width_m: f32) -> Option<Wall> {
        let resolution = self.grid.resolution_m();
        let n0 = Vector::new(face.normal.0 as f32, face.normal.1 as f32);
        let t0 = Vector::new(-n0.y, n0.x);
        let origin = self.grid.center_of(face.cell) + n0 * (resolution / 2.0);
        let half_step = resolution / 2.0;
        let halves = (half_width_m.max(FIT_HALF_M) / half_step).ceil() as i32;
        let under = (half_width_m / half_step).ceil() as i32;
        // From far enough out that a wall turned by the most allowed is still ahead of every
        // probe, to as far behind the face.
        let reach_m = RAGGED_M + resolution + halves as f32 * half_step * WALL_TILT_DEG.to_radians().tan();
        let step = resolution / 4.0;
        // (offset along the face, depth behind it, under the object).
        let mut hits: Vec<(f32, f32, bool)> = Vec::new();
        for k in -halves..=halves {
            let s = k as f32 * half_step;
            let start = origin + t0 * s + n0 * reach_m;
            // A probe starting inside something met it in front of any line it could have.
            if !self.grid.cell_at(start).is_some_and(|c| self.is_free(c)) {
                continue;
            }
            let hit = (1..=(2.0 * reach_m / step).ceil() as i32).find_map(|j| {
                let cell = self.grid.cell_at(start - n0 * (j as f32 * step))?;
                // The probe runs along the grid's axis: it meets the cell at its face.
                let met = self.grid.center_of(cell) + n0 * (resolution / 2.0);
                (!self.is_free(cell)).then(|| ((origin - met).dot(n0), self.grid.value(cell) == OCCUPIED))
            });
            if let Some((depth, true)) = hit {
                hits.push((s, depth, k.abs() <= under));
            }
        }
        let (a, b) = loop {
            let (a, b) = fit_line(&hits)?;
            // Residuals across the fitted line, not along the face's axis.
            let scale = (1.0 + b * b).sqrt();
            let (worst, residual) = hits
                .iter()
                .enumerate()
                .map(|(i, &(s, d, _))| (i, (d - a - b * s).abs() / scale))
                .max_by(|x, y| x.1.total_cmp(&y.1))?;
            if residual <= RAGGED_M {
                break (a, b);
            }
            hits.swap_remove(worst);
        };
        let held_under = hits.iter().filter(|h| h.2).count();
        let enough = 2 * hits.len() > (2 * halves + 1) as usize
            && held_under as f32 >= (1.0 - WALL_GAPS) * (2 * under + 1) as f32;
        if !enough || b.abs() > WALL_TILT_DEG.to_radians().tan() {
            return None;
        }
        Some(Wall { on_wall: origin - n0 * a, normal: (n0 + t0 * b) / (1.0 + b * b).sqrt() })
    }
}

/// The least-squares line d = a + b·s through the points (s, d, _), if they do not all share
/// one s.
fn fit_line(points: &[(f32, f32, bool)]) -> Option<(f32, f32)> {
    let n = points.len() as f32;
    let mean_s = points.iter().map(|p| p.0).sum::<f32>() / n;
    let mean_d = points.iter().map(|p| p.1).sum::<f32>() / n;
    let spread: f32 = points.iter().map(|p| (p.0 - mean_s).powi(2)).sum();
    if spread <= 0.0 {
        return None;
    }
    let b = points.iter().map(|p| (p.0 - mean_s) * (p.1 - mean_d)).sum::<f32>() / spread;
    Some((mean_d - b * mean_s, b))
}
