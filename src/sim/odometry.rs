//! Wheel odometry: the pose the robot would estimate from its wheel encoders.
//!
//! Each step the true wheel speeds (from the body's true motion) are read with multiplicative
//! Gaussian slip noise, turned back into a twist and integrated at the step's midpoint heading:
//! x += v·dt·cos(θ + ω·dt/2), y += v·dt·sin(θ + ω·dt/2), θ += ω·dt.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, within};
use crate::geometry::{Pose, wrap_angle};

use super::robot::{RobotSpec, Twist};

/// Odometry noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryConfig {
    /// Standard deviation of each wheel's speed error, as a fraction of the speed.
    pub wheel_slip_stddev: f32,
}

impl Default for OdometryConfig {
    fn default() -> Self {
        Self { wheel_slip_stddev: 0.01 }
    }
}

/// Dead-reckoned pose from noisy wheel speeds.
pub struct Odometry {
    config: OdometryConfig,
    rng: ChaCha8Rng,
    pose: Pose,
}

impl Odometry {
    /// Starts at `start` (the robot is told where its dock is).
    pub fn new(config: OdometryConfig, rng: ChaCha8Rng, start: Pose) -> Self {
        Self { config, rng, pose: start }
    }

    /// Integrates one step in which the robot truly moved with `true_twist`.
    pub fn update(&mut self, true_twist: Twist, dt_secs: f32, spec: &RobotSpec) {
        let (left, right) = true_twist.to_wheels(spec);
        let mut slip = || 1.0 + self.config.wheel_slip_stddev * self.rng.sample::<f32, _>(StandardNormal);
        let measured = Twist::from_wheels(left * slip(), right * slip(), spec);
        let mid_yaw = self.pose.yaw_rad + measured.angular_radps * dt_secs / 2.0;
        self.pose.x += measured.linear_mps * dt_secs * mid_yaw.cos();
        self.pose.y += measured.linear_mps * dt_secs * mid_yaw.sin();
        self.pose.yaw_rad = wrap_angle(self.pose.yaw_rad + measured.angular_radps * dt_secs);
    }

    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }
}

impl OdometryConfig {
    /// Checks the noise, naming the field within `odometry`: a fraction of the speed, 0 … 1.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        within("wheel_slip_stddev", f64::from(self.wheel_slip_stddev), 0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Stream, rng_for};
    use crate::sim::RobotModel;

    #[test]
    fn noiseless_odometry_integrates_a_quarter_circle() {
        let spec = RobotModel::Burger.spec();
        let config = OdometryConfig { wheel_slip_stddev: 0.0 };
        let mut odom = Odometry::new(config, rng_for(1, Stream::Odometry), Pose::default());
        // v = 0.1 m/s and ω = 0.5 rad/s for 2π s turn the robot by π on a circle of radius 0.2 m.
        let steps = 10_000;
        let dt = std::f32::consts::TAU / steps as f32;
        for _ in 0..steps {
            odom.update(Twist::new(0.1, 0.5), dt, &spec);
        }
        // Half a circle of radius v/ω = 0.2 m ends at (0, 0.4) facing −x.
        let p = odom.pose();
        assert!(p.x.abs() < 1e-3 && (p.y - 0.4).abs() < 1e-3, "{p:?}");
        assert!((p.yaw_rad.abs() - std::f32::consts::FRAC_PI_2 * 2.0).abs() < 1e-3);
    }
}
