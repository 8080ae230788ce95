//! Path smoothing: the staircase of grid cells becomes a smooth curve.
//!
//! Nav2's simple smoother: every interior point is pulled toward its original position and toward
//! the midpoint of its neighbours,
//!   p_i ← p_i + w_data·(o_i − p_i) + w_smooth·(p_{i−1} + p_{i+1} − 2·p_i),
//! repeated until the largest move is below a tolerance. A move that would put a point in a cell
//! of cost ≥ 253 is refused, so smoothing never cuts a corner through a wall.

use rapier2d::math::Vector;

use crate::map::{Cell, INSCRIBED, OccupancyGrid};

/// Weight pulling a point back to where the planner put it.
const W_DATA: f32 = 0.2;
/// Weight pulling a point to the midpoint of its neighbours.
const W_SMOOTH: f32 = 0.3;
/// Stop when no point moves more than this \[m\].
const TOLERANCE_M: f32 = 1e-4;
const MAX_ITERATIONS: usize = 200;

/// Cell centres of `cells` as world points, smoothed against `costs`.
pub fn smooth_path(cells: &[Cell], grid: &OccupancyGrid, costs: &[u8]) -> Vec<Vector> {
    let original: Vec<Vector> = cells.iter().map(|&c| grid.center_of(c)).collect();
    let mut path = original.clone();
    if path.len() < 3 {
        return path;
    }
    let passable = |p: Vector| grid.cell_at(p).is_some_and(|c| costs[grid.index(c)] < INSCRIBED);
    for _ in 0..MAX_ITERATIONS {
        let mut largest_move = 0.0f32;
        for i in 1..path.len() - 1 {
            let proposal =
                path[i] + (original[i] - path[i]) * W_DATA + (path[i - 1] + path[i + 1] - path[i] * 2.0) * W_SMOOTH;
            if passable(proposal) {
                largest_move = largest_move.max((proposal - path[i]).length());
                path[i] = proposal;
            }
        }
        if largest_move < TOLERANCE_M {
            break;
        }
    }
    path
}

/// Length of a polyline \[m\].
pub fn path_length_m(path: &[Vector]) -> f32 {
    path.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_shortens_a_staircase_and_keeps_its_ends() {
        let grid = OccupancyGrid::new(20, 20, 0.05, Vector::ZERO, vec![0; 400]);
        let costs = vec![0u8; 400];
        // A staircase: right, up, right, up ...
        let mut cells = vec![Cell { col: 0, row: 0 }];
        for k in 0..10 {
            cells.push(Cell { col: k + 1, row: k });
            cells.push(Cell { col: k + 1, row: k + 1 });
        }
        let raw_length = path_length_m(&cells.iter().map(|&c| grid.center_of(c)).collect::<Vec<_>>());
        let smooth = smooth_path(&cells, &grid, &costs);
        assert_eq!(smooth.first(), Some(&grid.center_of(cells[0])));
        assert_eq!(smooth.last(), Some(&grid.center_of(*cells.last().unwrap())));
        // The staircase is 20 steps of 0.05 m = 1.0 m; the diagonal is 10·√2·0.05 = 0.707 m.
        let smooth_length = path_length_m(&smooth);
        assert!((raw_length - 1.0).abs() < 1e-4);
        assert!(smooth_length < 0.8, "{smooth_length}");
    }

    #[test]
    fn smoothing_does_not_enter_lethal_cells() {
        let (w, h) = (10u32, 10u32);
        let grid = OccupancyGrid::new(w, h, 0.1, Vector::ZERO, vec![0; 100]);
        let mut costs = vec![0u8; 100];
        // An obstacle in the inner corner of an L-shaped path.
        costs[(w + 8) as usize] = 254;
        let mut cells: Vec<Cell> = (0..=9).map(|c| Cell { col: c, row: 0 }).collect();
        cells.extend((1..=9).map(|r| Cell { col: 9, row: r }));
        for p in smooth_path(&cells, &grid, &costs) {
            let c = grid.cell_at(p).unwrap();
            assert!(costs[grid.index(c)] < INSCRIBED, "{p:?}");
        }
    }
}
