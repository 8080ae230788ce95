//! The mapping file (TOML, docs/FORMATS.md): which entity of a home's history is which object or
//! column of the observation log, in which time zone the home's clock runs, and how a state is
//! read (`on` → a switch on, `open` → a door open, `home` → the occupant seen). Also the mapping
//! `--suggest-mapping` proposes from the entities a history holds.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::ImportError;
use super::history::Change;
use crate::obslog::{CUE_PREFIX, Weather};
use crate::vocab::{DoorState, ObjectState};

/// A mapping file as read.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mapping {
    /// The home's time zone (IANA, `Europe/Berlin`): `local_time` is its clock, daylight saving
    /// included; event files' times are read in it.
    pub time_zone: String,
    /// Objects by name: the entity each is read from.
    #[serde(default)]
    pub objects: BTreeMap<String, Source>,
    /// Columns of the log (`outdoor_c`, `humidity_pct`, `wind_mps`, `rain_mm`, `occupant_seen`,
    /// `cue:<name>`): the entity each is read from.
    #[serde(default)]
    pub columns: BTreeMap<String, Source>,
}

/// Where a value comes from: an entity's state, or one of its attributes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Source {
    /// The entity's state.
    Entity(String),
    /// In full.
    Detailed {
        /// The entity.
        entity: String,
        /// An attribute of its states instead of the state (the JSON history has them:
        /// a `climate.*`'s `current_temperature`, a `weather.*`'s `humidity`).
        #[serde(default)]
        attribute: Option<String>,
        /// The object's kind, where the entity's domain does not say it.
        #[serde(default)]
        kind: Option<Kind>,
    },
}

impl Source {
    /// The entity.
    pub fn entity(&self) -> &str {
        match self {
            Self::Entity(e) | Self::Detailed { entity: e, .. } => e,
        }
    }

    /// The attribute it reads, if not the state.
    pub fn attribute(&self) -> Option<&str> {
        match self {
            Self::Entity(_) => None,
            Self::Detailed { attribute, .. } => attribute.as_deref(),
        }
    }

    fn kind(&self) -> Option<Kind> {
        match self {
            Self::Entity(_) => None,
            Self::Detailed { kind, .. } => *kind,
        }
    }
}

/// What kind of object an entity is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Open or closed: a `cover.*`, a door or window `binary_sensor.*`.
    Door,
    /// On or off: a `switch.*`, `light.*`, `fan.*`, `input_boolean.*`, a `climate.*`'s mode.
    Switch,
    /// A temperature reading: a `sensor.*`.
    Thermometer,
}

impl Kind {
    /// The kind an entity's domain (the part before the dot) says, if it says one.
    pub fn of_domain(entity: &str) -> Option<Self> {
        match entity.split('.').next()? {
            "cover" | "binary_sensor" | "lock" => Some(Self::Door),
            "switch" | "light" | "fan" | "input_boolean" | "climate" | "humidifier" => Some(Self::Switch),
            "sensor" => Some(Self::Thermometer),
            _ => None,
        }
    }
}

/// One column of the log as the mapping fills it.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// An object, of its kind.
    Object(Kind),
    /// A number column (weather, `cue:`).
    Number,
    /// `occupant_seen`.
    Seen,
}

/// A value read from a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading {
    /// `unavailable`, `unknown` or empty: not known from here on.
    Missing,
    /// An object's state.
    Object(ObjectState),
    /// A number.
    Number(f64),
    /// Whether the occupant is there.
    Seen(bool),
}

/// A mapping checked against the log's columns: every object with its kind, every column one the
/// log has.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The file, for messages.
    pub file: PathBuf,
    /// The home's clock.
    pub zone: chrono_tz::Tz,
    /// The log's columns in their order (fixed ones first, `cue:` ones, then the objects):
    /// name, source, target.
    pub columns: Vec<(String, Source, Target)>,
}

impl Mapping {
    /// Reads and checks a mapping file.
    pub fn load(path: &Path) -> Result<Checked, ImportError> {
        let file = path.to_path_buf();
        let text = std::fs::read_to_string(path).map_err(|error| ImportError::Read { file: file.clone(), error })?;
        let mapping: Mapping = toml::from_str(&text).map_err(|e| ImportError::Mapping {
            file: file.clone(),
            problem: crate::toml_error::describe_toml_error(&e, &text),
        })?;
        let problem = |problem: String| ImportError::Mapping { file: file.clone(), problem };
        let zone: chrono_tz::Tz = mapping.time_zone.parse().map_err(|_| {
            problem(format!(
                "time_zone: \"{}\" is not an IANA time zone (e.g. Europe/Berlin, America/New_York, UTC)",
                mapping.time_zone
            ))
        })?;
        let mut columns = Vec::new();
        let fixed: Vec<&str> = Weather::COLUMNS.iter().copied().chain(["occupant_seen"]).collect();
        for name in &fixed {
            if let Some(source) = mapping.columns.get(*name) {
                let target = if *name == "occupant_seen" { Target::Seen } else { Target::Number };
                columns.push((name.to_string(), source.clone(), target));
            }
        }
        for (name, source) in &mapping.columns {
            if fixed.contains(&name.as_str()) {
                continue;
            }
            if name.strip_prefix(CUE_PREFIX).is_none_or(str::is_empty) {
                return Err(problem(format!(
                    "columns.\"{name}\": not a column of the log (outdoor_c, humidity_pct, wind_mps, rain_mm, occupant_seen, or cue:<name>)"
                )));
            }
            columns.push((name.clone(), source.clone(), Target::Number));
        }
        for (name, source) in &mapping.objects {
            let kind = source.kind().or_else(|| Kind::of_domain(source.entity())).ok_or_else(|| {
                problem(format!(
                    "objects.{name}: the domain of {} says no kind of object: add kind = \"door\", \"switch\" or \"thermometer\"",
                    source.entity()
                ))
            })?;
            columns.push((name.clone(), source.clone(), Target::Object(kind)));
        }
        Ok(Checked { file, zone, columns })
    }
}

/// Reads `change` for a column of `target` from `source`: the state (or the attribute the
/// source names), with `unavailable` and `unknown` missing. None: the change says nothing of
/// the attribute (the JSON history's `minimal_response` gives attributes only at the ends).
pub fn read(source: &Source, target: &Target, change: &Change) -> Result<Option<Reading>, String> {
    // Borrowed where it can be: a year's history is a million states.
    let text: std::borrow::Cow<str> = match source.attribute() {
        None => (&change.state).into(),
        Some(attribute) => match &change.attributes {
            None => return Ok(None),
            Some(attributes) => match attributes.get(attribute) {
                None | Some(serde_json::Value::Null) => return Ok(Some(Reading::Missing)),
                Some(serde_json::Value::String(s)) => s.into(),
                Some(other) => other.to_string().into(),
            },
        },
    };
    read_text(source, target, &text).map(Some)
}

fn read_text(source: &Source, target: &Target, text: &str) -> Result<Reading, String> {
    let text = text.trim();
    if text.is_empty() || text.eq_ignore_ascii_case("unavailable") || text.eq_ignore_ascii_case("unknown") {
        return Ok(Reading::Missing);
    }
    let lower = text.to_ascii_lowercase();
    let number = || crate::vocab::read_number(text, f64::from(f32::MAX)).map_err(|p| p.describe(text));
    match target {
        Target::Object(Kind::Door) => match lower.as_str() {
            "open" | "on" | "opening" | "unlocked" => Ok(Reading::Object(ObjectState::Door(DoorState::Open))),
            "half_open" => Ok(Reading::Object(ObjectState::Door(DoorState::HalfOpen))),
            "closed" | "close" | "off" | "closing" | "locked" => {
                Ok(Reading::Object(ObjectState::Door(DoorState::Closed)))
            }
            _ => Err(format!("state \"{text}\" is not one a door reads (open/half_open/closed, on/off)")),
        },
        Target::Object(Kind::Switch) => match lower.as_str() {
            "off" => Ok(Reading::Object(ObjectState::Switch { on: false })),
            // A climate entity's state is its mode: anything but off runs it.
            "on" | "heat" | "cool" | "heat_cool" | "auto" | "dry" | "fan_only" => {
                Ok(Reading::Object(ObjectState::Switch { on: true }))
            }
            _ => Err(format!("state \"{text}\" is not one a switch reads (on/off, or a climate mode)")),
        },
        Target::Object(Kind::Thermometer) => Ok(Reading::Object(ObjectState::Thermometer { reading_c: number()? })),
        Target::Number => Ok(Reading::Number(number()?)),
        Target::Seen => match lower.as_str() {
            "home" | "on" | "1" | "true" | "detected" | "open" => Ok(Reading::Seen(true)),
            "not_home" | "off" | "0" | "false" | "clear" | "away" | "closed" => Ok(Reading::Seen(false)),
            // A person's or tracker's state is the zone they are in: any zone but home is away.
            _ if matches!(source.entity().split('.').next(), Some("person" | "device_tracker")) => {
                Ok(Reading::Seen(false))
            }
            _ => Err(format!("state \"{text}\" is not one presence reads (home/not_home, on/off)")),
        },
    }
}

/// What the history says of one entity, for the suggestion.
#[derive(Debug, Clone, Default)]
struct Seen {
    changes: usize,
    numeric: usize,
    states: Vec<String>,
    device_class: Option<String>,
}

/// A mapping for the entities of `changes`, as TOML for the user to edit: objects for the
/// entities that open and close or switch, weather columns for temperatures and humidities
/// named as outdoor ones, `occupant_seen` for people and presence, `cue:` columns for the other
/// numeric ones, and every other entity listed in a comment.
pub fn suggest(changes: &[Change]) -> String {
    let mut entities: BTreeMap<&str, Seen> = BTreeMap::new();
    for change in changes {
        let seen = entities.entry(&change.entity).or_default();
        seen.changes += 1;
        let state = change.state.trim();
        if crate::vocab::read_number(state, f64::MAX).is_ok() {
            seen.numeric += 1;
        } else if seen.states.len() < 6 && !seen.states.iter().any(|s| s == state) {
            seen.states.push(state.to_string());
        }
        if let Some(class) = change.attributes.as_ref().and_then(|a| a.get("device_class")).and_then(|c| c.as_str()) {
            seen.device_class = Some(class.to_string());
        }
    }
    let key =
        |entity: &str| entity.rsplit('.').next().unwrap_or(entity).replace(|c: char| !c.is_ascii_alphanumeric(), "_");
    let (mut objects, mut columns, mut left) = (Vec::new(), Vec::new(), Vec::new());
    for (entity, seen) in &entities {
        let note = format!(
            "# {} changes{}",
            seen.changes,
            if seen.states.is_empty() { String::new() } else { format!("; states {}", seen.states.join(", ")) }
        );
        let domain = entity.split('.').next().unwrap_or("");
        let numeric = seen.numeric * 2 > seen.changes;
        let lower = entity.to_ascii_lowercase();
        let presence = matches!(domain, "person" | "device_tracker")
            || (domain == "binary_sensor"
                && (lower.contains("occupancy") || lower.contains("presence") || lower.contains("motion")))
            || seen.device_class.as_deref().is_some_and(|c| matches!(c, "occupancy" | "presence" | "motion"));
        if presence {
            columns.push(format!("{:<16} = \"{entity}\"   {note}", "occupant_seen"));
        } else if numeric {
            let name = if lower.contains("outdoor") && lower.contains("temp") {
                "outdoor_c".to_string()
            } else if lower.contains("outdoor") && lower.contains("humid") {
                "humidity_pct".to_string()
            } else if lower.contains("wind") {
                "wind_mps".to_string()
            } else if lower.contains("rain") || lower.contains("precip") {
                "rain_mm".to_string()
            } else {
                format!("cue:{}", key(entity))
            };
            columns.push(format!("{:<16} = \"{entity}\"   {note}", format!("\"{name}\"")));
        } else if domain == "weather" {
            columns.push(format!(
                "\"outdoor_c\"      = {{ entity = \"{entity}\", attribute = \"temperature\" }}   {note}"
            ));
            columns.push(format!("\"humidity_pct\"   = {{ entity = \"{entity}\", attribute = \"humidity\" }}"));
        } else if Kind::of_domain(entity).is_some_and(|k| k != Kind::Thermometer) {
            objects.push(format!("{:<16} = \"{entity}\"   {note}", key(entity)));
        } else {
            left.push(format!("#   {entity}   {note}"));
        }
    }
    let mut out = String::from(
        "# A mapping suggested by `habitbot import --suggest-mapping` from the entities of the history.\n\
         # Edit it: keep the objects whose changes are the occupant's habit, name the cues, and set\n\
         # the home's time zone (Home Assistant writes UTC; local_time is the home's clock).\n\
         time_zone = \"UTC\"\n\n[objects]\n",
    );
    for line in objects {
        out.push_str(&line);
        out.push('\n');
    }
    out.push_str("\n[columns]\n");
    for line in columns {
        out.push_str(&line);
        out.push('\n');
    }
    if !left.is_empty() {
        out.push_str(
            "\n# Not mapped (no rule reads them; map one with kind = \"door\" | \"switch\" | \"thermometer\"):\n",
        );
        for line in left {
            out.push_str(&line);
            out.push('\n');
        }
    }
    out
}
