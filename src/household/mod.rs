//! The household the robot serves: outdoor weather from real records and the indoor climate it
//! drives (the objects and the occupant are still to come).
//!
//! In: weather files. Out: a [`WeatherTrace`] giving the outdoor state at any sim time, and an
//! [`IndoorClimate`] advanced by the outdoors, the door, the AC and the occupant. This stage is
//! ground truth: the world uses it; the robot will know it only through what it senses.

mod climate;
mod home;
mod objects;
mod weather;

pub use climate::{ClimateConfig, ClimateInputs, IndoorClimate};
pub use home::{Home, HomeInputs, HouseholdConfig};
pub use objects::{Actor, ChangeError, ChangeEvent, ObjectKind, ObjectState, Objects};
pub use weather::{
    Counts, CsvMapping, DEFAULT_MAX_GAP_HOURS, DepthUnit, HumidityUnit, MappedColumn, OutdoorState, Ranges, SpeedUnit,
    StationFilter, TemperatureUnit, TimeColumns, WeatherError, WeatherInfo, WeatherRecord, WeatherTrace, read_csv,
    read_epw, read_weather,
};
