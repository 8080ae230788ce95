//! Wall geometry for physics: the occupied cells merged into few axis-aligned rectangles.
//!
//! Greedy maximal rectangles: scanning rows from the bottom, each unclaimed occupied cell starts
//! a rectangle that grows right as far as the run of unclaimed occupied cells goes, then up while
//! the whole span stays occupied and unclaimed. The rectangles cover every occupied cell exactly
//! once, so physics and the grid agree on where the walls are, at a fraction of one collider per
//! cell (the small house: 3,442 occupied cells become a few hundred rectangles).

use rapier2d::math::Vector;

use super::grid::OccupancyGrid;

/// A rectangle of occupied cells: `cols × rows` cells with the lower-left one at (`col`, `row`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallRect {
    /// Column of the lower-left cell.
    pub col: u32,
    /// Row of the lower-left cell.
    pub row: u32,
    /// Width in cells.
    pub cols: u32,
    /// Height in cells.
    pub rows: u32,
}

impl WallRect {
    /// Centre of the rectangle in the world \[m\].
    pub fn center_m(&self, grid: &OccupancyGrid) -> Vector {
        let offset = Vector::new(self.col as f32 + self.cols as f32 / 2.0, self.row as f32 + self.rows as f32 / 2.0);
        grid.origin_m() + offset * grid.resolution_m()
    }

    /// Half the rectangle's width and height \[m\].
    pub fn half_extents_m(&self, grid: &OccupancyGrid) -> Vector {
        Vector::new(self.cols as f32, self.rows as f32) * (grid.resolution_m() / 2.0)
    }
}

/// Merges a grid's occupied cells into rectangles that cover each exactly once.
pub fn merge_wall_rectangles(grid: &OccupancyGrid) -> Vec<WallRect> {
    let (width, height) = (grid.width() as usize, grid.height() as usize);
    let values = grid.values();
    let mut claimed = vec![false; values.len()];
    let free_wall = |i: usize, claimed: &[bool]| values[i] == 100 && !claimed[i];
    let mut rects = Vec::new();
    for row in 0..height {
        for col in 0..width {
            if !free_wall(row * width + col, &claimed) {
                continue;
            }
            let mut cols = 1;
            while col + cols < width && free_wall(row * width + col + cols, &claimed) {
                cols += 1;
            }
            let mut rows = 1;
            while row + rows < height && (col..col + cols).all(|c| free_wall((row + rows) * width + c, &claimed)) {
                rows += 1;
            }
            for r in row..row + rows {
                claimed[r * width + col..r * width + col + cols].fill(true);
            }
            rects.push(WallRect { col: col as u32, row: row as u32, cols: cols as u32, rows: rows as u32 });
        }
    }
    rects
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_cover_each_occupied_cell_once() {
        let (w, h) = (9u32, 7u32);
        // An L-shaped wall, a pillar and stray cells.
        let mut cells = vec![0i8; (w * h) as usize];
        cells[..9].fill(100);
        for r in 0..7 {
            cells[r * 9] = 100;
        }
        for (c, r) in [(4, 3), (5, 3), (4, 4), (5, 4), (8, 6), (2, 5)] {
            cells[r * 9 + c] = 100;
        }
        let grid = OccupancyGrid::new(w, h, 0.1, Vector::ZERO, cells.clone());
        let rects = merge_wall_rectangles(&grid);
        let mut covered = vec![0u8; cells.len()];
        for rect in &rects {
            for r in rect.row..rect.row + rect.rows {
                for c in rect.col..rect.col + rect.cols {
                    covered[(r * w + c) as usize] += 1;
                }
            }
        }
        for (i, &value) in cells.iter().enumerate() {
            assert_eq!(covered[i], u8::from(value == 100), "cell {i}");
        }
        // Bottom row, left column above it, the 2x2 pillar, two strays: 5 rectangles.
        assert_eq!(rects.len(), 5);
    }

    #[test]
    fn rectangle_geometry_in_metres() {
        let grid = OccupancyGrid::new(4, 4, 0.5, Vector::new(-1.0, -1.0), vec![0; 16]);
        let rect = WallRect { col: 1, row: 2, cols: 2, rows: 1 };
        assert_eq!(rect.center_m(&grid), Vector::new(0.0, 0.25));
        assert_eq!(rect.half_extents_m(&grid), Vector::new(0.5, 0.25));
    }
}
