//! Perception on the recording: the patches the camera captured (those `--record-patches`
//! asks for), and beside each look what the classifier read and what was true.

use image::RgbImage;

use crate::obslog::Percept;
use crate::vocab::ObjectState;

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// A look at `object` at the current time: the patch (unless `None`), and the reading with
    /// its confidence and the truth (for inspection; the robot never has it).
    pub fn log_look(
        &self,
        object: &str,
        patch: Option<&RgbImage>,
        percept: &Percept,
        truth: &ObjectState,
    ) -> Result<(), LogError> {
        let path = format!("{}/{object}", paths::PERCEPTION);
        if let Some(patch) = patch {
            let jpeg = patch_jpeg(patch).map_err(|e| self.fail(e))?;
            let image = rerun::EncodedImage::new(jpeg).with_media_type(rerun::MediaType::jpeg());
            self.log(&format!("{path}/patch"), &image)?;
        }
        let text = format!("read {} ({:.2}); truth {truth:?}", percept.text(), percept.confidence());
        self.log(&path, &rerun::TextLog::new(text))
    }
}

/// JPEG quality of the patches on the recording: a patch takes a fraction of its raw RGB's
/// bytes, and every committed perception fixture reads the same encoded so as raw (test
/// `a_patch_on_the_recording_reads_as_the_raw_one`).
pub const PATCH_JPEG_QUALITY: u8 = 90;

/// A patch as the recording holds it: JPEG at [`PATCH_JPEG_QUALITY`]. Perception read the raw
/// patch; this is for a person to look at.
pub fn patch_jpeg(patch: &RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, PATCH_JPEG_QUALITY).encode_image(patch)?;
    Ok(bytes)
}

/// How far a thermometer's reading must move from the one whose patch was recorded last for
/// `--record-patches changes` to record another \[°C\] (its readings have two decimals, so
/// nearly every look would differ in its text).
pub const PATCH_READING_STEP_C: f32 = 0.5;

/// Whether a look's reading differs from `last` enough to record its patch: another state of a
/// door or switch, or a thermometer [`PATCH_READING_STEP_C`] or more away.
pub fn reading_changed(last: &Percept, now: &Percept) -> bool {
    match (last, now) {
        (Percept::Thermometer { reading_c: a, .. }, Percept::Thermometer { reading_c: b, .. }) => {
            (a - b).abs() >= PATCH_READING_STEP_C
        }
        _ => last.text() != now.text(),
    }
}
