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
use crate::household::{ObjectState, OutdoorState};
use crate::sim::DoorState;

/// One patrol's perceptions.
#[derive(Debug, Clone, PartialEq, Default)]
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
    /// What the robot itself set after this patrol's looks (object, state as the log writes
    /// it), so that learning does not take its changes for the occupant's.
    pub robot_changes: Vec<(String, String)>,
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

/// The text of an object's (true) state, as the log would write it.
pub fn object_state_text(state: ObjectState) -> String {
    match state {
        ObjectState::Door(state) => state_text(&Percept::Door { state, angle_deg: 0.0, confidence: 1.0 }),
        ObjectState::Switch { on } => state_text(&Percept::Switch { on, confidence: 1.0 }),
        ObjectState::Thermometer { reading_c } => format!("{reading_c:.2}"),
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
        let mut header: Vec<String> = FIXED_COLUMNS.map(String::from).to_vec();
        header.push(ROBOT_COLUMN.to_string());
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
            record.robot_changes.iter().map(|(o, s)| format!("{o}={s}")).collect::<Vec<_>>().join(";"),
        ];
        for (_, percept) in &record.objects {
            row.push(percept.as_ref().map_or(String::new(), state_text));
            row.push(number(percept.as_ref().map(Percept::confidence)));
        }
        self.writer.write_record(&row).map_err(|e| fail(&e))?;
        self.writer.flush().map_err(|e| fail(&e))
    }
}

/// The column after the fixed ones, before the objects': the robot's own changes. Logs written
/// before the robot could act lack it.
const ROBOT_COLUMN: &str = "robot_changes";

/// The fixed columns before the objects' (and the robot's).
const FIXED_COLUMNS: [&str; 9] = [
    "time_secs",
    "local_time",
    "outdoor_c",
    "humidity_pct",
    "wind_mps",
    "rain_mm",
    "occupant_seen",
    "occupant_x_m",
    "occupant_y_m",
];

/// Reads an observation log written by [`ObservationLog`] (or by anyone following the format,
/// from a real home): the objects' names in column order, and the rows. A door's reading comes
/// back with the nominal angle of its state (the log keeps the state, not the estimated angle).
pub fn read_observations(path: &Path) -> Result<(Vec<String>, Vec<ObservationRecord>), ObservationLogError> {
    let fail = |message: String| ObservationLogError { path: path.to_path_buf(), message };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    let header: Vec<String> =
        reader.headers().map_err(|e| fail(format!("header: {e}")))?.iter().map(String::from).collect();
    for (i, expected) in FIXED_COLUMNS.iter().enumerate() {
        if header.get(i).map(String::as_str) != Some(*expected) {
            return Err(fail(format!("column {} must be \"{expected}\", found {:?}", i + 1, header.get(i))));
        }
    }
    let has_robot = header.get(FIXED_COLUMNS.len()).is_some_and(|h| h == ROBOT_COLUMN);
    let first_object = FIXED_COLUMNS.len() + usize::from(has_robot);
    let object_columns = &header[first_object..];
    if !object_columns.len().is_multiple_of(2) {
        return Err(fail("the object columns must come in pairs: <name>, <name>_confidence".into()));
    }
    let names: Vec<String> = object_columns.chunks(2).map(|pair| pair[0].clone()).collect();
    for pair in object_columns.chunks(2) {
        if pair[1] != format!("{}_confidence", pair[0]) {
            return Err(fail(format!("column \"{}\" must be followed by \"{}_confidence\"", pair[0], pair[0])));
        }
    }
    let mut records = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let line = i + 2;
        let row = row.map_err(|e| fail(format!("row {line}: {e}")))?;
        let cell = |c: usize| row.get(c).unwrap_or("");
        let bad =
            |c: usize, what: &str| fail(format!("row {line}, column {}: \"{}\" is not {what}", header[c], cell(c)));
        let number = |c: usize| -> Result<Option<f32>, ObservationLogError> {
            if cell(c).is_empty() { Ok(None) } else { cell(c).parse().map(Some).map_err(|_| bad(c, "a number")) }
        };
        let time_secs: f64 = cell(0).parse().map_err(|_| bad(0, "a number"))?;
        let local_time = if cell(1).is_empty() {
            None
        } else {
            Some(NaiveDateTime::parse_from_str(cell(1), "%Y-%m-%dT%H:%M:%S").map_err(|_| bad(1, "a local time"))?)
        };
        let outdoor = match (number(2)?, number(3)?, number(4)?) {
            (Some(temperature_c), Some(humidity_pct), Some(wind_mps)) => {
                Some(OutdoorState { temperature_c, humidity_pct, wind_mps, rain_mm: number(5)? })
            }
            _ => None,
        };
        let occupant = match (cell(6), number(7)?, number(8)?) {
            ("1", Some(x), Some(y)) => Some(Vector::new(x, y)),
            ("1", _, _) => return Err(bad(7, "a position for a seen occupant")),
            ("0" | "", _, _) => None,
            _ => return Err(bad(6, "0 or 1")),
        };
        let mut objects = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let (c, cc) = (first_object + 2 * k, first_object + 2 * k + 1);
            let confidence = number(cc)?.unwrap_or(0.0);
            let percept = match cell(c) {
                "" => None,
                "closed" => Some(Percept::Door { state: DoorState::Closed, angle_deg: 0.0, confidence }),
                "half_open" => Some(Percept::Door { state: DoorState::HalfOpen, angle_deg: 45.0, confidence }),
                "open" => Some(Percept::Door { state: DoorState::Open, angle_deg: 90.0, confidence }),
                "on" => Some(Percept::Switch { on: true, confidence }),
                "off" => Some(Percept::Switch { on: false, confidence }),
                text => match text.parse::<f32>() {
                    Ok(reading_c) if reading_c.is_finite() => Some(Percept::Thermometer { reading_c, confidence }),
                    _ => return Err(bad(c, "a door, switch or thermometer reading")),
                },
            };
            objects.push((name.clone(), percept));
        }
        let mut robot_changes = Vec::new();
        if has_robot {
            for change in cell(FIXED_COLUMNS.len()).split(';').filter(|c| !c.is_empty()) {
                match change.split_once('=') {
                    Some((object, state)) if names.iter().any(|n| n == object) => {
                        robot_changes.push((object.to_string(), state.to_string()));
                    }
                    _ => return Err(bad(FIXED_COLUMNS.len(), "a list of object=state")),
                }
            }
        }
        records.push(ObservationRecord { time_secs, local_time, outdoor, objects, occupant, robot_changes });
    }
    Ok((names, records))
}
