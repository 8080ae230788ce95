//! The household the robot serves: outdoor weather from real records, the indoor climate it
//! drives, the objects with their states, and the occupant who changes them by a hidden habit.
//!
//! In: weather files, a habit file, the map. Out: a [`Household`] advanced through sim time —
//! the outdoor state from a [`WeatherTrace`], an [`IndoorClimate`] driven by the outdoors, the
//! door, the AC and the occupant, [`Objects`] and their change log, and the [`Occupant`]'s
//! movements and actions. This stage is ground truth: the world and scoring use it; the robot
//! knows it only through what it senses.
//!
//! Only the habit (the occupant's hidden rules, which scoring consults) builds without the
//! `sim` feature; the rest is the simulated world.

#[cfg(feature = "sim")]
mod climate;
mod habit;
#[cfg(feature = "sim")]
mod home;
#[cfg(feature = "sim")]
mod objects;
#[cfg(feature = "sim")]
mod occupant;
#[cfg(feature = "sim")]
mod schedule;
#[cfg(feature = "sim")]
mod simulation;
#[cfg(feature = "sim")]
mod weather;

#[cfg(feature = "sim")]
pub use climate::{ClimateConfig, ClimateInputs, IndoorClimate};
pub use habit::{Condition, Cues, Habit, HabitError, HabitFile, HomeState, Range, RuleSpec, StateName, Verdict};
#[cfg(feature = "sim")]
pub use home::{Home, HomeInputs, HouseholdConfig};
#[cfg(feature = "sim")]
pub use objects::{Actor, ChangeError, ChangeEvent, Objects};
#[cfg(feature = "sim")]
pub use occupant::{
    Occupant, OccupantAction, OccupantConfig, OccupantStats, PersonPlanner, Place, Track, Walk, stand_point,
};
#[cfg(feature = "sim")]
pub use schedule::ScheduleConfig;
#[cfg(feature = "sim")]
pub use simulation::{COMFORT_EVERY_SECS, Comfort, Household, agreeable_share};
#[cfg(feature = "sim")]
pub use weather::{
    Counts, CsvMapping, DEFAULT_MAX_GAP_HOURS, DepthUnit, DewPointColumn, HumiditySource, HumidityUnit, MappedColumn,
    Quantity, Ranges, SpeedUnit, StationFilter, TemperatureUnit, TimeColumns, WeatherError, WeatherInfo, WeatherRecord,
    WeatherTrace, read_csv, read_epw, read_weather, relative_humidity_pct,
};
