//! `habitbot scenario new`: a scenario (and its occupant's habit) proposed for a map, written
//! and then loaded as any run loads it, so what is written is known to run.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::Error;
use crate::map::Map;
use crate::scenario::{NewScenarioPaths, Scenario, habit_text, propose_layout, scenario_text};
use crate::vocab::ObjectKind;

/// The weather a proposal names unless told otherwise, relative to the working folder.
pub const DEFAULT_WEATHER: &str = "assets/weather/jfk_2013_07.csv";

/// What to propose.
#[derive(Debug, Clone)]
pub struct NewScenario {
    /// The map_server YAML.
    pub map: PathBuf,
    /// The scenario file to write; the habit goes beside it as `<stem>_habit.toml`.
    pub out: PathBuf,
    /// The objects, in order.
    pub objects: Vec<ObjectKind>,
    /// The scenario's seed, which also draws the first object's wall.
    pub seed: u64,
    /// The weather file (none: [`DEFAULT_WEATHER`]).
    pub weather: Option<PathBuf>,
    /// Whether an existing scenario file may be replaced.
    pub force: bool,
}

/// What was written, as `scenario new` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct NewScenarioReport {
    /// The scenario file.
    pub scenario: String,
    /// The habit file, if the objects give the occupant anything to change.
    pub habit: Option<String>,
    /// The dock: x, y \[m\].
    pub dock: [f32; 2],
    /// Each object: name, kind, and its distance from its viewing pose \[m\].
    pub objects: Vec<NewObjectReport>,
    /// How many places the occupant got.
    pub places: usize,
}

/// One object of a proposal.
#[derive(Debug, Clone, Serialize)]
pub struct NewObjectReport {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: ObjectKind,
    /// On the wall: x, y \[m\].
    pub at: [f32; 2],
    /// From its viewing pose \[m\].
    pub view_distance_m: f32,
}

/// Proposes, writes and validates a scenario.
pub fn new_scenario(request: &NewScenario) -> Result<NewScenarioReport, Error> {
    if request.objects.is_empty() {
        return Err(Error::Option { option: "objects", problem: "names no object".into() });
    }
    let weather = request.weather.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_WEATHER));
    if !weather.is_file() {
        let problem = format!("{} is not a file (give the weather with --weather FILE)", weather.display());
        return Err(Error::Option { option: "weather", problem });
    }
    let map = Map::load(&request.map)?;
    let layout = propose_layout(&map, &request.objects, request.seed)
        .map_err(|problem| crate::ScenarioError::NoRoom { map: request.map.clone(), problem })?;

    let folder = request.out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(folder).map_err(|error| Error::Write { path: folder.to_path_buf(), error })?;
    let stem = request.out.file_stem().map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    let habit = habit_text(&layout, &stem);
    let habit_name = format!("{stem}_habit.toml");
    let paths = NewScenarioPaths {
        map: relative_to(folder, &request.map)?,
        weather: relative_to(folder, &weather)?,
        habit: habit.as_ref().map(|_| habit_name.clone()),
    };
    let habit_path = folder.join(&habit_name);
    // Neither file replaces one the user has, unless told to.
    let writes: Vec<&Path> =
        [Some(request.out.as_path()), habit.as_ref().map(|_| habit_path.as_path())].into_iter().flatten().collect();
    if let Some(existing) = writes.iter().find(|p| p.exists()).filter(|_| !request.force) {
        let problem = format!("{} exists; give --force to replace it", existing.display());
        return Err(Error::Option { option: "out", problem });
    }
    if let Some(habit) = &habit {
        crate::write_text(&habit_path, habit.trim_end())?;
    }
    let text = scenario_text(&layout, &stem, request.seed, &request.map.display().to_string(), &paths);
    crate::write_text(&request.out, text.trim_end())?;
    // Loaded as a run loads it: a proposal that does not validate is this command's fault, and
    // says which field; it is not left behind.
    if let Err(error) = Scenario::load(&request.out) {
        for path in writes {
            let _ = std::fs::remove_file(path);
        }
        return Err(error.into());
    }

    let objects = layout
        .objects
        .iter()
        .map(|o| NewObjectReport {
            name: o.name.clone(),
            kind: o.kind,
            at: [mm(o.pose.x), mm(o.pose.y)],
            view_distance_m: mm((o.view.position() - o.pose.position()).length()),
        })
        .collect();
    Ok(NewScenarioReport {
        scenario: request.out.display().to_string(),
        habit: habit.map(|_| habit_path.display().to_string()),
        dock: [mm(layout.dock.x), mm(layout.dock.y)],
        objects,
        places: if paths.habit.is_some() { layout.places.len() } else { 0 },
    })
}

/// A length rounded to the millimetre the scenario file writes.
fn mm(metres: f32) -> f32 {
    (metres * 1000.0).round() / 1000.0
}

/// `target` as a path relative to `folder` (both made absolute first, symbolic links kept), with
/// `/` separators.
fn relative_to(folder: &Path, target: &Path) -> Result<String, Error> {
    let absolute =
        |path: &Path| std::path::absolute(path).map_err(|error| Error::Write { path: path.to_path_buf(), error });
    let (folder, target) = (absolute(folder)?, absolute(target)?);
    let relative = pathdiff::diff_paths(&target, &folder).unwrap_or(target);
    Ok(relative.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"))
}
