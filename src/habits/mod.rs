//! Habit learning (in progress): from the robot's observation log alone, the occupant's habit
//! as a reward over home states, learned by max-margin inverse reinforcement learning.
//!
//! So far: behavioural footprints and agreeable samples from the observation log
//! ([`footprints`]), and the max-margin problem itself ([`max_margin`]), solved as a second-order
//! cone program with clarabel, with a soft-margin fallback when the comparisons cannot be
//! separated.

mod footprints;
mod irl;

pub use footprints::{Footprint, Setting, footprints};
pub use irl::{IrlError, MarginSolution, max_margin, read_diffs};
