//! Perception: what the robot knows of an object is what its camera shows of it.
//!
//! In: the robot's pose at a viewing pose, the object's pose, and — given only to the renderer —
//! the object's true state and the scene's light. Out: an RGB patch, and from the patch alone a
//! [`Percept`]: door closed / half open / open with its angle, switch on / off, thermometer
//! reading, each with a confidence. The classifiers never see anything but pixels.

mod camera;
mod door;
mod evaluate;
mod fixtures;
mod observations;
mod people;
mod pixels;
mod render;
mod shots;
mod switch;
mod thermometer;

use image::RgbImage;
use serde::Serialize;

pub use camera::{Conditions, Occlusion, PATCH_SIZE, Viewpoint, daylight_at, focal_px, occlusion_by};
pub use door::{DoorReading, read_door};
pub use evaluate::{KindReport, Score, evaluate};
pub use fixtures::{FixtureError, FixtureLabel, door_state_of, read_labels, write_fixtures};
pub use observations::{
    ObservationLog, ObservationLogError, ObservationRecord, object_state_text, read_observations, state_text,
};
pub use people::{PersonDetector, Sighting};
pub use pixels::Planes;
pub use render::{Shown, render};
pub use shots::{Shot, random_shot};
pub use switch::{SwitchReading, read_switch};
pub use thermometer::{ThermometerReading, read_thermometer};

use crate::household::ObjectKind;
use crate::sim::DoorState;

/// What the robot made of a patch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Percept {
    /// A door.
    Door {
        /// Its state.
        state: DoorState,
        /// Estimated opening angle \[deg\].
        angle_deg: f32,
        /// 0 … 1.
        confidence: f32,
    },
    /// A switch.
    Switch {
        /// On.
        on: bool,
        /// 0 … 1.
        confidence: f32,
    },
    /// A thermometer.
    Thermometer {
        /// The reading \[°C\].
        reading_c: f32,
        /// 0 … 1.
        confidence: f32,
    },
}

impl Percept {
    /// How much the classifier trusts it, 0 … 1.
    pub fn confidence(&self) -> f32 {
        match *self {
            Self::Door { confidence, .. } | Self::Switch { confidence, .. } | Self::Thermometer { confidence, .. } => {
                confidence
            }
        }
    }

    /// The kind of object it is a reading of.
    pub fn kind(&self) -> ObjectKind {
        match self {
            Self::Door { .. } => ObjectKind::Door,
            Self::Switch { .. } => ObjectKind::AcSwitch,
            Self::Thermometer { .. } => ObjectKind::Thermometer,
        }
    }
}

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
