//! The rapier2d world: the map's walls as fixed rectangles, bodies the map does not show, and
//! the robot as a dynamic disc driven by velocity commands.
//!
//! The plane has no gravity; the robot's wheels are modelled by setting its velocity each step
//! from the (limited) command, so contacts with walls are resolved by the physics solver and a
//! robot that drives into a wall stops there instead of passing through (CCD is on).

use rapier2d::prelude::*;

use crate::geometry::Pose;
use crate::map::Map;

use super::door::DoorGeometry;
use super::robot::{RobotSpec, Twist};
use crate::vocab::DoorState;

/// How close the robot's collider must come to another for a contact to count \[m\] (after
/// the step; the solver stops bodies at their surfaces within about this).
pub const TOUCH_TOLERANCE_M: f32 = 0.001;

/// Running measurements of the robot's physical run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldStats {
    /// Times the robot came into contact with a wall, a door or another body that does not yield
    /// (rising edges).
    pub wall_contacts: u64,
    /// Smallest distance from the robot's centre to a wall seen after any step \[m\].
    pub min_wall_clearance_m: f32,
    /// Times the occupant and the robot touched (rising edges).
    pub occupant_contacts: u64,
    /// Smallest gap between the robot's and the occupant's bodies after any step \[m\]
    /// (infinite if they never shared the world).
    pub min_occupant_gap_m: f32,
    /// Distance the robot's centre travelled \[m\].
    pub distance_m: f64,
    /// Physics steps taken.
    pub physics_steps: u64,
}

/// A box the map does not show (furniture moved since mapping, a parcel on the floor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxObstacle {
    /// Centre and rotation of the box.
    pub pose: Pose,
    /// Half width and half depth \[m\].
    pub half_extents_m: Vector,
}

/// The simulated world.
pub struct World {
    physics: PhysicsWorld,
    wall_body: RigidBodyHandle,
    robot_body: RigidBodyHandle,
    /// Colliders the map does not show; the lidar must see them.
    unmapped: Vec<ColliderHandle>,
    /// Door leaves: body, geometry and current state.
    doors: Vec<(RigidBodyHandle, DoorGeometry, DoorState)>,
    /// The occupant's body, if the world has one.
    occupant: Option<(RigidBodyHandle, ColliderHandle)>,
    spec: RobotSpec,
    dt_secs: f32,
    command: Twist,
    touching_wall: bool,
    touching_occupant: bool,
    stats: WorldStats,
}

impl World {
    /// Builds the world of `map` with the robot at `start`, stepping by `dt_secs`.
    pub fn new(map: &Map, spec: RobotSpec, start: Pose, dt_secs: f32) -> Self {
        let mut physics = PhysicsWorld { gravity: Vector::ZERO, ..PhysicsWorld::default() };
        physics.integration_parameters.dt = dt_secs;

        let wall_body = physics.insert_body(RigidBodyBuilder::fixed());
        for rect in &map.walls {
            let half = rect.half_extents_m(&map.grid);
            let collider = ColliderBuilder::cuboid(half.x, half.y).translation(rect.center_m(&map.grid)).friction(0.0);
            physics.insert_collider(collider, Some(wall_body));
        }

        // The robot never sleeps: rapier2d 0.36.1 loses track of a sleeping island's members
        // after a teleport (`IslandManager::extract_sleeping_sub_island` asserts, the kidnap
        // trial of seed 3035), and a body that is the only dynamic one gains nothing by it.
        let (robot_body, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(start.position())
                .rotation(start.yaw_rad)
                .ccd_enabled(true)
                .can_sleep(false),
            ColliderBuilder::ball(spec.radius_m).mass(spec.mass_kg).friction(0.0),
        );

        let stats = WorldStats {
            wall_contacts: 0,
            min_wall_clearance_m: f32::INFINITY,
            occupant_contacts: 0,
            min_occupant_gap_m: f32::INFINITY,
            distance_m: 0.0,
            physics_steps: 0,
        };
        let mut world = Self {
            physics,
            wall_body,
            robot_body,
            unmapped: Vec::new(),
            doors: Vec::new(),
            occupant: None,
            spec,
            dt_secs,
            command: Twist::default(),
            touching_wall: false,
            touching_occupant: false,
            stats,
        };
        // Contacts and the query tree exist only after collision detection has run once.
        world.physics.detect_collisions(&(), &());
        world.stats.min_wall_clearance_m = world.wall_clearance_m();
        world
    }

    /// Adds a fixed box that the map does not show.
    pub fn add_box_obstacle(&mut self, obstacle: &BoxObstacle) {
        let body = self.physics.insert_body(
            RigidBodyBuilder::fixed().translation(obstacle.pose.position()).rotation(obstacle.pose.yaw_rad),
        );
        let collider = ColliderBuilder::cuboid(obstacle.half_extents_m.x, obstacle.half_extents_m.y);
        let handle = self.physics.insert_collider(collider, Some(body));
        self.unmapped.push(handle);
        self.physics.detect_collisions(&(), &());
    }

    /// Adds a door leaf in its geometry's initial state; returns its index for [`Self::set_door`].
    pub fn add_door(&mut self, geometry: DoorGeometry) -> usize {
        let hinge = geometry.hinge();
        let body = self.physics.insert_body(
            RigidBodyBuilder::kinematic_position_based()
                .translation(hinge)
                .rotation(geometry.leaf_yaw_rad(geometry.state)),
        );
        let collider = ColliderBuilder::cuboid(geometry.length_m / 2.0, geometry.thickness_m / 2.0)
            .translation(Vector::new(geometry.length_m / 2.0, 0.0))
            .friction(0.0);
        let handle = self.physics.insert_collider(collider, Some(body));
        self.unmapped.push(handle);
        self.doors.push((body, geometry, geometry.state));
        self.physics.detect_collisions(&(), &());
        self.doors.len() - 1
    }

    /// Turns door `index` to `state` at once.
    ///
    /// # Panics
    /// If `index` is not a door of this world (a programming error).
    pub fn set_door(&mut self, index: usize, state: DoorState) {
        let (body, geometry, current) = &mut self.doors[index];
        *current = state;
        let leaf = rapier2d::math::Pose::new(geometry.hinge(), geometry.leaf_yaw_rad(state));
        self.physics.bodies[*body].set_position(leaf, true);
        self.physics.detect_collisions(&(), &());
    }

    /// The state of door `index`.
    pub fn door_state(&self, index: usize) -> DoorState {
        self.doors[index].2
    }

    /// Adds the occupant: a kinematic disc of `radius_m` (a person's legs at lidar height), away
    /// until [`Self::place_occupant`] puts them somewhere.
    pub fn add_occupant(&mut self, radius_m: f32) {
        let (body, collider) = self.physics.insert(
            RigidBodyBuilder::kinematic_position_based(),
            ColliderBuilder::ball(radius_m).friction(0.0).enabled(false),
        );
        self.unmapped.push(collider);
        self.occupant = Some((body, collider));
    }

    /// Puts the occupant at a point at once (`None`: they are away, nothing of them is in the
    /// world). For arrivals, departures and the start of a patrol; while the robot moves use
    /// [`Self::move_occupant`].
    pub fn place_occupant(&mut self, position: Option<Vector>) {
        let Some((body, collider)) = self.occupant else { return };
        self.physics.colliders[collider].set_enabled(position.is_some());
        if let Some(position) = position {
            let body = &mut self.physics.bodies[body];
            body.set_translation(position, true);
            body.set_next_kinematic_translation(position);
        }
        self.physics.detect_collisions(&(), &());
    }

    /// Where the occupant will be after the next step (the physics moves them there).
    pub fn move_occupant(&mut self, position: Vector) {
        if let Some((body, _)) = self.occupant {
            self.physics.bodies[body].set_next_kinematic_translation(position);
        }
    }

    /// The occupant's position, if they are in the world (ground truth).
    pub fn occupant_position(&self) -> Option<Vector> {
        let (body, collider) = self.occupant?;
        self.physics.colliders[collider].is_enabled().then(|| self.physics.bodies[body].translation())
    }

    /// Advances one step of `dt_secs` with the robot following `command` within its limits.
    /// Returns the command actually applied.
    pub fn step(&mut self, command: Twist) -> Twist {
        let applied = command.limited(self.command, self.dt_secs, &self.spec);
        let before = self.robot_pose().position();
        let body = &mut self.physics.bodies[self.robot_body];
        let heading = Vector::new(body.rotation().angle().cos(), body.rotation().angle().sin());
        body.set_linvel(heading * applied.linear_mps, true);
        body.set_angvel(applied.angular_radps, true);
        self.physics.step();
        self.command = applied;

        let (touching, touching_occupant) = self.touches();
        if touching && !self.touching_wall {
            self.stats.wall_contacts += 1;
        }
        if touching_occupant && !self.touching_occupant {
            self.stats.occupant_contacts += 1;
        }
        self.touching_wall = touching;
        self.touching_occupant = touching_occupant;
        let after = self.robot_pose().position();
        self.stats.distance_m += f64::from((after - before).length());
        self.stats.min_wall_clearance_m = self.stats.min_wall_clearance_m.min(self.wall_clearance_m());
        if let (Some(person), Some((_, collider))) = (self.occupant_position(), self.occupant) {
            let radius = self.physics.colliders[collider].shape().as_ball().map_or(0.0, |b| b.radius);
            let gap = (person - after).length() - radius - self.spec.radius_m;
            self.stats.min_occupant_gap_m = self.stats.min_occupant_gap_m.min(gap);
        }
        self.stats.physics_steps += 1;
        applied
    }

    /// Parks the robot: motors off, velocities zero. The clock may then jump without physics.
    pub fn park(&mut self) {
        let body = &mut self.physics.bodies[self.robot_body];
        body.set_linvel(Vector::ZERO, false);
        body.set_angvel(0.0, false);
        self.command = Twist::default();
    }

    /// Puts the robot at `pose`, standing still, without telling it (the kidnapped robot).
    pub fn teleport_robot(&mut self, pose: Pose) {
        let body = &mut self.physics.bodies[self.robot_body];
        body.set_position(rapier2d::math::Pose::new(Vector::new(pose.x, pose.y), pose.yaw_rad), true);
        self.park();
    }

    /// The robot's true pose (ground truth: the world and scoring only).
    pub fn robot_pose(&self) -> Pose {
        let body = &self.physics.bodies[self.robot_body];
        let p = body.translation();
        Pose::new(p.x, p.y, body.rotation().angle())
    }

    /// The robot's true velocity in its own frame, as the wheels turn.
    pub fn robot_twist(&self) -> Twist {
        let body = &self.physics.bodies[self.robot_body];
        let heading = Vector::new(body.rotation().angle().cos(), body.rotation().angle().sin());
        Twist::new(body.linvel().dot(heading), body.angvel())
    }

    /// The robot's specification.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// The physics time step \[s\].
    pub fn dt_secs(&self) -> f32 {
        self.dt_secs
    }

    /// The run's measurements so far.
    pub fn stats(&self) -> WorldStats {
        self.stats
    }

    /// Distance from the robot's centre to the nearest wall surface \[m\]: an exact query on
    /// the wall colliders, independent of the grid.
    pub fn wall_clearance_m(&self) -> f32 {
        let wall_body = self.wall_body;
        self.clearance_to(&|_, c: &Collider| c.parent() == Some(wall_body))
    }

    /// Distance from the robot's centre to the nearest collider `keep` accepts \[m\]; 0 inside
    /// one.
    fn clearance_to(&self, keep: &dyn Fn(ColliderHandle, &Collider) -> bool) -> f32 {
        let centre = self.robot_pose().position();
        // rapier takes a sized predicate: a closure around the one given.
        let predicate = |handle: ColliderHandle, c: &Collider| keep(handle, c);
        let filter = QueryFilter::default().predicate(&predicate);
        match self.physics.project_point(centre, f32::MAX, true, filter) {
            Some((_, projection)) if projection.is_inside => 0.0,
            Some((_, projection)) => (projection.point - centre).length(),
            None => f32::INFINITY,
        }
    }

    /// Whether the robot is in contact with a wall, a door or another body that does not yield;
    /// and whether with the occupant: within [`TOUCH_TOLERANCE_M`] of it, by the same exact
    /// query as the clearance. (rapier's solver contacts are no measure: it keeps speculative
    /// ones for bodies still apart and reuses a manifold while the pair moves little, so a wall
    /// 12 mm away counted as touched.)
    fn touches(&self) -> (bool, bool) {
        let occupant = self.occupant.map(|(_, collider)| collider);
        let bodies = &self.physics.bodies;
        let unyielding = |handle: ColliderHandle, c: &Collider| {
            Some(handle) != occupant && c.parent().and_then(|b| bodies.get(b)).is_some_and(|b| !b.is_dynamic())
        };
        let wall = self.clearance_to(&unyielding) <= self.spec.radius_m + TOUCH_TOLERANCE_M;
        let person = match (self.occupant_position(), occupant) {
            (Some(person), Some(collider)) => {
                let radius = self.physics.colliders[collider].shape().as_ball().map_or(0.0, |b| b.radius);
                let gap = (person - self.robot_pose().position()).length() - radius - self.spec.radius_m;
                gap <= TOUCH_TOLERANCE_M
            }
            _ => false,
        };
        (wall, person)
    }

    /// Colliders the map does not show, with their shapes and poses, for the lidar.
    pub fn unmapped_colliders(&self) -> impl Iterator<Item = &Collider> {
        self.unmapped.iter().filter_map(|&h| self.physics.colliders.get(h)).filter(|c| c.is_enabled())
    }

    /// The first hit of a ray on any collider but the robot, by rapier's own query: a second,
    /// independent ray caster against which the lidar is checked.
    pub fn cast_ray_exact(&self, origin: Vector, direction: Vector, max_range_m: f32) -> Option<f32> {
        let filter = QueryFilter::default().exclude_rigid_body(self.robot_body);
        self.physics.cast_ray(&Ray::new(origin, direction), max_range_m, true, filter).map(|(_, toi)| toi)
    }
}
