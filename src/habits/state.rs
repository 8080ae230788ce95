//! The home as the robot believes it to be at each patrol: one number per state dimension.
//!
//! The dimensions are those the observation log has: each weather cue it gives (outdoor
//! temperature, humidity, wind, rain — each on its own), each of a home's own `cue:` columns,
//! the cues derived from the row itself (the time of day, weekday or weekend, whether the
//! occupant was seen: [`DerivedCues`]) and one per object — a door's or a switch's setting as a
//! level (door closed 0, half open 1, open 2; switch off 0, on 1) and a thermometer's reading in
//! °C. A dimension not given on a row keeps the value it last had: that is what the robot
//! believes. Rows before every dimension has been given once have no view.

use std::f64::consts::TAU;

use chrono::{Datelike, Weekday};
use serde::{Deserialize, Serialize};

use crate::obslog::{ObservationRecord, Percept, Weather};
use crate::vocab::{DERIVED_CUES, DoorState, hour_of_day, switch_text};

/// Which cues are derived from each row besides those it logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DerivedCues {
    /// The local time of day, as the two cues `time_of_day_sin` and `time_of_day_cos` (the
    /// hour on the unit circle, so 23:30 is next to 00:30).
    pub time_of_day: bool,
    /// `weekend`: 1 on Saturday and Sunday, 0 on weekdays.
    pub weekday: bool,
    /// `occupant_seen`: 1 when the row saw the occupant, else 0 (for a log that shows both).
    pub presence: bool,
    /// Keep only those of the derived cues above that predict the occupant's behaviour: each
    /// choice is learned from the log's first three quarters and scored on the last
    /// ([`super::learn`]).
    pub select: bool,
}

impl Default for DerivedCues {
    fn default() -> Self {
        Self { time_of_day: true, weekday: true, presence: true, select: true }
    }
}

/// The derived cues' names ([`DERIVED_CUES`]).
const TIME_OF_DAY: [&str; 2] = [DERIVED_CUES[0], DERIVED_CUES[1]];
const WEEKEND: &str = DERIVED_CUES[2];
const PRESENCE: &str = DERIVED_CUES[3];

/// What a dimension holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DimensionKind {
    /// A weather cue from the feed.
    Weather,
    /// A cue of the home's own, a `cue:<name>` column.
    Cue,
    /// A cue derived from the row: the time of day, the weekend, presence.
    Derived,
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
            Self::Weather | Self::Cue | Self::Derived | Self::Reading => 0,
        }
    }

    /// The name of a setting's level, as the log writes the state (empty for a cue).
    pub fn level_name(self, level: usize) -> &'static str {
        match self {
            Self::Door => DoorState::from_level(level).text(),
            Self::Switch => switch_text(level >= 1),
            Self::Weather | Self::Cue | Self::Derived | Self::Reading => "",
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
const WEATHER: [&str; 4] = Weather::COLUMNS;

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

    /// The settings of `dims` the occupant changed between this patrol, as the robot left it,
    /// and `next`: (dimension, level), in order of dimension.
    pub fn occupant_changes(&self, next: &View, dims: &[Dimension]) -> Vec<(usize, usize)> {
        let left = self.left_as();
        (0..dims.len())
            .filter(|&d| dims[d].kind.is_setting() && left[d] != next.values[d])
            .map(|d| (d, next.values[d] as usize))
            .collect()
    }
}

/// The dimensions a log has: each weather cue and `cue:` column given at least once, the
/// derived cues `derived` asks for that the log can give (the clock's need `local_time`), each
/// object whose kind a percept showed.
pub fn dimensions(names: &[String], records: &[ObservationRecord], derived: &DerivedCues) -> Vec<Dimension> {
    let mut dims = Vec::new();
    let mut cue = |name: &str, kind: DimensionKind| dims.push(Dimension { name: name.to_string(), kind });
    for (i, name) in WEATHER.iter().enumerate() {
        if records.iter().any(|r| r.weather.value(i).is_some()) {
            cue(name, DimensionKind::Weather);
        }
    }
    for name in cue_columns(records) {
        if records.iter().any(|r| own_cue(r, &name).is_some()) {
            cue(&name, DimensionKind::Cue);
        }
    }
    let clock = records.iter().any(|r| r.local_time.is_some());
    if derived.time_of_day && clock {
        TIME_OF_DAY.iter().for_each(|name| cue(name, DimensionKind::Derived));
    }
    if derived.weekday && clock {
        cue(WEEKEND, DimensionKind::Derived);
    }
    if derived.presence && records.iter().any(|r| r.occupant.is_some()) && records.iter().any(|r| r.occupant.is_none())
    {
        cue(PRESENCE, DimensionKind::Derived);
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

/// What a log lacks for learning, in words: each weather, `cue:` or object column that gave
/// none of the log's dimensions `dims` ([`dimensions`]), and each derived cue asked for that it
/// cannot give.
pub fn missing(
    names: &[String],
    records: &[ObservationRecord],
    derived: &DerivedCues,
    dims: &[Dimension],
) -> Vec<String> {
    let absent = |name: &str| !dims.iter().any(|d| d.name == name);
    let mut missing = Vec::new();
    for name in WEATHER.iter().filter(|n| absent(n)) {
        missing.push(format!("{name}: no value in any row; learned without it"));
    }
    for name in cue_columns(records).into_iter().filter(|n| absent(n)) {
        missing.push(format!("cue:{name}: no value in any row; learned without it"));
    }
    for name in names.iter().filter(|n| absent(n)) {
        missing.push(format!("{name}: never seen; learned without it"));
    }
    let clock = records.iter().any(|r| r.local_time.is_some());
    if (derived.time_of_day || derived.weekday) && !clock {
        missing.push("local_time: no value in any row; no time of day or weekend cue".to_string());
    }
    if derived.presence && !records.iter().any(|r| r.occupant.is_some()) {
        missing.push("occupant_seen: the occupant is never seen; no presence cue".to_string());
    } else if derived.presence && records.iter().all(|r| r.occupant.is_some()) {
        missing.push("occupant_seen: the occupant is seen in every row; no presence cue".to_string());
    }
    missing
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
                    WEATHER.iter().position(|w| *w == dim.name).and_then(|i| record.weather.value(i)).map(f64::from)
                }
                DimensionKind::Cue => own_cue(record, &dim.name),
                DimensionKind::Derived => derived_value(record, &dim.name),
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

/// The names of the `cue:` columns of a log, in column order.
pub fn cue_columns(records: &[ObservationRecord]) -> Vec<String> {
    records.first().map(|r| r.cues.iter().map(|(name, _)| name.clone()).collect()).unwrap_or_default()
}

/// A record's value of its `cue:<name>` column.
fn own_cue(record: &ObservationRecord, name: &str) -> Option<f64> {
    record.cues.iter().find(|(n, _)| n == name).and_then(|(_, v)| *v)
}

/// A derived cue of a record (none for the clock's without a local time).
fn derived_value(record: &ObservationRecord, name: &str) -> Option<f64> {
    match name {
        PRESENCE => Some(f64::from(u8::from(record.occupant.is_some()))),
        WEEKEND => record.local_time.map(|t| f64::from(u8::from(matches!(t.weekday(), Weekday::Sat | Weekday::Sun)))),
        _ if name == TIME_OF_DAY[0] => record.local_time.map(|t| (TAU * hour_of_day(t) / 24.0).sin()),
        _ if name == TIME_OF_DAY[1] => record.local_time.map(|t| (TAU * hour_of_day(t) / 24.0).cos()),
        _ => None,
    }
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
