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
    /// Table cells per metre: `REFINE` over the map's cell size.
    per_m: f32,
    /// The map's cell size \[m\].
    cell_m: f32,
    origin_m: Vector,
    /// Row-major, with a border of one cell all round holding ln p(z) of an end point off the
    /// map.
    log_likelihood: Vec<f32>,
    /// Per map cell, row-major with a border of one cell all round (off the map: no), whether
    /// its centre is within `beam_skip_distance_m` of a wall's surface — farther, the map does
    /// not explain an end point (the log-likelihood cannot say: with σ_hit 0.05 m it is flat
    /// from 0.3 m on).
    near_wall: Vec<bool>,
    /// The map's width and height in its own cells.
    map_cells: (i32, i32),
    /// Centres of the cells a robot of the given radius fits on.
    free: Vec<Vector>,
}

impl LikelihoodField {
    /// The field of `map` for a robot of `radius_m` (which sets where particles may be put).
    pub fn new(map: &Map, config: &LocalisationConfig, radius_m: f32, max_range_m: f32) -> Self {
        Self::with_sigma(map, config, config.sigma_hit_m, REFINE, radius_m, max_range_m)
    }

    /// The field with σ `sigma_lost_m`, which scores the particles a lost filter draws from the
    /// scan (on the map's own cells: it need not place walls to the centimetre).
    pub fn broad(map: &Map, config: &LocalisationConfig, radius_m: f32, max_range_m: f32) -> Self {
        Self::with_sigma(map, config, config.sigma_lost_m, 1, radius_m, max_range_m)
    }

    fn with_sigma(
        map: &Map,
        config: &LocalisationConfig,
        sigma_m: f32,
        refine: u32,
        radius_m: f32,
        max_range_m: f32,
    ) -> Self {
        let grid = &map.grid;
        let fine = refined(grid, refine);
        let fine_distance = DistanceField::from_grid(&fine);
        let fine_resolution = fine.resolution_m();
        let resolution = grid.resolution_m();
        let uniform = config.z_rand / max_range_m;
        let two_sigma2 = 2.0 * sigma_m * sigma_m;
        let at = |d: f32| {
            let d = d.min(config.likelihood_max_dist_m);
            (config.z_hit * (-d * d / two_sigma2).exp() + uniform).ln()
        };
        let fine_surface_m = |cells: f32| (cells * fine_resolution - fine_resolution / 2.0).max(0.0);
        // The table has a border of one cell all round that holds the off-map value.
        let off_map = at(config.likelihood_max_dist_m);
        let (w, h) = (fine.width() as usize, fine.height() as usize);
        let mut log_likelihood = vec![off_map; (w + 2) * (h + 2)];
        for (row, line) in fine_distance.values().chunks(w).enumerate() {
            let start = (row + 1) * (w + 2) + 1;
            for (cell, &cells) in log_likelihood[start..start + w].iter_mut().zip(line) {
                *cell = at(fine_surface_m(cells));
            }
        }
        let free = free_cells(map, radius_m);
        Self {
            width: fine.width() as i32,
            height: fine.height() as i32,
            per_m: 1.0 / fine_resolution,
            cell_m: resolution,
            origin_m: grid.origin_m(),
            log_likelihood,
            near_wall: near_wall(map, config.beam_skip_distance_m),
            map_cells: (grid.width() as i32, grid.height() as i32),
            free,
        }
    }

    /// ln p(z) of an end point at (x, y) in the map frame.
    #[inline]
    pub fn at(&self, x: f32, y: f32) -> f32 {
        // Table coordinates shifted by the border: a point within the map's first column has
        // u + 1 in [1, 2), and truncation is the floor for everything that is not clamped onto
        // the border anyway (`as` saturates, and sends NaN to 0: the border too). No branch, no
        // `floor` (a library call on baseline x86-64).
        let u = (x - self.origin_m.x) * self.per_m + 1.0;
        let v = (y - self.origin_m.y) * self.per_m + 1.0;
        let col = (u as i32).clamp(0, self.width + 1);
        let row = (v as i32).clamp(0, self.height + 1);
        // Rows of the grid run from the map's bottom edge up (the origin is its lower left).
        self.log_likelihood[(row * (self.width + 2) + col) as usize]
    }

    /// Whether an end point at (x, y) lies within `beam_skip_distance_m` of a wall (to the
    /// map's cell).
    #[inline]
    pub fn near_wall(&self, x: f32, y: f32) -> bool {
        let (w, h) = self.map_cells;
        let col = ((x - self.origin_m.x) / self.cell_m + 1.0).max(0.0) as i32;
        let row = ((y - self.origin_m.y) / self.cell_m + 1.0).max(0.0) as i32;
        self.near_wall[(row.min(h + 1) * (w + 2) + col.min(w + 1)) as usize]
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

/// The cells of `map` within `distance_m` of a wall's surface, with a border of one cell.
fn near_wall(map: &Map, distance_m: f32) -> Vec<bool> {
    let grid = &map.grid;
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let resolution = grid.resolution_m();
    let mut near = vec![false; (w + 2) * (h + 2)];
    for (i, &cells) in map.distance.values().iter().enumerate() {
        near[(i / w + 1) * (w + 2) + i % w + 1] = cells * resolution - resolution / 2.0 <= distance_m;
    }
    near
}

/// The centres of the free cells of `map` whose nearest wall surface is more than `radius_m`
/// away: where a robot of that radius fits.
pub fn free_cells(map: &Map, radius_m: f32) -> Vec<Vector> {
    let grid = &map.grid;
    let resolution = grid.resolution_m();
    (0..grid.len())
        .filter(|&i| grid.values()[i] == 0 && map.distance.at_index(i) * resolution - resolution / 2.0 > radius_m)
        .map(|i| grid.center_of(grid.cell_of_index(i)))
        .collect()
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
