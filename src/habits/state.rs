//! The home as the robot believes it to be at each patrol: one number per state dimension.
//!
//! The dimensions are those the observation log has: the four weather cues of the feed (outdoor
//! temperature, humidity, wind, rain) and one per object — a door's or a switch's setting as a
//! level (door closed 0, half open 1, open 2; switch off 0, on 1) and a thermometer's reading in
//! °C. An object not seen on a patrol keeps the value it was last seen with: that is what the
//! robot believes. Patrols before every dimension has been seen once have no view.

use serde::{Deserialize, Serialize};

use crate::obslog::{ObservationRecord, Percept};
use crate::vocab::{DoorState, switch_text};

/// What a dimension holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DimensionKind {
    /// A weather cue from the feed.
    Weather,
    /// An instrument's reading (a thermometer's °C).
    Reading,
    /// A door's setting: closed 0, half open 1, open 2.
    Door,
    /// A switch's setting: off 0, on 1.
    Switch,
}

impl DimensionKind {
    /// Whether someone sets it (a door or a switch) rather than it being a cue.
    pub fn is_setting(self) -> bool {
        matches!(self, Self::Door | Self::Switch)
    }

    /// The number of levels of a setting (0 for a cue).
    pub fn levels(self) -> usize {
        match self {
            Self::Door => 3,
            Self::Switch => 2,
            Self::Weather | Self::Reading => 0,
        }
    }

    /// The name of a setting's level, as the log writes the state (empty for a cue).
    pub fn level_name(self, level: usize) -> &'static str {
        match self {
            Self::Door => DoorState::from_level(level).text(),
            Self::Switch => switch_text(level >= 1),
            Self::Weather | Self::Reading => "",
        }
    }
}

/// One state dimension.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dimension {
    /// The log's column name (`outdoor_c`, an object's name).
    pub name: String,
    /// What it holds.
    pub kind: DimensionKind,
}

/// The weather columns, in the log's order.
const WEATHER: [&str; 4] = ["outdoor_c", "humidity_pct", "wind_mps", "rain_mm"];

/// The robot's belief at one patrol.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The log row it comes from.
    pub row: usize,
    /// When the patrol started \[s\].
    pub time_secs: f64,
    /// One value per dimension.
    pub values: Vec<f64>,
    /// Whether the occupant was seen on this patrol.
    pub occupant_seen: bool,
    /// What the robot itself set after this patrol's looks: (dimension, level).
    pub robot_set: Vec<(usize, usize)>,
}

impl View {
    /// The home as the robot left it after this patrol: the belief with its own changes made.
    pub fn left_as(&self) -> Vec<f64> {
        let mut values = self.values.clone();
        for &(d, level) in &self.robot_set {
            values[d] = level as f64;
        }
        values
    }
}

/// The dimensions a log has: each weather cue the feed gave at least once, each object whose
/// kind a percept showed.
pub fn dimensions(names: &[String], records: &[ObservationRecord]) -> Vec<Dimension> {
    let mut dims = Vec::new();
    for (i, name) in WEATHER.iter().enumerate() {
        if records.iter().any(|r| weather_value(r, i).is_some()) {
            dims.push(Dimension { name: (*name).to_string(), kind: DimensionKind::Weather });
        }
    }
    for (k, name) in names.iter().enumerate() {
        let kind = records.iter().find_map(|r| r.objects.get(k).and_then(|(_, p)| p.as_ref())).map(|p| match p {
            Percept::Door { .. } => DimensionKind::Door,
            Percept::Switch { .. } => DimensionKind::Switch,
            Percept::Thermometer { .. } => DimensionKind::Reading,
        });
        if let Some(kind) = kind {
            dims.push(Dimension { name: name.clone(), kind });
        }
    }
    dims
}

/// Tracks the belief over the patrols of a log (or of several logs of one home, in order).
#[derive(Debug, Clone, Default)]
pub struct Belief {
    current: Vec<Option<f64>>,
}

impl Belief {
    /// Updates the belief with a patrol's record; its view once every dimension is known.
    pub fn update(
        &mut self,
        dims: &[Dimension],
        names: &[String],
        row: usize,
        record: &ObservationRecord,
    ) -> Option<View> {
        self.current.resize(dims.len(), None);
        for (slot, dim) in self.current.iter_mut().zip(dims) {
            let seen = match dim.kind {
                DimensionKind::Weather => {
                    WEATHER.iter().position(|w| *w == dim.name).and_then(|i| weather_value(record, i))
                }
                _ => names
                    .iter()
                    .position(|n| *n == dim.name)
                    .and_then(|k| record.objects.get(k))
                    .and_then(|(_, p)| p.as_ref())
                    .and_then(|p| percept_value(dim.kind, p)),
            };
            if seen.is_some() {
                *slot = seen;
            }
        }
        let values: Option<Vec<f64>> = self.current.iter().copied().collect();
        let robot_set: Vec<(usize, usize)> = record
            .robot_changes
            .iter()
            .filter_map(|(object, state)| {
                let d = dims.iter().position(|dim| dim.name == *object && dim.kind.is_setting())?;
                let level = (0..dims[d].kind.levels()).find(|&l| dims[d].kind.level_name(l) == state)?;
                Some((d, level))
            })
            .collect();
        // Until it looks again, the robot takes what it set to be as it left it.
        for &(d, level) in &robot_set {
            self.current[d] = Some(level as f64);
        }
        values.map(|values| View {
            row,
            time_secs: record.time_secs,
            values,
            occupant_seen: record.occupant.is_some(),
            robot_set,
        })
    }
}

impl Belief {
    /// Whether dimension `d` has been seen.
    pub fn is_known(&self, d: usize) -> bool {
        self.current.get(d).is_some_and(Option::is_some)
    }

    /// The belief's values, with `typical` standing in for dimensions never seen yet.
    pub fn values_or(&self, typical: &[f64]) -> Vec<f64> {
        typical.iter().enumerate().map(|(d, t)| self.current.get(d).copied().flatten().unwrap_or(*t)).collect()
    }
}

/// The views of a whole log, in row order (patrols before everything was known have none).
pub fn views(dims: &[Dimension], names: &[String], records: &[ObservationRecord]) -> Vec<View> {
    let mut belief = Belief::default();
    records.iter().enumerate().filter_map(|(row, record)| belief.update(dims, names, row, record)).collect()
}

/// The value of a percept in a dimension of `kind` (none if the percept is of another kind).
fn percept_value(kind: DimensionKind, percept: &Percept) -> Option<f64> {
    match (kind, percept) {
        (DimensionKind::Door, Percept::Door { state, .. }) => Some(state.level() as f64),
        (DimensionKind::Switch, Percept::Switch { on, .. }) => Some(f64::from(u8::from(*on))),
        (DimensionKind::Reading, Percept::Thermometer { reading_c, .. }) => Some(f64::from(*reading_c)),
        _ => None,
    }
}

/// The `i`-th weather cue of a record, if the feed gave it.
fn weather_value(record: &ObservationRecord, i: usize) -> Option<f64> {
    let outdoor = record.outdoor.as_ref()?;
    let value = match i {
        0 => Some(outdoor.temperature_c),
        1 => Some(outdoor.humidity_pct),
        2 => Some(outdoor.wind_mps),
        _ => outdoor.rain_mm,
    };
    value.map(f64::from)
}

/// Per-dimension mean and spread over a set of views, to compare cues across dimensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scale {
    /// Mean of each dimension.
    pub mean: Vec<f64>,
    /// Standard deviation of each (1 where a dimension never varies).
    pub std: Vec<f64>,
    /// Median of each: the typical value, taken for a dimension the robot has not seen yet.
    #[serde(default)]
    pub median: Vec<f64>,
}

impl Scale {
    /// The scale of `views` (each of `dims` values).
    pub fn of(dims: usize, views: &[View]) -> Self {
        let n = views.len().max(1) as f64;
        let mean: Vec<f64> = (0..dims).map(|d| views.iter().map(|v| v.values[d]).sum::<f64>() / n).collect();
        let std = (0..dims)
            .map(|d| {
                let var = views.iter().map(|v| (v.values[d] - mean[d]).powi(2)).sum::<f64>() / n;
                if var > 1e-12 { var.sqrt() } else { 1.0 }
            })
            .collect();
        let median = (0..dims)
            .map(|d| {
                let mut values: Vec<f64> = views.iter().map(|v| v.values[d]).collect();
                values.sort_by(f64::total_cmp);
                values.get(values.len() / 2).copied().unwrap_or(0.0)
            })
            .collect();
        Self { mean, std, median }
    }

    /// `values` in standard units.
    pub fn normalise(&self, values: &[f64]) -> Vec<f64> {
        values.iter().zip(self.mean.iter().zip(&self.std)).map(|(v, (m, s))| (v - m) / s).collect()
    }
}
