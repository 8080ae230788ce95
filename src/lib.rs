//! habitbot: a testbed for personalised home robots.
//!
//! A simulated TurtleBot patrols a real floor plan (ROS map_server format) in rapier2d, looks at
//! household objects, and — in later stages — learns its occupant's habits from the changes they
//! make (Li & Meng, "Personalizing a Service Robot by Learning Human Habits from Behavioral
//! Footprints", Engineering 2015). Everything is recorded with rerun.
//!
//! Stages, in data-flow order (each uses only earlier ones):
//! [`map`] → [`sim`] → [`nav`] → [`household`] → [`perception`] → [`habits`] → [`scenario`] →
//! [`log`] → [`run`].

pub mod geometry;
pub mod habits;
pub mod household;
pub mod log;
pub mod map;
pub mod nav;
pub mod perception;
pub mod run;
pub mod scenario;
pub mod seed;
pub mod sim;
mod toml_error;

pub use geometry::Pose;
pub use map::{Map, MapError};
pub use run::{PatrolOptions, PatrolSummary, run_patrol};
pub use scenario::{Scenario, ScenarioError};

/// Any error of the library, by stage.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad map.
    #[error(transparent)]
    Map(#[from] MapError),
    /// A bad scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A bad weather file or mapping.
    #[error(transparent)]
    Weather(#[from] household::WeatherError),
    /// The recording failed.
    #[error(transparent)]
    Log(#[from] log::LogError),
    /// Habit learning failed (or its input is bad).
    #[error(transparent)]
    Irl(#[from] habits::IrlError),
    /// The observation log could not be written.
    #[error(transparent)]
    Observations(#[from] perception::ObservationLogError),
    /// Fixtures could not be written or read.
    #[error(transparent)]
    Fixture(#[from] perception::FixtureError),
    /// Some of the images given to classify could not be (each was reported as it came).
    #[error("{failed} of {total} images could not be classified")]
    Unclassified {
        /// How many failed.
        failed: usize,
        /// How many were given.
        total: usize,
    },
    /// A file of habit learning (an observation log to learn from, a configuration, a learned
    /// model, a truth log) cannot be used.
    #[error("{}: {message}", path.display())]
    Learn {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The demo could not be completed.
    #[error("demo: {0}")]
    Demo(String),
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl Error {
    /// Whether the error is the user's input (exit code 2) rather than the run failing (1).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::Map(_)
                | Self::Scenario(_)
                | Self::Weather(_)
                | Self::Unclassified { .. }
                | Self::Learn { .. }
                | Self::Irl(
                    habits::IrlError::File { .. }
                        | habits::IrlError::Empty
                        | habits::IrlError::Ragged { .. }
                        | habits::IrlError::NotFinite { .. }
                )
        )
    }
}
