//! Evaluation: how well the robot judges, decides and perceives, scored against the ground truth
//! that only this stage (and the simulated world) may read.
//!
//! In: learned models and observation logs, the truth logs and the occupant's habit; with the
//! simulator, a run's world. Out: r_A and r_D ([`score`]), means, intervals and the paper's
//! claims ([`statistics`]) and their tables ([`tables`]); with the `sim` feature also the run summaries ([`summary`]), the
//! perception scores ([`truth`], [`perception`]) and the figures ([`plots`]).

pub mod causes;
pub mod occupant_log;
pub mod score;
pub mod statistics;
pub mod tables;

#[cfg(feature = "sim")]
pub mod localisation;
#[cfg(feature = "sim")]
pub mod perception;
#[cfg(feature = "sim")]
pub mod plots;
#[cfg(feature = "sim")]
pub mod summary;
#[cfg(feature = "sim")]
pub mod truth;

pub use causes::{Answered, Cause, CauseCounts, ErrorCauses, Evidence, decompose};
pub use occupant_log::{OccupantChange, OccupantLogError, read_occupant_log};
pub use score::{
    HabitScore, Judged, Mistake, ScoreError, judge, object_kinds, perceived_states, score_habit, score_judged,
    score_oracle_on_perception, score_robot_decisions,
};
pub use statistics::{
    ClaimRow, ResultRow, Split, SummaryRow, Variant, claims, mean_ci, read_results, read_summary_rows, summarise,
};
pub use tables::{ExperimentTables, experiment_tables};

#[cfg(feature = "sim")]
pub use localisation::{ErrorSample, LOST_ABOVE_M, LocalisationScore, LocalisationSummary};
#[cfg(feature = "sim")]
pub use perception::{HELD_TRANSFORMS, KindReport, Score, evaluate, evaluate_labelled};
#[cfg(feature = "sim")]
pub use plots::{PlotError, plot_comfort, plot_curves};
#[cfg(feature = "sim")]
pub use summary::{ComfortSummary, HabitSummary, MissedVisit, ObjectChanges, OccupantSummary, PatrolSummary};
#[cfg(feature = "sim")]
pub use truth::{PerceptionSummary, TruthKeeper, agrees};
