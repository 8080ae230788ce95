//! The household the robot serves: outdoor weather from real records, the indoor climate it
//! drives, the objects with their states, and the occupant who changes them by a hidden habit.
//!
//! In: weather files, a habit file, the map. Out: a [`Household`] advanced through sim time —
//! the outdoor state from a [`WeatherTrace`], an [`IndoorClimate`] driven by the outdoors, the
//! door, the AC and the occupant, [`Objects`] and their change log, and the [`Occupant`]'s
//! movements and actions. This stage is ground truth: the world and scoring use it; the robot
//! knows it only through what it senses.

mod climate;
mod habit;
mod home;
mod objects;
mod occupant;
mod schedule;
mod simulation;
mod weather;

pub use climate::{ClimateConfig, ClimateInputs, IndoorClimate};
pub use habit::{Condition, Cues, Habit, HabitError, HabitFile, HomeState, Range, RuleSpec, StateName, Verdict};
pub use home::{Home, HomeInputs, HouseholdConfig};
pub use objects::{Actor, ChangeError, ChangeEvent, ObjectKind, ObjectState, Objects};
pub use occupant::{
    Occupant, OccupantAction, OccupantConfig, OccupantStats, PersonPlanner, Place, Point, Walk, stand_point,
};
pub use schedule::ScheduleConfig;
pub use simulation::{COMFORT_EVERY_SECS, Comfort, Household, agreeable_share};
pub use weather::{
    Counts, CsvMapping, DEFAULT_MAX_GAP_HOURS, DepthUnit, HumidityUnit, MappedColumn, OutdoorState, Ranges, SpeedUnit,
    StationFilter, TemperatureUnit, TimeColumns, WeatherError, WeatherInfo, WeatherRecord, WeatherTrace, read_csv,
    read_epw, read_weather,
};
