//! The rerun recording: every stage's data on one `sim_time` timeline.
//!
//! In: what the stages produce (map, poses, scans, paths, events). Out: a `.rrd` file, or a
//! stream to a viewer. Entity paths are constants in [`paths`]; the map and object poses are
//! logged static. The recording id comes from the scenario and seed and no wall-clock timeline
//! is logged, so the same run gives the same recording.

mod blueprint;
mod experiment;
mod habit;
mod household;
mod perception;
mod recorder;

pub use recorder::{Recorder, RecordingTarget, paths};

/// How much an event on the recording's log matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventLevel {
    /// Something that happened as planned.
    Info,
    /// Something that went wrong or needs a look.
    Warning,
}

/// What can go wrong writing the recording.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The recording could not be opened or written.
    #[error("recording {target}: {message}")]
    Recording {
        /// The file or address.
        target: String,
        /// What went wrong.
        message: String,
    },
}
