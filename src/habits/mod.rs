//! Habit learning: from the robot's observation log alone, the occupant's habit as a reward over
//! home states, learned by max-margin inverse reinforcement learning — and the memorising
//! baseline it is compared with.
//!
//! The steps, in order (docs/METHOD.md maps them to the paper's equations):
//! [`state`] (the robot's belief at each patrol) → [`footprints`] (behaviours and agreeable
//! samples) → [`regularity`] (irregular behaviour dropped) → [`clusters`] (correlated dimensions
//! merged, cues discretised) → [`basis`] and [`transitions`] (basis functions, feature
//! expectations) → [`irl`] (the max-margin cone program) → [`model`] (choosing actions);
//! [`baseline`] memorises instead and [`tree`] is the supervised peer; [`learn`] prepares what they
//! learn from and hands it to each method's [`fit`] (IRL's in `irl_fit.rs`).
//!
//! In: observation records ([`crate::obslog`]). Out: a [`LearnReport`] with the learned model.
//! The stage depends on [`crate::vocab`] and [`crate::obslog`] only, so it learns from a real
//! home's log without the simulator.

pub mod asking;
pub mod baseline;
pub mod basis;
pub mod behaviour;
pub mod cells;
pub mod clusters;
pub mod comparisons;
mod cue_choice;
pub mod decide;
mod files;
pub mod fit;
pub mod footprints;
pub mod irl;
mod irl_fit;
pub mod learn;
pub mod model;
pub mod regularity;
pub mod report;
pub mod rollouts;
pub mod schedule;
pub mod state;
pub mod transitions;
pub mod tree;

pub use behaviour::{
    ActScore, BehaviourScore, JudgeScore, Pairs, Reference, References, judge_on_behaviour, score_on_behaviour,
};
pub use decide::{RowDecision, StateChange, decide_on_log};
pub use files::LearnFileError;
pub use fit::{Fit, FitReport, IrlReport, Training};
pub use irl::{
    IrlError, MarginSolution, Posed, Solver, max_margin, max_margin_of_rows, max_margin_posed, max_margin_seeded,
    max_margin_with, read_diffs,
};
pub use learn::{LearnConfig, LearnError, Learned, Learner, Method};
pub use model::HabitModel;
pub use report::LearnReport;
pub use state::{Dimension, DimensionKind, View};
