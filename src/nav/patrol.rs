//! The patrol schedule: when patrols start and what each one visits.
//!
//! A patrol starts every `period_min` simulated minutes, visits every object's viewing pose in
//! the scenario's order, dwells `dwell_secs` at each (time to look), and returns to the dock.
//! Between patrols the robot is parked and the clock jumps to the next start.

use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, non_negative, positive};
use crate::geometry::Pose;

/// Patrol timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PatrolConfig {
    /// Time between patrol starts \[min\] (the paper's weather feed: 30).
    pub period_min: f64,
    /// Time of the first patrol after the start \[min\].
    pub first_patrol_min: f64,
    /// Time spent looking at each viewpoint \[s\].
    pub dwell_secs: f64,
    /// A reading less confident than this (0 … 1) sends the robot 40 % closer for a second
    /// look.
    pub look_again_below: f32,
}

impl Default for PatrolConfig {
    fn default() -> Self {
        Self { period_min: 30.0, first_patrol_min: 0.0, dwell_secs: 2.0, look_again_below: 0.5 }
    }
}

impl PatrolConfig {
    /// Start times \[s\] of the patrols within `duration_secs`.
    ///
    /// ```
    /// # use habitbot::nav::PatrolConfig;
    /// let day = PatrolConfig::default().start_times_secs(86_400.0);
    /// assert_eq!(day.len(), 48);
    /// assert_eq!(day[1], 1800.0);
    /// ```
    pub fn start_times_secs(&self, duration_secs: f64) -> Vec<f64> {
        let period = self.period_min * 60.0;
        let first = self.first_patrol_min * 60.0;
        (0..).map(|k| first + f64::from(k) * period).take_while(|&t| t < duration_secs).collect()
    }
}

/// One stop of a patrol.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// What is looked at here (an object's name, or "dock").
    pub name: String,
    /// Where the robot stands.
    pub pose: Pose,
    /// Whether the robot dwells here to look.
    pub dwell: bool,
}

impl PatrolConfig {
    /// Checks the schedule's numbers, naming the field within `patrol`.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        positive("period_min", self.period_min)?;
        non_negative("look_again_below", f64::from(self.look_again_below))?;
        non_negative("dwell_secs", self.dwell_secs)?;
        non_negative("first_patrol_min", self.first_patrol_min)
    }
}
