//! The scenario: one TOML file that says which home, which robot, what to look at, when to
//! patrol, and the one seed behind every random draw.
//!
//! In: a scenario path. Out: a validated [`Scenario`] with its [`Map`] loaded. Paths inside the
//! file are relative to the file's folder. Every field has a default except the map; unknown
//! fields are errors, so a typo is never silently ignored. docs/FORMATS.md lists the fields.

mod new_file;
mod propose;
mod validate;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use crate::geometry::PoseSpec;
use crate::household::{
    CsvMapping, Habit, HabitError, HouseholdConfig, OccupantConfig, PersonPlanner, WeatherError, WeatherTrace,
    read_weather,
};
use crate::localisation::LocalisationConfig;
use crate::map::{Map, MapError};
use crate::nav::{NavConfig, PatrolConfig};
use crate::sim::{DoorGeometry, LidarSpec, OdometryConfig, RobotModel};
use crate::toml_error::describe_toml_error;
use crate::vocab::ObjectKind;
pub use new_file::{NewScenarioPaths, habit_text, scenario_text};
pub use propose::{Layout, PlacedObject, propose_layout};

/// What can go wrong reading a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read: {error}", file.display())]
    Read {
        /// The scenario file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The file is not valid TOML for a scenario (wrong type, unknown field, bad syntax).
    #[error("{}: {message}", file.display())]
    Parse {
        /// The scenario file.
        file: PathBuf,
        /// The TOML parser's message, which names the field and line.
        message: String,
    },
    /// A field has a value that parses but makes no sense.
    #[error("{}: {field} {problem}", file.display())]
    Field {
        /// The scenario file.
        file: PathBuf,
        /// The field, as a path (`objects\[2\].view`).
        field: String,
        /// What is wrong with it, quoting the value.
        problem: String,
    },
    /// The map the scenario names is bad.
    #[error(transparent)]
    Map(#[from] MapError),
    /// The weather file (or its mapping) the scenario names is bad.
    #[error(transparent)]
    Weather(#[from] WeatherError),
    /// The occupant's habit file is bad.
    #[error(transparent)]
    Habit(#[from] HabitError),
    /// `scenario new` found no room on a map for the robot, an object or the occupant.
    #[error("{}: cannot propose a scenario: {problem}", map.display())]
    NoRoom {
        /// The map.
        map: PathBuf,
        /// What did not fit, and why.
        problem: String,
    },
}

/// A household object and where the robot stands to look at it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// A unique name (`front_door`).
    pub name: String,
    /// What it is.
    pub kind: ObjectKind,
    /// Where it is; its heading is the direction its face looks.
    pub pose: PoseSpec,
    /// Where the robot stands to see it.
    pub view: PoseSpec,
    /// For a door that is a body in the world: its leaf.
    #[serde(default)]
    pub door: Option<DoorGeometry>,
}

/// A door that no one watches: a leaf in a doorway (cut into the map's wall if the map shows one
/// there), standing as it is set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoorSpec {
    /// A unique name.
    pub name: String,
    /// Its leaf.
    pub leaf: DoorGeometry,
}

/// A box in the home that the map does not show.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Centre and rotation.
    pub pose: PoseSpec,
    /// Width and depth \[m\].
    pub size_m: [f32; 2],
}

/// The robot.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Which robot.
    pub model: RobotModel,
    /// Where it starts.
    pub start: PoseSpec,
    /// Wheel odometry noise.
    pub odometry: OdometryConfig,
}

/// What goes into the recording, and how often.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LogConfig {
    /// Interval between logged robot poses \[s\].
    pub pose_every_secs: f64,
    /// Interval between logged lidar scans \[s\] (every scan is used by navigation; logging all
    /// of a day's scans would make a recording of hundreds of MB).
    pub lidar_every_secs: f64,
    /// Least interval between logged particle sets and covariance ellipses \[s\] (the filter
    /// updates about once a second while the robot drives).
    pub particles_every_secs: f64,
}

impl Default for LogConfig {
    fn default() -> Self {
        Self { pose_every_secs: 0.2, lidar_every_secs: 1.0, particles_every_secs: 10.0 }
    }
}

/// The scenario file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A name for recordings and summaries.
    #[serde(default = "default_name")]
    pub name: String,
    /// The one seed behind every random draw.
    #[serde(default)]
    pub seed: u64,
    /// The map_server YAML, relative to the scenario file.
    pub map: PathBuf,
    /// Physics and control step \[s\].
    #[serde(default = "default_dt")]
    pub dt_secs: f32,
    /// The robot.
    #[serde(default)]
    pub robot: RobotConfig,
    /// The lidar.
    #[serde(default)]
    pub lidar: LidarSpec,
    /// How the robot localises itself.
    #[serde(default)]
    pub localisation: LocalisationConfig,
    /// Navigation.
    #[serde(default)]
    pub nav: NavConfig,
    /// The patrol timing.
    #[serde(default)]
    pub patrol: PatrolConfig,
    /// Where the robot parks between patrols.
    pub dock: PoseSpec,
    /// What the robot looks at.
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
    /// Doors that are not objects the robot looks at.
    #[serde(default)]
    pub doors: Vec<DoorSpec>,
    /// Boxes the map does not show.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The recording.
    #[serde(default)]
    pub log: LogConfig,
    /// The household: weather and indoor climate (none: the robot patrols an empty map).
    #[serde(default)]
    pub household: Option<HouseholdConfig>,
}

impl ScenarioFile {
    /// Every door leaf with its name: the objects' first, then the other doors.
    pub fn door_leaves(&self) -> impl Iterator<Item = (&str, &DoorGeometry)> {
        let objects = self.objects.iter().filter_map(|o| o.door.as_ref().map(|d| (o.name.as_str(), d)));
        objects.chain(self.doors.iter().map(|d| (d.name.as_str(), &d.leaf)))
    }
}

/// The scenario's weather trace and where in it sim time 0 falls.
fn load_weather(path: &Path, folder: &Path, household: &HouseholdConfig) -> Result<(WeatherTrace, f64), ScenarioError> {
    if household.max_gap_hours <= 0.0 {
        return Err(ScenarioError::Field {
            file: path.to_path_buf(),
            field: "household.max_gap_hours".into(),
            problem: format!("must be > 0 h, got {}", household.max_gap_hours),
        });
    }
    let mapping =
        household.weather_mapping.as_ref().map(|m| CsvMapping::from_toml_file(&folder.join(m))).transpose()?;
    let trace = read_weather(&folder.join(&household.weather), mapping.as_ref(), household.max_gap_hours)?;
    let offset_secs = match household.start {
        None => 0.0,
        Some(start) => {
            let offset = (start - trace.start()).as_seconds_f64();
            if offset < 0.0 || offset > trace.duration_secs() {
                return Err(ScenarioError::Field {
                    file: path.to_path_buf(),
                    field: "household.start".into(),
                    problem: format!(
                        "{start} is outside the weather file, which runs from {} to {}",
                        trace.start(),
                        trace.info().last
                    ),
                });
            }
            offset
        }
    };
    Ok((trace, offset_secs))
}

fn default_name() -> String {
    "scenario".into()
}

fn default_dt() -> f32 {
    0.05
}

/// A validated scenario with its map.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from.
    pub source: PathBuf,
    /// Its contents.
    pub file: ScenarioFile,
    /// The map it names, loaded.
    pub map: Map,
    /// The weather it names, loaded, and the seconds from its first record to sim time 0.
    pub weather: Option<(WeatherTrace, f64)>,
    /// The occupant's habit, loaded (ground truth: the simulated occupant and scoring only).
    pub habit: Option<Habit>,
}

impl Scenario {
    /// The objects' names, in the scenario's order (the observation log's columns).
    pub fn object_names(&self) -> Vec<String> {
        self.file.objects.iter().map(|o| o.name.clone()).collect()
    }

    /// Reads, parses and validates a scenario file and loads its map.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text =
            std::fs::read_to_string(path).map_err(|error| ScenarioError::Read { file: path.to_path_buf(), error })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses scenario text; `path` names the file in errors and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let parse_error = |e: toml::de::Error| ScenarioError::Parse {
            file: path.to_path_buf(),
            message: describe_toml_error(&e, text),
        };
        let raw: toml::Table = toml::from_str(text).map_err(parse_error)?;
        validate::finite_numbers(&raw, path)?;
        let file: ScenarioFile = toml::from_str(text).map_err(parse_error)?;
        // Before the habit, which names objects: a duplicate is the scenario's error, not the habit's.
        validate::object_names(&file, path)?;
        let folder = path.parent().unwrap_or_else(|| Path::new(""));
        // Every door's doorway is cut out of the walls: its leaf alone closes it.
        let doorways: Vec<_> = file.door_leaves().map(|(_, leaf)| leaf.doorway()).collect();
        let (map, _) = Map::load(&folder.join(&file.map))?.with_doorways(&doorways);
        let weather = match &file.household {
            Some(household) => Some(load_weather(path, folder, household)?),
            None => None,
        };
        let habit = match file.household.as_ref().and_then(|h| h.occupant.as_ref()) {
            Some(occupant) => {
                let objects: Vec<(String, ObjectKind)> =
                    file.objects.iter().map(|o| (o.name.clone(), o.kind)).collect();
                Some(Habit::load(&folder.join(&occupant.habit), &objects)?)
            }
            None => None,
        };
        let scenario = Self { source: path.to_path_buf(), file, map, weather, habit };
        validate::validate(&scenario)?;
        Ok(scenario)
    }

    /// The occupant's planner on the scenario's map: their radius, the robot's dock kept clear.
    pub fn person_planner(&self, occupant: &OccupantConfig) -> PersonPlanner {
        let file = &self.file;
        let keep_clear_m = file.robot.model.spec().radius_m + occupant.radius_m + 0.05;
        PersonPlanner::new(&self.map, &file.nav, occupant.radius_m, file.dock.pose().position(), keep_clear_m)
    }

    /// The same scenario with another seed.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.file.seed = seed;
        self
    }
}
