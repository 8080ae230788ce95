//! The simulated world: rapier2d physics for walls, unmapped bodies and the robot; the robot's
//! drive, lidar and wheel odometry.
//!
//! In: a [`crate::map::Map`], a robot model, poses. Out: a steppable [`World`], lidar
//! [`Scan`]s and odometry poses. Ground truth (the true pose) lives here and goes only to
//! scoring; the robot's own estimates come from its sensors.

mod door;
mod lidar;
mod odometry;
mod raycast;
mod robot;
mod world;

pub use door::DoorGeometry;
pub use lidar::{Lidar, LidarSpec, Scan};
pub use odometry::{MotionSplit, MotionSpread, Odometry, OdometryConfig, compose, relative};
pub use raycast::WallCaster;
pub use robot::{RobotModel, RobotSpec, Twist};
pub use world::{BoxObstacle, TOUCH_TOLERANCE_M, World, WorldStats};
