//! What a patrol run reports: the JSON summary `habitbot patrol --summary` writes.

use serde::Serialize;

use crate::household::{Actor, ObjectKind};

/// How many changes one actor made to one kind of object.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ObjectChanges {
    /// Who.
    pub actor: Actor,
    /// To what kind of object.
    pub kind: ObjectKind,
    /// How many changes.
    pub count: usize,
}

/// A viewpoint the robot could not reach on one patrol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissedVisit {
    /// Patrol number, from 0.
    pub patrol: usize,
    /// The object (or "dock").
    pub target: String,
    /// When the robot gave up \[s\].
    pub sim_time_secs: f64,
    /// Why, in words (`unreachable: no path: ...`, `stuck after 3 recoveries`).
    pub reason: String,
}

/// The summary of a patrol run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatrolSummary {
    /// Scenario name.
    pub scenario: String,
    /// The seed used.
    pub seed: u64,
    /// Simulated time covered \[s\].
    pub sim_seconds: f64,
    /// Simulated time in which physics ran (the rest was skipped while parked) \[s\].
    pub moving_sim_seconds: f64,
    /// Wall-clock time of the run \[s\] (the only field that differs between identical runs).
    pub wall_seconds: f64,
    /// Patrols started.
    pub patrols: usize,
    /// Viewpoint visits scheduled (objects × patrols started).
    pub visits_planned: usize,
    /// Viewpoint visits reached.
    pub visits_reached: usize,
    /// Visits (and dock returns) that failed, with reasons.
    pub unreachable: Vec<MissedVisit>,
    /// Times the robot touched a wall.
    pub wall_contacts: u64,
    /// Least distance from the robot's centre to a wall \[m\].
    pub min_wall_clearance_m: f32,
    /// Distance driven \[m\].
    pub distance_m: f64,
    /// Physics steps.
    pub physics_steps: u64,
    /// Lidar rays cast.
    pub lidar_rays: u64,
    /// Paths planned (including re-plans).
    pub plans: u64,
    /// Re-plans because the path ahead was blocked.
    pub replans: u64,
    /// Recoveries from being stuck.
    pub recoveries: u64,
    /// Distance between odometry's estimate and the true pose at the end \[m\].
    pub odometry_error_m: f32,
    /// Object changes by actor and kind (ground truth, for scoring).
    pub object_changes: Vec<ObjectChanges>,
    /// Whether the run was interrupted (Ctrl-C) before its end.
    pub interrupted: bool,
}
