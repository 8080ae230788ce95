//! Perception on the recording: each patch the camera captured, and beside it what the
//! classifier read and what was true.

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

/// JPEG quality of the patches on the recording: a tenth of the raw RGB's bytes, and every
/// committed perception fixture still reads as labelled when encoded so (test
/// `a_patch_on_the_recording_still_reads_as_labelled`).
pub const PATCH_JPEG_QUALITY: u8 = 90;

/// A patch as the recording holds it: JPEG at [`PATCH_JPEG_QUALITY`]. Perception read the raw
/// patch; this is for a person to look at.
pub fn patch_jpeg(patch: &RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, PATCH_JPEG_QUALITY).encode_image(patch)?;
    Ok(bytes)
}
