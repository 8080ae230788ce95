//! The local controller: regulated pure pursuit (Macenski et al., "Regulated Pure Pursuit for
//! Robot Path Tracking", Autonomous Robots 2023), as in Nav2.
//!
//! The robot steers for a lookahead point on the path, L ahead, with curvature κ = 2·y/L² (y is
//! the point's lateral offset in the robot frame) and ω = v·κ. The speed v is regulated down in
//! tight turns (radius 1/κ below `regulated_min_radius_m`), near obstacles, and on the final
//! approach to the goal. If the lookahead point lies far off the heading, the robot first turns
//! in place.

use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, non_negative, positive, within};
use crate::geometry::Pose;
use crate::sim::{RobotSpec, Twist};

/// Controller parameters; defaults follow Nav2's regulated pure pursuit where they exist.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Lookahead distance is the speed times this \[s\] (Nav2: 1.5).
    pub lookahead_time_secs: f32,
    /// Shortest lookahead \[m\] (Nav2: 0.3).
    pub min_lookahead_m: f32,
    /// Longest lookahead \[m\] (Nav2: 0.9).
    pub max_lookahead_m: f32,
    /// Turn in place when the lookahead point is more than this off the heading \[rad\] (Nav2: 0.785).
    pub rotate_to_heading_min_angle_rad: f32,
    /// Turn rate when turning in place \[rad/s\] (Nav2: 1.8).
    pub rotate_to_heading_radps: f32,
    /// Below this turning radius speed is scaled down proportionally \[m\] (Nav2: 0.9).
    pub regulated_min_radius_m: f32,
    /// Within this path distance of the goal speed is scaled down \[m\] (Nav2: 0.6).
    pub approach_distance_m: f32,
    /// Slowest speed on the approach \[m/s\] (Nav2: 0.05).
    pub min_approach_mps: f32,
    /// Closer than this (robot centre to obstacle) speed is scaled down \[m\].
    pub near_obstacle_distance_m: f32,
    /// Smallest speed factor near obstacles.
    pub near_obstacle_min_scale: f32,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            lookahead_time_secs: 1.5,
            min_lookahead_m: 0.3,
            max_lookahead_m: 0.9,
            rotate_to_heading_min_angle_rad: 0.785,
            rotate_to_heading_radps: 1.8,
            regulated_min_radius_m: 0.9,
            approach_distance_m: 0.6,
            min_approach_mps: 0.05,
            near_obstacle_distance_m: 0.35,
            near_obstacle_min_scale: 0.4,
        }
    }
}

/// Regulated pure pursuit along one path.
#[derive(Debug, Clone)]
pub struct PurePursuit {
    config: ControllerConfig,
    /// Index of the path point nearest the robot; only moves forward.
    progress: usize,
    /// Whether the next command is the first on this path (then the whole path is searched).
    fresh: bool,
}

impl PurePursuit {
    /// A controller starting at the beginning of a path.
    pub fn new(config: ControllerConfig) -> Self {
        Self { config, progress: 0, fresh: true }
    }

    /// Starts over on a new path.
    pub fn reset(&mut self) {
        self.progress = 0;
        self.fresh = true;
    }

    /// Index of the path point nearest the robot.
    pub fn progress(&self) -> usize {
        self.progress
    }

    /// The command toward `path` from `pose` at current speed `current`, with the nearest
    /// obstacle `obstacle_distance_m` from the robot's centre.
    pub fn command(
        &mut self,
        pose: Pose,
        current: Twist,
        path: &[Vector],
        obstacle_distance_m: f32,
        spec: &RobotSpec,
    ) -> Twist {
        let c = self.config;
        let Some(&goal) = path.last() else { return Twist::default() };
        self.advance(pose.position(), path);

        let lookahead_m =
            (current.linear_mps.abs() * c.lookahead_time_secs).clamp(c.min_lookahead_m, c.max_lookahead_m);
        let target = lookahead_point(path, self.progress, pose.position(), lookahead_m).unwrap_or(goal);
        let local = pose.local_from_world(target);
        let bearing = local.y.atan2(local.x);
        if bearing.abs() > c.rotate_to_heading_min_angle_rad {
            let rate = c.rotate_to_heading_radps.min(spec.max_angular_radps);
            return Twist::new(0.0, rate.copysign(bearing));
        }

        let distance_sq = local.length_squared().max(1e-6);
        let curvature = 2.0 * local.y / distance_sq;
        let mut speed = spec.max_linear_mps;
        if curvature.abs() > 1e-3 {
            let radius = 1.0 / curvature.abs();
            if radius < c.regulated_min_radius_m {
                speed *= radius / c.regulated_min_radius_m;
            }
        }
        let margin = obstacle_distance_m - spec.radius_m;
        let near = c.near_obstacle_distance_m - spec.radius_m;
        if margin < near && near > 0.0 {
            speed *= (margin / near).clamp(c.near_obstacle_min_scale, 1.0);
        }
        let remaining = remaining_length_m(path, self.progress, pose.position());
        if remaining < c.approach_distance_m {
            speed = (speed * remaining / c.approach_distance_m).max(c.min_approach_mps);
        }
        let mut turn = speed * curvature;
        if turn.abs() > spec.max_angular_radps {
            turn = spec.max_angular_radps.copysign(turn);
            speed = turn / curvature;
        }
        Twist::new(speed, turn)
    }

    /// Moves `progress` to the nearest path point within a window ahead (the whole path on the
    /// first call, so a robot joining a path midway starts in the right place).
    fn advance(&mut self, position: Vector, path: &[Vector]) {
        const WINDOW: usize = 40;
        let end = if self.fresh { path.len() } else { (self.progress + WINDOW).min(path.len()) };
        self.fresh = false;
        let mut best = (self.progress, f32::INFINITY);
        for (i, p) in path.iter().enumerate().take(end).skip(self.progress) {
            let d = (*p - position).length_squared();
            if d < best.1 {
                best = (i, d);
            }
        }
        self.progress = best.0;
    }
}

/// The point `lookahead_m` from `position` along the path, searching from `start`.
fn lookahead_point(path: &[Vector], start: usize, position: Vector, lookahead_m: f32) -> Option<Vector> {
    // The first path point at least the lookahead away, interpolated back onto the circle.
    for i in start..path.len() {
        if (path[i] - position).length() >= lookahead_m {
            if i == start {
                return Some(path[i]);
            }
            let (a, b) = (path[i - 1], path[i]);
            // Solve |a + s(b − a) − position| = L for s in [0, 1].
            let d = b - a;
            let f = a - position;
            let qa = d.dot(d);
            let qb = 2.0 * f.dot(d);
            let qc = f.dot(f) - lookahead_m * lookahead_m;
            let disc = (qb * qb - 4.0 * qa * qc).max(0.0);
            let s = ((-qb + disc.sqrt()) / (2.0 * qa)).clamp(0.0, 1.0);
            return Some(a + d * s);
        }
    }
    None
}

/// Path length from the robot (via the nearest point) to the end \[m\].
fn remaining_length_m(path: &[Vector], progress: usize, position: Vector) -> f32 {
    let Some(&nearest) = path.get(progress) else { return 0.0 };
    (nearest - position).length() + path[progress..].windows(2).map(|w| (w[1] - w[0]).length()).sum::<f32>()
}

impl ControllerConfig {
    /// Checks every number, naming the field within `controller`; the lookahead's bounds must
    /// be in order.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        for (field, value) in [
            ("lookahead_time_secs", self.lookahead_time_secs),
            ("min_lookahead_m", self.min_lookahead_m),
            ("rotate_to_heading_radps", self.rotate_to_heading_radps),
            ("regulated_min_radius_m", self.regulated_min_radius_m),
            ("approach_distance_m", self.approach_distance_m),
            ("near_obstacle_distance_m", self.near_obstacle_distance_m),
        ] {
            positive(field, f64::from(value))?;
        }
        non_negative("rotate_to_heading_min_angle_rad", f64::from(self.rotate_to_heading_min_angle_rad))?;
        non_negative("min_approach_mps", f64::from(self.min_approach_mps))?;
        within("near_obstacle_min_scale", f64::from(self.near_obstacle_min_scale), 0.0, 1.0)?;
        // Both are finite here (min checked above, max compared with it), so `<` is the negation.
        if !self.max_lookahead_m.is_finite() || self.max_lookahead_m < self.min_lookahead_m {
            return Err(FieldProblem::new(
                "max_lookahead_m",
                format!("must be >= min_lookahead_m {}, got {}", self.min_lookahead_m, self.max_lookahead_m),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::RobotModel;

    fn straight_path() -> Vec<Vector> {
        (0..=60).map(|i| Vector::new(i as f32 * 0.05, 0.0)).collect()
    }

    #[test]
    fn drives_straight_at_top_speed_on_a_straight_path() {
        let spec = RobotModel::Burger.spec();
        let mut pp = PurePursuit::new(ControllerConfig::default());
        let cmd = pp.command(Pose::default(), Twist::new(0.22, 0.0), &straight_path(), 10.0, &spec);
        assert!((cmd.linear_mps - 0.22).abs() < 1e-6 && cmd.angular_radps.abs() < 1e-6);
    }

    #[test]
    fn turns_in_place_when_the_path_is_behind() {
        let spec = RobotModel::Burger.spec();
        let mut pp = PurePursuit::new(ControllerConfig::default());
        let facing_back = Pose::new(0.0, 0.0, std::f32::consts::PI);
        let cmd = pp.command(facing_back, Twist::default(), &straight_path(), 10.0, &spec);
        assert_eq!(cmd.linear_mps, 0.0);
        assert!((cmd.angular_radps.abs() - 1.8).abs() < 1e-6);
    }

    #[test]
    fn curvature_steers_toward_the_path() {
        let spec = RobotModel::Burger.spec();
        let mut pp = PurePursuit::new(ControllerConfig::default());
        // The robot 0.1 m right of the path: the lookahead point (L = 0.3 m) is to its left.
        let cmd = pp.command(Pose::new(0.0, -0.1, 0.0), Twist::default(), &straight_path(), 10.0, &spec);
        // Target at (0.283, 0.1) in the robot frame: κ = 2·0.1/0.09 = 2.22 1/m, radius 0.45 m
        // < 0.9 m, so v = 0.22·0.45/0.9 = 0.11 m/s and ω = v·κ = 0.244 rad/s.
        assert!((cmd.linear_mps - 0.11).abs() < 2e-3, "{cmd:?}");
        assert!((cmd.angular_radps - 0.244).abs() < 5e-3, "{cmd:?}");
    }

    #[test]
    fn slows_near_the_goal_and_near_obstacles() {
        let spec = RobotModel::Burger.spec();
        let mut pp = PurePursuit::new(ControllerConfig::default());
        let near_goal = Pose::new(2.7, 0.0, 0.0);
        let cmd = pp.command(near_goal, Twist::new(0.2, 0.0), &straight_path(), 10.0, &spec);
        // 0.3 m left of a 0.6 m approach: half speed.
        assert!((cmd.linear_mps - 0.11).abs() < 2e-3, "{cmd:?}");
        let mut pp = PurePursuit::new(ControllerConfig::default());
        let cmd = pp.command(Pose::default(), Twist::new(0.2, 0.0), &straight_path(), 0.2, &spec);
        // Margin 0.095 of 0.245 m: factor 0.388, clamped to 0.4 -> 0.088 m/s.
        assert!((cmd.linear_mps - 0.088).abs() < 1e-3, "{cmd:?}");
    }
}
