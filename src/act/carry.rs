//! Carrying a change out: drive to the object, set it by contact (a door's leaf really moves),
//! go back to the viewing pose and look again to confirm.
//!
//! The robot's body — driving, the hand, the camera, the event log — is behind [`Body`], so
//! the sequence is the same for any world that can move and look.

use rapier2d::math::Vector;

use crate::Error;
use crate::geometry::Pose;
use crate::household::ChangeError;
use crate::nav::{NavFailure, Waypoint};
use crate::obslog::Percept;
use crate::vocab::ObjectState;

/// How far from an object the robot stands to set it \[m\] (within `household.reach_m`, clear of
/// the wall it is on).
const ACTUATE_FROM_M: f32 = 0.45;

/// An occupant seen this close to an object is using it \[m\]: the robot leaves it alone.
const IN_USE_WITHIN_M: f32 = 1.0;

/// How a drive to a waypoint ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trip {
    /// At the waypoint.
    Arrived,
    /// The navigator gave up.
    Failed(NavFailure),
    /// The run was interrupted on the way.
    Interrupted,
}

/// How one change went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// Left alone: the occupant is at the object.
    InUse,
    /// The robot could not get to the object, or not set it.
    Unreachable,
    /// Set; `confirmed` if the camera then read the new state.
    Made {
        /// Whether the look afterwards read the state set.
        confirmed: bool,
    },
    /// The run was interrupted.
    Interrupted,
}

/// What the robot does with its body.
pub trait Body {
    /// Where the person detector saw the occupant on this patrol \[m\].
    fn sighting(&self) -> Option<Vector>;
    /// Puts a note on the event log.
    fn note(&mut self, text: &str) -> Result<(), Error>;
    /// Puts a warning on the event log.
    fn warn(&mut self, text: &str) -> Result<(), Error>;
    /// Drives to `waypoint`.
    fn drive(&mut self, waypoint: &Waypoint) -> Result<Trip, Error>;
    /// Sets the object `name` to `state` by contact, from where the robot stands; the inner
    /// error if the world refuses (out of reach).
    fn set(&mut self, name: &str, state: ObjectState) -> Result<Result<(), ChangeError>, Error>;
    /// Notes for the observation log (and the recording) that the robot set `name` to `state`
    /// (as the log writes it), so that learning does not take the change for the occupant's.
    fn remember_change(&mut self, name: &str, state: &str) -> Result<(), Error>;
    /// Stands still to look at object `index` again, and reads it.
    fn look_again(&mut self, index: usize) -> Result<Percept, Error>;
}

/// The object a change is for: its place in the log, its name, where it is and where it is
/// viewed from.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// Its place in the log's objects.
    pub index: usize,
    /// Its name.
    pub name: &'a str,
    /// Where it is \[m\].
    pub position: Vector,
    /// Where the robot looks at it from.
    pub view: Pose,
}

impl Target<'_> {
    /// Where the robot stands to set it: `ACTUATE_FROM_M` out from the object towards its
    /// viewing pose, facing the object.
    pub fn actuation_pose(&self) -> Pose {
        let toward_view = (self.view.position() - self.position).normalize_or_zero();
        let stand = self.position + toward_view * ACTUATE_FROM_M;
        Pose::new(stand.x, stand.y, (-toward_view.y).atan2(-toward_view.x))
    }
}

/// Sets `target` to `state` with `body`: drive there, set it, look again from the viewing pose.
pub fn carry_out(body: &mut impl Body, target: &Target, state: ObjectState) -> Result<Change, Error> {
    let (name, wanted) = (target.name, state.text());
    if let Some(person) = body.sighting()
        && (person - target.position).length() <= IN_USE_WITHIN_M
    {
        body.note(&format!("robot: leaves {name} as it is, the occupant is at it"))?;
        return Ok(Change::InUse);
    }
    body.note(&format!("robot: to set {name} {wanted}"))?;
    let at_object = Waypoint { name: format!("{name} (to set)"), pose: target.actuation_pose(), dwell: false };
    match body.drive(&at_object)? {
        Trip::Arrived => {}
        Trip::Failed(failure) => {
            body.warn(&format!("robot: cannot reach {name}: {failure}"))?;
            return Ok(Change::Unreachable);
        }
        Trip::Interrupted => return Ok(Change::Interrupted),
    }
    if let Err(refused) = body.set(name, state)? {
        body.warn(&format!("robot: could not set {name}: {refused}"))?;
        return Ok(Change::Unreachable);
    }
    body.note(&format!("robot: set {name} {wanted}"))?;
    body.remember_change(name, &wanted)?;
    let back = Waypoint { name: format!("{name} (to confirm)"), pose: target.view, dwell: true };
    match body.drive(&back)? {
        Trip::Arrived => {}
        Trip::Failed(failure) => {
            body.warn(&format!("robot: cannot look at {name} again: {failure}"))?;
            return Ok(Change::Made { confirmed: false });
        }
        Trip::Interrupted => return Ok(Change::Interrupted),
    }
    let percept = body.look_again(target.index)?;
    let confirmed = wanted == percept.text();
    if confirmed {
        body.note(&format!("robot: confirmed {name} is {wanted}"))?;
    } else {
        body.warn(&format!("robot: {name} reads {} after setting it {wanted}", percept.text()))?;
    }
    Ok(Change::Made { confirmed })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::PlanError;
    use crate::vocab::DoorState;

    /// A body that drives where it is told (or fails to), sets what it is asked, and reads what
    /// it was told to read; it keeps the event log.
    struct Scripted {
        occupant: Option<Vector>,
        reach: bool,
        reads: Percept,
        log: Vec<String>,
    }

    impl Body for Scripted {
        fn sighting(&self) -> Option<Vector> {
            self.occupant
        }
        fn note(&mut self, text: &str) -> Result<(), Error> {
            self.log.push(text.to_string());
            Ok(())
        }
        fn warn(&mut self, text: &str) -> Result<(), Error> {
            self.log.push(format!("warning: {text}"));
            Ok(())
        }
        fn drive(&mut self, waypoint: &Waypoint) -> Result<Trip, Error> {
            self.log.push(format!("drive to {}", waypoint.name));
            Ok(if self.reach {
                Trip::Arrived
            } else {
                Trip::Failed(NavFailure::Unreachable(PlanError::NoPath { expanded: 0 }))
            })
        }
        fn set(&mut self, name: &str, state: ObjectState) -> Result<Result<(), ChangeError>, Error> {
            self.log.push(format!("set {name} {}", state.text()));
            Ok(Ok(()))
        }
        fn remember_change(&mut self, name: &str, state: &str) -> Result<(), Error> {
            self.log.push(format!("remember {name}={state}"));
            Ok(())
        }
        fn look_again(&mut self, _index: usize) -> Result<Percept, Error> {
            Ok(self.reads)
        }
    }

    fn door() -> Target<'static> {
        Target {
            index: 0,
            name: "door",
            position: Vector::new(0.0, 0.0),
            view: Pose::new(1.0, 0.0, std::f32::consts::PI),
        }
    }

    fn body(occupant: Option<Vector>, reach: bool, reads: DoorState) -> Scripted {
        let reads = Percept::Door { state: reads, angle_deg: reads.nominal_angle_deg(), confidence: 0.9 };
        Scripted { occupant, reach, reads, log: Vec::new() }
    }

    #[test]
    fn a_change_is_driven_to_made_remembered_and_confirmed_in_that_order() {
        let mut robot = body(None, true, DoorState::Open);
        let change = carry_out(&mut robot, &door(), ObjectState::Door(DoorState::Open)).unwrap();
        assert_eq!(change, Change::Made { confirmed: true });
        assert_eq!(
            robot.log,
            [
                "robot: to set door open",
                "drive to door (to set)",
                "set door open",
                "robot: set door open",
                "remember door=open",
                "drive to door (to confirm)",
                "robot: confirmed door is open",
            ]
        );
        // It stands 0.45 m out towards the viewing pose (1, 0), facing the door: yaw π.
        let stand = door().actuation_pose();
        assert!((stand.x - 0.45).abs() < 1e-6 && stand.y.abs() < 1e-6);
        assert!((stand.yaw_rad.abs() - std::f32::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn an_occupant_at_the_object_an_unreachable_object_and_a_misread_are_told_apart() {
        let mut robot = body(Some(Vector::new(0.5, 0.5)), true, DoorState::Open);
        assert_eq!(carry_out(&mut robot, &door(), ObjectState::Door(DoorState::Open)).unwrap(), Change::InUse);
        assert!(robot.log.iter().all(|line| !line.starts_with("drive")), "{:?}", robot.log);
        let mut robot = body(None, false, DoorState::Open);
        assert_eq!(carry_out(&mut robot, &door(), ObjectState::Door(DoorState::Open)).unwrap(), Change::Unreachable);
        assert!(robot.log.iter().all(|line| !line.starts_with("set")), "{:?}", robot.log);
        let mut robot = body(None, true, DoorState::HalfOpen);
        let change = carry_out(&mut robot, &door(), ObjectState::Door(DoorState::Open)).unwrap();
        assert_eq!(change, Change::Made { confirmed: false });
        assert_eq!(
            robot.log.last().map(String::as_str),
            Some("warning: robot: door reads half_open after setting it open")
        );
    }
}
