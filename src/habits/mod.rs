//! Habit learning (in progress): from the robot's observation log alone, the occupant's habit
//! as a reward over home states, learned by max-margin inverse reinforcement learning.
//!
//! So far: the max-margin problem itself ([`max_margin`]), solved as a second-order cone program
//! with clarabel, with a soft-margin fallback when the comparisons cannot be separated.

mod irl;

pub use irl::{IrlError, MarginSolution, max_margin, read_diffs};
