//! The occupancy grid: cell values in rows from the bottom, and the conversions between world
//! points \[m\] and cells.

use rapier2d::math::Vector;

use super::image_rules::{FREE, OCCUPIED, UNKNOWN};

/// A grid cell by column (along +x) and row (along +y, row 0 at the bottom).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    /// Column index, 0 at the map's left edge.
    pub col: u32,
    /// Row index, 0 at the map's bottom edge.
    pub row: u32,
}

/// Counts of cells by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct CellCounts {
    /// Cells with value 0 (and, in scale mode, the intermediate values 1..99).
    pub free: usize,
    /// Cells with value 100.
    pub occupied: usize,
    /// Cells with value −1.
    pub unknown: usize,
}

/// A map as a grid of cells: values −1 (unknown), 0..100 (occupancy), rows from the bottom.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    width: u32,
    height: u32,
    resolution_m: f32,
    /// World position of the lower-left corner of cell (0, 0) \[m\].
    origin_m: Vector,
    cells: Vec<i8>,
}

impl OccupancyGrid {
    /// Builds a grid from row-major values with row 0 at the bottom.
    ///
    /// # Panics
    /// If `cells.len() != width * height`: a programming error, not an input error.
    pub fn new(width: u32, height: u32, resolution_m: f32, origin_m: Vector, cells: Vec<i8>) -> Self {
        assert_eq!(cells.len(), width as usize * height as usize, "grid size mismatch");
        Self { width, height, resolution_m, origin_m, cells }
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Edge length of a cell \[m\].
    pub fn resolution_m(&self) -> f32 {
        self.resolution_m
    }

    /// World position of the map's lower-left corner \[m\].
    pub fn origin_m(&self) -> Vector {
        self.origin_m
    }

    /// Row-major cell values, row 0 at the bottom.
    pub fn values(&self) -> &[i8] {
        &self.cells
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Row-major index of a cell.
    pub fn index(&self, cell: Cell) -> usize {
        cell.row as usize * self.width as usize + cell.col as usize
    }

    /// The cell at a row-major index.
    pub fn cell_of_index(&self, index: usize) -> Cell {
        Cell { col: (index % self.width as usize) as u32, row: (index / self.width as usize) as u32 }
    }

    /// The value of a cell.
    pub fn value(&self, cell: Cell) -> i8 {
        self.cells[self.index(cell)]
    }

    /// Whether a cell is occupied (value 100): a wall for physics and lidar.
    pub fn is_occupied(&self, cell: Cell) -> bool {
        self.value(cell) == OCCUPIED
    }

    /// The cell containing a world point, or `None` off the map (a NaN or infinite point is on
    /// no cell: cast to an integer, NaN would be cell (0, 0)).
    ///
    /// ```
    /// # use habitbot::map::{OccupancyGrid, Cell};
    /// # use rapier2d::math::Vector;
    /// let grid = OccupancyGrid::new(4, 2, 0.5, Vector::new(-1.0, 0.0), vec![0; 8]);
    /// assert_eq!(grid.cell_at(Vector::new(0.3, 0.9)), Some(Cell { col: 2, row: 1 }));
    /// assert_eq!(grid.cell_at(Vector::new(1.01, 0.0)), None);
    /// assert_eq!(grid.cell_at(Vector::new(f32::NAN, 0.0)), None);
    /// ```
    pub fn cell_at(&self, point_m: Vector) -> Option<Cell> {
        let local = (point_m - self.origin_m) / self.resolution_m;
        if !(local.x >= 0.0 && local.y >= 0.0 && local.is_finite()) {
            return None;
        }
        let (col, row) = (local.x as u32, local.y as u32);
        (col < self.width && row < self.height).then_some(Cell { col, row })
    }

    /// The world position of a cell's centre \[m\].
    pub fn center_of(&self, cell: Cell) -> Vector {
        self.origin_m + Vector::new(cell.col as f32 + 0.5, cell.row as f32 + 0.5) * self.resolution_m
    }

    /// Counts of free, occupied and unknown cells.
    pub fn counts(&self) -> CellCounts {
        let mut counts = CellCounts::default();
        for &value in &self.cells {
            match value {
                OCCUPIED => counts.occupied += 1,
                UNKNOWN => counts.unknown += 1,
                FREE..OCCUPIED => counts.free += 1,
                _ => counts.unknown += 1,
            }
        }
        counts
    }

    /// The map's extent in the world: lower-left and upper-right corners \[m\].
    pub fn bounds_m(&self) -> (Vector, Vector) {
        let size = Vector::new(self.width as f32, self.height as f32) * self.resolution_m;
        (self.origin_m, self.origin_m + size)
    }

    /// The extent of the known cells (free or occupied), lower-left and upper-right corners
    /// \[m\]: where the home is on a map whose scan left a wide unknown border. `None` if no
    /// cell is known.
    ///
    /// ```
    /// # use habitbot::map::OccupancyGrid;
    /// # use rapier2d::math::Vector;
    /// // 4 × 3 cells of 0.5 m from (−1, 0); known: (col 1, row 0) and (col 2, row 1).
    /// let grid = OccupancyGrid::new(4, 3, 0.5, Vector::new(-1.0, 0.0), vec![-1, 0, -1, -1, -1, -1, 100, -1, -1, -1, -1, -1]);
    /// assert_eq!(grid.known_bounds_m(), Some((Vector::new(-0.5, 0.0), Vector::new(0.5, 1.0))));
    /// ```
    pub fn known_bounds_m(&self) -> Option<(Vector, Vector)> {
        let (mut low, mut high) = ((u32::MAX, u32::MAX), (0, 0));
        for (index, _) in self.cells.iter().enumerate().filter(|(_, v)| (FREE..=OCCUPIED).contains(*v)) {
            let cell = self.cell_of_index(index);
            low = (low.0.min(cell.col), low.1.min(cell.row));
            high = (high.0.max(cell.col + 1), high.1.max(cell.row + 1));
        }
        let corner = |(col, row): (u32, u32)| self.origin_m + Vector::new(col as f32, row as f32) * self.resolution_m;
        (low.0 != u32::MAX).then(|| (corner(low), corner(high)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_centres_round_trip() {
        let grid = OccupancyGrid::new(10, 5, 0.05, Vector::new(-12.5, -12.5), vec![0; 50]);
        let cell = Cell { col: 7, row: 3 };
        let centre = grid.center_of(cell);
        // Hand calculation: -12.5 + 7.5 * 0.05 = -12.125, -12.5 + 3.5 * 0.05 = -12.325.
        assert!((centre.x + 12.125).abs() < 1e-5 && (centre.y + 12.325).abs() < 1e-5);
        assert_eq!(grid.cell_at(centre), Some(cell));
        assert_eq!(grid.cell_of_index(grid.index(cell)), cell);
    }

    #[test]
    fn counts_by_kind() {
        let grid = OccupancyGrid::new(2, 2, 1.0, Vector::ZERO, vec![0, 100, -1, 50]);
        assert_eq!(grid.counts(), CellCounts { free: 2, occupied: 1, unknown: 1 });
    }
}
