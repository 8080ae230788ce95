//! habitbot: a testbed for personalised home robots.
//!
//! A simulated TurtleBot patrols a real floor plan (ROS map_server format) in rapier2d, looks at
//! household objects, learns its occupant's habits from the changes they make (Li & Meng,
//! "Personalizing a Service Robot by Learning Human Habits from Behavioral Footprints",
//! Engineering 2015) and acts on them. Everything is recorded with rerun.
//!
//! Stages, in data-flow order (each uses only earlier ones): at the bottom [`vocab`] (the words
//! every stage shares) and [`obslog`] (the observation log); then [`map`] → [`sim`] → [`nav`] →
//! [`household`] → [`perception`] → [`habits`] → [`act`] → [`eval`]; at the edge [`scenario`]
//! (the files that wire a run), [`log`] (the recording) and [`run`] (the commands).
//!
//! The learner needs only the bottom: built without the default `sim` feature, the crate is
//! [`vocab`], [`obslog`], [`habits`], the occupant's habit of [`household`] and the scoring of
//! [`eval`] — no physics, images or viewer.

pub mod eval;
pub mod habits;
pub mod household;
pub mod obslog;
pub mod vocab;

#[cfg(feature = "sim")]
pub mod act;
#[cfg(feature = "sim")]
pub mod checks;
#[cfg(feature = "sim")]
pub mod geometry;
#[cfg(feature = "sim")]
pub mod localisation;
#[cfg(feature = "sim")]
pub mod log;
#[cfg(feature = "sim")]
pub mod map;
#[cfg(feature = "sim")]
pub mod nav;
#[cfg(feature = "sim")]
pub mod perception;
pub mod run;
#[cfg(feature = "sim")]
pub mod scenario;
#[cfg(feature = "sim")]
pub mod seed;
#[cfg(feature = "sim")]
pub mod sim;
mod toml_error;

#[cfg(feature = "sim")]
pub use geometry::Pose;
#[cfg(feature = "sim")]
pub use map::{Map, MapError};
#[cfg(feature = "sim")]
pub use run::{PatrolOptions, run_patrol};
#[cfg(feature = "sim")]
pub use scenario::{Scenario, ScenarioError};

/// How the binary's allocator (mimalloc) is set up, for `src/main.rs` and the benches alike.
/// Freed memory is kept for the next allocation, never handed back to the kernel: a learn
/// allocates and frees its programs and Gram matrices (hundreds of megabytes each), and pages
/// handed back came back zeroed one by one — on a virtual machine's host about as slow as the
/// solve itself (docs/PERFORMANCE.md). The commands are batch jobs; their peak is what they hold.
pub const ALLOCATOR: commonware_allocator::mimalloc::Config = commonware_allocator::mimalloc::Config {
    purge: commonware_allocator::mimalloc::Purge::Never,
    ..commonware_allocator::mimalloc::Config::DEFAULT
};

/// Any error of the library, by stage.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad map.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Map(#[from] MapError),
    /// A bad scenario.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A bad weather file or mapping.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Weather(#[from] household::WeatherError),
    /// The recording failed.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Log(#[from] log::LogError),
    /// Fixtures could not be written or read.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Fixture(#[from] perception::FixtureError),
    /// A figure could not be drawn.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Plot(#[from] eval::PlotError),
    /// Some of the images given to classify could not be (each was reported as it came).
    #[error("{failed} of {total} images could not be classified")]
    Unclassified {
        /// How many failed.
        failed: usize,
        /// How many were given.
        total: usize,
    },
    /// An observation log cannot be read (or written).
    #[error(transparent)]
    ObservationLog(#[from] obslog::ObservationLogError),
    /// A home's history cannot be imported (or its log written).
    #[error(transparent)]
    Import(#[from] obslog::import::ImportError),
    /// A file of habit learning (a learning configuration, a learned model) cannot be used.
    #[error(transparent)]
    LearnFile(#[from] habits::LearnFileError),
    /// Nothing could be learned from a log.
    #[error("{}: {error}", path.display())]
    Learn {
        /// The log.
        path: std::path::PathBuf,
        /// Why.
        error: habits::LearnError,
    },
    /// The max-margin problem's input is bad, or the solver failed.
    #[error(transparent)]
    Irl(#[from] habits::IrlError),
    /// An occupant's habit file cannot be used.
    #[error(transparent)]
    Habit(#[from] household::HabitError),
    /// An occupant's log of changes (analysis only) cannot be read.
    #[error(transparent)]
    OccupantLog(#[from] eval::OccupantLogError),
    /// Logs cannot be scored together.
    #[error(transparent)]
    Score(#[from] eval::ScoreError),
    /// A truth log cannot be scored with its observation log.
    #[error("{}: {error}", path.display())]
    ScoreLogs {
        /// The truth log.
        path: std::path::PathBuf,
        /// Why.
        error: eval::ScoreError,
    },
    /// An experiment's files cannot be used.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Experiment(#[from] run::ExperimentError),
    /// A command-line option is out of range.
    #[error("--{option}: {problem}")]
    Option {
        /// The option, without its dashes.
        option: &'static str,
        /// What is wrong, quoting the value.
        problem: String,
    },
    /// A run of the demo failed (a thread of it stopped).
    #[error("demo: the {arm} run stopped unexpectedly")]
    DemoArm {
        /// Which run.
        arm: &'static str,
    },
    /// The demo's scenario has no household to serve.
    #[error("{}: the demo needs a scenario with a household and an occupant", path.display())]
    NoHousehold {
        /// The scenario.
        path: std::path::PathBuf,
    },
    /// An output file could not be written.
    #[error("{}: cannot write: {error}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A table could not be written as CSV.
    #[error("{}: cannot write: {error}", path.display())]
    Csv {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        error: csv::Error,
    },
    /// A result could not be printed as JSON.
    #[error("cannot print the result as JSON: {0}")]
    Print(serde_json::Error),
    /// A result could not be written as JSON.
    #[error("{}: cannot write JSON: {error}", path.display())]
    Json {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        error: serde_json::Error,
    },
}

impl Error {
    /// Whether the error is the user's input (exit code 2) rather than the run failing (1:
    /// an output that could not be written, a solver or a thread that failed).
    pub fn is_bad_input(&self) -> bool {
        match self {
            #[cfg(feature = "sim")]
            Self::Map(_) | Self::Scenario(_) | Self::Weather(_) => true,
            #[cfg(feature = "sim")]
            Self::Experiment(_) => true,
            #[cfg(feature = "sim")]
            Self::Fixture(_) | Self::Log(_) | Self::Plot(_) => false,
            Self::ObservationLog(error) => error.is_bad_input(),
            Self::Import(error) => !matches!(error, obslog::import::ImportError::Write { .. }),
            Self::LearnFile(_)
            | Self::Learn { .. }
            | Self::Habit(_)
            | Self::Score(_)
            | Self::OccupantLog(_)
            | Self::ScoreLogs { .. }
            | Self::Option { .. }
            | Self::NoHousehold { .. }
            | Self::Unclassified { .. } => true,
            Self::Irl(error) => error.is_bad_input(),
            Self::DemoArm { .. } | Self::Write { .. } | Self::Csv { .. } | Self::Json { .. } | Self::Print(_) => false,
        }
    }
}

/// The most days an option may give: a hundred years, far past any weather file.
pub const MAX_DAYS: f64 = 36_525.0;

/// Checks a number of days given as `--option`: finite, not negative, at most [`MAX_DAYS`].
///
/// ```
/// assert!(habitbot::check_days("days", 7.0).is_ok());
/// let error = habitbot::check_days("days", f64::INFINITY).unwrap_err();
/// assert_eq!(error.to_string(), "--days: inf is not a finite number of days");
/// ```
pub fn check_days(option: &'static str, days: f64) -> Result<(), Error> {
    let problem = if !days.is_finite() {
        format!("{days} is not a finite number of days")
    } else if days < 0.0 {
        format!("{days} days; it must be 0 or more")
    } else if days > MAX_DAYS {
        format!("{days} days is more than the {MAX_DAYS} an option may give")
    } else {
        return Ok(());
    };
    Err(Error::Option { option, problem })
}

/// Writes `text` and a newline to `path`, creating its folder.
pub fn write_text(path: &std::path::Path, text: &str) -> Result<(), Error> {
    let write = || -> std::io::Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, format!("{text}\n"))
    };
    write().map_err(|error| Error::Write { path: path.to_path_buf(), error })
}

/// Writes `value` as pretty JSON and a newline to `path`, creating its folder.
pub fn write_json(path: &std::path::Path, value: &impl serde::Serialize) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(value).map_err(|error| Error::Json { path: path.to_path_buf(), error })?;
    write_text(path, &json)
}
