//! How the occupant gets about: the robot's A* planner and smoother on a costmap inflated for a
//! person, and a walk along the result at a steady pace that can pause (to let the robot by).

use rapier2d::math::Vector;

use crate::map::{Cell, LETHAL, Map, OccupancyGrid};
use crate::nav::{GridPlanner, NavConfig, PlanError, smooth_path};

/// The person's planner: the map's costs for their radius, with the robot's dock kept clear
/// (nobody walks over a docked robot).
pub struct PersonPlanner {
    grid: OccupancyGrid,
    costs: Vec<u8>,
    planner: GridPlanner,
}

impl PersonPlanner {
    /// A planner for a person of `radius_m` on `map`, keeping `keep_clear_m` off `dock`.
    pub fn new(map: &Map, nav: &NavConfig, radius_m: f32, dock: Vector, keep_clear_m: f32) -> Self {
        let grid = map.grid.clone();
        let costs = map.costmap(radius_m, &nav.inflation).costs().to_vec();
        let planner = GridPlanner::new(grid.width(), grid.height(), nav.travel_cost_weight);
        let mut person = Self { grid, costs, planner };
        for index in person.cells_within(dock, keep_clear_m) {
            person.costs[index] = LETHAL;
        }
        person
    }

    /// Whether a person can stand at `point`.
    pub fn can_stand(&self, point: Vector) -> bool {
        self.grid.cell_at(point).is_some_and(|c| self.costs[self.grid.index(c)] < crate::map::INSCRIBED)
    }

    /// A smooth path from `from` to `to` that keeps its centre `keep_off_m` from `obstacle`.
    pub fn path_avoiding(
        &mut self,
        from: Vector,
        to: Vector,
        obstacle: Vector,
        keep_off_m: f32,
    ) -> Result<Vec<Vector>, PlanError> {
        // Block the disc for this one plan, then put the costs back.
        let saved: Vec<(usize, u8)> = self
            .cells_within(obstacle, keep_off_m)
            .into_iter()
            .map(|index| (index, std::mem::replace(&mut self.costs[index], LETHAL)))
            .collect();
        let path = self.path(from, to);
        for (index, cost) in saved {
            self.costs[index] = cost;
        }
        path
    }

    /// Row-major indices of the cells whose centres lie within `radius_m` of `centre`.
    fn cells_within(&self, centre: Vector, radius_m: f32) -> Vec<usize> {
        let grid = &self.grid;
        let reach = (radius_m / grid.resolution_m()).ceil() as i64 + 1;
        let Some(middle) = grid.cell_at(centre) else { return Vec::new() };
        let mut cells = Vec::new();
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let (col, row) = (i64::from(middle.col) + dc, i64::from(middle.row) + dr);
                if col < 0 || row < 0 || col >= i64::from(grid.width()) || row >= i64::from(grid.height()) {
                    continue;
                }
                let cell = Cell { col: col as u32, row: row as u32 };
                if (grid.center_of(cell) - centre).length() <= radius_m {
                    cells.push(grid.index(cell));
                }
            }
        }
        cells
    }

    /// A smooth path from `from` to `to`, ending exactly at `to`.
    pub fn path(&mut self, from: Vector, to: Vector) -> Result<Vec<Vector>, PlanError> {
        let start = self.grid.cell_at(from).ok_or(PlanError::StartOffMap)?;
        let goal = self.grid.cell_at(to).ok_or(PlanError::GoalOffMap)?;
        let cells = self.planner.plan(&self.costs, start, goal)?;
        let mut path = smooth_path(&cells, &self.grid, &self.costs);
        path[0] = from;
        if let Some(last) = path.last_mut() {
            *last = to;
        }
        Ok(path)
    }
}

/// A walk along a polyline at constant speed, started at a sim time, possibly paused.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    points: Vec<Vector>,
    /// Distance along the path at each point \[m\].
    along_m: Vec<f32>,
    speed_mps: f32,
    start_secs: f64,
    /// Time spent standing still on the way \[s\].
    paused_secs: f64,
}

impl Walk {
    /// A walk along `points` (at least one) at `speed_mps` from `start_secs`.
    pub fn new(points: Vec<Vector>, speed_mps: f32, start_secs: f64) -> Self {
        let mut along_m = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                total += (*p - points[i - 1]).length();
            }
            along_m.push(total);
        }
        Self { points, along_m, speed_mps, start_secs, paused_secs: 0.0 }
    }

    /// The path's length \[m\].
    pub fn length_m(&self) -> f32 {
        self.along_m.last().copied().unwrap_or(0.0)
    }

    /// The path.
    pub fn points(&self) -> &[Vector] {
        &self.points
    }

    /// When the walk ends \[s\].
    pub fn end_secs(&self) -> f64 {
        self.start_secs + self.paused_secs + f64::from(self.length_m() / self.speed_mps)
    }

    /// Where the walker is at `time_secs` (pauses so far included).
    pub fn position(&self, time_secs: f64) -> Vector {
        let walked = ((time_secs - self.start_secs - self.paused_secs).max(0.0) as f32) * self.speed_mps;
        let i = self.along_m.partition_point(|&a| a <= walked);
        if i == 0 {
            return self.points[0];
        }
        if i >= self.points.len() {
            return self.points[self.points.len() - 1];
        }
        let (a, b) = (self.along_m[i - 1], self.along_m[i]);
        let f = if b > a { (walked - a) / (b - a) } else { 0.0 };
        self.points[i - 1] + (self.points[i] - self.points[i - 1]) * f
    }

    /// Leaves the path at `time_secs` for a new one from where the walker is then.
    pub fn reroute(&mut self, points: Vec<Vector>, time_secs: f64) {
        *self = Self::new(points, self.speed_mps, time_secs);
    }

    /// Stands still for `secs` before going on.
    pub fn pause(&mut self, secs: f64) {
        self.paused_secs += secs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walk_moves_at_its_speed_and_a_pause_delays_it() {
        // An L: 3 m east then 4 m north, at 1 m/s from t = 10 s.
        let points = vec![Vector::new(0.0, 0.0), Vector::new(3.0, 0.0), Vector::new(3.0, 4.0)];
        let mut walk = Walk::new(points, 1.0, 10.0);
        assert_eq!(walk.length_m(), 7.0);
        assert_eq!(walk.end_secs(), 17.0);
        assert_eq!(walk.position(5.0), Vector::new(0.0, 0.0));
        assert!((walk.position(11.5) - Vector::new(1.5, 0.0)).length() < 1e-6);
        assert!((walk.position(15.0) - Vector::new(3.0, 2.0)).length() < 1e-6);
        walk.pause(2.0);
        assert_eq!(walk.end_secs(), 19.0);
        assert!((walk.position(15.0) - Vector::new(3.0, 0.0)).length() < 1e-6);
        assert_eq!(walk.position(30.0), Vector::new(3.0, 4.0));
    }
}
