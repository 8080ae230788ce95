//! The home's own clock and climate: where in the weather trace the simulation starts, and the
//! indoor climate advanced through simulated time.

use std::path::PathBuf;

use chrono::NaiveDateTime;
use serde::{Deserialize, Serialize};

use super::climate::{ClimateConfig, ClimateInputs, IndoorClimate};
use super::occupant::OccupantConfig;
use super::weather::WeatherTrace;
use crate::vocab::OutdoorState;

/// Longest step of the climate while inputs are sampled from the weather \[s\]: the solution is
/// exact for constant inputs, and the weather changes hourly.
const CLIMATE_STEP_SECS: f64 = 600.0;

/// The household section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HouseholdConfig {
    /// The weather file (CSV or EPW), relative to the scenario.
    pub weather: PathBuf,
    /// For a CSV weather file: its column mapping (TOML), relative to the scenario.
    #[serde(default)]
    pub weather_mapping: Option<PathBuf>,
    /// The weather file's local time at sim time 0, `YYYY-MM-DDTHH:MM:SS` (default: its first
    /// record).
    #[serde(default)]
    pub start: Option<NaiveDateTime>,
    /// Indoor temperature at sim time 0 \[°C\] (default: the outdoor temperature then).
    #[serde(default)]
    pub initial_indoor_c: Option<f64>,
    /// The indoor climate model.
    #[serde(default)]
    pub climate: ClimateConfig,
    /// How close someone must stand to an object to change it \[m\].
    #[serde(default = "default_reach")]
    pub reach_m: f32,
    /// The person who lives here (none: nobody comes home).
    #[serde(default)]
    pub occupant: Option<OccupantConfig>,
    /// A stretch of missing weather values longer than this \[h\] refuses a run whose period
    /// touches it (every stretch is interpolated; this bounds how far a run may rely on that).
    #[serde(default = "default_max_gap_hours")]
    pub max_gap_hours: f64,
}

fn default_reach() -> f32 {
    0.6
}

fn default_max_gap_hours() -> f64 {
    super::DEFAULT_MAX_GAP_HOURS
}

/// What the climate's inputs are besides the weather, at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HomeInputs {
    /// Openness of the door the house breathes through (0 closed … 1 open).
    pub door_openness: f64,
    /// Whether an air conditioner runs.
    pub ac_on: bool,
    /// Whether the occupant is home.
    pub occupant_home: bool,
}

/// The home's weather and indoor climate on the simulation clock (ground truth).
#[derive(Debug, Clone)]
pub struct Home {
    trace: WeatherTrace,
    /// Seconds from the trace's first record to sim time 0.
    offset_secs: f64,
    climate: IndoorClimate,
    config: ClimateConfig,
    now_secs: f64,
}

impl Home {
    /// A home starting `offset_secs` into `trace`.
    pub fn new(trace: WeatherTrace, offset_secs: f64, initial_indoor_c: Option<f64>, config: ClimateConfig) -> Self {
        let outdoor = trace.at(offset_secs);
        let climate = IndoorClimate {
            temperature_c: initial_indoor_c.unwrap_or(f64::from(outdoor.temperature_c)),
            humidity_pct: f64::from(outdoor.humidity_pct),
        };
        Self { trace, offset_secs, climate, config, now_secs: 0.0 }
    }

    /// The weather's local time at a sim time.
    pub fn local_time(&self, sim_secs: f64) -> NaiveDateTime {
        self.trace.start() + chrono::TimeDelta::milliseconds(((self.offset_secs + sim_secs) * 1000.0) as i64)
    }

    /// Sim seconds the weather covers from sim time 0.
    pub fn covered_secs(&self) -> f64 {
        self.trace.duration_secs() - self.offset_secs
    }

    /// The outdoor state at a sim time.
    pub fn outdoor(&self, sim_secs: f64) -> OutdoorState {
        self.trace.at(self.offset_secs + sim_secs)
    }

    /// The indoor climate now.
    pub fn indoor(&self) -> IndoorClimate {
        self.climate
    }

    /// Advances the indoor climate to `sim_secs` with `inputs` held since the last call, in steps
    /// of at most 10 minutes that each sample the weather at their start.
    pub fn advance_to(&mut self, sim_secs: f64, inputs: HomeInputs) {
        while self.now_secs < sim_secs {
            let dt = (sim_secs - self.now_secs).min(CLIMATE_STEP_SECS);
            let step = ClimateInputs {
                outdoor: self.outdoor(self.now_secs),
                door_openness: inputs.door_openness,
                ac_on: inputs.ac_on,
                occupant_home: inputs.occupant_home,
            };
            self.climate.advance(&step, &self.config, dt);
            self.now_secs += dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::household::WeatherRecord;
    use chrono::NaiveDate;
    use std::path::Path;

    /// A day at a constant 30 °C and 70 %.
    fn constant_trace() -> WeatherTrace {
        let day = NaiveDate::from_ymd_opt(2013, 7, 8).unwrap();
        let records: Vec<WeatherRecord> = (0..24)
            .map(|hour| WeatherRecord {
                row: hour as usize + 2,
                time: day.and_hms_opt(hour, 0, 0).unwrap(),
                temperature_c: Some(30.0),
                humidity_pct: Some(70.0),
                wind_mps: Some(1.0),
                rain_mm: Some(0.0),
            })
            .collect();
        WeatherTrace::from_records(Path::new("constant.csv"), &records, 3.0).unwrap()
    }

    #[test]
    fn the_house_warms_toward_the_outdoors_by_the_closed_form() {
        let mut home = Home::new(constant_trace(), 3600.0, Some(26.0), ClimateConfig::default());
        assert_eq!(home.local_time(0.0).to_string(), "2013-07-08 01:00:00");
        let closed = HomeInputs { door_openness: 0.0, ac_on: false, occupant_home: false };
        // In 10-minute steps over 8 h (one closed time constant): 30 − 4·e^(−1) = 28.5285 °C.
        home.advance_to(8.0 * 3600.0, closed);
        assert!((home.indoor().temperature_c - (30.0 - 4.0 * (-1f64).exp())).abs() < 1e-9);
        // The day has 23 h left after the 01:00 start.
        assert_eq!(home.covered_secs(), 22.0 * 3600.0);
    }
}
