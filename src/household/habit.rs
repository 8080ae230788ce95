//! The occupant's hidden habit: a comfort rule over the cues, and the ground-truth oracle built
//! on it.
//!
//! A habit is an ordered list of rules, each "when these cues hold, this object should be in
//! this state". For each object the first rule whose condition holds says what the occupant
//! wants; when none holds they do not care about that object. The cues are what the paper's
//! robot could know too: the outdoor temperature, humidity, wind and rain from a weather feed,
//! and the indoor temperature a thermometer shows. Between an "on above 27 °C" and an "off below
//! 24.5 °C" rule lies a band where the occupant leaves the switch as it is, which is what makes
//! the AC cycle like a real one.
//!
//! The oracle ([`Habit::verdict`]) answers, for any full home state, whether it is agreeable to
//! the occupant and what they would change. It is for the simulated occupant and for scoring;
//! the robot never reads it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::toml_error::describe_toml_error;
use crate::vocab::{DoorState, ObjectKind, ObjectState, OutdoorState};

/// What is wrong with a habit file.
#[derive(Debug, thiserror::Error)]
pub enum HabitError {
    /// The file could not be read.
    #[error("{}: cannot read: {error}", file.display())]
    Read {
        /// The habit file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// Not valid TOML for a habit.
    #[error("{}: {message}", file.display())]
    Parse {
        /// The habit file.
        file: PathBuf,
        /// The parser's message with the line.
        message: String,
    },
    /// A rule names an object the scenario does not have, or a state the object cannot take.
    #[error("{}: {field} {problem}", file.display())]
    Field {
        /// The habit file.
        file: PathBuf,
        /// The field (`rules\[2\].set`).
        field: String,
        /// What is wrong.
        problem: String,
    },
}

/// What the occupant reacts to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cues {
    /// The weather outside.
    pub outdoor: OutdoorState,
    /// The indoor temperature, as a thermometer shows it \[°C\].
    pub indoor_c: f64,
    /// The local hour of the day, 0 … 24 (none without a clock).
    pub hour: Option<f64>,
    /// Whether the occupant is at home (none: not known).
    pub home: Option<bool>,
}

/// A full home state: the cues and every object's state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HomeState {
    /// Weather and indoor temperature.
    pub cues: Cues,
    /// Each object's state, by name.
    pub objects: BTreeMap<String, ObjectState>,
}

/// An open interval: the value must lie above `above` and below `below` (either may be absent).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Lower bound, exclusive.
    #[serde(default)]
    pub above: Option<f64>,
    /// Upper bound, exclusive.
    #[serde(default)]
    pub below: Option<f64>,
}

impl Range {
    fn holds(&self, value: f64) -> bool {
        self.above.is_none_or(|a| value > a) && self.below.is_none_or(|b| value < b)
    }

    /// As [`Self::holds`], but on a 24-hour clock: `above` past `below` wraps around midnight.
    fn holds_on_clock(&self, hour: f64) -> bool {
        match (self.above, self.below) {
            (Some(a), Some(b)) if a > b => hour > a || hour < b,
            _ => self.holds(hour),
        }
    }
}

/// A conjunction of ranges over the cues; an empty condition always holds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Condition {
    /// Outdoor temperature \[°C\].
    pub outdoor_c: Option<Range>,
    /// Outdoor relative humidity \[%\].
    pub humidity_pct: Option<Range>,
    /// Wind speed \[m/s\].
    pub wind_mps: Option<Range>,
    /// Precipitation of the current weather record \[mm\]; never holds when the weather file
    /// does not observe rain.
    pub rain_mm: Option<Range>,
    /// Indoor temperature \[°C\].
    pub indoor_c: Option<Range>,
    /// The local hour of the day, 0 … 24; a range whose `above` is past its `below` runs across
    /// midnight (`{ above = 22, below = 7 }`: from 22:00 to 07:00).
    pub hour: Option<Range>,
    /// Whether the occupant is at home (they act only then; for the oracle, a rule with
    /// `home = true` does not hold while they are away, so what it sets is not wanted then).
    pub home: Option<bool>,
}

impl Condition {
    /// The cues the condition reads: `outdoor_c`, `humidity_pct`, `wind_mps`, `rain_mm`,
    /// `indoor_c`.
    pub fn cues(&self) -> Vec<&'static str> {
        let ranges = [
            ("outdoor_c", &self.outdoor_c),
            ("humidity_pct", &self.humidity_pct),
            ("wind_mps", &self.wind_mps),
            ("rain_mm", &self.rain_mm),
            ("indoor_c", &self.indoor_c),
            ("hour", &self.hour),
        ];
        let mut read: Vec<&'static str> =
            ranges.into_iter().filter(|(_, r)| r.is_some()).map(|(name, _)| name).collect();
        if self.home.is_some() {
            read.push("home");
        }
        read
    }

    /// Whether every range of the condition holds for `cues`.
    pub fn holds(&self, cues: &Cues) -> bool {
        let outdoor = &cues.outdoor;
        let check = |range: &Option<Range>, value: Option<f64>| match (range, value) {
            (None, _) => true,
            (Some(range), Some(value)) => range.holds(value),
            (Some(_), None) => false,
        };
        check(&self.outdoor_c, Some(f64::from(outdoor.temperature_c)))
            && check(&self.humidity_pct, Some(f64::from(outdoor.humidity_pct)))
            && check(&self.wind_mps, Some(f64::from(outdoor.wind_mps)))
            && check(&self.rain_mm, outdoor.rain_mm.map(f64::from))
            && check(&self.indoor_c, Some(cues.indoor_c))
            && self.hour.is_none_or(|range| cues.hour.is_some_and(|h| range.holds_on_clock(h)))
            && self.home.is_none_or(|home| cues.home == Some(home))
    }
}

/// A state as a habit file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StateName {
    /// A switch on.
    On,
    /// A switch off.
    Off,
    /// A door closed.
    Closed,
    /// A door half open.
    HalfOpen,
    /// A door open.
    Open,
}

impl StateName {
    /// The state for an object of `kind`, if it can take it.
    fn for_kind(self, kind: ObjectKind) -> Option<ObjectState> {
        match (kind, self) {
            (ObjectKind::AcSwitch, Self::On) => Some(ObjectState::Switch { on: true }),
            (ObjectKind::AcSwitch, Self::Off) => Some(ObjectState::Switch { on: false }),
            (ObjectKind::Door, Self::Closed) => Some(ObjectState::Door(DoorState::Closed)),
            (ObjectKind::Door, Self::HalfOpen) => Some(ObjectState::Door(DoorState::HalfOpen)),
            (ObjectKind::Door, Self::Open) => Some(ObjectState::Door(DoorState::Open)),
            _ => None,
        }
    }
}

/// One rule as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSpec {
    /// The object's name in the scenario.
    pub object: String,
    /// The state the occupant wants it in.
    pub set: StateName,
    /// When.
    #[serde(default)]
    pub when: Condition,
}

/// A habit file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HabitFile {
    /// A short name for summaries.
    pub name: String,
    /// What kind of person this is, in words.
    #[serde(default)]
    pub description: String,
    /// The rules, in priority order.
    pub rules: Vec<RuleSpec>,
}

/// One rule, checked against the scenario's objects.
#[derive(Debug, Clone, PartialEq)]
struct Rule {
    object: String,
    state: ObjectState,
    when: Condition,
}

/// What the occupant makes of a home state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Verdict {
    /// The changes they would make, by object name, in name order; empty when agreeable.
    pub changes: Vec<(String, ObjectState)>,
}

impl Verdict {
    /// Whether the occupant would leave the home as it is.
    pub fn agreeable(&self) -> bool {
        self.changes.is_empty()
    }
}

/// A habit, its rules checked against the objects of a home.
#[derive(Debug, Clone, PartialEq)]
pub struct Habit {
    /// Its name.
    pub name: String,
    rules: Vec<Rule>,
}

impl Habit {
    /// Reads a habit file for a home with `objects` (name, kind).
    pub fn load(path: &Path, objects: &[(String, ObjectKind)]) -> Result<Self, HabitError> {
        let text =
            std::fs::read_to_string(path).map_err(|error| HabitError::Read { file: path.to_path_buf(), error })?;
        let file: HabitFile = toml::from_str(&text)
            .map_err(|e| HabitError::Parse { file: path.to_path_buf(), message: describe_toml_error(&e, &text) })?;
        Self::from_file(file, path, objects)
    }

    /// Checks a parsed habit against the home's objects; `path` names the file in errors.
    pub fn from_file(file: HabitFile, path: &Path, objects: &[(String, ObjectKind)]) -> Result<Self, HabitError> {
        let bad = |field: String, problem: String| HabitError::Field { file: path.to_path_buf(), field, problem };
        let mut rules = Vec::with_capacity(file.rules.len());
        for (i, spec) in file.rules.into_iter().enumerate() {
            let Some(&(_, kind)) = objects.iter().find(|(name, _)| *name == spec.object) else {
                let names: Vec<&str> = objects.iter().map(|(name, _)| name.as_str()).collect();
                return Err(bad(
                    format!("rules[{i}].object"),
                    format!("\"{}\" is not an object of the scenario ({})", spec.object, names.join(", ")),
                ));
            };
            let Some(state) = spec.set.for_kind(kind) else {
                return Err(bad(format!("rules[{i}].set"), format!("{:?} is not a state of a {kind:?}", spec.set)));
            };
            rules.push(Rule { object: spec.object, state, when: spec.when });
        }
        Ok(Self { name: file.name, rules })
    }

    /// What the occupant wants each object they care about to be, given the cues: for each
    /// object, the state of the first rule that holds.
    pub fn wanted(&self, cues: &Cues) -> BTreeMap<&str, ObjectState> {
        let mut wanted = BTreeMap::new();
        for rule in &self.rules {
            if !wanted.contains_key(rule.object.as_str()) && rule.when.holds(cues) {
                wanted.insert(rule.object.as_str(), rule.state);
            }
        }
        wanted
    }

    /// The cues any rule for `object` reads (see [`Condition::cues`]), each once.
    pub fn cues_for(&self, object: &str) -> Vec<&'static str> {
        let mut cues: Vec<&'static str> =
            self.rules.iter().filter(|r| r.object == object).flat_map(|r| r.when.cues()).collect();
        cues.sort_unstable();
        cues.dedup();
        cues
    }

    /// The oracle: what the occupant would change in `state` (nothing if it is agreeable).
    pub fn verdict(&self, state: &HomeState) -> Verdict {
        let changes = self
            .wanted(&state.cues)
            .into_iter()
            .filter(|(object, want)| state.objects.get(*object).is_some_and(|now| now != want))
            .map(|(object, want)| (object.to_string(), want))
            .collect();
        Verdict { changes }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HABIT: &str = r#"
        name = "test"
        [[rules]]
        object = "door"
        set = "closed"
        when = { rain_mm = { above = 0.0 } }
        [[rules]]
        object = "door"
        set = "open"
        when = { outdoor_c = { above = 18.0, below = 27.0 }, wind_mps = { below = 6.0 } }
        [[rules]]
        object = "ac"
        set = "on"
        when = { indoor_c = { above = 27.0 } }
        [[rules]]
        object = "ac"
        set = "off"
        when = { indoor_c = { below = 24.5 } }
    "#;

    fn objects() -> Vec<(String, ObjectKind)> {
        vec![("door".into(), ObjectKind::Door), ("ac".into(), ObjectKind::AcSwitch)]
    }

    fn habit() -> Habit {
        Habit::from_file(toml::from_str(HABIT).unwrap(), Path::new("test.toml"), &objects()).unwrap()
    }

    fn state(outdoor_c: f32, rain_mm: f32, indoor_c: f64, door: DoorState, ac_on: bool) -> HomeState {
        let outdoor =
            OutdoorState { temperature_c: outdoor_c, humidity_pct: 60.0, wind_mps: 2.0, rain_mm: Some(rain_mm) };
        let objects = BTreeMap::from([
            ("door".into(), ObjectState::Door(door)),
            ("ac".into(), ObjectState::Switch { on: ac_on }),
        ]);
        HomeState { cues: Cues { outdoor, indoor_c, hour: None, home: None }, objects }
    }

    #[test]
    fn the_first_rule_that_holds_decides_and_bands_between_rules_leave_things_be() {
        let habit = habit();
        // Mild and dry, 28 °C inside with the AC off: open the door, switch the AC on.
        let verdict = habit.verdict(&state(22.0, 0.0, 28.0, DoorState::Closed, false));
        assert_eq!(
            verdict.changes,
            vec![("ac".into(), ObjectState::Switch { on: true }), ("door".into(), ObjectState::Door(DoorState::Open))]
        );
        // The same but raining: the rain rule comes first, the closed door is what they want.
        let verdict = habit.verdict(&state(22.0, 1.5, 28.0, DoorState::Closed, true));
        assert!(verdict.agreeable(), "{verdict:?}");
        // 26 °C inside lies between the AC rules: either switch state is fine; 30 °C outside
        // is outside the door's "open" range: either door state is fine.
        assert!(habit.verdict(&state(30.0, 0.0, 26.0, DoorState::Open, true)).agreeable());
        assert!(habit.verdict(&state(30.0, 0.0, 26.0, DoorState::Closed, false)).agreeable());
        // Cool inside with the AC on: off.
        let verdict = habit.verdict(&state(30.0, 0.0, 24.0, DoorState::Open, true));
        assert_eq!(verdict.changes, vec![("ac".into(), ObjectState::Switch { on: false })]);
    }

    #[test]
    fn the_clock_wraps_at_midnight_and_a_home_rule_waits_for_them() {
        let file: HabitFile = toml::from_str(
            "name = \"t\"\n[[rules]]\nobject = \"door\"\nset = \"closed\"\nwhen = { hour = { above = 22.0, below = 7.0 } }\n\
             [[rules]]\nobject = \"door\"\nset = \"open\"\nwhen = { home = true }\n",
        )
        .unwrap();
        let habit = Habit::from_file(file, Path::new("t.toml"), &objects()).unwrap();
        let wanted = |hour: f64, home: bool| {
            let mut cues = state(20.0, 0.0, 24.0, DoorState::Open, false).cues;
            cues.hour = Some(hour);
            cues.home = Some(home);
            habit.wanted(&cues).get("door").copied()
        };
        let (closed, open) = (Some(ObjectState::Door(DoorState::Closed)), Some(ObjectState::Door(DoorState::Open)));
        // 23:30 and 03:00 are inside 22:00–07:00; 07:00 itself and noon are not.
        assert_eq!(
            [wanted(23.5, true), wanted(3.0, true), wanted(7.0, true), wanted(12.0, true)],
            [closed, closed, open, open]
        );
        // Away at noon: no rule holds, so the door is left as it is.
        assert_eq!(wanted(12.0, false), None);
        assert_eq!(habit.cues_for("door"), vec!["home", "hour"]);
    }

    #[test]
    fn unobserved_rain_never_satisfies_a_rain_condition() {
        let mut home = state(22.0, 0.0, 25.0, DoorState::Open, false);
        home.cues.outdoor.rain_mm = None;
        assert!(habit().verdict(&home).agreeable(), "no rain known: the open-door rule applies");
    }

    #[test]
    fn rules_must_name_real_objects_and_fitting_states() {
        let mut file: HabitFile = toml::from_str(HABIT).unwrap();
        file.rules[2].object = "window".into();
        let err = Habit::from_file(file, Path::new("h.toml"), &objects()).unwrap_err().to_string();
        assert!(err.starts_with("h.toml: rules[2].object \"window\" is not an object"), "{err}");
        let mut file: HabitFile = toml::from_str(HABIT).unwrap();
        file.rules[0].set = StateName::On;
        let err = Habit::from_file(file, Path::new("h.toml"), &objects()).unwrap_err().to_string();
        assert_eq!(err, "h.toml: rules[0].set On is not a state of a Door");
    }
}
