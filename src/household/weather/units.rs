//! Units a weather file may use, and their conversion to the ones the simulation uses
//! (°C, %, m/s, mm per hour).

use serde::{Deserialize, Serialize};

/// Temperature units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TemperatureUnit {
    /// Degrees Celsius.
    #[serde(rename = "degC")]
    Celsius,
    /// Degrees Fahrenheit: °C = (°F − 32)·5/9.
    #[serde(rename = "degF")]
    Fahrenheit,
}

/// Wind speed units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpeedUnit {
    /// Metres per second.
    #[serde(rename = "m/s")]
    MetresPerSecond,
    /// Miles per hour: 1 mph = 0.44704 m/s (exact).
    #[serde(rename = "mph")]
    MilesPerHour,
    /// Knots: 1 kn = 1852/3600 m/s (exact).
    #[serde(rename = "knots")]
    Knots,
    /// Kilometres per hour.
    #[serde(rename = "km/h")]
    KilometresPerHour,
}

/// Precipitation depth units (per record interval).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DepthUnit {
    /// Millimetres.
    #[serde(rename = "mm")]
    Millimetres,
    /// Inches: 1 in = 25.4 mm (exact).
    #[serde(rename = "in")]
    Inches,
}

/// Relative humidity units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum HumidityUnit {
    /// Percent, 0..100.
    #[serde(rename = "percent")]
    Percent,
    /// A fraction, 0..1.
    #[serde(rename = "fraction")]
    Fraction,
}

impl TemperatureUnit {
    /// The value in °C.
    ///
    /// ```
    /// # use habitbot::household::TemperatureUnit;
    /// assert!((TemperatureUnit::Fahrenheit.to_celsius(98.6) - 37.0).abs() < 1e-9);
    /// ```
    pub fn to_celsius(self, value: f64) -> f64 {
        match self {
            Self::Celsius => value,
            Self::Fahrenheit => (value - 32.0) * 5.0 / 9.0,
        }
    }
}

impl SpeedUnit {
    /// The value in m/s.
    pub fn to_mps(self, value: f64) -> f64 {
        match self {
            Self::MetresPerSecond => value,
            Self::MilesPerHour => value * 0.44704,
            Self::Knots => value * 1852.0 / 3600.0,
            Self::KilometresPerHour => value / 3.6,
        }
    }
}

impl DepthUnit {
    /// The value in mm.
    pub fn to_mm(self, value: f64) -> f64 {
        match self {
            Self::Millimetres => value,
            Self::Inches => value * 25.4,
        }
    }
}

impl HumidityUnit {
    /// The value in percent.
    pub fn to_percent(self, value: f64) -> f64 {
        match self {
            Self::Percent => value,
            Self::Fraction => value * 100.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_by_their_definitions() {
        assert_eq!(TemperatureUnit::Fahrenheit.to_celsius(32.0), 0.0);
        assert!((TemperatureUnit::Fahrenheit.to_celsius(212.0) - 100.0).abs() < 1e-12);
        assert!((SpeedUnit::MilesPerHour.to_mps(10.0) - 4.4704).abs() < 1e-12);
        assert!((SpeedUnit::Knots.to_mps(1.0) - 0.514_444).abs() < 1e-6);
        assert!((SpeedUnit::KilometresPerHour.to_mps(36.0) - 10.0).abs() < 1e-12);
        assert!((DepthUnit::Inches.to_mm(0.1) - 2.54).abs() < 1e-12);
        assert_eq!(HumidityUnit::Fraction.to_percent(0.5), 50.0);
    }
}
