//! The observation log as CSV, one row per patrol (docs/FORMATS.md):
//! `time_secs, local_time, outdoor_c, humidity_pct, wind_mps, rain_mm, occupant_seen,
//! occupant_x_m, occupant_y_m, robot_changes`, then for each object `<name>` (door `closed` /
//! `half_open` / `open`, switch `on` / `off`, thermometer °C; empty if it was not seen) and
//! `<name>_confidence`. Each row is flushed as it is written, so an interrupted run keeps every
//! finished patrol.

use std::fs::File;
use std::path::{Path, PathBuf};

use chrono::NaiveDateTime;

use super::{ObservationLogError, ObservationRecord, Percept};
use crate::vocab::{DoorState, OutdoorState, Point, switch_from_text};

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

/// How the log writes local time.
const LOCAL_TIME_FORMAT: &str = "%Y-%m-%dT%H:%M:%S";

/// An observation log being written.
pub struct ObservationLog {
    path: PathBuf,
    writer: csv::Writer<File>,
}

impl ObservationLog {
    /// Creates the file at `path` with the header for `objects`.
    pub fn create(path: &Path, objects: &[String]) -> Result<Self, ObservationLogError> {
        let fail = |error: csv::Error| ObservationLogError::Write { path: path.to_path_buf(), error };
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| fail(e.into()))?;
        }
        let mut writer = csv::Writer::from_path(path).map_err(fail)?;
        let mut header: Vec<String> = FIXED_COLUMNS.map(String::from).to_vec();
        header.push(ROBOT_COLUMN.to_string());
        for name in objects {
            header.push(name.clone());
            header.push(format!("{name}_confidence"));
        }
        writer.write_record(&header).map_err(fail)?;
        writer.flush().map_err(|e| fail(e.into()))?;
        Ok(Self { path: path.to_path_buf(), writer })
    }

    /// Appends a patrol's row and flushes it.
    pub fn append(&mut self, record: &ObservationRecord) -> Result<(), ObservationLogError> {
        let fail = |error: csv::Error| ObservationLogError::Write { path: self.path.clone(), error };
        let number = |v: Option<f32>| v.map_or(String::new(), |v| format!("{v:.3}"));
        let outdoor = record.outdoor.as_ref();
        let mut row = vec![
            format!("{:.1}", record.time_secs),
            record.local_time.map_or(String::new(), |t| t.format(LOCAL_TIME_FORMAT).to_string()),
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
            row.push(percept.as_ref().map_or(String::new(), Percept::text));
            row.push(number(percept.as_ref().map(Percept::confidence)));
        }
        self.writer.write_record(&row).map_err(fail)?;
        self.writer.flush().map_err(|e| fail(e.into()))
    }
}

/// Reads an observation log written by [`ObservationLog`] (or by anyone following the format,
/// from a real home): the objects' names in column order, and the rows. A door's reading comes
/// back with the nominal angle of its state (the log keeps the state, not the estimated angle).
pub fn read_observations(path: &Path) -> Result<(Vec<String>, Vec<ObservationRecord>), ObservationLogError> {
    let file = || path.to_path_buf();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|error| ObservationLogError::Read { path: file(), error })?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|error| ObservationLogError::Header { path: file(), error })?
        .iter()
        .map(String::from)
        .collect();
    for (index, expected) in FIXED_COLUMNS.iter().enumerate() {
        if header.get(index).map(String::as_str) != Some(*expected) {
            return Err(ObservationLogError::Column {
                path: file(),
                index,
                expected,
                found: header.get(index).cloned(),
            });
        }
    }
    let has_robot = header.get(FIXED_COLUMNS.len()).is_some_and(|h| h == ROBOT_COLUMN);
    let first_object = FIXED_COLUMNS.len() + usize::from(has_robot);
    let object_columns = &header[first_object..];
    if !object_columns.len().is_multiple_of(2) {
        return Err(ObservationLogError::Unpaired { path: file() });
    }
    let names: Vec<String> = object_columns.chunks(2).map(|pair| pair[0].clone()).collect();
    for pair in object_columns.chunks(2) {
        if pair[1] != format!("{}_confidence", pair[0]) {
            return Err(ObservationLogError::NoConfidence { path: file(), object: pair[0].clone() });
        }
    }
    let mut records = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let line = i + 2;
        let row = row.map_err(|error| ObservationLogError::Row { path: file(), line, error })?;
        let columns = Columns { path, header: &header, row: &row, line };
        records.push(columns.record(&names, first_object, has_robot)?);
    }
    Ok((names, records))
}

/// One row being read, with what it takes to name a bad value.
struct Columns<'a> {
    path: &'a Path,
    header: &'a [String],
    row: &'a csv::StringRecord,
    line: usize,
}

impl Columns<'_> {
    fn cell(&self, c: usize) -> &str {
        self.row.get(c).unwrap_or("")
    }

    fn bad(&self, c: usize, expected: &'static str) -> ObservationLogError {
        ObservationLogError::Value {
            path: self.path.to_path_buf(),
            line: self.line,
            column: self.header[c].clone(),
            value: self.cell(c).to_string(),
            expected,
        }
    }

    fn number(&self, c: usize) -> Result<Option<f32>, ObservationLogError> {
        let cell = self.cell(c);
        if cell.is_empty() { Ok(None) } else { cell.parse().map(Some).map_err(|_| self.bad(c, "a number")) }
    }

    fn record(
        &self,
        names: &[String],
        first_object: usize,
        has_robot: bool,
    ) -> Result<ObservationRecord, ObservationLogError> {
        let time_secs: f64 = self.cell(0).parse().map_err(|_| self.bad(0, "a number"))?;
        let local_time = if self.cell(1).is_empty() {
            None
        } else {
            let parsed = NaiveDateTime::parse_from_str(self.cell(1), LOCAL_TIME_FORMAT);
            Some(parsed.map_err(|_| self.bad(1, "a local time"))?)
        };
        let outdoor = match (self.number(2)?, self.number(3)?, self.number(4)?) {
            (Some(temperature_c), Some(humidity_pct), Some(wind_mps)) => {
                Some(OutdoorState { temperature_c, humidity_pct, wind_mps, rain_mm: self.number(5)? })
            }
            _ => None,
        };
        let occupant = match (self.cell(6), self.number(7)?, self.number(8)?) {
            ("1", Some(x), Some(y)) => Some(Point::new(x, y)),
            ("1", _, _) => return Err(self.bad(7, "a position for a seen occupant")),
            ("0" | "", _, _) => None,
            _ => return Err(self.bad(6, "0 or 1")),
        };
        let mut objects = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let (c, cc) = (first_object + 2 * k, first_object + 2 * k + 1);
            let confidence = self.number(cc)?.unwrap_or(0.0);
            objects.push((name.clone(), self.percept(c, confidence)?));
        }
        let mut robot_changes = Vec::new();
        if has_robot {
            let c = FIXED_COLUMNS.len();
            for change in self.cell(c).split(';').filter(|c| !c.is_empty()) {
                match change.split_once('=') {
                    Some((object, state)) if names.iter().any(|n| n == object) => {
                        robot_changes.push((object.to_string(), state.to_string()));
                    }
                    _ => return Err(self.bad(c, "a list of object=state")),
                }
            }
        }
        Ok(ObservationRecord { time_secs, local_time, outdoor, objects, occupant, robot_changes })
    }

    /// The reading in column `c` (none: not seen).
    fn percept(&self, c: usize, confidence: f32) -> Result<Option<Percept>, ObservationLogError> {
        let text = self.cell(c);
        if text.is_empty() {
            return Ok(None);
        }
        if let Some(state) = DoorState::from_text(text) {
            return Ok(Some(Percept::Door { state, angle_deg: state.nominal_angle_deg(), confidence }));
        }
        if let Some(on) = switch_from_text(text) {
            return Ok(Some(Percept::Switch { on, confidence }));
        }
        match text.parse::<f32>() {
            Ok(reading_c) if reading_c.is_finite() => Ok(Some(Percept::Thermometer { reading_c, confidence })),
            _ => Err(self.bad(c, "a door, switch or thermometer reading")),
        }
    }
}
