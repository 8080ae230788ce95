//! Navigation: plan on the inflated costmap, follow the path, re-plan around obstacles the
//! lidar sees, recover when stuck, and the patrol schedule.
//!
//! In: the [`crate::map::Map`], the robot's pose and lidar scans. Out: velocity commands and
//! typed outcomes ([`NavStatus`], [`NavFailure`]). Localisation: for now the navigator is given
//! the simulated pose (see docs/METHOD.md); odometry is simulated alongside for later use.

mod controller;
mod layers;
mod navigator;
mod patrol;
mod planner;
mod recovery;
mod smoother;

pub use controller::{ControllerConfig, PurePursuit};
pub use layers::{CostLayers, ObstacleLayerConfig};
pub use navigator::{NavConfig, NavFailure, NavStats, NavStatus, Navigator};
pub use patrol::{PatrolConfig, Waypoint};
pub use planner::{GridPlanner, PlanError};
pub use recovery::{RETRIES, Recovery, estimate_impossible, retries_for};
pub use smoother::{path_length_m, smooth_path};
