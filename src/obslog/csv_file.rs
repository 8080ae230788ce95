//! The observation log as CSV, one row per patrol (docs/FORMATS.md):
//! `time_secs, local_time, outdoor_c, humidity_pct, wind_mps, rain_mm, occupant_seen,
//! occupant_x_m, occupant_y_m, robot_changes`, then for each object `<name>` (door `closed` /
//! `half_open` / `open`, switch `on` / `off`, thermometer °C; empty if it was not seen) and
//! `<name>_confidence`. Each row is flushed as it is written, so an interrupted run keeps every
//! finished patrol. A real home's log may lack any fixed column but `time_secs` and add
//! `cue:<name>` columns of its own.

use std::fs::File;
use std::path::{Path, PathBuf};

use chrono::NaiveDateTime;

use super::{ObservationLogError, ObservationRecord, Percept, Weather};
use crate::vocab::{DERIVED_CUES, DoorState, NumberProblem, Point, read_number, switch_from_text};

/// The column after the fixed ones, before the objects': the robot's own changes. Logs written
/// before the robot could act lack it.
const ROBOT_COLUMN: &str = "robot_changes";

/// The header prefix of a further numeric cue column: `cue:co2_ppm`.
pub const CUE_PREFIX: &str = "cue:";

/// The fixed columns, in the order the simulator writes them. Only `time_secs` is required, first.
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
        // A value not given, or not known (a presence sensor's occupant has no place), is empty.
        let number = |v: Option<f32>| v.filter(|v| v.is_finite()).map_or(String::new(), |v| format!("{v:.3}"));
        let weather = &record.weather;
        let mut row = vec![
            format!("{:.1}", record.time_secs),
            record.local_time.map_or(String::new(), |t| t.format(LOCAL_TIME_FORMAT).to_string()),
            number(weather.outdoor_c),
            number(weather.humidity_pct),
            number(weather.wind_mps),
            number(weather.rain_mm),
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
/// from a real home): the objects' names in column order, and the rows. `time_secs` comes first;
/// every other fixed column may be missing (a home without an anemometer has no `wind_mps`), and
/// `cue:<name>` columns may stand anywhere after it. A door's reading comes back with the
/// nominal angle of its state (the log keeps the state, not the estimated angle).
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
    let layout = Layout::of(path, &header)?;
    let mut records = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let line = i + 2;
        let row = row.map_err(|error| ObservationLogError::Row { path: file(), line, error })?;
        let columns = Columns { path, header: &header, row: &row, line };
        let record = columns.record(&layout)?;
        if let Some(previous) = records.last().map(|r: &ObservationRecord| r.time_secs)
            && record.time_secs <= previous
        {
            return Err(ObservationLogError::Order { path: file(), line, time_secs: record.time_secs, previous });
        }
        records.push(record);
    }
    Ok((layout.objects.iter().map(|(name, _)| name.clone()).collect(), records))
}

/// Where each column of a log is.
struct Layout {
    /// Each fixed column's index, in [`FIXED_COLUMNS`]'s order (none: not in the log).
    fixed: [Option<usize>; 9],
    /// The robot's changes.
    robot: Option<usize>,
    /// Each object's name and the index of its reading (its confidence follows).
    objects: Vec<(String, usize)>,
    /// Each extra cue's name (without the prefix) and index.
    cues: Vec<(String, usize)>,
}

impl Layout {
    fn of(path: &Path, header: &[String]) -> Result<Self, ObservationLogError> {
        let file = || path.to_path_buf();
        if header.first().map(String::as_str) != Some(FIXED_COLUMNS[0]) {
            return Err(ObservationLogError::Column {
                path: file(),
                index: 0,
                expected: FIXED_COLUMNS[0],
                found: header.first().cloned(),
            });
        }
        let mut layout = Self { fixed: [None; 9], robot: None, objects: Vec::new(), cues: Vec::new() };
        let mut c = 0;
        while c < header.len() {
            let name = header[c].as_str();
            if header[..c].iter().any(|h| h == name) {
                return Err(ObservationLogError::Duplicate { path: file(), column: name.to_string() });
            }
            if let Some(k) = FIXED_COLUMNS.iter().position(|f| *f == name) {
                layout.fixed[k] = Some(c);
            } else if name == ROBOT_COLUMN {
                layout.robot = Some(c);
            } else if let Some(cue) = name.strip_prefix(CUE_PREFIX) {
                if cue.is_empty() {
                    return Err(ObservationLogError::CueName { path: file(), index: c });
                }
                layout.cues.push((cue.to_string(), c));
            } else {
                if header.get(c + 1) != Some(&format!("{name}_confidence")) {
                    return Err(ObservationLogError::NoConfidence { path: file(), object: name.to_string() });
                }
                layout.objects.push((name.to_string(), c));
                c += 1;
            }
            c += 1;
        }
        // A cue or an object named like a column of the format or a derived cue would be two
        // dimensions of one name.
        let taken = |name: &str| FIXED_COLUMNS.contains(&name) || name == ROBOT_COLUMN || DERIVED_CUES.contains(&name);
        let names: Vec<&str> = layout.cues.iter().chain(&layout.objects).map(|(n, _)| n.as_str()).collect();
        for (k, name) in names.iter().enumerate() {
            if taken(name) || names[..k].contains(name) {
                return Err(ObservationLogError::Duplicate { path: file(), column: (*name).to_string() });
            }
        }
        Ok(layout)
    }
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

    fn out_of_range(&self, c: usize, range: String) -> ObservationLogError {
        ObservationLogError::OutOfRange {
            path: self.path.to_path_buf(),
            line: self.line,
            column: self.header[c].clone(),
            value: self.cell(c).to_string(),
            range,
        }
    }

    /// The number in column `c` within ±`largest`: a number too large for it is out of range,
    /// text that is no number is not `expected`.
    fn finite(&self, c: usize, largest: f64, expected: &'static str) -> Result<f64, ObservationLogError> {
        read_number(self.cell(c), largest).map_err(|problem| match problem {
            NumberProblem::NotANumber => self.bad(c, expected),
            NumberProblem::OutOfRange { largest } => {
                self.out_of_range(c, format!("a number here lies within ±{largest:.1e}"))
            }
        })
    }

    /// A finite number (32 bits), or none for an empty (or absent) cell.
    fn number(&self, c: Option<usize>) -> Result<Option<f32>, ObservationLogError> {
        let Some(c) = c else { return Ok(None) };
        if self.cell(c).is_empty() {
            return Ok(None);
        }
        Ok(Some(self.finite(c, f64::from(f32::MAX), "a number")? as f32))
    }

    fn record(&self, layout: &Layout) -> Result<ObservationRecord, ObservationLogError> {
        let at = |k: usize| layout.fixed[k];
        let time_secs = self.finite(0, f64::MAX, "a number")?;
        let local_time = match at(1).map(|c| (c, self.cell(c))) {
            None | Some((_, "")) => None,
            Some((c, text)) => {
                Some(NaiveDateTime::parse_from_str(text, LOCAL_TIME_FORMAT).map_err(|_| self.bad(c, "a local time"))?)
            }
        };
        let weather = Weather {
            outdoor_c: self.number(at(2))?,
            humidity_pct: self.number(at(3))?,
            wind_mps: self.number(at(4))?,
            rain_mm: self.number(at(5))?,
        };
        let place = (self.number(at(7))?, self.number(at(8))?);
        let seen = match at(6).map(|c| self.cell(c)) {
            Some("1") => true,
            Some("0" | "") => false,
            Some(_) => return Err(self.bad(at(6).unwrap_or(0), "0 or 1")),
            // No `occupant_seen` column: seen where a place is given.
            None => place.0.is_some() && place.1.is_some(),
        };
        let occupant = match place {
            _ if !seen => None,
            (Some(x), Some(y)) => Some(Point::new(x, y)),
            // Seen, but where is not logged (a presence sensor): the place is unknown, NaN.
            _ => Some(Point::new(f32::NAN, f32::NAN)),
        };
        let mut objects = Vec::with_capacity(layout.objects.len());
        for (name, c) in &layout.objects {
            let confidence = self.number(Some(c + 1))?.unwrap_or(0.0);
            if !(0.0..=1.0).contains(&confidence) {
                return Err(self.out_of_range(c + 1, "a confidence lies in 0–1".into()));
            }
            objects.push((name.clone(), self.percept(*c, confidence)?));
        }
        let mut cues = Vec::with_capacity(layout.cues.len());
        for (name, c) in &layout.cues {
            cues.push((name.clone(), self.number(Some(*c))?.map(f64::from)));
        }
        let mut robot_changes = Vec::new();
        if let Some(c) = layout.robot {
            for change in self.cell(c).split(';').filter(|c| !c.is_empty()) {
                match change.split_once('=') {
                    Some((object, state)) if layout.objects.iter().any(|(n, _)| n == object) => {
                        robot_changes.push((object.to_string(), state.to_string()));
                    }
                    _ => return Err(self.bad(c, "a list of object=state")),
                }
            }
        }
        Ok(ObservationRecord { time_secs, local_time, weather, cues, objects, occupant, robot_changes })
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
        let reading_c = self.finite(c, f64::from(f32::MAX), "a door, switch or thermometer reading")? as f32;
        Ok(Some(Percept::Thermometer { reading_c, confidence }))
    }
}
