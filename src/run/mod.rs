//! The commands: the stages wired into runs a researcher starts from the command line.
//!
//! In: a scenario and options. Out: summaries (JSON-serialisable) and recordings.

mod demo;
mod experiment;
mod habit_files;
mod household;
mod observe;
mod patrol;
mod plots;
mod score;
mod statistics;
mod summary;

pub use demo::{DemoArm, DemoReport, OBSERVE_DAYS, run_demo};
pub use experiment::{
    ExperimentConfig, ResultRow, read_experiment, read_summary, record_experiment, run_experiment, write_csv,
};
pub use habit_files::{learn_from_log, read_learn_config, score_from_logs};
pub use household::build_household;
pub use observe::PerceptionSummary;
pub use patrol::{ActionSummary, LearnPlan, PatrolOptions, run_patrol};
pub(crate) use plots::METHOD_COLOURS;
pub use plots::plot_curves;
pub use score::{HabitScore, object_kinds, score_habit};
pub use statistics::{ClaimRow, SummaryRow, claims, mean_ci, summarise};
pub use summary::{ComfortSummary, HabitSummary, MissedVisit, ObjectChanges, OccupantSummary, PatrolSummary};

/// Writes `text` and a newline to `path`, creating its folder.
pub fn write_text(path: &std::path::Path, text: &str) -> Result<(), crate::Error> {
    let write = || -> std::io::Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, format!("{text}\n"))
    };
    write().map_err(|source| crate::Error::Write { path: path.to_path_buf(), source })
}
