//! Acting on the learned habit: after a patrol's looks the robot asks the habit what the
//! occupant would change in the home as it perceives it ([`Servant`]), and carries each change
//! out ([`carry_out`]): drive to the object, set it by contact, go back to its viewing pose and
//! confirm the new state with the camera. It leaves alone an object the occupant is at.
//!
//! In: a learned model, the observation records, and a [`Body`] that drives, sets and looks.
//! Out: the changes made and an [`ActionSummary`].

mod carry;
mod decide;

pub use carry::{Body, Change, Target, Trip, carry_out};
pub use decide::{ActionSummary, Decision, Servant, object_state};
