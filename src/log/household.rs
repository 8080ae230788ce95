//! The household on the recording: weather and climate as time series, object states and their
//! changes, and the occupant's comings, goings and walks.

use rapier2d::math::Vector;

use crate::household::{ChangeEvent, IndoorClimate};
use crate::vocab::{ObjectState, OutdoorState};

use super::LogError;
use super::recorder::{Recorder, paths};

/// An object's state as one number for a time-series plot.
fn state_value(state: ObjectState) -> f64 {
    match state {
        ObjectState::Door(door) => f64::from(door.openness()),
        ObjectState::Switch { on } => f64::from(u8::from(on)),
        ObjectState::Thermometer { reading_c } => reading_c,
    }
}

impl Recorder {
    /// The outdoor weather and the indoor climate, as time series.
    pub fn log_climate(&self, outdoor: &OutdoorState, indoor: &IndoorClimate) -> Result<(), LogError> {
        let series = [
            (format!("{}/temperature_c", paths::OUTDOOR), f64::from(outdoor.temperature_c)),
            (format!("{}/humidity_pct", paths::OUTDOOR), f64::from(outdoor.humidity_pct)),
            (format!("{}/wind_mps", paths::OUTDOOR), f64::from(outdoor.wind_mps)),
            (format!("{}/temperature_c", paths::INDOOR), indoor.temperature_c),
            (format!("{}/humidity_pct", paths::INDOOR), indoor.humidity_pct),
        ];
        for (path, value) in &series {
            self.log(path, &rerun::Scalars::single(*value))?;
        }
        if let Some(rain) = outdoor.rain_mm {
            self.log(&format!("{}/rain_mm", paths::OUTDOOR), &rerun::Scalars::single(f64::from(rain)))?;
        }
        Ok(())
    }

    /// The occupant's comfort today so far, a share of 0 … 1.
    pub fn log_comfort(&self, share: f64) -> Result<(), LogError> {
        self.log(paths::COMFORT, &rerun::Scalars::single(share))
    }

    /// An object's state at the current time.
    pub fn log_object_state(&self, object: &str, state: ObjectState) -> Result<(), LogError> {
        self.log(&format!("{}/{object}", paths::OBJECT_STATES), &rerun::Scalars::single(state_value(state)))
    }

    /// A change of an object's state at its own time: the new state and a line in the event log
    /// naming who made it (and, for the occupant, whether their habit asked for it).
    pub fn log_object_change(&self, event: &ChangeEvent, regular: Option<bool>) -> Result<(), LogError> {
        self.set_time(event.time_secs);
        self.log_object_state(&event.object, event.new)?;
        let why = match regular {
            Some(true) => " (habit)",
            Some(false) => " (irregular)",
            None => "",
        };
        let text = format!("{:?} changed {}: {:?} → {:?}{why}", event.actor, event.object, event.old, event.new)
            .to_lowercase();
        self.log(paths::EVENTS, &rerun::TextLog::new(text).with_level(rerun::TextLogLevel::INFO))
    }

    /// The occupant comes home (their body appears) or leaves (it disappears) at `time_secs`.
    pub fn log_occupant_presence(&self, time_secs: f64, present: bool, radius_m: f32) -> Result<(), LogError> {
        self.set_time(time_secs);
        if present {
            self.log(
                paths::OCCUPANT_BODY,
                &rerun::Ellipsoids3D::from_half_sizes([[radius_m, radius_m, 0.85]])
                    .with_centers([[0.0, 0.0, 0.85]])
                    .with_colors([rerun::Color::from_rgb(240, 160, 40)])
                    .with_fill_mode(rerun::components::FillMode::Solid),
            )
        } else {
            self.log(paths::OCCUPANT_BODY, &rerun::Clear::flat())
        }
    }

    /// A stretch of the occupant's positions as columns.
    pub fn log_occupant_track(&self, times_secs: &[f64], positions: &[Vector]) -> Result<(), LogError> {
        if times_secs.is_empty() {
            return Ok(());
        }
        let time = rerun::TimeColumn::new_duration_secs("sim_time", times_secs.iter().copied());
        let transforms = rerun::Transform3D::update_fields()
            .with_many_translation(positions.iter().map(|p| [p.x, p.y, 0.0]))
            .columns_of_unit_batches()
            .map_err(|e| self.fail(e))?;
        self.stream.send_columns(paths::OCCUPANT, [time], transforms).map_err(|e| self.fail(e))
    }

    /// The path of a walk the occupant starts at `time_secs`.
    pub fn log_occupant_path(&self, time_secs: f64, path: &[Vector]) -> Result<(), LogError> {
        self.set_time(time_secs);
        let strip: Vec<[f32; 3]> = path.iter().map(|p| [p.x, p.y, 0.02]).collect();
        self.log(
            paths::OCCUPANT_PATH,
            &rerun::LineStrips3D::new([strip]).with_colors([rerun::Color::from_rgb(240, 160, 40)]).with_radii([0.015]),
        )
    }
}
