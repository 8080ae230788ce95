//! The indoor climate: temperature and humidity relaxing toward the outdoors, faster with the
//! door open, pulled toward the air conditioner's set point while it runs, warmed by the occupant.
//!
//! Between events (a door opened, the AC switched, the occupant arriving) every coefficient is
//! constant, so both quantities follow a linear first-order equation
//!
//!   dT/dt = g·(T_out − T) + a·(T_ac − T)/τ_ac + q,   g = g_closed + o·(g_open − g_closed),
//!
//! with o the door's openness (0 closed, ½ half open, 1 open), g = 1/τ the envelope's
//! conductance [1/h], a = 1 while the AC runs, and q the occupant's heat gain [°C/h] while home.
//! Humidity H follows the same form toward H_out and the AC's dehumidified H_ac, without q.
//! Written dT/dt = λ·(T_∞ − T), its exact solution over a step Δt is
//!
//!   T(t + Δt) = T_∞ + (T(t) − T_∞)·e^(−λ·Δt),   λ = g + a/τ_ac,   T_∞ = (g·T_out + a·T_ac/τ_ac + q)/λ,
//!
//! which [`IndoorClimate::advance`] applies: exact for any step, so a 30-minute skip between
//! patrols is as accurate as a thousand small steps and can never overshoot.

use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, non_negative, positive, within};
use crate::vocab::OutdoorState;

/// Climate parameters. Defaults are typical of a small house: an envelope time constant of 8 h
/// closed and 1 h with the door wide open, and a split AC that pulls toward 24 °C / 50 % with a
/// 30 min time constant; a person adds about 0.3 °C/h to a closed room.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClimateConfig {
    /// Envelope time constant with the door closed \[h\].
    pub closed_time_constant_h: f64,
    /// Envelope time constant with the door fully open \[h\].
    pub open_time_constant_h: f64,
    /// AC set point \[°C\].
    pub ac_setpoint_c: f64,
    /// Humidity the AC dries the air toward \[%\].
    pub ac_humidity_pct: f64,
    /// AC time constant \[h\].
    pub ac_time_constant_h: f64,
    /// Heat gain from the occupant while home \[°C/h\].
    pub occupant_gain_c_per_h: f64,
}

impl Default for ClimateConfig {
    fn default() -> Self {
        Self {
            closed_time_constant_h: 8.0,
            open_time_constant_h: 1.0,
            ac_setpoint_c: 24.0,
            ac_humidity_pct: 50.0,
            ac_time_constant_h: 0.5,
            occupant_gain_c_per_h: 0.3,
        }
    }
}

/// What the indoor climate depends on during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClimateInputs {
    /// The outdoor state.
    pub outdoor: OutdoorState,
    /// The door's openness: 0 closed, 0.5 half open, 1 open.
    pub door_openness: f64,
    /// Whether any air conditioner runs.
    pub ac_on: bool,
    /// Whether the occupant is home.
    pub occupant_home: bool,
}

/// Indoor temperature and humidity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IndoorClimate {
    /// Air temperature \[°C\].
    pub temperature_c: f64,
    /// Relative humidity \[%\].
    pub humidity_pct: f64,
}

impl IndoorClimate {
    /// Advances by `dt_secs` with the inputs held constant, by the exact solution.
    pub fn advance(&mut self, inputs: &ClimateInputs, config: &ClimateConfig, dt_secs: f64) {
        let hours = dt_secs / 3600.0;
        let g_closed = 1.0 / config.closed_time_constant_h;
        let g_open = 1.0 / config.open_time_constant_h;
        let g = g_closed + inputs.door_openness.clamp(0.0, 1.0) * (g_open - g_closed);
        let ac = if inputs.ac_on { 1.0 / config.ac_time_constant_h } else { 0.0 };
        let rate = g + ac;
        let decay = (-rate * hours).exp();
        let gain = if inputs.occupant_home { config.occupant_gain_c_per_h } else { 0.0 };
        let outdoor = &inputs.outdoor;
        let t_inf = (g * f64::from(outdoor.temperature_c) + ac * config.ac_setpoint_c + gain) / rate;
        let h_inf = (g * f64::from(outdoor.humidity_pct) + ac * config.ac_humidity_pct) / rate;
        self.temperature_c = t_inf + (self.temperature_c - t_inf) * decay;
        self.humidity_pct = (h_inf + (self.humidity_pct - h_inf) * decay).clamp(0.0, 100.0);
    }
}

impl ClimateConfig {
    /// Checks the model's numbers, naming the field within `climate`: time constants above 0,
    /// the AC's setpoint and humidity plausible, the occupant's gain not negative.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        positive("closed_time_constant_h", self.closed_time_constant_h)?;
        positive("open_time_constant_h", self.open_time_constant_h)?;
        positive("ac_time_constant_h", self.ac_time_constant_h)?;
        within("ac_setpoint_c", self.ac_setpoint_c, 5.0, 40.0)?;
        within("ac_humidity_pct", self.ac_humidity_pct, 0.0, 100.0)?;
        non_negative("occupant_gain_c_per_h", self.occupant_gain_c_per_h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outdoor(temperature_c: f32, humidity_pct: f32) -> OutdoorState {
        OutdoorState { temperature_c, humidity_pct, wind_mps: 2.0, rain_mm: Some(0.0) }
    }

    fn inputs(door_openness: f64, ac_on: bool, occupant_home: bool) -> ClimateInputs {
        ClimateInputs { outdoor: outdoor(32.0, 80.0), door_openness, ac_on, occupant_home }
    }

    #[test]
    fn closed_house_approaches_outdoors_exponentially() {
        let config = ClimateConfig::default();
        let mut climate = IndoorClimate { temperature_c: 24.0, humidity_pct: 50.0 };
        // After one time constant (8 h) a closed, empty house has closed 1 − 1/e of the gap:
        // 32 − 8·e^(−1) = 29.0570 °C.
        climate.advance(&inputs(0.0, false, false), &config, 8.0 * 3600.0);
        assert!((climate.temperature_c - (32.0 - 8.0 * (-1f64).exp())).abs() < 1e-9);
        assert!((climate.humidity_pct - (80.0 - 30.0 * (-1f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn one_big_step_equals_many_small_ones() {
        let config = ClimateConfig::default();
        let step = inputs(0.5, false, true);
        let mut once = IndoorClimate { temperature_c: 20.0, humidity_pct: 40.0 };
        once.advance(&step, &config, 1800.0);
        let mut often = IndoorClimate { temperature_c: 20.0, humidity_pct: 40.0 };
        for _ in 0..1800 {
            often.advance(&step, &config, 1.0);
        }
        assert!((once.temperature_c - often.temperature_c).abs() < 1e-9);
    }

    #[test]
    fn the_ac_reaches_its_steady_state_and_never_overshoots() {
        let config = ClimateConfig::default();
        // Closed door, AC on, nobody home: T_∞ = (32/8 + 24/0.5)/(1/8 + 1/0.5) = 52/2.125 =
        // 24.4706 °C; H_∞ = (80/8 + 50/0.5)/2.125 = 51.7647 %.
        let mut climate = IndoorClimate { temperature_c: 30.0, humidity_pct: 80.0 };
        let mut previous = climate.temperature_c;
        for _ in 0..48 {
            climate.advance(&inputs(0.0, true, false), &config, 1800.0);
            assert!(climate.temperature_c <= previous && climate.temperature_c >= 24.4705);
            previous = climate.temperature_c;
        }
        assert!((climate.temperature_c - 52.0 / 2.125).abs() < 1e-6);
        assert!((climate.humidity_pct - 110.0 / 2.125).abs() < 1e-6);
    }

    #[test]
    fn an_open_door_couples_the_house_to_the_outdoors_faster() {
        let config = ClimateConfig::default();
        let mut open = IndoorClimate { temperature_c: 24.0, humidity_pct: 50.0 };
        let mut closed = open;
        open.advance(&inputs(1.0, false, false), &config, 3600.0);
        closed.advance(&inputs(0.0, false, false), &config, 3600.0);
        // Open: τ = 1 h, 32 − 8/e = 29.057 °C in one hour; closed: 32 − 8·e^(−1/8) = 24.940 °C.
        assert!((open.temperature_c - (32.0 - 8.0 * (-1f64).exp())).abs() < 1e-9);
        assert!((closed.temperature_c - (32.0 - 8.0 * (-0.125f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn the_occupant_warms_a_closed_house_above_the_outdoors() {
        let config = ClimateConfig::default();
        let mut climate = IndoorClimate { temperature_c: 32.0, humidity_pct: 80.0 };
        climate.advance(&inputs(0.0, false, true), &config, 1000.0 * 3600.0);
        // Steady state: T_out + q·τ = 32 + 0.3·8 = 34.4 °C.
        assert!((climate.temperature_c - 34.4).abs() < 1e-6);
    }
}
