//! EnergyPlus weather files (EPW): eight header lines, then one comma-separated row an hour.
//!
//! Fields used (0-based, per the EnergyPlus Auxiliary Programs manual, "Weather Data Format"):
//! 1 month, 2 day, 3 hour (1–24, the hour *ending* then, local standard time), 6 dry-bulb
//! temperature \[°C\] (missing: 99.9), 8 relative humidity \[%\] (missing: 999), 21 wind speed \[m/s\]
//! (missing: 999), 33 liquid precipitation depth \[mm\] (missing: 999). Typical-year (TMY) files
//! splice months from different years; when the rows' years differ, every row takes the nominal
//! year 2001, which like a typical year has no 29 February. A file of one real year keeps it.

use std::path::Path;

use chrono::{Datelike, NaiveDate, TimeDelta};

use super::{Quantity, WeatherError, WeatherRecord};
use crate::vocab::read_number;

const HEADER_LINES: usize = 8;
/// The fields of a data line (the manual's N1 … N35): a line with fewer or more is not one.
const FIELDS: usize = 35;
/// The year of spliced typical-year rows: not a leap year, like a typical year.
const NOMINAL_YEAR: i32 = 2001;

/// Reads an EPW file's hourly rows.
pub fn read_epw(path: &Path) -> Result<Vec<WeatherRecord>, WeatherError> {
    let file = path.to_path_buf();
    let text = std::fs::read_to_string(path).map_err(|error| WeatherError::Read { file: file.clone(), error })?;
    let mut lines = text.lines();
    if !lines.next().is_some_and(|l| l.starts_with("LOCATION")) {
        return Err(WeatherError::NotEpw { file });
    }
    let mut records = Vec::new();
    let mut years = Vec::new();
    for (offset, line) in text.lines().enumerate().skip(HEADER_LINES) {
        let row = offset + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != FIELDS {
            return Err(WeatherError::FieldCount { file, row, found: fields.len(), wanted: FIELDS });
        }
        let bad = |column: &str, problem: String| WeatherError::Value {
            file: file.clone(),
            row,
            column: column.to_string(),
            problem,
        };
        let field = |i: usize, name: &str| -> Result<f64, WeatherError> {
            let text = fields.get(i).map(|s| s.trim()).unwrap_or("");
            read_number(text, f64::MAX).map_err(|problem| bad(name, problem.describe(text)))
        };
        let whole = |i: usize, name: &str| -> Result<u32, WeatherError> {
            let value = field(i, name)?;
            if value.fract() == 0.0 && value >= 0.0 {
                Ok(value as u32)
            } else {
                Err(bad(name, format!("{value} is not a whole number")))
            }
        };
        let year = whole(0, "year")? as i32;
        years.push(year);
        let (month, day, hour) = (whole(1, "month")?, whole(2, "day")?, whole(3, "hour")?);
        // Valid in the nominal year too: it is checked again below if the year changes.
        let time = NaiveDate::from_ymd_opt(NOMINAL_YEAR, month, day)
            .and_then(|d| d.and_hms_opt(0, 0, 0))
            .filter(|_| (1..=24).contains(&hour))
            .map(|midnight| midnight + TimeDelta::hours(i64::from(hour)))
            .ok_or_else(|| bad("hour", format!("month {month}, day {day}, hour {hour} is not a valid time")))?;
        let value = |i: usize, name: &str, missing_at: f64, quantity: Quantity| -> Result<Option<f64>, WeatherError> {
            let v = field(i, name)?;
            (v < missing_at).then(|| quantity.check(v).map_err(|problem| bad(name, problem))).transpose()
        };
        records.push(WeatherRecord {
            row,
            time,
            temperature_c: value(6, "dry bulb temperature", 99.9, Quantity::Temperature)?,
            humidity_pct: value(8, "relative humidity", 999.0, Quantity::Humidity)?,
            wind_mps: value(21, "wind speed", 999.0, Quantity::Wind)?,
            rain_mm: value(33, "liquid precipitation depth", 999.0, Quantity::Rain)?,
        });
    }
    if let Some(&first) = years.first()
        && years.iter().all(|&y| y == first)
    {
        for (record, _) in records.iter_mut().zip(&years) {
            record.time = record.time.with_year(first).ok_or_else(|| WeatherError::Value {
                file: file.clone(),
                row: record.row,
                column: "year".into(),
                problem: format!("{} is not a date in {first}", record.time.date()),
            })?;
        }
    }
    Ok(records)
}
