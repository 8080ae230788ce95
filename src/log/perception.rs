//! Perception on the recording: each patch the camera captured, and beside it what the
//! classifier read and what was true.

use image::RgbImage;

use crate::obslog::Percept;
use crate::vocab::ObjectState;

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// A look at `object` at the current time: the patch, and the reading with its confidence
    /// and the truth (for inspection; the robot never has it).
    pub fn log_look(
        &self,
        object: &str,
        patch: &RgbImage,
        percept: &Percept,
        truth: &ObjectState,
    ) -> Result<(), LogError> {
        let path = format!("{}/{object}", paths::PERCEPTION);
        self.log(
            &format!("{path}/patch"),
            &rerun::Image::from_rgb24(patch.as_raw().clone(), [patch.width(), patch.height()]),
        )?;
        let text = format!("read {} ({:.2}); truth {truth:?}", percept.text(), percept.confidence());
        self.log(&path, &rerun::TextLog::new(text))
    }
}
