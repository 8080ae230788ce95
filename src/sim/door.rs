//! Doors: a leaf that turns about its hinge, a real body in the physics world.
//!
//! The leaf is a kinematic cuboid whose body sits at the hinge, so turning the body turns the leaf
//! about the hinge. A door may stand in a wall the map shows: the scenario cuts its doorway out
//! of the map ([`DoorGeometry::doorway`]) and the leaf alone closes it. Closed, it spans the doorway and blocks the robot, its planner (once the lidar
//! has seen it) and its lidar; open, it stands aside. Its pose changes only through
//! [`crate::sim::World::set_door`], which a later stage calls when someone pushes it.

use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::map::Doorway;
use crate::vocab::DoorState;

/// A door's geometry, as written in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoorGeometry {
    /// The hinge's position in the map frame: x, y \[m\].
    pub hinge_m: [f32; 2],
    /// Leaf width, hinge to edge \[m\].
    pub length_m: f32,
    /// Leaf thickness \[m\].
    #[serde(default = "default_thickness")]
    pub thickness_m: f32,
    /// Direction from the hinge along the leaf when closed \[deg\].
    pub closed_yaw_deg: f32,
    /// The same when open \[deg\].
    pub open_yaw_deg: f32,
    /// The state at the start.
    #[serde(default)]
    pub state: DoorState,
    /// The wall's depth the doorway is cut through, centred on the closed leaf \[m\]: the map's
    /// cells there become free, the leaf takes their place.
    #[serde(default = "default_wall_depth")]
    pub wall_depth_m: f32,
}

fn default_thickness() -> f32 {
    0.04
}

fn default_wall_depth() -> f32 {
    0.2
}

impl DoorGeometry {
    /// The hinge's position \[m\].
    pub fn hinge(&self) -> Vector {
        Vector::new(self.hinge_m[0], self.hinge_m[1])
    }

    /// The doorway the closed leaf stands in, to cut out of the map's walls.
    pub fn doorway(&self) -> Doorway {
        let closed = self.closed_yaw_deg.to_radians();
        Doorway {
            hinge_m: self.hinge(),
            along: Vector::new(closed.cos(), closed.sin()),
            width_m: self.length_m,
            depth_m: self.wall_depth_m,
        }
    }

    /// Distance from `point` to the leaf's middle line in `state` \[m\] (subtract half the
    /// thickness for its face).
    pub fn distance_m(&self, point: Vector, state: DoorState) -> f32 {
        let yaw = self.leaf_yaw_rad(state);
        let along = Vector::new(yaw.cos(), yaw.sin());
        let t = (point - self.hinge()).dot(along).clamp(0.0, self.length_m);
        (point - (self.hinge() + along * t)).length()
    }

    /// Direction of the leaf in a state \[rad\]: the closed and open directions blended by
    /// openness.
    pub fn leaf_yaw_rad(&self, state: DoorState) -> f32 {
        let (closed, open) = (self.closed_yaw_deg.to_radians(), self.open_yaw_deg.to_radians());
        closed + (open - closed) * state.openness()
    }
}
