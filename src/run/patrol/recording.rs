//! What the patrol puts on the recording: events, the poses and scans (buffered, logged as
//! columns at each cut), each leg's trail, the planned paths, and what happened in the household.

use rapier2d::math::Vector;

use super::body::PatrolRun;
use crate::Error;
use crate::geometry::Pose;
use crate::household::Actor;
use crate::log::{EventLevel, Recorder, RecordingContent};
use crate::obslog::Percept;

/// Poses not yet logged (those since the recording's last cut), and where the current leg
/// begins among them.
#[derive(Debug, Default)]
pub(super) struct PoseBuffer {
    times_secs: Vec<f64>,
    truth: Vec<Pose>,
    odometry: Vec<Pose>,
    estimate: Vec<Pose>,
    leg_start: usize,
}

impl PoseBuffer {
    /// Adds the true, the odometry and the estimated pose at `time_secs`.
    pub fn push(&mut self, time_secs: f64, truth: Pose, odometry: Pose, estimate: Pose) {
        self.times_secs.push(time_secs);
        self.truth.push(truth);
        self.odometry.push(odometry);
        self.estimate.push(estimate);
    }

    /// Empties it, keeping its memory.
    pub fn clear(&mut self) {
        self.times_secs.clear();
        self.truth.clear();
        self.odometry.clear();
        self.estimate.clear();
        self.leg_start = 0;
    }
}

/// Scans not yet logged: their times, every return of all of them, and how many returns each
/// has.
#[derive(Debug, Default)]
pub(super) struct ScanBuffer {
    times_secs: Vec<f64>,
    points: Vec<[f32; 3]>,
    lengths: Vec<usize>,
}

impl ScanBuffer {
    /// Adds a scan at `time_secs` with its `points`.
    pub fn push(&mut self, time_secs: f64, points: impl Iterator<Item = [f32; 3]>) {
        let before = self.points.len();
        self.points.extend(points);
        self.lengths.push(self.points.len() - before);
        self.times_secs.push(time_secs);
    }

    /// Empties it, keeping its memory.
    pub fn clear(&mut self) {
        self.times_secs.clear();
        self.points.clear();
        self.lengths.clear();
    }

    /// Moves `other`'s scans to the end of this one.
    pub fn append(&mut self, other: &mut Self) {
        self.times_secs.append(&mut other.times_secs);
        self.points.append(&mut other.points);
        self.lengths.append(&mut other.lengths);
    }
}

/// Object changes already on the recording.
#[derive(Debug, Default)]
pub(super) struct LoggedChanges {
    /// All of them.
    events: usize,
    /// Of them, the occupant's.
    by_occupant: usize,
}

/// Whether a leg's trail goes on the recording when the leg ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Trail {
    /// A drive: its trail is drawn.
    Drawn,
    /// Standing still: no trail.
    None,
}

/// What goes on the recording, and when: the recorder, which scans and patches it takes, and
/// what is buffered for it or already on it.
pub(super) struct Recording {
    pub recorder: Option<Recorder>,
    /// Which scans and patches go on the recording.
    pub content: RecordingContent,
    /// With [`crate::log::LidarRecording::Patrols`], the last scan, for the next look to record.
    pub last_scan: ScanBuffer,
    /// With [`crate::log::PatchRecording::Changes`], each object's reading whose patch was recorded last.
    pub recorded_readings: Vec<Option<Percept>>,
    /// When the recording was last cut \[s\].
    pub last_cut_secs: f64,
    pub next_pose_log_secs: f64,
    pub next_scan_log_secs: f64,
    pub next_particles_log_secs: f64,
    /// Plans already on the recording.
    pub logged_plans: u64,
    /// Object changes already on the recording, and of them the occupant's.
    pub logged_changes: LoggedChanges,
    /// Poses not yet logged (since the last cut).
    pub track: PoseBuffer,
    /// Scans not yet logged (since the last cut).
    pub scans: ScanBuffer,
}

impl Recording {
    /// Nothing recorded yet, to `recorder` (none: nothing is), of a home of `objects` objects.
    pub fn new(recorder: Option<Recorder>, content: RecordingContent, objects: usize) -> Self {
        Self {
            recorder,
            content,
            last_scan: ScanBuffer::default(),
            recorded_readings: vec![None; objects],
            last_cut_secs: 0.0,
            next_pose_log_secs: 0.0,
            next_scan_log_secs: 0.0,
            next_particles_log_secs: 0.0,
            logged_plans: 0,
            logged_changes: LoggedChanges::default(),
            track: PoseBuffer::default(),
            scans: ScanBuffer::default(),
        }
    }
}

impl PatrolRun<'_> {
    /// Puts a note on the event log.
    pub(super) fn note(&self, text: &str) -> Result<(), Error> {
        self.event(EventLevel::Info, text)
    }

    /// Puts a warning on the event log.
    pub(super) fn warn(&self, text: &str) -> Result<(), Error> {
        self.event(EventLevel::Warning, text)
    }

    fn event(&self, level: EventLevel, text: &str) -> Result<(), Error> {
        if let Some(recorder) = &self.recording.recorder {
            recorder.set_time(self.now_secs);
            recorder.log_event(level, text)?;
        }
        Ok(())
    }

    /// Ends a leg: its trail goes on the recording if it was a drive.
    pub(super) fn end_leg(&mut self, trail: Trail) -> Result<(), Error> {
        let track = &mut self.recording.track;
        let leg = &track.truth[track.leg_start..];
        if let Some(recorder) = &self.recording.recorder
            && trail == Trail::Drawn
            && let Some(&end) = track.times_secs.last()
            && !leg.is_empty()
        {
            let mut points: Vec<Vector> = Vec::new();
            for pose in leg {
                if points.last().is_none_or(|p| (*p - pose.position()).length() > 0.05) {
                    points.push(pose.position());
                }
            }
            recorder.set_time(end);
            recorder.log_trail(&points)?;
        }
        track.leg_start = track.truth.len();
        // A viewer watching live gets each leg as it ends; a file waits for the next cut.
        if self.recording.recorder.as_ref().is_some_and(|r| r.is_live()) {
            self.log_tracks()?;
        }
        Ok(())
    }

    /// Logs the buffered poses and scans as columns (a chunk per entity) and empties the
    /// buffers.
    pub(super) fn log_tracks(&mut self) -> Result<(), Error> {
        let (track, scans) = (&mut self.recording.track, &mut self.recording.scans);
        if let Some(recorder) = &self.recording.recorder {
            recorder.log_pose_track(crate::log::paths::ROBOT, &track.times_secs, &track.truth)?;
            recorder.log_pose_track(crate::log::paths::ODOMETRY, &track.times_secs, &track.odometry)?;
            recorder.log_pose_track(crate::log::paths::ESTIMATE, &track.times_secs, &track.estimate)?;
            recorder.log_scan_track(&scans.times_secs, &scans.points, &scans.lengths)?;
        }
        track.clear();
        scans.clear();
        Ok(())
    }

    pub(super) fn log_path_if_new(&mut self) -> Result<(), Error> {
        let plans = self.robot.nav.stats().plans;
        if plans != self.recording.logged_plans {
            self.recording.logged_plans = plans;
            if let Some(recorder) = &self.recording.recorder {
                recorder.set_time(self.now_secs);
                recorder.log_path(self.robot.nav.path())?;
            }
        }
        Ok(())
    }

    /// Records the object changes, the occupant's walks and their comings and goings since the
    /// last call.
    pub(super) fn log_household(&mut self) -> Result<(), Error> {
        let Some(household) = &mut self.truth.household else { return Ok(()) };
        // The occupant's buffers are emptied recorded or not, so they never pile up.
        let (track, presence, paths, radius_m) = household
            .occupant_mut()
            .map(|o| (o.take_track(), o.take_presence(), o.take_paths(), o.radius_m()))
            .unwrap_or_default();
        let Some(recorder) = &self.recording.recorder else { return Ok(()) };
        let logged = &mut self.recording.logged_changes;
        let actions = household.occupant().map_or(&[][..], |o| o.actions());
        for event in &household.objects().events()[logged.events..] {
            let regular = (event.actor == Actor::Occupant).then(|| {
                logged.by_occupant += 1;
                actions.get(logged.by_occupant - 1).is_some_and(|a| a.regular)
            });
            recorder.log_object_change(event, regular)?;
        }
        logged.events = household.objects().events().len();
        recorder.log_occupant_track(&track.times_secs, &track.positions)?;
        for (time_secs, present) in presence {
            recorder.log_occupant_presence(time_secs, present, radius_m)?;
        }
        for (time_secs, path) in paths {
            recorder.log_occupant_path(time_secs, &path)?;
        }
        Ok(())
    }
}
