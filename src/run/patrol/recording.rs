//! What the patrol puts on the recording: events, the legs' poses, scans and trails, the
//! planned paths, and what happened in the household.

use rapier2d::math::Vector;

use super::PatrolRun;
use crate::Error;
use crate::household::Actor;

impl PatrolRun<'_> {
    pub(super) fn event(&self, warning: bool, text: &str) -> Result<(), Error> {
        if let Some(recorder) = &self.recorder {
            recorder.set_time(self.now_secs);
            recorder.log_event(warning, text)?;
        }
        Ok(())
    }

    /// Logs the buffered poses as columns, and the leg's trail if `with_trail`.
    pub(super) fn log_track(&mut self, with_trail: bool) -> Result<(), Error> {
        let (times, truth, odometry) = &mut self.track;
        if let Some(recorder) = &self.recorder {
            recorder.log_pose_track(crate::log::paths::ROBOT, times, truth)?;
            recorder.log_pose_track(crate::log::paths::ODOMETRY, times, odometry)?;
            if with_trail && let Some(&end) = times.last() {
                let mut trail: Vec<Vector> = Vec::new();
                for pose in truth.iter() {
                    if trail.last().is_none_or(|p| (*p - pose.position()).length() > 0.05) {
                        trail.push(pose.position());
                    }
                }
                recorder.set_time(end);
                recorder.log_trail(&trail)?;
            }
        }
        times.clear();
        truth.clear();
        odometry.clear();
        let (scan_times, points, lengths) = &mut self.scans;
        if let Some(recorder) = &self.recorder {
            recorder.log_scan_track(scan_times, points, lengths)?;
        }
        scan_times.clear();
        points.clear();
        lengths.clear();
        Ok(())
    }

    pub(super) fn log_path_if_new(&mut self) -> Result<(), Error> {
        let plans = self.nav.stats().plans;
        if plans != self.logged_plans {
            self.logged_plans = plans;
            if let Some(recorder) = &self.recorder {
                recorder.set_time(self.now_secs);
                recorder.log_path(self.nav.path())?;
            }
        }
        Ok(())
    }

    /// Records the object changes, the occupant's walks and their comings and goings since the
    /// last call.
    pub(super) fn log_household(&mut self) -> Result<(), Error> {
        let Some(household) = &mut self.household else { return Ok(()) };
        // The occupant's buffers are emptied recorded or not, so they never pile up.
        let (track, presence, paths, radius_m) = household
            .occupant_mut()
            .map(|o| (o.take_track(), o.take_presence(), o.take_paths(), o.radius_m()))
            .unwrap_or_default();
        let Some(recorder) = &self.recorder else { return Ok(()) };
        let (events, by_occupant) = &mut self.logged_changes;
        let actions = household.occupant().map_or(&[][..], |o| o.actions());
        for event in &household.objects().events()[*events..] {
            let regular = (event.actor == Actor::Occupant).then(|| {
                *by_occupant += 1;
                actions.get(*by_occupant - 1).is_some_and(|a| a.regular)
            });
            recorder.log_object_change(event, regular)?;
        }
        *events = household.objects().events().len();
        recorder.log_occupant_track(&track.0, &track.1)?;
        for (time_secs, present) in presence {
            recorder.log_occupant_presence(time_secs, present, radius_m)?;
        }
        for (time_secs, path) in paths {
            recorder.log_occupant_path(time_secs, &path)?;
        }
        Ok(())
    }
}
