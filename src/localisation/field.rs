//! The likelihood field (Thrun, Burgard & Fox, *Probabilistic Robotics*, table 6.3): how likely a
//! lidar end point is, given how far it falls from the nearest wall of the map.
//!
//! p(z) = z_hit · exp(−d² / 2σ²) + z_rand / z_max, with d the distance from the end point to
//! the nearest occupied cell's surface (the map's distance field, centre to centre, less half a
//! cell: the simulated walls, like real ones, are the cells' squares), capped at
//! `likelihood_max_dist_m`. The logarithm is tabled per cell, so a beam costs one look-up. The
//! uniform term is what lets the filter live with what the map does not show — the occupant,
//! door leaves, boxes: an end point far from every wall costs a fixed amount, not everything.

use rapier2d::math::Vector;

use super::config::LocalisationConfig;
use crate::map::{DistanceField, Map, OccupancyGrid};

/// ln p(z) per cell, and the free cells particles may be put on.
pub struct LikelihoodField {
    width: i32,
    height: i32,
    /// The table's cell size \[m\]: the map's, divided by `REFINE`.
    table_m: f32,
    /// The map's cell size \[m\].
    cell_m: f32,
    origin_m: Vector,
    log_likelihood: Vec<f32>,
    /// ln p(z) of an end point off the map.
    off_map: f32,
    /// Centres of the cells a robot of the given radius fits on.
    free: Vec<Vector>,
}

impl LikelihoodField {
    /// The field of `map` for a robot of `radius_m` (which sets where particles may be put).
    pub fn new(map: &Map, config: &LocalisationConfig, radius_m: f32, max_range_m: f32) -> Self {
        let grid = &map.grid;
        let fine = refined(grid, REFINE);
        let fine_distance = DistanceField::from_grid(&fine);
        let fine_resolution = fine.resolution_m();
        let resolution = grid.resolution_m();
        let uniform = config.z_rand / max_range_m;
        let two_sigma2 = 2.0 * config.sigma_hit_m * config.sigma_hit_m;
        let at = |d: f32| {
            let d = d.min(config.likelihood_max_dist_m);
            (config.z_hit * (-d * d / two_sigma2).exp() + uniform).ln()
        };
        let surface_m = |cells: f32| (cells * resolution - resolution / 2.0).max(0.0);
        let fine_surface_m = |cells: f32| (cells * fine_resolution - fine_resolution / 2.0).max(0.0);
        let log_likelihood = fine_distance.values().iter().map(|&cells| at(fine_surface_m(cells))).collect();
        let free = (0..grid.len())
            .filter(|&i| grid.values()[i] == 0 && surface_m(map.distance.at_index(i)) > radius_m)
            .map(|i| grid.center_of(grid.cell_of_index(i)))
            .collect();
        Self {
            width: fine.width() as i32,
            height: fine.height() as i32,
            table_m: fine_resolution,
            cell_m: resolution,
            origin_m: grid.origin_m(),
            log_likelihood,
            off_map: at(config.likelihood_max_dist_m),
            free,
        }
    }

    /// ln p(z) of an end point at (x, y) in the map frame.
    #[inline]
    pub fn at(&self, x: f32, y: f32) -> f32 {
        let col = ((x - self.origin_m.x) / self.table_m).floor() as i32;
        let row = ((y - self.origin_m.y) / self.table_m).floor() as i32;
        if col < 0 || row < 0 || col >= self.width || row >= self.height {
            return self.off_map;
        }
        // Rows of the grid run from the map's bottom edge up (the origin is its lower left).
        self.log_likelihood[(row * self.width + col) as usize]
    }

    /// The centres of the cells a robot fits on.
    pub fn free_cells(&self) -> &[Vector] {
        &self.free
    }

    /// The map's cell size \[m\] (the free cells' size).
    pub fn cell_m(&self) -> f32 {
        self.cell_m
    }
}

/// How many table cells a map cell is split into along each axis. The map's own cells would make
/// the likelihood flat across the 5 cm of a wall cell, so that an end point anywhere in it fits
/// equally well; a quarter of a cell lets the filter place walls to about a centimetre.
const REFINE: u32 = 4;

/// `grid` with each cell split into `factor` × `factor` cells of the same value.
fn refined(grid: &OccupancyGrid, factor: u32) -> OccupancyGrid {
    let (w, h) = (grid.width() * factor, grid.height() * factor);
    let values = grid.values();
    let mut cells = Vec::with_capacity((w * h) as usize);
    for row in 0..h {
        let source = (row / factor) * grid.width();
        cells.extend((0..w).map(|col| values[(source + col / factor) as usize]));
    }
    OccupancyGrid::new(w, h, grid.resolution_m() / factor as f32, grid.origin_m(), cells)
}
