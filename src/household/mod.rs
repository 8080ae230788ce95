//! The household the robot serves: outdoor weather from real records (and, to come, the indoor
//! climate, the objects and the occupant).
//!
//! In: weather files. Out: a [`WeatherTrace`] giving the outdoor state at any sim time. This
//! stage is ground truth: the world uses it; the robot will know it only through what it senses.

mod weather;

pub use weather::{
    Counts, CsvMapping, DEFAULT_MAX_GAP_HOURS, DepthUnit, HumidityUnit, MappedColumn, OutdoorState, Ranges, SpeedUnit,
    StationFilter, TemperatureUnit, TimeColumns, WeatherError, WeatherInfo, WeatherRecord, WeatherTrace, read_csv,
    read_epw, read_weather,
};
