//! Ray casting against the map's occupied cells, fast enough for a lidar at thousands of times
//! real time.
//!
//! A beam jumps along by the distance field: a point inside a cell whose centre lies D cells from
//! the nearest occupied centre is at least D − √2 cells from any occupied cell's square (half a
//! diagonal for the point's offset in its cell, half for the square), so the beam may jump that
//! far without missing a wall. Near walls, where the jump would be under a cell, an exact cell
//! walk (Amanatides & Woo, "A Fast Voxel Traversal Algorithm", 1987) takes over until the beam
//! enters an occupied cell — exactly where the physics world's wall rectangles begin — or is in
//! the open again.
//!
//! Speed: a scan's beams advance in interleaved groups so their memory reads overlap, and share
//! the origin's first jump. On the small house a beam takes about 4.7 jumps and walks 3.5 cells.

use rapier2d::math::Vector;

use crate::map::Map;

/// Beams a scan advances together in [`GridRayCaster::cast_scan`].
pub const LANES: usize = 4;

/// A walk hands back to jumps in a cell this far from walls \[cells\]: the next jump is ≥ 2 cells.
const OPEN_CELLS: f32 = 2.0 + std::f32::consts::SQRT_2;

/// Casts rays against a map's occupied cells.
#[derive(Debug, Clone, Copy)]
pub struct GridRayCaster<'a> {
    /// Distance from each cell's centre to the nearest occupied cell's centre \[cells\].
    field: &'a [f32],
    width: u32,
    height: u32,
    resolution_m: f32,
    origin_m: Vector,
}

impl<'a> GridRayCaster<'a> {
    /// A caster over a map's distance field.
    pub fn new(map: &'a Map) -> Self {
        Self {
            field: map.distance.values(),
            width: map.grid.width(),
            height: map.grid.height(),
            resolution_m: map.grid.resolution_m(),
            origin_m: map.grid.origin_m(),
        }
    }

    /// Distance \[m\] along the unit vector `direction` from `origin_m` to the first occupied cell,
    /// or `None` if there is none within `max_range_m` (or the beam leaves the map).
    pub fn cast(&self, origin_m: Vector, direction: Vector, max_range_m: f32) -> Option<f32> {
        let frame = self.frame(origin_m, max_range_m);
        let mut t = 0.0;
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
    /// memory reads of independent beams instead of waiting on each; and every beam starts with
    /// the jump of the origin's cell, which they share.
    pub fn cast_scan(&self, origin_m: Vector, directions: &[Vector], max_range_m: f32, out: &mut Vec<Option<f32>>) {
        out.clear();
        out.resize(directions.len(), None);
        let frame = self.frame(origin_m, max_range_m);
        let start = self.cell_distance(frame.start).map_or(0.0, jump_cells);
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

    fn frame(&self, origin_m: Vector, max_range_m: f32) -> Frame {
        let inv_res = 1.0 / self.resolution_m;
        Frame {
            start: (origin_m - self.origin_m) * inv_res,
            max_t: max_range_m * inv_res,
            width: self.width as f32,
            height: self.height as f32,
        }
    }

    /// The distance field at the cell containing a grid-coordinate point, if on the map.
    fn cell_distance(&self, p: Vector) -> Option<f32> {
        (p.x >= 0.0 && p.y >= 0.0 && p.x < self.width as f32 && p.y < self.height as f32)
            .then(|| self.field[p.y as usize * self.width as usize + p.x as usize])
    }

    /// One step of a beam at ray parameter `t` \[cells\]: a jump, or a cell walk that ends at a
    /// wall, the beam's end, or open space again.
    #[inline(always)]
    fn advance(&self, frame: &Frame, direction: Vector, t: f32) -> Step {
        if t > frame.max_t {
            return Step::Done(None);
        }
        let p = frame.start + direction * t;
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x < frame.width && p.y < frame.height) {
            return Step::Done(None);
        }
        let jump = jump_cells(self.field[p.y as usize * self.width as usize + p.x as usize]);
        if jump >= 1.0 {
            return Step::Continue(t + jump);
        }
        match self.walk(p, direction, t, frame.max_t) {
            Walk::Hit(t_hit) => Step::Done(Some(t_hit * self.resolution_m)),
            Walk::Miss => Step::Done(None),
            // A nudge past the cell boundary, so rounding cannot put the beam back a cell.
            Walk::Continue(t_next) => Step::Continue(t_next + 1e-3),
        }
    }

    /// Walks cell by cell from `p` (at ray parameter `t`, in cells) until a wall, the end of the
    /// beam, or a cell open enough for jumps again.
    fn walk(&self, p: Vector, direction: Vector, t: f32, max_t: f32) -> Walk {
        let (width, height) = (self.width as i32, self.height as i32);
        let (mut col, mut row) = (p.x as i32, p.y as i32);
        // Per axis: the step direction, the ray parameter of the next cell boundary, and the
        // parameter between boundaries.
        let axis = |pos: f32, cell: i32, dir: f32| -> (i32, f32, f32) {
            let inv = 1.0 / dir;
            if dir > 0.0 {
                (1, t + (cell as f32 + 1.0 - pos) * inv, inv)
            } else if dir < 0.0 {
                (-1, t + (cell as f32 - pos) * inv, -inv)
            } else {
                (0, f32::INFINITY, f32::INFINITY)
            }
        };
        let (step_x, mut next_x, delta_x) = axis(p.x, col, direction.x);
        let (step_y, mut next_y, delta_y) = axis(p.y, row, direction.y);
        let mut t_entry = t;
        let mut first = true;
        loop {
            let distance = self.field[row as usize * width as usize + col as usize];
            if distance == 0.0 {
                return Walk::Hit(t_entry);
            }
            if !first && distance >= OPEN_CELLS {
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

/// How far a beam may jump from anywhere in a cell `distance_cells` from walls \[cells\].
#[inline(always)]
fn jump_cells(distance_cells: f32) -> f32 {
    (distance_cells - std::f32::consts::SQRT_2).max(0.0)
}

/// A beam's origin and limits in grid coordinates (cells).
struct Frame {
    start: Vector,
    max_t: f32,
    width: f32,
    height: f32,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{MapMetadata, MapMode, OccupancyGrid};
    use std::path::PathBuf;

    /// A 40×40 map at 0.1 m with a wall column at x = 3.0–3.1 m.
    fn wall_map() -> Map {
        let mut cells = vec![0i8; 1600];
        for row in 0..40 {
            cells[row * 40 + 30] = 100;
        }
        let grid = OccupancyGrid::new(40, 40, 0.1, Vector::ZERO, cells);
        let metadata = MapMetadata {
            image: PathBuf::new(),
            resolution_m: 0.1,
            origin: [0.0; 3],
            occupied_thresh: 0.65,
            free_thresh: 0.196,
            negate: false,
            mode: MapMode::Trinary,
        };
        Map::from_grid(PathBuf::new(), metadata, grid)
    }

    #[test]
    fn ranges_to_a_wall_by_hand() {
        let map = wall_map();
        let caster = GridRayCaster::new(&map);
        // From x = 0.55 m straight at the wall's face at x = 3.0 m: 2.45 m.
        let straight = caster.cast(Vector::new(0.55, 2.0), Vector::new(1.0, 0.0), 3.5).unwrap();
        assert!((straight - 2.45).abs() < 1e-4, "{straight}");
        // At 60° from the wall's normal the beam travels 2.45 / cos 60° = 4.9 m: out of range.
        let (s, c) = 60f32.to_radians().sin_cos();
        assert_eq!(caster.cast(Vector::new(0.55, 0.2), Vector::new(c, s), 3.5), None);
        // At 45°: 2.45·√2 = 3.4648 m.
        let d = Vector::new(1.0, 1.0).normalize();
        let slanted = caster.cast(Vector::new(0.55, 0.2), d, 3.5).unwrap();
        assert!((slanted - 3.4648).abs() < 1e-3, "{slanted}");
        // Away from the wall: the beam leaves the map.
        assert_eq!(caster.cast(Vector::new(0.55, 2.0), Vector::new(-1.0, 0.0), 3.5), None);
    }

    #[test]
    fn a_scan_equals_its_beams_cast_one_by_one() {
        let map = wall_map();
        let caster = GridRayCaster::new(&map);
        let origin = Vector::new(1.23, 1.87);
        let directions: Vec<Vector> =
            (0..37).map(|i| (i as f32 * 0.17).sin_cos()).map(|(s, c)| Vector::new(c, s)).collect();
        let mut scan = Vec::new();
        caster.cast_scan(origin, &directions, 3.5, &mut scan);
        for (range, &direction) in scan.iter().zip(&directions) {
            assert_eq!(*range, caster.cast(origin, direction, 3.5));
        }
    }
}
