//! The observation log: what the robot perceived on each patrol — the weather feed, each object's
//! perceived state and confidence, and whether and where it saw the occupant. This, not the
//! world's true state, is what habit learning consumes.
//!
//! CSV, one row per patrol, columns (docs/FORMATS.md):
//! `time_secs, local_time, outdoor_c, humidity_pct, wind_mps, rain_mm, occupant_seen,
//! occupant_x_m, occupant_y_m`, then for each object `<name>` (door `closed` / `half_open` /
//! `open`, switch `on` / `off`, thermometer °C; empty if it was not seen) and
//! `<name>_confidence`. Each row is flushed as it is written, so an interrupted run keeps every
//! finished patrol.

use std::fs::File;
use std::path::{Path, PathBuf};

use chrono::NaiveDateTime;
use rapier2d::math::Vector;

use super::Percept;
use crate::household::OutdoorState;
use crate::sim::DoorState;

/// One patrol's perceptions.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationRecord {
    /// When the patrol started \[s of sim time\].
    pub time_secs: f64,
    /// The same as local time.
    pub local_time: Option<NaiveDateTime>,
    /// The weather feed at the patrol's start (none without a household).
    pub outdoor: Option<OutdoorState>,
    /// Each object by name and what was made of it (none: not seen on this patrol).
    pub objects: Vec<(String, Option<Percept>)>,
    /// Where the occupant was seen last on this patrol (none: not seen).
    pub occupant: Option<Vector>,
}

/// The text of a percept's state for the log.
pub fn state_text(percept: &Percept) -> String {
    match *percept {
        Percept::Door { state, .. } => match state {
            DoorState::Closed => "closed",
            DoorState::HalfOpen => "half_open",
            DoorState::Open => "open",
        }
        .to_string(),
        Percept::Switch { on, .. } => (if on { "on" } else { "off" }).to_string(),
        Percept::Thermometer { reading_c, .. } => format!("{reading_c:.2}"),
    }
}

/// Why the log could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct ObservationLogError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// An observation log being written.
pub struct ObservationLog {
    path: PathBuf,
    writer: csv::Writer<File>,
}

impl ObservationLog {
    /// Creates the file at `path` with the header for `objects`.
    pub fn create(path: &Path, objects: &[String]) -> Result<Self, ObservationLogError> {
        let fail = |e: &dyn std::fmt::Display| ObservationLogError { path: path.to_path_buf(), message: e.to_string() };
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| fail(&e))?;
        }
        let mut writer = csv::Writer::from_path(path).map_err(|e| fail(&e))?;
        let mut header: Vec<String> = [
            "time_secs",
            "local_time",
            "outdoor_c",
            "humidity_pct",
            "wind_mps",
            "rain_mm",
            "occupant_seen",
            "occupant_x_m",
            "occupant_y_m",
        ]
        .map(String::from)
        .to_vec();
        for name in objects {
            header.push(name.clone());
            header.push(format!("{name}_confidence"));
        }
        writer.write_record(&header).map_err(|e| fail(&e))?;
        writer.flush().map_err(|e| fail(&e))?;
        Ok(Self { path: path.to_path_buf(), writer })
    }

    /// Appends a patrol's row and flushes it.
    pub fn append(&mut self, record: &ObservationRecord) -> Result<(), ObservationLogError> {
        let fail = |e: &dyn std::fmt::Display| ObservationLogError { path: self.path.clone(), message: e.to_string() };
        let number = |v: Option<f32>| v.map_or(String::new(), |v| format!("{v:.3}"));
        let outdoor = record.outdoor.as_ref();
        let mut row = vec![
            format!("{:.1}", record.time_secs),
            record.local_time.map_or(String::new(), |t| t.format("%Y-%m-%dT%H:%M:%S").to_string()),
            number(outdoor.map(|o| o.temperature_c)),
            number(outdoor.map(|o| o.humidity_pct)),
            number(outdoor.map(|o| o.wind_mps)),
            number(outdoor.and_then(|o| o.rain_mm)),
            u8::from(record.occupant.is_some()).to_string(),
            number(record.occupant.map(|p| p.x)),
            number(record.occupant.map(|p| p.y)),
        ];
        for (_, percept) in &record.objects {
            row.push(percept.as_ref().map_or(String::new(), state_text));
            row.push(number(percept.as_ref().map(Percept::confidence)));
        }
        self.writer.write_record(&row).map_err(|e| fail(&e))?;
        self.writer.flush().map_err(|e| fail(&e))
    }
}
