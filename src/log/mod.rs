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

pub use perception::{PATCH_JPEG_QUALITY, PATCH_READING_STEP_C, patch_jpeg, reading_changed};
pub use recorder::{Recorder, RecordingTarget, paths};

/// What of a patrol goes on its recording beyond what always does (map, poses, paths, events,
/// household, habit): the layout, the lidar, the camera's patches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordingContent {
    /// Send the layout (a rerun blueprint) with the recording.
    pub blueprint: bool,
    /// Which lidar scans.
    pub lidar: LidarRecording,
    /// Which camera patches.
    pub patches: PatchRecording,
}

/// Which lidar scans go on the recording. A scan is ~2 kB (about 170 returns); a day of the
/// small house drives about 13,000 s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LidarRecording {
    /// A scan every `log.lidar_every_secs` while the robot runs.
    #[default]
    Every,
    /// Only the scan before each look: what was around the robot where it stopped to look.
    Patrols,
    /// None.
    Off,
}

/// Which of the camera's patches go on the recording (its readings always do).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PatchRecording {
    /// Every look's.
    #[default]
    Every,
    /// A look's only when its reading differs from the last recorded one of that object (and
    /// each object's first): the footprints and what perception got wrong.
    Changes,
    /// None.
    Off,
}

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
