//! Poses in the plane, shared by the simulated stages. Points are [`rapier2d::math::Vector`] in
//! metres (the plain [`crate::vocab::Point`] of the logs and files converts to one); grid cells
//! are [`crate::map::Cell`]: the two are different types on purpose.

use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::vocab::Point;

impl Point {
    /// As a vector \[m\].
    pub fn vector(self) -> Vector {
        Vector::new(self.x, self.y)
    }
}

/// A pose in the map frame: position \[m\] and heading \[rad, counter-clockwise from +x\].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// x \[m\].
    pub x: f32,
    /// y \[m\].
    pub y: f32,
    /// Heading \[rad\], counter-clockwise from +x.
    pub yaw_rad: f32,
}

impl Pose {
    /// A pose from position \[m\] and heading \[rad\].
    pub fn new(x: f32, y: f32, yaw_rad: f32) -> Self {
        Self { x, y, yaw_rad }
    }

    /// The position \[m\].
    pub fn position(&self) -> Vector {
        Vector::new(self.x, self.y)
    }

    /// Unit vector along the heading.
    pub fn heading(&self) -> Vector {
        Vector::new(self.yaw_rad.cos(), self.yaw_rad.sin())
    }

    /// A world point expressed in this pose's frame (x forward, y left).
    ///
    /// ```
    /// # use habitbot::geometry::Pose;
    /// # use rapier2d::math::Vector;
    /// let robot = Pose::new(1.0, 2.0, std::f32::consts::FRAC_PI_2);
    /// let p = robot.local_from_world(Vector::new(1.0, 3.0));
    /// assert!((p.x - 1.0).abs() < 1e-6 && p.y.abs() < 1e-6);
    /// ```
    pub fn local_from_world(&self, point: Vector) -> Vector {
        let d = point - self.position();
        let (s, c) = self.yaw_rad.sin_cos();
        Vector::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// A point given in this pose's frame, expressed in the world.
    pub fn world_from_local(&self, point: Vector) -> Vector {
        let (s, c) = self.yaw_rad.sin_cos();
        self.position() + Vector::new(c * point.x - s * point.y, s * point.x + c * point.y)
    }
}

/// A pose as written in a scenario: metres and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// x \[m\] in the map frame.
    pub x: f32,
    /// y \[m\] in the map frame.
    pub y: f32,
    /// Heading \[deg\], counter-clockwise from +x.
    #[serde(default)]
    pub yaw_deg: f32,
}

impl PoseSpec {
    /// The pose in metres and radians.
    pub fn pose(&self) -> Pose {
        Pose::new(self.x, self.y, self.yaw_deg.to_radians())
    }
}

/// An angle wrapped into (−π, π] \[rad\].
///
/// ```
/// # use habitbot::geometry::wrap_angle;
/// assert!((wrap_angle(3.0 * std::f32::consts::PI) - std::f32::consts::PI).abs() < 1e-5);
/// assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-6);
/// ```
pub fn wrap_angle(angle_rad: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    // The common case, an angle a turn or less out, without the division's library call.
    if angle_rad > -PI && angle_rad <= PI {
        return angle_rad;
    }
    if angle_rad > PI && angle_rad - TAU > -PI && angle_rad - TAU <= PI {
        return angle_rad - TAU;
    }
    if angle_rad <= -PI && angle_rad + TAU > -PI && angle_rad + TAU <= PI {
        return angle_rad + TAU;
    }
    let wrapped = (angle_rad + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI { wrapped + TAU } else { wrapped }
}
