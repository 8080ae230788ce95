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

pub use csv_file::{
    CsvMapping, DewPointColumn, HumiditySource, MappedColumn, StationFilter, TimeColumns, read_csv,
    relative_humidity_pct,
};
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
    /// A column a mapping file names is not in the header: the mapping's line is named.
    #[error(
        "{}: line {line}: {field} reads column \"{column}\", which is not in the header of {}",
        mapping.display(),
        file.display()
    )]
    MappedColumnMissing {
        /// The mapping file.
        mapping: PathBuf,
        /// Its line that names the column.
        line: usize,
        /// Which quantity it was to give.
        field: &'static str,
        /// The column name.
        column: String,
        /// The CSV file.
        file: PathBuf,
    },
    /// An EPW data line with other than its 35 fields.
    #[error("{}: row {row}: {found} fields, where an EPW data line has {wanted}", file.display())]
    FieldCount {
        /// The file.
        file: PathBuf,
        /// Its line (1 = the first).
        row: usize,
        /// The fields it has.
        found: usize,
        /// The fields it should have.
        wanted: usize,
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
        "{}: row {row}: {quantity} is missing for {hours:.1} h (from {from}), longer than the {max_hours} h a run may rely on interpolating",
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
        /// The last time with a value, or the start of the file.
        from: String,
        /// The longest gap interpolated \[h\].
        max_hours: f64,
    },
    /// A quantity has no value anywhere in the file.
    #[error("{}: {quantity} has no value in any row", file.display())]
    NoValues {
        /// The file.
        file: PathBuf,
        /// Which quantity.
        quantity: &'static str,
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

/// A quantity a weather file holds, and the range it can physically take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Air temperature or dew point \[°C\]: the records are −89.2 and 56.7 °C.
    Temperature,
    /// Relative humidity \[%\].
    Humidity,
    /// Wind speed \[m/s\]: the record gust is 113 m/s.
    Wind,
    /// Precipitation in a record's interval \[mm\]: the record day is 1,825 mm.
    Rain,
}

impl Quantity {
    /// The least and greatest value it can take, in simulation units, and the unit.
    pub fn range(self) -> (f64, f64, &'static str) {
        match self {
            Self::Temperature => (-90.0, 60.0, "°C"),
            Self::Humidity => (0.0, 100.0, "%"),
            Self::Wind => (0.0, 115.0, "m/s"),
            Self::Rain => (0.0, 2000.0, "mm"),
        }
    }

    /// `value` if it lies in the range, else what is wrong (a unit or a sensor fault).
    pub fn check(self, value: f64) -> Result<f64, String> {
        let (low, high, unit) = self.range();
        if value.is_infinite() {
            // A huge reading (1e308 °F) that the unit's conversion took past any number.
            Err(format!("out of range once converted to {unit} (beyond ±{:.1e})", f64::MAX))
        } else if (low..=high).contains(&value) {
            Ok(value)
        } else {
            Err(format!("{} {unit} is outside {low}..{high} {unit}", short_number(value)))
        }
    }
}

/// `value` to two places, or in scientific notation where that would run to many digits (1e308).
fn short_number(value: f64) -> String {
    if value.abs() < 1e6 { format!("{value:.2}") } else { format!("{value:.3e}") }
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
    /// Stretches longer than the gap limit (filled from their neighbours all the same): a run
    /// that uses one is refused ([`WeatherTrace::check_period`]), a run elsewhere is not.
    long_gaps: Vec<LongGap>,
}

/// A stretch of missing values longer than the gap limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LongGap {
    /// Which quantity.
    pub quantity: &'static str,
    /// The row where it ends (or the first row of a missing stretch at an end of the file).
    pub row: usize,
    /// The last time with a value before it, or "the start of the file".
    pub from: String,
    /// Its length \[h\].
    pub hours: f64,
    /// Whether the quantity has no value at all.
    pub everywhere: bool,
    /// Seconds since the first record it spans.
    #[serde(skip)]
    span_secs: [f64; 2],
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
    /// Per quantity: values filled — interpolated, or held from the nearest known value at the
    /// file's ends.
    pub interpolated: Counts,
    /// Stretches longer than the gap limit: a run whose period touches one is refused.
    pub long_gaps: Vec<LongGap>,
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
        let mut long_gaps = Vec::new();
        let mut fill = |quantity: &'static str, values: Vec<Option<f64>>| {
            fill_gaps(records, &times_secs, values, max_gap_secs, quantity, &mut long_gaps)
        };
        let missing = Counts {
            temperature: records.iter().filter(|r| r.temperature_c.is_none()).count(),
            humidity: records.iter().filter(|r| r.humidity_pct.is_none()).count(),
            wind: records.iter().filter(|r| r.wind_mps.is_none()).count(),
            rain: records.iter().filter(|r| r.rain_mm.is_none()).count(),
        };
        let temperature = fill("temperature", records.iter().map(|r| r.temperature_c).collect());
        let humidity = fill("humidity", records.iter().map(|r| r.humidity_pct).collect());
        let wind = fill("wind", records.iter().map(|r| r.wind_mps).collect());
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
            long_gaps: long_gaps.clone(),
        };
        Ok(Self { source: file.to_path_buf(), start, times_secs, states, info, long_gaps })
    }

    /// Refuses a run over seconds `from_secs..to_secs` since the first record if a stretch of
    /// missing values longer than the gap limit lies in it (touching it counts).
    pub fn check_period(&self, from_secs: f64, to_secs: f64, max_gap_hours: f64) -> Result<(), WeatherError> {
        match self.long_gaps.iter().find(|g| g.span_secs[0] <= to_secs && g.span_secs[1] >= from_secs) {
            Some(gap) if gap.everywhere => {
                Err(WeatherError::NoValues { file: self.source.clone(), quantity: gap.quantity })
            }
            Some(gap) => Err(WeatherError::Gap {
                file: self.source.clone(),
                row: gap.row,
                quantity: gap.quantity,
                hours: gap.hours,
                from: gap.from.clone(),
                max_hours: max_gap_hours,
            }),
            None => Ok(()),
        }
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

/// Fills missing values by linear interpolation in time between their nearest known neighbours,
/// and at the ends of the file with the nearest known value; each stretch longer than
/// `max_gap_secs` (the ends' included) is noted in `long_gaps`. A quantity with no value at all is
/// one long gap over the whole file (filled with NaN, which no run may use).
fn fill_gaps(
    records: &[WeatherRecord],
    times: &[f64],
    mut values: Vec<Option<f64>>,
    max_gap_secs: f64,
    quantity: &'static str,
    long_gaps: &mut Vec<LongGap>,
) -> Vec<f64> {
    let end = times[times.len() - 1];
    // `from`: the last record with a value before the stretch, none at the start of the file.
    let mut note = |row: usize, from: Option<usize>, span_secs: [f64; 2]| {
        if span_secs[1] - span_secs[0] > max_gap_secs {
            long_gaps.push(LongGap {
                quantity,
                row,
                from: from.map_or_else(|| "the start of the file".into(), |i| records[i].time.to_string()),
                hours: (span_secs[1] - span_secs[0]) / 3600.0,
                everywhere: false,
                span_secs,
            });
        }
    };
    let known: Vec<usize> = (0..values.len()).filter(|&i| values[i].is_some()).collect();
    let Some((&first, &last)) = known.first().zip(known.last()) else {
        // Noted whatever its length: there is nothing to fill it from.
        long_gaps.push(LongGap {
            quantity,
            row: records[0].row,
            from: "the start of the file".into(),
            hours: end / 3600.0,
            everywhere: true,
            span_secs: [0.0, end],
        });
        return vec![f64::NAN; values.len()];
    };
    if first > 0 {
        note(records[first].row, None, [0.0, times[first]]);
    }
    if last < values.len() - 1 {
        note(records[last + 1].row, Some(last), [times[last], end]);
    }
    let (head, tail) = (values[first], values[last]);
    for slot in &mut values[..first] {
        *slot = head;
    }
    for slot in &mut values[last + 1..] {
        *slot = tail;
    }
    for pair in known.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let span = times[b] - times[a];
        // Rows marked missing or rows absent: either way nothing was measured in between.
        note(records[b].row, Some(a), [times[a], times[b]]);
        let (va, vb) = (values[a].unwrap_or(0.0), values[b].unwrap_or(0.0));
        for slot in a + 1..b {
            let w = (times[slot] - times[a]) / span;
            values[slot] = Some(va + (vb - va) * w);
        }
    }
    values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect()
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
    fn long_gaps_refuse_the_runs_that_use_them_and_disorder_is_an_error_naming_the_row() {
        // Hourly to 08:00; temperature missing 01:00–04:00, known 00:00 and 05:00 (a 5 h
        // stretch, the limit 3 h).
        let records: Vec<WeatherRecord> = (0..=8)
            .map(|h| record(h as usize + 2, h, (!(1..=4).contains(&h)).then(|| 20.0 + 0.8 * f64::from(h)), None))
            .collect();
        let trace = WeatherTrace::from_records(Path::new("w.csv"), &records, 3.0).unwrap();
        assert_eq!(trace.info().long_gaps.len(), 1);
        // A run over 01:00–02:00 uses it; one over 06:00–07:00 does not; 05:00 touches it.
        let err = trace.check_period(3600.0, 7200.0, 3.0).unwrap_err().to_string();
        assert!(err.starts_with("w.csv: row 7: temperature is missing for 5.0 h (from 2013-07-01 00:00:00)"), "{err}");
        assert!(trace.check_period(6.0 * 3600.0, 7.0 * 3600.0, 3.0).is_ok());
        assert!(trace.check_period(5.0 * 3600.0, 7.0 * 3600.0, 3.0).is_err());
        // Filled all the same: halfway through, halfway between 20 and 24 °C.
        assert!((trace.at(2.5 * 3600.0).temperature_c - 22.0).abs() < 1e-4);
        // Records merely far apart are a gap too: 00:00 and 05:00 with nothing between.
        let sparse = [record(2, 0, Some(20.0), None), record(3, 5, Some(24.0), None)];
        let trace = WeatherTrace::from_records(Path::new("w.csv"), &sparse, 3.0).unwrap();
        assert!(trace.check_period(0.0, 3600.0, 3.0).is_err());
        // Missing from the start: named from its first known row, "from the start of the file".
        let late = [record(2, 0, None, None), record(3, 4, Some(20.0), None), record(4, 5, Some(21.0), None)];
        let trace = WeatherTrace::from_records(Path::new("w.csv"), &late, 3.0).unwrap();
        let err = trace.check_period(0.0, 3600.0, 3.0).unwrap_err().to_string();
        assert!(
            err.starts_with("w.csv: row 3: temperature is missing for 4.0 h (from the start of the file)"),
            "{err}"
        );
        // A quantity with no value at all refuses any run.
        let none = [record(2, 0, None, None), record(3, 1, None, None)];
        let trace = WeatherTrace::from_records(Path::new("w.csv"), &none, 3.0).unwrap();
        let err = trace.check_period(0.0, 60.0, 3.0).unwrap_err().to_string();
        assert_eq!(err, "w.csv: temperature has no value in any row");
        let records = [record(2, 1, Some(20.0), None), record(3, 0, Some(21.0), None)];
        let err = WeatherTrace::from_records(Path::new("w.csv"), &records, 3.0).unwrap_err().to_string();
        assert!(err.starts_with("w.csv: row 3: time 2013-07-01 00:00:00 is not after"), "{err}");
    }
}
