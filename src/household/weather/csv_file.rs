//! CSV station records with a declared mapping: which column holds what, in which unit.

use std::path::Path;

use chrono::{NaiveDate, NaiveDateTime};
use serde::{Deserialize, Serialize};

use crate::toml_error::describe_toml_error;
use crate::vocab::read_number;

use super::units::{DepthUnit, HumidityUnit, SpeedUnit, TemperatureUnit};
use super::{Quantity, WeatherError, WeatherRecord};

/// Which CSV columns hold the weather, and in which units. Written in TOML:
///
/// ```toml
/// time = { year = "year", month = "month", day = "day", hour = "hour" }
/// temperature = { column = "temp", unit = "degF" }
/// humidity = { column = "humid", unit = "percent" }   # or from the dew point:
///                                                     # { dew_point = "dewp", unit = "degF" }
/// wind = { column = "wind_speed", unit = "mph" }
/// rain = { column = "precip", unit = "in" }
/// station = { column = "origin", value = "JFK" }   # optional: keep only these rows
/// missing = ["NA", ""]                             # cells that mean "no value"
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvMapping {
    /// Keep only rows whose column equals a value (files with several stations).
    #[serde(default)]
    pub station: Option<StationFilter>,
    /// Where the time is.
    pub time: TimeColumns,
    /// Air temperature.
    pub temperature: MappedColumn<TemperatureUnit>,
    /// Relative humidity, or the dew point it is computed from.
    pub humidity: HumiditySource,
    /// Wind speed.
    pub wind: MappedColumn<SpeedUnit>,
    /// Precipitation per record.
    pub rain: MappedColumn<DepthUnit>,
    /// Cell texts that mean "missing".
    #[serde(default = "default_missing")]
    pub missing: Vec<String>,
    /// The file it was read from, for errors that point at a field's line.
    #[serde(skip)]
    pub source: Option<MappingSource>,
}

/// Where a mapping came from: its file and the line of each top-level field.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MappingSource {
    /// The mapping file.
    pub path: std::path::PathBuf,
    /// Field name and 1-based line, for each line that starts a top-level field.
    pub lines: Vec<(String, usize)>,
}

impl MappingSource {
    /// The line that sets top-level field `key` (`key = …` or `[key]`).
    fn line_of(&self, key: &str) -> Option<usize> {
        self.lines.iter().find(|(k, _)| k == key).map(|&(_, line)| line)
    }
}

/// A column and its unit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MappedColumn<U> {
    /// Header name.
    pub column: String,
    /// Unit of its values.
    pub unit: U,
}

/// Where the relative humidity comes from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged, try_from = "HumidityFields")]
pub enum HumiditySource {
    /// A column of relative humidity.
    Relative(MappedColumn<HumidityUnit>),
    /// A column of dew point, the humidity computed from it and the row's temperature by the
    /// Magnus formula ([`relative_humidity_pct`]).
    DewPoint(DewPointColumn),
}

/// The humidity entry as written: `column` and a humidity unit, or `dew_point` and a
/// temperature unit; read this way so that a wrong unit or a missing key gets its own message.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumidityFields {
    column: Option<String>,
    dew_point: Option<String>,
    unit: String,
}

impl TryFrom<HumidityFields> for HumiditySource {
    type Error = String;

    fn try_from(fields: HumidityFields) -> Result<Self, String> {
        let unit = |value: &str| toml::Value::String(value.to_string());
        match (fields.column, fields.dew_point) {
            (Some(column), None) => {
                let unit = HumidityUnit::deserialize(unit(&fields.unit))
                    .map_err(|_| format!("humidity unit \"{}\" is not one of percent, fraction", fields.unit))?;
                Ok(Self::Relative(MappedColumn { column, unit }))
            }
            (None, Some(dew_point)) => {
                let unit = TemperatureUnit::deserialize(unit(&fields.unit))
                    .map_err(|_| format!("dew point unit \"{}\" is not one of degC, degF", fields.unit))?;
                Ok(Self::DewPoint(DewPointColumn { dew_point, unit }))
            }
            _ => Err("humidity needs exactly one of column (relative humidity) or dew_point".into()),
        }
    }
}

/// A dew-point column and its unit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DewPointColumn {
    /// Header name.
    pub dew_point: String,
    /// Unit of its values.
    pub unit: TemperatureUnit,
}

/// Relative humidity \[%\] at air temperature `temperature_c` and dew point `dew_point_c` by
/// the Magnus formula with Alduchov and Eskridge's (1996) constants, 17.625 and 243.04 °C (within
/// 0.4 % of the saturation pressure from −40 to 50 °C).
///
/// ```
/// # use habitbot::household::relative_humidity_pct;
/// // 20 °C with a dew point of 10 °C: 52.6 % in the psychrometric tables.
/// assert!((relative_humidity_pct(20.0, 10.0) - 52.6).abs() < 0.2);
/// assert!((relative_humidity_pct(15.0, 15.0) - 100.0).abs() < 1e-9);
/// ```
pub fn relative_humidity_pct(temperature_c: f64, dew_point_c: f64) -> f64 {
    let (a, b) = (17.625, 243.04);
    100.0 * ((a * dew_point_c / (b + dew_point_c)) - (a * temperature_c / (b + temperature_c))).exp()
}

/// How far a station's dew point may lie above its temperature and still be read as saturation
/// \[°C\]: both are rounded (to 0.1 °C, or to a whole °F: 0.28 °C each at worst).
pub const DEW_POINT_ROUNDING_C: f64 = 0.5;

/// Rows to keep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationFilter {
    /// Header name.
    pub column: String,
    /// The value kept.
    pub value: String,
}

/// Where a row's time is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TimeColumns {
    /// One column: RFC 3339 (`2013-07-01T04:00:00Z`, read as UTC) or `YYYY-MM-DD HH:MM:SS`.
    Timestamp {
        /// Header name.
        timestamp: String,
    },
    /// Separate whole-number columns.
    Parts {
        /// Header name of the year.
        year: String,
        /// Header name of the month (1–12).
        month: String,
        /// Header name of the day (1–31).
        day: String,
        /// Header name of the hour (0–23).
        hour: String,
    },
}

fn default_missing() -> Vec<String> {
    vec!["NA".into(), String::new()]
}

impl CsvMapping {
    /// Reads a mapping from a TOML file.
    pub fn from_toml_file(path: &Path) -> Result<Self, WeatherError> {
        let fail = |message: String| WeatherError::Mapping { file: path.to_path_buf(), message };
        let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
        let mut mapping: Self = toml::from_str(&text).map_err(|e| fail(describe_toml_error(&e, &text)))?;
        let lines = text
            .lines()
            .enumerate()
            .filter_map(|(i, line)| {
                let line_text = line.trim_start();
                let key = match line_text.strip_prefix('[') {
                    Some(table) => table.split(']').next()?,
                    None => line_text.split('=').next().filter(|_| line_text.contains('='))?,
                };
                Some((key.trim().to_string(), i + 1))
            })
            .collect();
        mapping.source = Some(MappingSource { path: path.to_path_buf(), lines });
        Ok(mapping)
    }

    /// The layout of the nycflights13 `weather` table (local time, °F, %, mph, inches).
    pub fn nycflights13() -> Self {
        let column = |name: &str| name.to_string();
        Self {
            station: None,
            time: TimeColumns::Parts {
                year: column("year"),
                month: column("month"),
                day: column("day"),
                hour: column("hour"),
            },
            temperature: MappedColumn { column: column("temp"), unit: TemperatureUnit::Fahrenheit },
            humidity: HumiditySource::Relative(MappedColumn { column: column("humid"), unit: HumidityUnit::Percent }),
            wind: MappedColumn { column: column("wind_speed"), unit: SpeedUnit::MilesPerHour },
            rain: MappedColumn { column: column("precip"), unit: DepthUnit::Inches },
            missing: default_missing(),
            source: None,
        }
    }
}

/// Reads a CSV weather file by `mapping`.
pub fn read_csv(path: &Path, mapping: &CsvMapping) -> Result<Vec<WeatherRecord>, WeatherError> {
    let file = path.to_path_buf();
    let read_error = |error: csv::Error| WeatherError::ReadCsv { file: file.clone(), error };
    let mut reader = csv::ReaderBuilder::new().flexible(true).from_path(path).map_err(read_error)?;
    let headers = reader.headers().map_err(read_error)?.clone();
    let index = |column: &str, field: &'static str| {
        headers.iter().position(|h| h.trim() == column).ok_or_else(|| {
            // The time's parts are fields of `time`.
            let key = if ["year", "month", "day", "hour"].contains(&field) { "time" } else { field };
            match mapping.source.as_ref().and_then(|s| Some((s, s.line_of(key)?))) {
                Some((source, line)) => WeatherError::MappedColumnMissing {
                    mapping: source.path.clone(),
                    line,
                    field,
                    column: column.to_string(),
                    file: file.clone(),
                },
                None => WeatherError::MissingColumn { file: file.clone(), column: column.to_string(), field },
            }
        })
    };
    let station = match &mapping.station {
        Some(filter) => Some((index(&filter.column, "station")?, filter.value.as_str())),
        None => None,
    };
    let time = match &mapping.time {
        TimeColumns::Timestamp { timestamp } => TimeIndex::Timestamp(index(timestamp, "time")?),
        TimeColumns::Parts { year, month, day, hour } => {
            TimeIndex::Parts([index(year, "year")?, index(month, "month")?, index(day, "day")?, index(hour, "hour")?])
        }
    };
    let humidity_column = match &mapping.humidity {
        HumiditySource::Relative(mapped) => &mapped.column,
        HumiditySource::DewPoint(dew) => &dew.dew_point,
    };
    let columns = [
        index(&mapping.temperature.column, "temperature")?,
        index(humidity_column, "humidity")?,
        index(&mapping.wind.column, "wind")?,
        index(&mapping.rain.column, "rain")?,
    ];

    let mut records = Vec::new();
    for result in reader.records() {
        let row = result.map_err(read_error)?;
        let line = row.position().map_or(0, |p| p.line() as usize);
        let cell = |i: usize| row.get(i).unwrap_or("").trim();
        if let Some((i, value)) = station
            && cell(i) != value
        {
            continue;
        }
        let bad = |i: usize, problem: String| WeatherError::Value {
            file: file.clone(),
            row: line,
            column: headers.get(i).unwrap_or("?").to_string(),
            problem,
        };
        let number = |i: usize| -> Result<Option<f64>, WeatherError> {
            let text = cell(i);
            if mapping.missing.iter().any(|m| m == text) {
                return Ok(None);
            }
            read_number(text, f64::MAX).map(Some).map_err(|problem| bad(i, problem.describe(text)))
        };
        let time = match time {
            TimeIndex::Timestamp(i) => parse_timestamp(cell(i))
                .ok_or_else(|| bad(i, format!("\"{}\" is not a time (RFC 3339 or YYYY-MM-DD HH:MM:SS)", cell(i))))?,
            TimeIndex::Parts(parts) => {
                let mut values = [0i64; 4];
                for (slot, &i) in values.iter_mut().zip(&parts) {
                    *slot = cell(i).parse().map_err(|_| bad(i, format!("\"{}\" is not a whole number", cell(i))))?;
                }
                let [y, m, d, h] = values;
                NaiveDate::from_ymd_opt(y as i32, m as u32, d as u32)
                    .and_then(|date| date.and_hms_opt(h as u32, 0, 0))
                    .ok_or_else(|| bad(parts[0], format!("{y}-{m}-{d} {h}:00 is not a valid date and hour")))?
            }
        };
        let [temperature, humidity, wind, rain] = columns;
        // Each value in simulation units, checked against what the quantity can be.
        let value = |i: usize, quantity: Quantity, convert: &dyn Fn(f64) -> f64| -> Result<Option<f64>, WeatherError> {
            number(i)?.map(|v| quantity.check(convert(v)).map_err(|problem| bad(i, problem))).transpose()
        };
        let temperature_c = value(temperature, Quantity::Temperature, &|v| mapping.temperature.unit.to_celsius(v))?;
        let humidity_pct = match &mapping.humidity {
            HumiditySource::Relative(mapped) => value(humidity, Quantity::Humidity, &|v| mapped.unit.to_percent(v))?,
            HumiditySource::DewPoint(dew) => {
                let dew_point_c = value(humidity, Quantity::Temperature, &|v| dew.unit.to_celsius(v))?;
                match (temperature_c, dew_point_c) {
                    // Stations round both: a dew point a little above the temperature is saturation.
                    (Some(t), Some(d)) if d > t && d - t <= DEW_POINT_ROUNDING_C => Some(100.0),
                    (Some(t), Some(d)) => Some(
                        Quantity::Humidity
                            .check(relative_humidity_pct(t, d))
                            .map_err(|p| bad(humidity, format!("dew point {d:.1} °C at {t:.1} °C: {p}")))?,
                    ),
                    _ => None,
                }
            }
        };
        records.push(WeatherRecord {
            row: line,
            time,
            temperature_c,
            humidity_pct,
            wind_mps: value(wind, Quantity::Wind, &|v| mapping.wind.unit.to_mps(v))?,
            rain_mm: value(rain, Quantity::Rain, &|v| mapping.rain.unit.to_mm(v))?,
        });
    }
    Ok(records)
}

#[derive(Clone, Copy)]
enum TimeIndex {
    Timestamp(usize),
    Parts([usize; 4]),
}

fn parse_timestamp(text: &str) -> Option<NaiveDateTime> {
    chrono::DateTime::parse_from_rfc3339(text)
        .map(|t| t.naive_utc())
        .ok()
        .or_else(|| NaiveDateTime::parse_from_str(text, "%Y-%m-%d %H:%M:%S").ok())
}
