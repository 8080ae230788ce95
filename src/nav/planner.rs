//! The global planner: A* over the costmap's cells, 8-connected.
//!
//! A step from one cell to a neighbour costs its length (1 or √2 cells) times
//! (1 + travel_cost_weight · cost/252), where cost is the entered cell's inflation cost, as
//! Nav2's Smac 2D planner weighs travel: paths keep away from walls where there is room. Cells of
//! cost ≥ 253 (within the robot's radius of an obstacle, or unknown) are never entered. The
//! octile distance is an admissible heuristic since every step costs at least its length.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::map::{Cell, INSCRIBED, LETHAL};

/// Why no plan came back. Callers recover per case: a patrol skips an unreachable viewpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// The start is off the map.
    #[error("start is off the map")]
    StartOffMap,
    /// The goal is off the map.
    #[error("goal is off the map")]
    GoalOffMap,
    /// The start cell is an obstacle.
    #[error("start lies in an obstacle (cost {cost})")]
    StartOccupied {
        /// The start cell's cost.
        cost: u8,
    },
    /// The goal is an obstacle or too close to one for the robot.
    #[error("goal lies in or too near an obstacle (cost {cost})")]
    GoalOccupied {
        /// The goal cell's cost.
        cost: u8,
    },
    /// Every reachable cell was searched and the goal was not among them.
    #[error("no path: the goal is not connected to the start ({expanded} cells searched)")]
    NoPath {
        /// Cells expanded before giving up.
        expanded: usize,
    },
}

/// Reusable A* search buffers for one map size.
pub struct GridPlanner {
    width: u32,
    height: u32,
    /// Weight of the cell cost in a step's cost (Smac 2D's `cost_travel_multiplier`, 2.0).
    travel_cost_weight: f32,
    g: Vec<f32>,
    parent: Vec<u32>,
    /// Search generation that last touched each cell, so buffers need no clearing between plans.
    touched: Vec<u32>,
    /// Search generation that expanded each cell.
    closed: Vec<u32>,
    generation: u32,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
}

const NO_PARENT: u32 = u32::MAX;

impl GridPlanner {
    /// A planner for grids of `width × height` cells.
    pub fn new(width: u32, height: u32, travel_cost_weight: f32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            travel_cost_weight,
            g: vec![f32::INFINITY; n],
            parent: vec![NO_PARENT; n],
            touched: vec![0; n],
            closed: vec![0; n],
            generation: 0,
            heap: BinaryHeap::new(),
        }
    }

    /// The cheapest 8-connected path of cells from `start` to `goal`, both included.
    ///
    /// A start inside the inscribed zone is allowed (a robot may find itself near a wall and must
    /// be able to leave); a lethal one is not.
    pub fn plan(&mut self, costs: &[u8], start: Cell, goal: Cell) -> Result<Vec<Cell>, PlanError> {
        debug_assert_eq!(costs.len(), self.g.len());
        let in_map = |c: Cell| c.col < self.width && c.row < self.height;
        if !in_map(start) {
            return Err(PlanError::StartOffMap);
        }
        if !in_map(goal) {
            return Err(PlanError::GoalOffMap);
        }
        let w = self.width as usize;
        let index = |c: Cell| c.row as usize * w + c.col as usize;
        let (start_i, goal_i) = (index(start), index(goal));
        if costs[start_i] >= LETHAL {
            return Err(PlanError::StartOccupied { cost: costs[start_i] });
        }
        if costs[goal_i] >= INSCRIBED {
            return Err(PlanError::GoalOccupied { cost: costs[goal_i] });
        }

        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.touched.fill(0);
            self.closed.fill(0);
            self.generation = 1;
        }
        self.heap.clear();
        let generation = self.generation;
        self.touch(start_i, 0.0, NO_PARENT);
        let (gc, gr) = (goal.col as i32, goal.row as i32);
        let heuristic = |i: usize| {
            let dx = ((i % w) as i32 - gc).abs() as f32;
            let dy = ((i / w) as i32 - gr).abs() as f32;
            dx.max(dy) + (std::f32::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        self.heap.push(Reverse((heuristic(start_i).to_bits(), start_i as u32)));
        let step_weight = self.travel_cost_weight / 252.0;
        let mut expanded = 0usize;
        const NEIGHBOURS: [(i32, i32, f32); 8] = [
            (1, 0, 1.0),
            (-1, 0, 1.0),
            (0, 1, 1.0),
            (0, -1, 1.0),
            (1, 1, std::f32::consts::SQRT_2),
            (-1, 1, std::f32::consts::SQRT_2),
            (1, -1, std::f32::consts::SQRT_2),
            (-1, -1, std::f32::consts::SQRT_2),
        ];

        while let Some(Reverse((_, i))) = self.heap.pop() {
            let i = i as usize;
            // A stale heap entry: the cell was expanded already, by a cheaper route.
            if self.closed[i] == generation {
                continue;
            }
            self.closed[i] = generation;
            let g = self.g[i];
            if i == goal_i {
                return Ok(self.trace(goal_i));
            }
            expanded += 1;
            let (col, row) = ((i % w) as i32, (i / w) as i32);
            for &(dc, dr, length) in &NEIGHBOURS {
                let (c, r) = (col + dc, row + dr);
                if c < 0 || r < 0 || c >= self.width as i32 || r >= self.height as i32 {
                    continue;
                }
                let j = r as usize * w + c as usize;
                let cost = costs[j];
                if cost >= INSCRIBED || self.closed[j] == generation {
                    continue;
                }
                let candidate = g + length * (1.0 + step_weight * f32::from(cost));
                if self.touched[j] != generation || candidate < self.g[j] {
                    self.touch(j, candidate, i as u32);
                    self.heap.push(Reverse(((candidate + heuristic(j)).to_bits(), j as u32)));
                }
            }
        }
        Err(PlanError::NoPath { expanded })
    }

    fn touch(&mut self, i: usize, g: f32, parent: u32) {
        self.touched[i] = self.generation;
        self.g[i] = g;
        self.parent[i] = parent;
    }

    fn trace(&self, goal_i: usize) -> Vec<Cell> {
        let w = self.width as usize;
        let mut path = Vec::new();
        let mut i = goal_i as u32;
        while i != NO_PARENT {
            let i_usize = i as usize;
            path.push(Cell { col: (i_usize % w) as u32, row: (i_usize / w) as u32 });
            i = self.parent[i_usize];
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_grid(w: u32, h: u32) -> Vec<u8> {
        vec![0; (w * h) as usize]
    }

    #[test]
    fn straight_and_diagonal_paths_are_shortest() {
        let costs = open_grid(10, 10);
        let mut planner = GridPlanner::new(10, 10, 2.0);
        let path = planner.plan(&costs, Cell { col: 0, row: 0 }, Cell { col: 9, row: 0 }).unwrap();
        assert_eq!(path.len(), 10);
        let diagonal = planner.plan(&costs, Cell { col: 0, row: 0 }, Cell { col: 5, row: 5 }).unwrap();
        assert_eq!(diagonal.len(), 6);
    }

    #[test]
    fn goes_around_a_wall_and_reports_a_walled_off_goal() {
        // A vertical wall at column 5 with a gap at the top row.
        let (w, h) = (11u32, 7u32);
        let mut costs = open_grid(w, h);
        for r in 0..h - 1 {
            costs[(r * w + 5) as usize] = LETHAL;
        }
        let mut planner = GridPlanner::new(w, h, 2.0);
        let path = planner.plan(&costs, Cell { col: 0, row: 0 }, Cell { col: 10, row: 0 }).unwrap();
        assert!(path.contains(&Cell { col: 5, row: 6 }), "must pass the gap: {path:?}");
        // Close the gap: the right half is walled off.
        costs[((h - 1) * w + 5) as usize] = LETHAL;
        let err = planner.plan(&costs, Cell { col: 0, row: 0 }, Cell { col: 10, row: 0 }).unwrap_err();
        // Everything left of the wall (5 columns x 7 rows) is searched, no more.
        assert_eq!(err, PlanError::NoPath { expanded: 35 });
    }

    #[test]
    fn refuses_goals_in_obstacles() {
        let mut costs = open_grid(4, 4);
        costs[15] = INSCRIBED;
        let mut planner = GridPlanner::new(4, 4, 2.0);
        let err = planner.plan(&costs, Cell { col: 0, row: 0 }, Cell { col: 3, row: 3 }).unwrap_err();
        assert_eq!(err, PlanError::GoalOccupied { cost: INSCRIBED });
    }

    #[test]
    fn prefers_low_cost_cells_when_the_detour_is_cheap() {
        // 3 rows; the middle row is costly except at its ends; the top row is free.
        let (w, h) = (9u32, 3u32);
        let mut costs = open_grid(w, h);
        for c in 1..w - 1 {
            costs[(w + c) as usize] = 200;
        }
        let mut planner = GridPlanner::new(w, h, 2.0);
        let path = planner.plan(&costs, Cell { col: 0, row: 1 }, Cell { col: 8, row: 1 }).unwrap();
        // Through the middle: 8 steps at 1 + 2*200/252 = 2.587 each = 20.7; via a free row:
        // 2 diagonals + 6 straight = 8.83. The cheap detour wins.
        assert!(path.iter().all(|c| c.row != 1 || c.col == 0 || c.col == 8), "{path:?}");
    }
}
