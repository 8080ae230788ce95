//! The commands: the stages wired into runs a researcher starts from the command line.
//!
//! In: a scenario (or a log) and options. Out: summaries (JSON-serialisable), logs, figures and
//! recordings. Only the learning commands ([`learn_from_log`], [`score_from_logs`]) are built
//! without the `sim` feature.

mod learning;

#[cfg(feature = "sim")]
mod demo;
#[cfg(feature = "sim")]
mod experiment;
#[cfg(feature = "sim")]
mod household;
#[cfg(feature = "sim")]
mod new_scenario;
#[cfg(feature = "sim")]
mod observe;
#[cfg(feature = "sim")]
mod patrol;

pub use learning::{decide_from_log, learn_from_log, score_from_logs, score_on_log};

#[cfg(feature = "sim")]
pub use demo::{DemoArm, DemoReport, OBSERVE_DAYS, run_demo};
#[cfg(feature = "sim")]
pub use experiment::{
    ExperimentConfig, ExperimentError, ExperimentRun, Job, NotLearned, Runs, Shard, ShardRun, jobs, merge_shards, plan,
    read_claims, read_experiment, read_summary, record_experiment, run_experiment, run_shard, write_csv,
};
#[cfg(feature = "sim")]
pub use household::build_household;
#[cfg(feature = "sim")]
pub use new_scenario::{DEFAULT_WEATHER, NewObjectReport, NewScenario, NewScenarioReport, new_scenario};
#[cfg(feature = "sim")]
pub use patrol::{
    LearnPlan, PatrolOptions, TrialOptions, TrialResult, TrialSummary, run_localisation_trials, run_patrol,
};
