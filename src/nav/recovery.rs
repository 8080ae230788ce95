//! What the robot tries before it gives a goal up, as Nav2's default behaviour tree does
//! (`navigate_to_pose_w_replanning_and_recovery.xml`): when the goal fails — no plan from where
//! the robot believes it is, stuck, blocked, out of time — one recovery of a round robin
//! (clear the obstacle layer; spin a quarter turn; wait 5 s; back up 0.30 m at 0.05 m/s) and
//! the goal again, up to 6 tries. One step Nav2 leaves to the operator comes first when the
//! estimate puts the robot where it cannot be (inside a wall, off the map): the localiser
//! searches again about its estimate while the robot turns on the spot, before anything else.
//!
//! The behaviours are the robot's own: each runs on its odometry (how far it has turned or
//! backed up) and the costs it has sensed; the caller steps the world and senses meanwhile.

use crate::geometry::{Pose, wrap_angle};
use crate::sim::Twist;

use super::{NavFailure, PlanError};

/// Goal tries after the first (Nav2's `number_of_retries`).
pub const RETRIES: usize = 6;

/// One recovery behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recovery {
    /// Turn on the spot until the localiser, searching again, has settled, for at most a
    /// full turn: driving on an estimate still spread over metres touches walls.
    Relocalise,
    /// Forget what the lidar marked (Nav2's `ClearEntireCostmap`).
    ClearObstacles,
    /// Turn on the spot by 1.57 rad (`SPIN_RAD`; new scans for the localiser).
    Spin,
    /// Stand still for 5 s (`WAIT_SECS`; a person in the way may walk on).
    Wait,
    /// Drive backwards 0.30 m at 0.05 m/s (`BACK_UP_M`, `BACK_UP_MPS`), stopping where the
    /// space behind is not free.
    BackUp,
}

/// Nav2's `spin_dist` \[rad\].
const SPIN_RAD: f32 = 1.57;
/// Nav2's spin rate cap (`max_rotational_vel`) \[rad/s\].
const SPIN_RADPS: f32 = 1.0;
/// Nav2's `wait_duration` \[s\].
const WAIT_SECS: f64 = 5.0;
/// Nav2's `backup_dist` \[m\].
const BACK_UP_M: f32 = 0.30;
/// Nav2's `backup_speed` \[m/s\].
const BACK_UP_MPS: f32 = 0.05;
/// A behaviour that has not finished after its own time and this much more is ended \[s\]
/// (Nav2's `time_allowance`, 10 s).
const ALLOWANCE_SECS: f64 = 10.0;

impl Recovery {
    /// The `try_`th recovery of the round robin (from 0).
    pub fn nth(try_: usize) -> Self {
        [Self::ClearObstacles, Self::Spin, Self::Wait, Self::BackUp][try_ % 4]
    }

    /// Its name, as the warnings say it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Relocalise => "relocalise",
            Self::ClearObstacles => "clear the obstacle layer",
            Self::Spin => "spin",
            Self::Wait => "wait",
            Self::BackUp => "back up",
        }
    }

    /// How long it may run at most \[s\].
    pub fn time_limit_secs(self) -> f64 {
        match self {
            Self::ClearObstacles => 0.0,
            Self::Relocalise => f64::from(std::f32::consts::TAU / SPIN_RADPS) + ALLOWANCE_SECS,
            Self::Spin => f64::from(SPIN_RAD / SPIN_RADPS) + ALLOWANCE_SECS,
            Self::Wait => WAIT_SECS + ALLOWANCE_SECS,
            Self::BackUp => f64::from(BACK_UP_M / BACK_UP_MPS) + ALLOWANCE_SECS,
        }
    }

    /// The command now, `from` the odometry's pose when it began and `now` the odometry's
    /// pose; `None` when it is done. `free_behind` says whether the robot may back up, `settled`
    /// whether the localiser has converged.
    pub fn command(self, from: Pose, now: Pose, elapsed_secs: f64, free_behind: bool, settled: bool) -> Option<Twist> {
        match self {
            Self::ClearObstacles => None,
            // Turned through, by the time it has spun a full turn at its rate.
            Self::Relocalise => {
                let full_turn_secs = f64::from(std::f32::consts::TAU / SPIN_RADPS);
                (!settled && elapsed_secs < full_turn_secs).then_some(Twist::new(0.0, SPIN_RADPS))
            }
            Self::Spin => {
                // Unwrapped by the caller's steps being small: a quarter turn never wraps.
                let turned = wrap_angle(now.yaw_rad - from.yaw_rad).abs();
                (turned < SPIN_RAD).then_some(Twist::new(0.0, SPIN_RADPS))
            }
            Self::Wait => (elapsed_secs < WAIT_SECS).then_some(Twist::default()),
            Self::BackUp => {
                let backed = (now.position() - from.position()).length();
                (backed < BACK_UP_M && free_behind).then_some(Twist::new(-BACK_UP_MPS, 0.0))
            }
        }
    }
}

/// Whether a failure says the estimate puts the robot where it cannot be: the localiser should
/// search before anything else is tried.
pub fn estimate_impossible(failure: &NavFailure) -> bool {
    matches!(failure, NavFailure::Unreachable(PlanError::StartOccupied { .. } | PlanError::StartOffMap))
}

/// How many recoveries a goal that failed so gets: none when the goal itself is off the map;
/// one, the clearing, when the way was blocked — the navigator has already waited and turned on
/// the spot ([`super::NavConfig::blocked_wait_secs`]), which is Nav2's wait and spin, and a
/// leaf or a person that stays put would cost a minute of tries for nothing; [`RETRIES`] else.
pub fn retries_for(failure: &NavFailure) -> usize {
    match failure {
        NavFailure::Unreachable(PlanError::GoalOffMap) => 0,
        NavFailure::Blocked { .. } => 1,
        _ => RETRIES,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_round_robin_is_nav2s_and_each_behaviour_ends_where_nav2s_does() {
        let names: Vec<&str> = (0..5).map(|k| Recovery::nth(k).name()).collect();
        assert_eq!(names, ["clear the obstacle layer", "spin", "wait", "back up", "clear the obstacle layer"]);
        let start = Pose::new(1.0, 1.0, 3.0);
        // A spin goes on until a quarter turn (1.57 rad), across ±π.
        assert!(
            Recovery::Spin
                .command(start, Pose::new(1.0, 1.0, 3.0 + 1.5 - std::f32::consts::TAU), 1.5, true, true)
                .is_some()
        );
        assert!(
            Recovery::Spin
                .command(start, Pose::new(1.0, 1.0, 3.0 + 1.58 - std::f32::consts::TAU), 1.6, true, true)
                .is_none()
        );
        // Backing up: 0.30 m, and not into anything.
        let behind = Pose::new(1.0 - 0.29 * 3f32.cos(), 1.0 - 0.29 * 3f32.sin(), 3.0);
        assert_eq!(Recovery::BackUp.command(start, behind, 5.8, true, true), Some(Twist::new(-0.05, 0.0)));
        assert_eq!(Recovery::BackUp.command(start, behind, 5.8, false, true), None);
        let further = Pose::new(1.0 - 0.31 * 3f32.cos(), 1.0 - 0.31 * 3f32.sin(), 3.0);
        assert_eq!(Recovery::BackUp.command(start, further, 6.2, true, true), None);
        // Relocalising: until settled, for a full turn at most (2π s at 1 rad/s).
        assert!(Recovery::Relocalise.command(start, start, 6.0, true, false).is_some());
        assert!(Recovery::Relocalise.command(start, start, 6.0, true, true).is_none());
        assert!(Recovery::Relocalise.command(start, start, 6.3, true, false).is_none());
        // Waiting: 5 s.
        assert!(Recovery::Wait.command(start, start, 4.9, true, true).is_some());
        assert!(Recovery::Wait.command(start, start, 5.0, true, true).is_none());
    }
}
