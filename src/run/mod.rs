//! The commands: the stages wired into runs a researcher starts from the command line.
//!
//! In: a scenario and options. Out: summaries (JSON-serialisable) and recordings.

mod habit_files;
mod household;
mod observe;
mod patrol;
mod score;
mod summary;

pub use habit_files::{learn_from_log, read_learn_config, score_from_logs};
pub use household::build_household;
pub use observe::PerceptionSummary;
pub use patrol::{ActionSummary, LearnPlan, PatrolOptions, run_patrol};
pub use score::{AgreeabilityScore, object_kinds, score_agreeability};
pub use summary::{ComfortSummary, HabitSummary, MissedVisit, ObjectChanges, OccupantSummary, PatrolSummary};
