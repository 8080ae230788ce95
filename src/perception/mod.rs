//! Perception: what the robot knows of an object is what its camera shows of it.
//!
//! In: the robot's pose at a viewing pose, the object's pose, and — given only to the renderer —
//! the object's true state and the scene's light. Out: an RGB patch, and from the patch alone a
//! [`Percept`] (the observation log's): door closed / half open / open with its angle, switch on
//! / off, thermometer reading, each with a confidence. The classifiers never see anything but
//! pixels; the lidar's person detector finds the occupant.

mod camera;
mod door;
mod fixtures;
mod people;
mod pixels;
mod render;
mod shots;
mod switch;
mod thermometer;

use image::RgbImage;

pub use camera::{Conditions, Occlusion, PATCH_SIZE, Viewpoint, daylight_at, focal_px, occlusion_by};
pub use door::{DoorReading, read_door};
pub use fixtures::{FixtureError, FixtureLabel, door_state_of, read_labels, write_fixtures};
pub use people::{PersonDetector, Sighting};
pub use pixels::Planes;
pub use render::{Shown, render};
pub use shots::{Shot, random_shot, trained_view};
pub use switch::{SwitchReading, read_switch};
pub use thermometer::{ThermometerReading, read_thermometer};

use crate::obslog::Percept;
use crate::vocab::ObjectKind;

/// Why a patch could not be classified.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PatchError {
    /// The patch is not the camera's size.
    #[error("the patch is {width}×{height} px; the camera's patches are {PATCH_SIZE}×{PATCH_SIZE}")]
    WrongSize {
        /// Its width \[px\].
        width: u32,
        /// Its height \[px\].
        height: u32,
    },
}

/// Classifies a patch of an object of `kind`.
pub fn classify(kind: ObjectKind, image: &RgbImage) -> Result<Percept, PatchError> {
    if image.width() != PATCH_SIZE || image.height() != PATCH_SIZE {
        return Err(PatchError::WrongSize { width: image.width(), height: image.height() });
    }
    Ok(match kind {
        ObjectKind::Door => {
            let r = read_door(image, focal_px(ObjectKind::Door));
            Percept::Door { state: r.state, angle_deg: r.angle_deg, confidence: r.confidence }
        }
        ObjectKind::AcSwitch => {
            let r = read_switch(&Planes::of(image));
            Percept::Switch { on: r.on, confidence: r.confidence }
        }
        ObjectKind::Thermometer => {
            let r = read_thermometer(&Planes::of(image));
            Percept::Thermometer { reading_c: r.reading_c, confidence: r.confidence }
        }
    })
}
