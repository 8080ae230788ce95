//! Labelled patches on disk: PNG files and a CSV of what each shows and how it was rendered, for
//! regression tests and for anyone checking a classifier of their own.

use std::path::{Path, PathBuf};

use image::RgbImage;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::render::{Shown, render};
use super::shots::{Shot, random_shot};
use crate::vocab::DoorState;
use crate::vocab::ObjectKind;

/// The door state an opening angle belongs to: closed below 22.5°, open from 67.5°.
pub fn door_state_of(angle_deg: f32) -> DoorState {
    if angle_deg < 22.5 {
        DoorState::Closed
    } else if angle_deg < 67.5 {
        DoorState::HalfOpen
    } else {
        DoorState::Open
    }
}

/// One row of `labels.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixtureLabel {
    /// The PNG's file name, in the same folder.
    pub file: String,
    /// door, ac_switch or thermometer.
    pub kind: ObjectKind,
    /// closed / half_open / open for a door, on / off for a switch, empty for a thermometer.
    pub state: String,
    /// The door's angle \[deg\], the switch as 1 / 0, the thermometer's reading \[°C\].
    pub value: f32,
    /// Camera distance \[m\].
    pub distance_m: f32,
    /// Camera bearing off the object's axis \[deg\].
    pub bearing_deg: f32,
    /// Crop offset, right \[px\].
    pub offset_x_px: f32,
    /// Crop offset, down \[px\].
    pub offset_y_px: f32,
    /// Daylight outdoors, 0 … 1.
    pub daylight: f32,
    /// Room lamps on.
    pub lamps_on: bool,
    /// Sensor noise σ.
    pub noise_sigma: f32,
    /// Blur σ \[px\].
    pub blur_px: f32,
    /// Share of the width hidden by the occupant (0: none).
    pub occluded_share: f32,
}

impl FixtureLabel {
    fn of(file: String, shot: &Shot) -> Self {
        let (state, value) = match shot.shown {
            Shown::Door { angle_deg } => (snake(&format!("{:?}", door_state_of(angle_deg))), angle_deg),
            Shown::Switch { on } => ((if on { "on" } else { "off" }).to_string(), f32::from(u8::from(on))),
            Shown::Thermometer { reading_c } => (String::new(), reading_c),
        };
        let c = &shot.conditions;
        Self {
            file,
            kind: shot.shown.kind(),
            state,
            value,
            distance_m: shot.view.distance_m,
            bearing_deg: shot.view.bearing_rad.to_degrees(),
            offset_x_px: shot.view.offset_px[0],
            offset_y_px: shot.view.offset_px[1],
            daylight: c.daylight,
            lamps_on: c.lamps_on,
            noise_sigma: c.noise_sigma,
            blur_px: c.blur_px,
            occluded_share: c.occlusion.map_or(0.0, |o| o.width_share),
        }
    }
}

fn snake(name: &str) -> String {
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.extend(ch.to_lowercase());
    }
    out
}

/// Why fixtures could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum FixtureError {
    /// A file or folder could not be written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A patch could not be saved as PNG.
    #[error("{}: {error}", path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// Why.
        error: image::ImageError,
    },
    /// `labels.csv` could not be written or read.
    #[error("{}: {error}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// Why.
        error: csv::Error,
    },
}

/// Renders `count` patches of each kind of object from `rng` into `dir`, with `labels.csv`.
pub fn write_fixtures(dir: &Path, count: usize, rng: &mut ChaCha8Rng) -> Result<Vec<FixtureLabel>, FixtureError> {
    std::fs::create_dir_all(dir).map_err(|error| FixtureError::Io { path: dir.to_path_buf(), error })?;
    let mut labels = Vec::with_capacity(3 * count);
    for kind in [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::Thermometer] {
        for i in 0..count {
            let shot = random_shot(kind, rng);
            let image: RgbImage = render(&shot.shown, &shot.view, &shot.conditions, rng);
            let file = format!("{}_{i:04}.png", snake(&format!("{kind:?}")));
            let path = dir.join(&file);
            image.save(&path).map_err(|error| FixtureError::Image { path: path.clone(), error })?;
            labels.push(FixtureLabel::of(file, &shot));
        }
    }
    let csv_path = dir.join("labels.csv");
    let fail = |error: csv::Error| FixtureError::Csv { path: csv_path.clone(), error };
    let mut writer = csv::Writer::from_path(&csv_path).map_err(fail)?;
    for label in &labels {
        writer.serialize(label).map_err(fail)?;
    }
    writer.flush().map_err(|e| fail(e.into()))?;
    Ok(labels)
}

/// Reads a fixture folder's `labels.csv`.
pub fn read_labels(dir: &Path) -> Result<Vec<FixtureLabel>, FixtureError> {
    let path = dir.join("labels.csv");
    let fail = |error: csv::Error| FixtureError::Csv { path: path.clone(), error };
    let mut reader = csv::Reader::from_path(&path).map_err(fail)?;
    reader.deserialize().map(|row| row.map_err(fail)).collect()
}
