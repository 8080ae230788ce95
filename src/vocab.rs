//! The words every stage shares: the kinds of household objects and their states (with the one
//! encoding of a door's and a switch's setting as a level and as text), the outdoor state, and a
//! plain point in the plane.
//!
//! This module depends on nothing else in the crate, so the observation log and the learner can
//! use it without the simulator.
//!
//! ```
//! use habitbot::vocab::{DoorState, ObjectState};
//! assert_eq!(DoorState::HalfOpen.level(), 1);
//! assert_eq!(DoorState::from_text("open"), Some(DoorState::Open));
//! assert_eq!(ObjectState::Thermometer { reading_c: 24.456 }.text(), "24.46");
//! ```

use serde::{Deserialize, Serialize};

/// How far a door is open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DoorState {
    /// Spanning the doorway.
    #[default]
    Closed,
    /// Halfway between closed and open.
    HalfOpen,
    /// Fully open.
    Open,
}

impl DoorState {
    /// Every state, by level: closed 0, half open 1, open 2.
    pub const ALL: [Self; 3] = [Self::Closed, Self::HalfOpen, Self::Open];

    /// 0 closed, 0.5 half open, 1 open.
    pub fn openness(self) -> f32 {
        self.level() as f32 / 2.0
    }

    /// The opening angle of a door in this state \[deg\]: 0, 45, 90.
    pub fn nominal_angle_deg(self) -> f32 {
        90.0 * self.openness()
    }

    /// The state's level: closed 0, half open 1, open 2.
    pub fn level(self) -> usize {
        match self {
            Self::Closed => 0,
            Self::HalfOpen => 1,
            Self::Open => 2,
        }
    }

    /// The state of a level (levels above 2 are open).
    pub fn from_level(level: usize) -> Self {
        Self::ALL[level.min(2)]
    }

    /// The state as the observation log and habit files write it.
    pub fn text(self) -> &'static str {
        match self {
            Self::Closed => "closed",
            Self::HalfOpen => "half_open",
            Self::Open => "open",
        }
    }

    /// The state a text names, if any.
    pub fn from_text(text: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.text() == text)
    }
}

/// The names of the cues the learner derives from each row of a log (the time of day, the
/// weekend, presence): a log's own cue or object may not take one.
pub const DERIVED_CUES: [&str; 4] = ["time_of_day_sin", "time_of_day_cos", "weekend", "occupant_seen"];

/// The local hour of the day of `time`, 0 … 24 (fractional).
pub fn hour_of_day(time: chrono::NaiveDateTime) -> f64 {
    f64::from(chrono::Timelike::num_seconds_from_midnight(&time)) / 3600.0
}

/// A switch's setting as text: `on` or `off`.
pub fn switch_text(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}

/// The setting a switch's text names, if any.
pub fn switch_from_text(text: &str) -> Option<bool> {
    match text {
        "on" => Some(true),
        "off" => Some(false),
        _ => None,
    }
}

/// The kinds of household objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    /// A door: closed, half open or open.
    Door,
    /// An air-conditioner switch: on or off.
    AcSwitch,
    /// A thermometer showing the indoor temperature.
    Thermometer,
}

impl ObjectKind {
    /// The kind as files write it (`door`, `ac_switch`, `thermometer`: its serde name).
    pub fn word(self) -> &'static str {
        match self {
            Self::Door => "door",
            Self::AcSwitch => "ac_switch",
            Self::Thermometer => "thermometer",
        }
    }
}

/// An object's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectState {
    /// How far the door is open.
    Door(DoorState),
    /// Whether the switch is on.
    Switch {
        /// On.
        on: bool,
    },
    /// What the thermometer shows \[°C\].
    Thermometer {
        /// The reading \[°C\].
        reading_c: f64,
    },
}

impl ObjectState {
    /// The state an object of `kind` starts in: doors closed, switches off, thermometers at 0.
    pub fn initial(kind: ObjectKind) -> Self {
        match kind {
            ObjectKind::Door => Self::Door(DoorState::Closed),
            ObjectKind::AcSwitch => Self::Switch { on: false },
            ObjectKind::Thermometer => Self::Thermometer { reading_c: 0.0 },
        }
    }

    /// The kind of object with this state.
    pub fn kind(&self) -> ObjectKind {
        match self {
            Self::Door(_) => ObjectKind::Door,
            Self::Switch { .. } => ObjectKind::AcSwitch,
            Self::Thermometer { .. } => ObjectKind::Thermometer,
        }
    }

    /// The state as the observation log writes it: `closed` / `half_open` / `open`, `on` /
    /// `off`, or the reading in °C with two decimals.
    pub fn text(&self) -> String {
        match *self {
            Self::Door(state) => state.text().to_string(),
            Self::Switch { on } => switch_text(on).to_string(),
            Self::Thermometer { reading_c } => format!("{reading_c:.2}"),
        }
    }
}

/// The outdoor state at one moment: what the paper's robot read from a weather service.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutdoorState {
    /// Air temperature \[°C\].
    pub temperature_c: f32,
    /// Relative humidity \[%\].
    pub humidity_pct: f32,
    /// Wind speed \[m/s\].
    pub wind_mps: f32,
    /// Precipitation of the current record interval \[mm\], `None` if the file did not observe it.
    pub rain_mm: Option<f32>,
}

impl OutdoorState {
    /// Whether it rains (any observed precipitation).
    pub fn is_raining(&self) -> bool {
        self.rain_mm.is_some_and(|r| r > 0.0)
    }
}

/// A point in the map frame \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// x \[m\].
    pub x: f32,
    /// y \[m\].
    pub y: f32,
}

impl Point {
    /// The point at `x`, `y` \[m\].
    pub fn new(x: f32, y: f32) -> Self {
        Self { x, y }
    }
}

/// Why a file's text is not a usable number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NumberProblem {
    /// Not a number at all (`broken`), or a number's name that is none (`NaN`, `inf`).
    NotANumber,
    /// A number, but beyond what the reader holds (`1e309` as 64 bits, `1e39` as 32).
    OutOfRange {
        /// The largest magnitude the reader holds.
        largest: f64,
    },
}

impl NumberProblem {
    /// What is wrong with `text`, for an error message.
    pub fn describe(self, text: &str) -> String {
        match self {
            Self::NotANumber => format!("\"{text}\" is not a number"),
            Self::OutOfRange { largest } => {
                format!("\"{text}\" is out of range (a number here lies within ±{largest:.1e})")
            }
        }
    }
}

/// A finite number written as `text` (surrounding spaces allowed), whose magnitude is at most
/// `largest` (`f64::MAX`, or `f32::MAX` for a reader that keeps 32 bits): numbers too large
/// are told apart from text that is no number.
pub fn read_number(text: &str, largest: f64) -> Result<f64, NumberProblem> {
    let text = text.trim();
    let value: f64 = text.parse().map_err(|_| NumberProblem::NotANumber)?;
    let spelled_out = text.chars().any(|c| c.is_ascii_digit());
    if value.is_nan() || (value.is_infinite() && !spelled_out) {
        Err(NumberProblem::NotANumber)
    } else if !value.is_finite() || value.abs() > largest {
        Err(NumberProblem::OutOfRange { largest })
    } else {
        Ok(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kind_s_word_is_the_name_files_use() {
        for kind in [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::Thermometer] {
            assert_eq!(serde_json::to_string(&kind).unwrap(), format!("\"{}\"", kind.word()));
        }
    }

    #[test]
    fn a_door_state_round_trips_through_its_level_and_its_text() {
        for state in DoorState::ALL {
            assert_eq!(DoorState::from_level(state.level()), state);
            assert_eq!(DoorState::from_text(state.text()), Some(state));
        }
        assert_eq!(DoorState::ALL.map(DoorState::openness), [0.0, 0.5, 1.0]);
        assert_eq!(DoorState::from_text("ajar"), None);
    }

    #[test]
    fn states_are_written_as_the_log_writes_them() {
        assert_eq!(ObjectState::Door(DoorState::HalfOpen).text(), "half_open");
        assert_eq!(ObjectState::Switch { on: false }.text(), "off");
        assert_eq!(switch_from_text("on"), Some(true));
        assert_eq!(ObjectState::Thermometer { reading_c: 21.0 }.text(), "21.00");
    }

    #[test]
    fn numbers_too_large_are_told_apart_from_text_that_is_none() {
        assert_eq!(read_number(" 21.5 ", f64::MAX), Ok(21.5));
        // 1e308 is below f64::MAX (1.797…e308), above f32::MAX (3.40…e38).
        assert_eq!(read_number("1e308", f64::MAX), Ok(1e308));
        assert_eq!(
            read_number("1e308", f64::from(f32::MAX)),
            Err(NumberProblem::OutOfRange { largest: f64::from(f32::MAX) })
        );
        assert_eq!(read_number("1e309", f64::MAX), Err(NumberProblem::OutOfRange { largest: f64::MAX }));
        assert_eq!(read_number("-1e309", f64::MAX), Err(NumberProblem::OutOfRange { largest: f64::MAX }));
        for none in ["broken", "", "NaN", "inf", "-infinity", "1,5"] {
            assert_eq!(read_number(none, f64::MAX), Err(NumberProblem::NotANumber), "{none}");
        }
        assert_eq!(NumberProblem::NotANumber.describe("x"), "\"x\" is not a number");
        assert!(NumberProblem::OutOfRange { largest: f64::from(f32::MAX) }.describe("1e308").contains("±3.4e38"));
    }
}
