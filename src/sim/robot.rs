//! The robot's body: which TurtleBot, its size and limits, and differential-drive kinematics.
//!
//! A differential drive with wheel separation L and wheel radius r turns wheel speeds
//! (ω_l, ω_r) \[rad/s\] into a twist: v = r·(ω_r + ω_l)/2 \[m/s\], ω = r·(ω_r − ω_l)/L \[rad/s\].

use serde::{Deserialize, Serialize};

/// The robots the scenario can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// TurtleBot3 Burger (the paper's robot was a TurtleBot).
    #[default]
    Burger,
    /// TurtleBot3 Waffle Pi.
    WafflePi,
    /// TurtleBot2 (Kobuki base).
    Kobuki,
}

/// Size and limits of a robot. Sources: ROBOTIS TurtleBot3 specifications and Nav2's TurtleBot3
/// parameters (radius, velocity smoother accelerations); Kobuki's user guide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSpec {
    /// Radius of the round footprint \[m\].
    pub radius_m: f32,
    /// Distance between the wheels \[m\].
    pub wheel_separation_m: f32,
    /// Wheel radius \[m\].
    pub wheel_radius_m: f32,
    /// Top forward speed \[m/s\].
    pub max_linear_mps: f32,
    /// Top turn rate \[rad/s\].
    pub max_angular_radps: f32,
    /// Largest change of forward speed \[m/s²\].
    pub max_linear_accel_mps2: f32,
    /// Largest change of turn rate \[rad/s²\].
    pub max_angular_accel_radps2: f32,
    /// Mass \[kg\].
    pub mass_kg: f32,
}

impl RobotModel {
    /// The model's specification.
    pub fn spec(self) -> RobotSpec {
        match self {
            Self::Burger => RobotSpec {
                radius_m: 0.105,
                wheel_separation_m: 0.160,
                wheel_radius_m: 0.033,
                max_linear_mps: 0.22,
                max_angular_radps: 2.84,
                max_linear_accel_mps2: 2.5,
                max_angular_accel_radps2: 3.2,
                mass_kg: 1.0,
            },
            Self::WafflePi => RobotSpec {
                radius_m: 0.22,
                wheel_separation_m: 0.287,
                wheel_radius_m: 0.033,
                max_linear_mps: 0.26,
                max_angular_radps: 1.82,
                max_linear_accel_mps2: 2.5,
                max_angular_accel_radps2: 3.2,
                mass_kg: 1.8,
            },
            Self::Kobuki => RobotSpec {
                radius_m: 0.176,
                wheel_separation_m: 0.230,
                wheel_radius_m: 0.035,
                max_linear_mps: 0.7,
                max_angular_radps: std::f32::consts::PI, // 180 deg/s
                max_linear_accel_mps2: 1.0,
                max_angular_accel_radps2: 2.0,
                mass_kg: 2.35,
            },
        }
    }
}

/// A velocity command or measurement: forward speed \[m/s\] and turn rate \[rad/s\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Forward speed \[m/s\].
    pub linear_mps: f32,
    /// Turn rate \[rad/s\], counter-clockwise positive.
    pub angular_radps: f32,
}

impl Twist {
    /// A twist from forward speed \[m/s\] and turn rate \[rad/s\].
    pub fn new(linear_mps: f32, angular_radps: f32) -> Self {
        Self { linear_mps, angular_radps }
    }

    /// The twist that wheel speeds \[rad/s\] produce.
    ///
    /// ```
    /// # use habitbot::sim::{RobotModel, Twist};
    /// let burger = RobotModel::Burger.spec();
    /// // Both wheels at 5 rad/s: v = 0.033 * 5 = 0.165 m/s, no turn.
    /// let t = Twist::from_wheels(5.0, 5.0, &burger);
    /// assert!((t.linear_mps - 0.165).abs() < 1e-6 && t.angular_radps == 0.0);
    /// ```
    pub fn from_wheels(left_radps: f32, right_radps: f32, spec: &RobotSpec) -> Self {
        Self {
            linear_mps: spec.wheel_radius_m * (right_radps + left_radps) / 2.0,
            angular_radps: spec.wheel_radius_m * (right_radps - left_radps) / spec.wheel_separation_m,
        }
    }

    /// The wheel speeds (left, right) \[rad/s\] that produce this twist.
    pub fn to_wheels(self, spec: &RobotSpec) -> (f32, f32) {
        let half_turn = self.angular_radps * spec.wheel_separation_m / 2.0;
        ((self.linear_mps - half_turn) / spec.wheel_radius_m, (self.linear_mps + half_turn) / spec.wheel_radius_m)
    }

    /// This command clamped to the robot's speed limits and to what its accelerations allow
    /// within `dt_secs` of `previous`.
    pub fn limited(self, previous: Twist, dt_secs: f32, spec: &RobotSpec) -> Self {
        let step = |target: f32, from: f32, max: f32, accel: f32| {
            let target = target.clamp(-max, max);
            from + (target - from).clamp(-accel * dt_secs, accel * dt_secs)
        };
        Self {
            linear_mps: step(self.linear_mps, previous.linear_mps, spec.max_linear_mps, spec.max_linear_accel_mps2),
            angular_radps: step(
                self.angular_radps,
                previous.angular_radps,
                spec.max_angular_radps,
                spec.max_angular_accel_radps2,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheels_round_trip() {
        let spec = RobotModel::WafflePi.spec();
        let twist = Twist::new(0.2, -0.7);
        let (l, r) = twist.to_wheels(&spec);
        let back = Twist::from_wheels(l, r, &spec);
        assert!((back.linear_mps - 0.2).abs() < 1e-6 && (back.angular_radps + 0.7).abs() < 1e-6);
    }

    #[test]
    fn limits_speed_and_acceleration() {
        let spec = RobotModel::Burger.spec();
        let cmd = Twist::new(5.0, -10.0).limited(Twist::default(), 0.05, &spec);
        // 2.5 m/s² * 0.05 s = 0.125 m/s; 3.2 rad/s² * 0.05 s = 0.16 rad/s.
        assert!((cmd.linear_mps - 0.125).abs() < 1e-6);
        assert!((cmd.angular_radps + 0.16).abs() < 1e-6);
        let cruising = Twist::new(5.0, 0.0).limited(Twist::new(0.2, 0.0), 0.05, &spec);
        assert!((cruising.linear_mps - 0.22).abs() < 1e-6);
    }
}
