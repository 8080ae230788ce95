//! The costs the planner and controller see: the map's inflated costmap, plus an obstacle layer
//! marked from lidar returns that the map does not explain (a box that was not there when the map
//! was made; later a door or the occupant).
//!
//! A return is explained when it lies within a tolerance of an occupied map cell: 1.5 cells plus
//! the lidar's accuracy at that range. Unexplained returns mark their cell; a mark is cleared when
//! a later beam passes through it (its range is longer than the mark by two cells) or when it has
//! not been seen for `mark_lifetime_secs`. Marks are inflated like map obstacles.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, positive};
use crate::map::{Cell, Costmap, InflationConfig, Map, edge_distance_m, inflation_cost};
use crate::sim::{LidarSpec, Scan};

/// Obstacle-layer parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleLayerConfig {
    /// Returns farther than this do not mark \[m\] (Nav2 `obstacle_max_range` 2.5).
    pub mark_range_m: f32,
    /// A mark not seen again for this long is dropped \[s\].
    pub mark_lifetime_secs: f64,
}

impl Default for ObstacleLayerConfig {
    fn default() -> Self {
        Self { mark_range_m: 2.5, mark_lifetime_secs: 30.0 }
    }
}

/// The map's costs combined with the obstacle layer.
pub struct CostLayers {
    static_costs: Costmap,
    combined: Vec<u8>,
    /// Marked cells (row-major index) and when each was last seen \[s\].
    marks: BTreeMap<usize, f64>,
    /// Inflation costs around a mark (see [`inflation_kernel`]) and their reach in cells.
    kernel: Vec<u8>,
    kernel_reach: i64,
    config: ObstacleLayerConfig,
}

impl CostLayers {
    /// Layers for a robot of `inscribed_radius_m` on `map`.
    pub fn new(map: &Map, inscribed_radius_m: f32, inflation: InflationConfig, config: ObstacleLayerConfig) -> Self {
        let static_costs = map.costmap(inscribed_radius_m, &inflation);
        let combined = static_costs.costs().to_vec();
        let res = map.grid.resolution_m();
        let kernel_reach = (inflation.inflation_radius_m / res).ceil() as i64;
        let kernel = inflation_kernel(res, kernel_reach, inscribed_radius_m, &inflation);
        Self { static_costs, combined, marks: BTreeMap::new(), kernel, kernel_reach, config }
    }

    /// The combined cost of every cell, row-major.
    pub fn costs(&self) -> &[u8] {
        &self.combined
    }

    /// The map's own costs, without obstacle marks.
    pub fn static_costs(&self) -> &[u8] {
        self.static_costs.costs()
    }

    /// Number of cells currently marked as obstacles the map does not show.
    pub fn mark_count(&self) -> usize {
        self.marks.len()
    }

    /// Updates the obstacle marks from a scan. Returns whether the combined costs changed.
    pub fn update(&mut self, map: &Map, scan: &Scan, lidar: &LidarSpec) -> bool {
        let grid = &map.grid;
        let res = grid.resolution_m();
        let mut changed = false;

        // Clear marks that a beam now passes through, and stale ones.
        let beams = scan.ranges_m.len();
        let (origin, yaw) = (scan.pose.position(), scan.pose.yaw_rad);
        self.marks.retain(|&index, last_seen| {
            let offset = grid.center_of(grid.cell_of_index(index)) - origin;
            let distance = offset.length();
            if distance < lidar.max_range_m - 2.0 * res && distance > lidar.min_range_m {
                let beam = ((offset.y.atan2(offset.x) - yaw) / scan.angle_increment_rad).round() as i64;
                let range = scan.ranges_m[beam.rem_euclid(beams as i64) as usize];
                if !range.is_nan() && range > distance + 2.0 * res {
                    changed = true;
                    return false;
                }
            }
            if scan.time_secs - *last_seen > self.config.mark_lifetime_secs {
                changed = true;
                return false;
            }
            true
        });

        // Mark returns the map does not explain.
        for (_, range, point) in scan.returns_world() {
            if range > self.config.mark_range_m {
                continue;
            }
            let Some((index, false)) = map.explains_return(point, lidar.accuracy_m(range)) else { continue };
            if self.marks.insert(index, scan.time_secs).is_none() {
                changed = true;
            }
        }
        if changed {
            self.rebuild(map);
        }
        changed
    }

    /// Forgets every mark (Nav2's `ClearEntireCostmap`): what the lidar sees next marks anew.
    pub fn clear(&mut self) {
        self.marks.clear();
        self.combined.copy_from_slice(self.static_costs.costs());
    }

    /// Recomputes the combined costs from the static costmap and the marks.
    fn rebuild(&mut self, map: &Map) {
        self.combined.copy_from_slice(self.static_costs.costs());
        let grid = &map.grid;
        let reach = self.kernel_reach;
        let side = (2 * reach + 1) as usize;
        for &index in self.marks.keys() {
            let Cell { col, row } = grid.cell_of_index(index);
            for dr in -reach..=reach {
                for dc in -reach..=reach {
                    let (c, r) = (i64::from(col) + dc, i64::from(row) + dr);
                    if c < 0 || r < 0 || c >= i64::from(grid.width()) || r >= i64::from(grid.height()) {
                        continue;
                    }
                    let cost = self.kernel[(dr + reach) as usize * side + (dc + reach) as usize];
                    let slot = &mut self.combined[r as usize * grid.width() as usize + c as usize];
                    *slot = (*slot).max(cost);
                }
            }
        }
    }
}

/// The inflation costs around one marked cell, row by row over offsets −reach..=reach: the same
/// for every mark, so computed once.
fn inflation_kernel(res: f32, reach: i64, inscribed_radius_m: f32, inflation: &InflationConfig) -> Vec<u8> {
    let mut kernel = Vec::with_capacity(((2 * reach + 1) * (2 * reach + 1)) as usize);
    for dr in -reach..=reach {
        for dc in -reach..=reach {
            let distance_m = edge_distance_m(((dc * dc + dr * dr) as f32).sqrt(), res);
            kernel.push(inflation_cost(distance_m, inscribed_radius_m, inflation));
        }
    }
    kernel
}

impl ObstacleLayerConfig {
    /// Checks every number, naming the field within `obstacles`.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        positive("mark_range_m", f64::from(self.mark_range_m))?;
        positive("mark_lifetime_secs", self.mark_lifetime_secs)
    }
}
