//! Outdoor weather from real records: CSV station files (with a declared column mapping and
//! units) and EnergyPlus EPW files, as a trace the simulation samples at any time.
//!
//! Outdoor state is what the paper's robot read from a weather service: temperature, humidity,
//! wind and rain. Between records temperature, humidity and wind are interpolated linearly; rain
//! is held from the last record, never interpolated, so no rain is invented. Missing values are
//! interpolated over gaps up to `max_gap_hours` (3 h by default); a longer gap is an error naming
//! the row. Missing rain stays "not observed" (EPW files often carry no rain at all).

mod csv_file;
mod epw;
mod units;

use std::path::{Path, PathBuf};

use chrono::NaiveDateTime;
use serde::Serialize;

use crate::vocab::OutdoorState;

pub use csv_file::{CsvMapping, MappedColumn, StationFilter, TimeColumns, read_csv};
pub use epw::read_epw;
pub use units::{DepthUnit, HumidityUnit, SpeedUnit, TemperatureUnit};

/// What can go wrong reading weather.
#[derive(Debug, thiserror::Error)]
pub enum WeatherError {
    /// The file could not be read.
    #[error("{}: cannot read: {error}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A file given as EPW that is not one.
    #[error("{}: cannot read: not an EPW file: the first line must start with LOCATION", file.display())]
    NotEpw {
        /// The file.
        file: PathBuf,
    },
    /// A CSV file could not be read as CSV.
    #[error("{}: cannot read: {error}", file.display())]
    ReadCsv {
        /// The file.
        file: PathBuf,
        /// Why.
        error: csv::Error,
    },
    /// A column the mapping names is not in the header.
    #[error("{}: column \"{column}\" ({field}) is not in the header", file.display())]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The column name.
        column: String,
        /// Which quantity it was to give.
        field: &'static str,
    },
    /// A value could not be read.
    #[error("{}: row {row}, column {column}: {problem}", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// Row number, 1 = the first line of the file.
        row: usize,
        /// The column name.
        column: String,
        /// What is wrong, quoting the value.
        problem: String,
    },
    /// Rows out of time order.
    #[error("{}: row {row}: time {time} is not after the previous row's {previous}", file.display())]
    OutOfOrder {
        /// The file.
        file: PathBuf,
        /// Row number.
        row: usize,
        /// This row's time.
        time: NaiveDateTime,
        /// The previous row's time.
        previous: NaiveDateTime,
    },
    /// A gap too long to interpolate over.
    #[error(
        "{}: row {row}: {quantity} is missing for {hours:.1} h (after {from}), longer than the {max_hours} h that are interpolated",
        file.display()
    )]
    Gap {
        /// The file.
        file: PathBuf,
        /// The row where the gap ends (or the first row of a missing stretch).
        row: usize,
        /// Which quantity.
        quantity: &'static str,
        /// Length of the gap \[h\].
        hours: f64,
        /// The last time with a value.
        from: NaiveDateTime,
        /// The longest gap interpolated \[h\].
        max_hours: f64,
    },
    /// The file holds no records.
    #[error("{}: no weather records", file.display())]
    Empty {
        /// The file.
        file: PathBuf,
    },
    /// A CSV mapping file is not valid (unknown unit, missing field, bad TOML).
    #[error("{}: {message}", file.display())]
    Mapping {
        /// The mapping file.
        file: PathBuf,
        /// The TOML parser's message, naming the field.
        message: String,
    },
}

/// One row as read, in simulation units; `None` where the file says the value is missing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeatherRecord {
    /// Row number in the file (1 = first line), for error messages.
    pub row: usize,
    /// When (the file's own clock).
    pub time: NaiveDateTime,
    /// Air temperature \[°C\].
    pub temperature_c: Option<f64>,
    /// Relative humidity \[%\].
    pub humidity_pct: Option<f64>,
    /// Wind speed \[m/s\].
    pub wind_mps: Option<f64>,
    /// Precipitation in the record's interval \[mm\].
    pub rain_mm: Option<f64>,
}

/// A weather trace: records with gaps filled, sampled by time since its first record.
#[derive(Debug, Clone)]
pub struct WeatherTrace {
    source: PathBuf,
    start: NaiveDateTime,
    /// Seconds since `start` of each record.
    times_secs: Vec<f64>,
    states: Vec<OutdoorState>,
    info: WeatherInfo,
}

/// A weather file's summary, as `habitbot weather info` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeatherInfo {
    /// The file.
    pub file: String,
    /// First record's time.
    pub first: String,
    /// Last record's time.
    pub last: String,
    /// Records.
    pub records: usize,
    /// Median spacing of records \[s\].
    pub cadence_secs: f64,
    /// Per quantity: least and greatest value (after filling).
    pub ranges: Ranges,
    /// Per quantity: values the file marked missing.
    pub missing: Counts,
    /// Per quantity: values filled by interpolation.
    pub interpolated: Counts,
}

/// Least and greatest of each quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Ranges {
    /// \[°C\].
    pub temperature_c: [f64; 2],
    /// \[%\].
    pub humidity_pct: [f64; 2],
    /// \[m/s\].
    pub wind_mps: [f64; 2],
    /// \[mm\] over observed records.
    pub rain_mm: [f64; 2],
}

/// A count per quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub struct Counts {
    /// Temperature values.
    pub temperature: usize,
    /// Humidity values.
    pub humidity: usize,
    /// Wind values.
    pub wind: usize,
    /// Rain values.
    pub rain: usize,
}

/// Default longest gap that is interpolated \[h\].
pub const DEFAULT_MAX_GAP_HOURS: f64 = 3.0;

impl WeatherTrace {
    /// Builds a trace from rows in file order, filling gaps of up to `max_gap_hours`.
    pub fn from_records(file: &Path, records: &[WeatherRecord], max_gap_hours: f64) -> Result<Self, WeatherError> {
        let Some(first) = records.first() else { return Err(WeatherError::Empty { file: file.to_path_buf() }) };
        for pair in records.windows(2) {
            if pair[1].time <= pair[0].time {
                return Err(WeatherError::OutOfOrder {
                    file: file.to_path_buf(),
                    row: pair[1].row,
                    time: pair[1].time,
                    previous: pair[0].time,
                });
            }
        }
        let start = first.time;
        let times_secs: Vec<f64> = records.iter().map(|r| (r.time - start).as_seconds_f64()).collect();
        let max_gap_secs = max_gap_hours * 3600.0;
        let fill = |quantity: &'static str, values: Vec<Option<f64>>| {
            fill_gaps(file, records, &times_secs, values, max_gap_secs, quantity)
        };
        let missing = Counts {
            temperature: records.iter().filter(|r| r.temperature_c.is_none()).count(),
            humidity: records.iter().filter(|r| r.humidity_pct.is_none()).count(),
            wind: records.iter().filter(|r| r.wind_mps.is_none()).count(),
            rain: records.iter().filter(|r| r.rain_mm.is_none()).count(),
        };
        let temperature = fill("temperature", records.iter().map(|r| r.temperature_c).collect())?;
        let humidity = fill("humidity", records.iter().map(|r| r.humidity_pct).collect())?;
        let wind = fill("wind", records.iter().map(|r| r.wind_mps).collect())?;
        let states: Vec<OutdoorState> = (0..records.len())
            .map(|i| OutdoorState {
                temperature_c: temperature[i] as f32,
                humidity_pct: humidity[i] as f32,
                wind_mps: wind[i] as f32,
                rain_mm: records[i].rain_mm.map(|r| r as f32),
            })
            .collect();
        let range = |values: &mut dyn Iterator<Item = f64>| {
            values.fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], v| [lo.min(v), hi.max(v)])
        };
        let mut spacings: Vec<f64> = times_secs.windows(2).map(|w| w[1] - w[0]).collect();
        spacings.sort_by(f64::total_cmp);
        let info = WeatherInfo {
            file: file.display().to_string(),
            first: start.to_string(),
            last: records[records.len() - 1].time.to_string(),
            records: records.len(),
            cadence_secs: spacings.get(spacings.len() / 2).copied().unwrap_or(0.0),
            ranges: Ranges {
                temperature_c: range(&mut temperature.iter().copied()),
                humidity_pct: range(&mut humidity.iter().copied()),
                wind_mps: range(&mut wind.iter().copied()),
                rain_mm: range(&mut records.iter().filter_map(|r| r.rain_mm)),
            },
            missing,
            interpolated: Counts {
                temperature: missing.temperature,
                humidity: missing.humidity,
                wind: missing.wind,
                rain: 0,
            },
        };
        Ok(Self { source: file.to_path_buf(), start, times_secs, states, info })
    }

    /// The file it came from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Time of the first record.
    pub fn start(&self) -> NaiveDateTime {
        self.start
    }

    /// Seconds from the first record to the last.
    pub fn duration_secs(&self) -> f64 {
        self.times_secs.last().copied().unwrap_or(0.0)
    }

    /// The summary.
    pub fn info(&self) -> &WeatherInfo {
        &self.info
    }

    /// The outdoor state `secs` after the first record (clamped to the trace's span):
    /// temperature, humidity and wind interpolated, rain held from the last record at or before.
    pub fn at(&self, secs: f64) -> OutdoorState {
        let t = secs.clamp(0.0, self.duration_secs());
        let next = self.times_secs.partition_point(|&x| x <= t);
        if next == 0 {
            return self.states[0];
        }
        let i = next - 1;
        let Some(&t1) = self.times_secs.get(next) else { return self.states[i] };
        let (a, b) = (self.states[i], self.states[next]);
        let w = ((t - self.times_secs[i]) / (t1 - self.times_secs[i])) as f32;
        let lerp = |x: f32, y: f32| x + (y - x) * w;
        OutdoorState {
            temperature_c: lerp(a.temperature_c, b.temperature_c),
            humidity_pct: lerp(a.humidity_pct, b.humidity_pct),
            wind_mps: lerp(a.wind_mps, b.wind_mps),
            rain_mm: a.rain_mm,
        }
    }
}

/// Fills missing values by linear interpolation in time between their nearest known neighbours;
/// a stretch longer than `max_gap_secs` (or with no neighbour on one side) is an error.
fn fill_gaps(
    file: &Path,
    records: &[WeatherRecord],
    times: &[f64],
    mut values: Vec<Option<f64>>,
    max_gap_secs: f64,
    quantity: &'static str,
) -> Result<Vec<f64>, WeatherError> {
    let gap_error = |row: usize, from: usize, secs: f64| WeatherError::Gap {
        file: file.to_path_buf(),
        row,
        quantity,
        hours: secs / 3600.0,
        from: records[from].time,
        max_hours: max_gap_secs / 3600.0,
    };
    let known: Vec<usize> = (0..values.len()).filter(|&i| values[i].is_some()).collect();
    let Some((&first, &last)) = known.first().zip(known.last()) else {
        return Err(gap_error(records[0].row, 0, times[times.len() - 1]));
    };
    if first > 0 {
        return Err(gap_error(records[0].row, 0, times[first]));
    }
    if last < values.len() - 1 {
        return Err(gap_error(records[last + 1].row, last, times[values.len() - 1] - times[last]));
    }
    for pair in known.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let span = times[b] - times[a];
        if span > max_gap_secs {
            return Err(gap_error(records[b].row, a, span));
        }
        let (va, vb) = (values[a].unwrap_or(0.0), values[b].unwrap_or(0.0));
        for slot in a + 1..b {
            let w = (times[slot] - times[a]) / span;
            values[slot] = Some(va + (vb - va) * w);
        }
    }
    Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// Reads a weather file by its extension: `.epw` as EnergyPlus, anything else as CSV with
/// `mapping` (or the nycflights13 layout when none is given).
pub fn read_weather(
    path: &Path,
    mapping: Option<&CsvMapping>,
    max_gap_hours: f64,
) -> Result<WeatherTrace, WeatherError> {
    let records = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("epw")) {
        read_epw(path)?
    } else {
        let default = CsvMapping::nycflights13();
        read_csv(path, mapping.unwrap_or(&default))?
    };
    WeatherTrace::from_records(path, &records, max_gap_hours)
}

#[cfg(test)]
mod tests {
    use super::*;
    use chrono::NaiveDate;

    fn record(row: usize, hour: u32, temperature: Option<f64>, rain: Option<f64>) -> WeatherRecord {
        WeatherRecord {
            row,
            time: NaiveDate::from_ymd_opt(2013, 7, 1).unwrap().and_hms_opt(hour, 0, 0).unwrap(),
            temperature_c: temperature,
            humidity_pct: Some(50.0),
            wind_mps: Some(2.0),
            rain_mm: rain,
        }
    }

    #[test]
    fn short_gaps_are_interpolated_and_rain_is_held() {
        let records =
            [record(2, 0, Some(20.0), Some(0.0)), record(3, 1, None, Some(1.5)), record(4, 2, Some(24.0), Some(0.0))];
        let trace = WeatherTrace::from_records(Path::new("w.csv"), &records, 3.0).unwrap();
        // The missing 01:00 temperature is halfway: 22 °C.
        assert!((trace.at(3600.0).temperature_c - 22.0).abs() < 1e-5);
        // 00:30 interpolates temperature but holds the 00:00 record's rain (none).
        let half = trace.at(1800.0);
        assert!((half.temperature_c - 21.0).abs() < 1e-5);
        assert_eq!(half.rain_mm, Some(0.0));
        assert!(trace.at(5400.0).is_raining());
        assert_eq!(trace.info().interpolated.temperature, 1);
    }

    #[test]
    fn long_gaps_and_disorder_are_errors_naming_the_row() {
        let records = [record(2, 0, Some(20.0), None), record(3, 1, None, None), record(4, 5, Some(24.0), None)];
        let err = WeatherTrace::from_records(Path::new("w.csv"), &records, 3.0).unwrap_err().to_string();
        assert!(err.starts_with("w.csv: row 4: temperature is missing for 5.0 h"), "{err}");
        let records = [record(2, 1, Some(20.0), None), record(3, 0, Some(21.0), None)];
        let err = WeatherTrace::from_records(Path::new("w.csv"), &records, 3.0).unwrap_err().to_string();
        assert!(err.starts_with("w.csv: row 3: time 2013-07-01 00:00:00 is not after"), "{err}");
    }
}
