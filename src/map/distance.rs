//! Euclidean distance from every cell to the nearest occupied cell.
//!
//! Computed exactly with the separable lower-envelope algorithm of Felzenszwalb & Huttenlocher,
//! "Distance Transforms of Sampled Functions" (Theory of Computing 8, 2012): a 1-D transform of
//! squared distances along each column, then along each row. Distances are between cell centres.
//! The field serves inflation (the costmap) and the lidar, which steps along a beam by it.

use super::grid::OccupancyGrid;

/// Squared distance used where no occupied cell exists.
const FAR: f32 = 1e20;

/// Distance from each cell centre to the nearest occupied cell's centre, in cells.
#[derive(Debug, Clone)]
pub struct DistanceField {
    width: u32,
    distance_cells: Vec<f32>,
}

impl DistanceField {
    /// Computes the field of a grid; occupied means value 100.
    pub fn from_grid(grid: &OccupancyGrid) -> Self {
        let (width, height) = (grid.width() as usize, grid.height() as usize);
        let mut squared: Vec<f32> = grid.values().iter().map(|&v| if v == 100 { 0.0 } else { FAR }).collect();
        let mut line = Vec::new();
        let mut out = Vec::new();
        for col in 0..width {
            line.clear();
            line.extend((0..height).map(|row| squared[row * width + col]));
            transform_1d(&line, &mut out);
            for (row, value) in out.iter().enumerate() {
                squared[row * width + col] = *value;
            }
        }
        for row in 0..height {
            let span = row * width..(row + 1) * width;
            line.clear();
            line.extend_from_slice(&squared[span.clone()]);
            transform_1d(&line, &mut out);
            squared[span].copy_from_slice(&out);
        }
        let distance_cells = squared.into_iter().map(|s| if s >= FAR { f32::INFINITY } else { s.sqrt() }).collect();
        Self { width: grid.width(), distance_cells }
    }

    /// Distance at a row-major index, in cells (infinite on a map without occupied cells).
    #[inline]
    pub fn at_index(&self, index: usize) -> f32 {
        self.distance_cells[index]
    }

    /// Distance at a column and row, in cells.
    #[inline]
    pub fn at(&self, col: u32, row: u32) -> f32 {
        self.distance_cells[row as usize * self.width as usize + col as usize]
    }

    /// All distances, row-major, in cells.
    pub fn values(&self) -> &[f32] {
        &self.distance_cells
    }
}

/// 1-D squared distance transform: out\[q\] = min_p (q − p)² + f\[p\], over the finite f\[p\].
fn transform_1d(f: &[f32], out: &mut Vec<f32>) {
    let n = f.len();
    out.clear();
    out.resize(n, FAR);
    // vertex[k]: the k-th parabola of the lower envelope; it rules over boundary[k]..boundary[k+1].
    let mut vertex = vec![0usize; n];
    let mut boundary = vec![0f32; n + 1];
    let mut count = 0usize;
    for q in (0..n).filter(|&q| f[q] < FAR) {
        let height_q = f[q] + (q * q) as f32;
        while count > 0 {
            let p = vertex[count - 1];
            let s = (height_q - (f[p] + (p * p) as f32)) / (2.0 * (q - p) as f32);
            if count > 1 && s <= boundary[count - 1] {
                count -= 1; // parabola p is hidden by its neighbours
            } else {
                boundary[count] = s;
                break;
            }
        }
        if count == 0 {
            boundary[0] = f32::NEG_INFINITY;
        }
        vertex[count] = q;
        count += 1;
        boundary[count] = f32::INFINITY;
    }
    if count == 0 {
        return;
    }
    let mut k = 0usize;
    for (q, slot) in out.iter_mut().enumerate() {
        while boundary[k + 1] < q as f32 {
            k += 1;
        }
        let d = q as f32 - vertex[k] as f32;
        *slot = d * d + f[vertex[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier2d::math::Vector;

    /// Brute force: the minimum over every occupied cell.
    fn brute_force(grid: &OccupancyGrid) -> Vec<f32> {
        let w = grid.width() as usize;
        let occupied: Vec<(f32, f32)> =
            (0..grid.len()).filter(|&i| grid.values()[i] == 100).map(|i| ((i % w) as f32, (i / w) as f32)).collect();
        (0..grid.len())
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                occupied
                    .iter()
                    .map(|(ox, oy)| ((x - ox).powi(2) + (y - oy).powi(2)).sqrt())
                    .fold(f32::INFINITY, f32::min)
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_on_a_scattered_grid() {
        let (w, h) = (23u32, 17u32);
        // A deterministic scatter of occupied cells (a linear congruential pattern).
        let cells = (0..w * h).map(|i| if (i * 37 + 11) % 29 == 0 { 100 } else { 0 }).collect();
        let grid = OccupancyGrid::new(w, h, 0.05, Vector::ZERO, cells);
        let field = DistanceField::from_grid(&grid);
        for (got, want) in field.values().iter().zip(brute_force(&grid)) {
            assert!((got - want).abs() < 1e-4, "got {got}, want {want}");
        }
    }

    #[test]
    fn one_wall_cell_gives_hand_checked_distances() {
        let mut cells = vec![0; 25];
        cells[12] = 100; // centre of a 5x5 grid
        let grid = OccupancyGrid::new(5, 5, 1.0, Vector::ZERO, cells);
        let field = DistanceField::from_grid(&grid);
        assert_eq!(field.at(2, 2), 0.0);
        assert_eq!(field.at(4, 2), 2.0);
        assert!((field.at(0, 0) - 8f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn empty_map_is_infinitely_far() {
        let grid = OccupancyGrid::new(3, 3, 1.0, Vector::ZERO, vec![0; 9]);
        assert!(DistanceField::from_grid(&grid).at(1, 1).is_infinite());
    }
}
