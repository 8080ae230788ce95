//! The commands: the stages wired into runs a researcher starts from the command line.
//!
//! In: a scenario and options. Out: summaries (JSON-serialisable) and recordings.

mod household;
mod observe;
mod patrol;
mod summary;

pub use household::build_household;
pub use observe::PerceptionSummary;
pub use patrol::{PatrolOptions, run_patrol};
pub use summary::{MissedVisit, ObjectChanges, OccupantSummary, PatrolSummary};
