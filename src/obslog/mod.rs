//! The observation log: what the robot perceived on each patrol — the weather feed, each object's
//! perceived state and confidence, whether and where it saw the occupant, and what it set itself.
//! This, not the world's true state, is what habit learning consumes; a real home's log in the
//! same format (docs/FORMATS.md) is learned from the same way.
//!
//! In: records, from the simulator's patrols or from a CSV file. Out: records, and the CSV file
//! (`csv_file.rs`); a home's own history imported as such a log ([`import`]). Depends on
//! [`crate::vocab`] only, so it builds without the simulator.

mod csv_file;
pub mod import;

use std::path::PathBuf;

use chrono::NaiveDateTime;
use serde::Serialize;

pub use csv_file::{CUE_PREFIX, ObservationLog, read_observations};

use crate::vocab::{DoorState, ObjectKind, ObjectState, OutdoorState, Point};

/// The weather a row gives, each cue on its own: a home's station may lack an anemometer or a
/// rain gauge, and a feed may miss a reading now and then.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Weather {
    /// Outdoor air temperature \[°C\].
    pub outdoor_c: Option<f32>,
    /// Outdoor relative humidity \[%\].
    pub humidity_pct: Option<f32>,
    /// Wind speed \[m/s\].
    pub wind_mps: Option<f32>,
    /// Precipitation of the weather record's interval \[mm\].
    pub rain_mm: Option<f32>,
}

impl Weather {
    /// The columns, in the log's order.
    pub const COLUMNS: [&'static str; 4] = ["outdoor_c", "humidity_pct", "wind_mps", "rain_mm"];

    /// The value of column `i` of [`Self::COLUMNS`], if the row gives it.
    pub fn value(&self, i: usize) -> Option<f32> {
        [self.outdoor_c, self.humidity_pct, self.wind_mps, self.rain_mm].get(i).copied().flatten()
    }

    /// The whole outdoor state, when temperature, humidity and wind are all given (a truth log's
    /// rows always are).
    pub fn outdoor(&self) -> Option<OutdoorState> {
        Some(OutdoorState {
            temperature_c: self.outdoor_c?,
            humidity_pct: self.humidity_pct?,
            wind_mps: self.wind_mps?,
            rain_mm: self.rain_mm,
        })
    }
}

impl From<OutdoorState> for Weather {
    fn from(o: OutdoorState) -> Self {
        Self {
            outdoor_c: Some(o.temperature_c),
            humidity_pct: Some(o.humidity_pct),
            wind_mps: Some(o.wind_mps),
            rain_mm: o.rain_mm,
        }
    }
}

/// What the robot made of a look at an object.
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
    /// A true state written as a reading of full confidence (a door at its state's nominal
    /// angle): how the truth log writes the world.
    pub fn certain(state: ObjectState) -> Self {
        match state {
            ObjectState::Door(state) => Self::Door { state, angle_deg: state.nominal_angle_deg(), confidence: 1.0 },
            ObjectState::Switch { on } => Self::Switch { on, confidence: 1.0 },
            ObjectState::Thermometer { reading_c } => {
                Self::Thermometer { reading_c: reading_c as f32, confidence: 1.0 }
            }
        }
    }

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
        self.state().kind()
    }

    /// The state it reads.
    pub fn state(&self) -> ObjectState {
        match *self {
            Self::Door { state, .. } => ObjectState::Door(state),
            Self::Switch { on, .. } => ObjectState::Switch { on },
            Self::Thermometer { reading_c, .. } => ObjectState::Thermometer { reading_c: f64::from(reading_c) },
        }
    }

    /// The state as the log writes it (a thermometer's reading with two decimals).
    pub fn text(&self) -> String {
        self.state().text()
    }
}

/// One patrol's perceptions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObservationRecord {
    /// When the patrol started \[s of sim time\].
    pub time_secs: f64,
    /// The same as local time.
    pub local_time: Option<NaiveDateTime>,
    /// The weather feed at the patrol's start (nothing without a household).
    pub weather: Weather,
    /// A real home's further cues, `cue:<name>` columns (an irradiance, a CO₂ level), by name
    /// in column order (none: empty in this row). The simulator writes none.
    pub cues: Vec<(String, Option<f64>)>,
    /// Each object by name and what was made of it (none: not seen on this patrol).
    pub objects: Vec<(String, Option<Percept>)>,
    /// Where the occupant was seen last on this patrol, in the map frame (none: not seen; NaN
    /// coordinates: seen, place unknown, as a presence sensor logs it).
    pub occupant: Option<Point>,
    /// What the robot itself set after this patrol's looks (object, state as the log writes
    /// it), so that learning does not take its changes for the occupant's.
    pub robot_changes: Vec<(String, String)>,
}

/// Why an observation log could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ObservationLogError {
    /// The file could not be opened or read.
    #[error("{}: cannot read: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: csv::Error,
    },
    /// The header row is not CSV.
    #[error("{}: header: {error}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// Why.
        error: csv::Error,
    },
    /// A fixed column is not where the format puts it.
    #[error("{}: column {} must be \"{expected}\", found {found:?}", path.display(), index + 1)]
    Column {
        /// The file.
        path: PathBuf,
        /// The column, from 0.
        index: usize,
        /// The column the format puts there.
        expected: &'static str,
        /// What the header has there.
        found: Option<String>,
    },
    /// A column named twice, or a cue or object named like a column of the format or a
    /// derived cue.
    #[error(
        "{}: column \"{column}\" appears twice in the header, or is a name the format or the learner's derived cues use",
        path.display()
    )]
    Duplicate {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
    },
    /// A row that does not come after the one before it.
    #[error("{}: row {line}: time_secs {time_secs} does not come after the row before's {previous}", path.display())]
    Order {
        /// The file.
        path: PathBuf,
        /// The line of the file, 1 = the header.
        line: usize,
        /// Its time.
        time_secs: f64,
        /// The row before's.
        previous: f64,
    },
    /// A `cue:` column without a name.
    #[error("{}: column {} is \"cue:\" without a name (write cue:<name>)", path.display(), index + 1)]
    CueName {
        /// The file.
        path: PathBuf,
        /// The column, from 0.
        index: usize,
    },
    /// An object column without its confidence column after it (or a column the format does
    /// not know).
    #[error(
        "{}: column \"{object}\" is not a column of the format, so it must be an object followed by \"{object}_confidence\" (a cue of your own: name it \"cue:{object}\")",
        path.display()
    )]
    NoConfidence {
        /// The file.
        path: PathBuf,
        /// The object's column.
        object: String,
    },
    /// A row that is not CSV.
    #[error("{}: row {line}: {error}", path.display())]
    Row {
        /// The file.
        path: PathBuf,
        /// The line of the file, 1 = the header.
        line: usize,
        /// Why.
        error: csv::Error,
    },
    /// A value that is not what its column holds.
    #[error("{}: row {line}, column {column}: \"{value}\" is not {expected}", path.display())]
    Value {
        /// The file.
        path: PathBuf,
        /// The line of the file, 1 = the header.
        line: usize,
        /// The column's name.
        column: String,
        /// The value as written.
        value: String,
        /// What the column holds.
        expected: &'static str,
    },
    /// A number outside what its column can hold.
    #[error("{}: row {line}, column {column}: {value} is out of range: {range}", path.display())]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// The line of the file, 1 = the header.
        line: usize,
        /// The column's name.
        column: String,
        /// The value as written.
        value: String,
        /// What the column can hold.
        range: String,
    },
    /// The file could not be created or written.
    #[error("{}: cannot write: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: csv::Error,
    },
}

impl ObservationLogError {
    /// Whether the file given is at fault (rather than the disk it is written to).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Write { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_certain_percept_reads_the_state_it_was_made_of() {
        for state in [
            ObjectState::Door(DoorState::HalfOpen),
            ObjectState::Switch { on: true },
            ObjectState::Thermometer { reading_c: 23.5 },
        ] {
            let percept = Percept::certain(state);
            assert_eq!(percept.state(), state);
            assert_eq!(percept.text(), state.text());
            assert_eq!(percept.confidence(), 1.0);
        }
        assert!(matches!(
            Percept::certain(ObjectState::Door(DoorState::HalfOpen)),
            Percept::Door { angle_deg: 45.0, .. }
        ));
    }
}
