//! The paper's experiment (`habitbot experiment`): for each habit and seed the robot observes the
//! home for a week and is then tested on days it did not learn from — the days right after, in
//! the same weather (`same_weather`), and days of another city's summer it never saw
//! (`new_cues`). Learning is done from the first N = 1 … `observe_days` days, for every method
//! and ablation, with and without the thermometer; each model is scored with r_A and r_D on the
//! test days. The simulations (the expensive part) run once per habit, seed and split, in
//! parallel; everything after them is read from their logs.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::habit_files::read_log;
use super::patrol::{PatrolOptions, run_patrol};
use super::score::score_habit;
use super::statistics::{ClaimRow, SummaryRow};
use crate::Error;
use crate::habits::{LearnConfig, Learner, Method};
use crate::household::Habit;
use crate::log::{Recorder, RecordingTarget};
use crate::perception::{ObservationRecord, read_observations};
use crate::scenario::Scenario;

/// An experiment (TOML; paths relative to the file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The home.
    pub scenario: PathBuf,
    /// The occupants' habits, each run in turn.
    pub habits: Vec<PathBuf>,
    /// Seeds `first_seed .. first_seed + seeds`.
    pub seeds: u64,
    /// The first seed.
    #[serde(default = "one")]
    pub first_seed: u64,
    /// Days the robot observes (N runs from 1 to this).
    pub observe_days: usize,
    /// Test days, in each split.
    pub test_days: f64,
    /// The weather of the new-cue split.
    pub new_cues: NewCues,
    /// The object a second object set leaves out (the paper's Figure 6 has no thermometer).
    #[serde(default)]
    pub without: Option<String>,
    /// The learning parameters every method starts from (the ablations change theirs from
    /// here); missing fields keep their defaults.
    #[serde(default)]
    pub learn: LearnConfig,
}

fn one() -> u64 {
    1
}

/// Where the new-cue split's weather comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NewCues {
    /// A weather file (CSV or EPW).
    pub weather: PathBuf,
    /// Its local time at the start of the test, `YYYY-MM-DDTHH:MM:SS`.
    pub start: String,
}

/// One learned model scored on one split.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResultRow {
    /// The habit's name.
    pub habit: String,
    /// `all` or `without_<object>`.
    pub objects: String,
    /// `same_weather` or `new_cues`.
    pub split: String,
    /// `irl`, `baseline-exact`, `baseline-nearest`, `irl-no-filter`, `irl-no-clusters`.
    pub method: String,
    /// Days observed.
    pub days: usize,
    /// The seed.
    pub seed: u64,
    /// Samples learned from.
    pub samples: usize,
    /// r_A on the test days.
    pub r_a: f64,
    /// r_D on the test days.
    pub r_d: f64,
    /// States scored.
    pub states: usize,
    /// Decision points scored.
    pub decision_points: usize,
}

/// The methods and ablations compared: a name, a method, and what changes in its parameters.
fn variants(default: LearnConfig) -> Vec<(&'static str, Method, LearnConfig)> {
    let mut no_clusters = default;
    no_clusters.clusters.relation = 2.0;
    vec![
        ("irl", Method::Irl, default),
        ("baseline-exact", Method::BaselineExact, default),
        ("baseline-nearest", Method::BaselineNearest, default),
        ("irl-no-filter", Method::Irl, LearnConfig { filter: false, ..default }),
        ("irl-no-clusters", Method::Irl, no_clusters),
    ]
}

/// Reads an experiment file.
pub fn read_experiment(path: &Path) -> Result<ExperimentConfig, Error> {
    let bad = |message: String| Error::Learn { path: path.to_path_buf(), message };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let mut config: ExperimentConfig =
        toml::from_str(&text).map_err(|e| bad(crate::toml_error::describe_toml_error(&e, &text)))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    config.scenario = folder.join(&config.scenario);
    config.habits = config.habits.iter().map(|h| absolute(&folder.join(h))).collect();
    config.new_cues.weather = absolute(&folder.join(&config.new_cues.weather));
    if config.habits.is_empty() || config.seeds == 0 || config.observe_days == 0 || config.test_days <= 0.0 {
        return Err(bad("habits, seeds, observe_days and test_days must not be empty or zero".into()));
    }
    Ok(config)
}

fn absolute(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The scenario with another habit and seed, and for the new-cue split another weather.
fn variant(config: &ExperimentConfig, habit: &Path, seed: u64, new_cues: bool) -> Result<Scenario, Error> {
    let path = &config.scenario;
    let bad = |message: String| Error::Learn { path: path.clone(), message };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let household = table
        .get_mut("household")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| bad("an experiment needs a scenario with a [household]".into()))?;
    if new_cues {
        household.insert("weather".into(), config.new_cues.weather.display().to_string().into());
        household.insert("start".into(), config.new_cues.start.clone().into());
        household.remove("weather_mapping");
    }
    household
        .get_mut("occupant")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| bad("an experiment needs a scenario with an occupant".into()))?
        .insert("habit".into(), habit.display().to_string().into());
    let text = toml::to_string(&table).map_err(|e| bad(e.to_string()))?;
    Ok(Scenario::from_toml_str(&text, path)?.with_seed(seed))
}

/// One simulated run's logs: object names, what the robot perceived, the truth.
type Logs = (Vec<String>, Vec<ObservationRecord>, Vec<ObservationRecord>);

/// Runs the scenario for `days` observing only, with its logs under `folder/<name>_*.csv` —
/// or, with `reuse`, reads those logs if an earlier run left both.
fn simulate(scenario: &Scenario, days: f64, folder: &Path, name: &str, reuse: bool) -> Result<Logs, Error> {
    let observations = folder.join(format!("{name}_observations.csv"));
    let truth = folder.join(format!("{name}_truth.csv"));
    if reuse && observations.exists() && truth.exists() {
        let (names, observed) = read_log(&observations)?;
        let (_, truth) = read_log(&truth)?;
        return Ok((names, observed, truth));
    }
    let options = PatrolOptions {
        days,
        observations: Some(observations.clone()),
        truth: Some(truth.clone()),
        ..Default::default()
    };
    run_patrol(scenario, &options, &AtomicBool::new(false))?;
    let (names, observed) = read_observations(&observations)?;
    let (_, truth) = read_observations(&truth)?;
    Ok((names, observed, truth))
}

/// `records` without the object `without` (the names and each record's column).
fn drop_object(
    names: &[String],
    records: &[ObservationRecord],
    without: &str,
) -> (Vec<String>, Vec<ObservationRecord>) {
    let keep: Vec<bool> = names.iter().map(|n| n != without).collect();
    let names = names.iter().zip(&keep).filter(|(_, k)| **k).map(|(n, _)| n.clone()).collect();
    let records = records
        .iter()
        .map(|r| {
            let mut r = r.clone();
            let mut flags = keep.iter();
            r.objects.retain(|_| *flags.next().unwrap_or(&true));
            r
        })
        .collect();
    (names, records)
}

/// Runs the experiment, writing the runs' logs under `out/runs/` and returning every result row
/// in a fixed order. With `reuse_runs`, runs whose logs are already there are read, not
/// simulated again (for learning and scoring anew; the logs must come from the same scenario,
/// habits, seeds and days).
pub fn run_experiment(config: &ExperimentConfig, out: &Path, reuse_runs: bool) -> Result<Vec<ResultRow>, Error> {
    let runs_folder = out.join("runs");
    std::fs::create_dir_all(&runs_folder).map_err(|source| Error::Write { path: runs_folder.clone(), source })?;
    let jobs: Vec<(usize, u64)> = (0..config.habits.len())
        .flat_map(|h| (config.first_seed..config.first_seed + config.seeds).map(move |s| (h, s)))
        .collect();
    let rows: Result<Vec<Vec<ResultRow>>, Error> = jobs
        .par_iter()
        .map(|&(h, seed)| {
            let habit_path = &config.habits[h];
            let same = variant(config, habit_path, seed, false)?;
            let habit: Habit = same.habit.clone().ok_or_else(|| Error::Demo("the scenario has no occupant".into()))?;
            let name = format!("{}_seed{seed}", habit.name);
            let days = config.observe_days as f64 + config.test_days;
            let seen = simulate(&same, days, &runs_folder, &format!("{name}_same"), reuse_runs)?;
            let new = variant(config, habit_path, seed, true)?;
            let unseen = simulate(&new, config.test_days, &runs_folder, &format!("{name}_new"), reuse_runs)?;
            Ok(evaluate(config, &habit, seed, &seen, &unseen))
        })
        .collect();
    Ok(rows?.into_iter().flatten().collect())
}

/// Every model of one habit and seed, scored on both splits.
fn evaluate(config: &ExperimentConfig, habit: &Habit, seed: u64, seen: &Logs, unseen: &Logs) -> Vec<ResultRow> {
    let observe_secs = config.observe_days as f64 * 86_400.0;
    let mut object_sets = vec![("all".to_string(), None)];
    if let Some(without) = &config.without {
        object_sets.push((format!("without_{without}"), Some(without.as_str())));
    }
    let mut rows = Vec::new();
    for (objects, without) in &object_sets {
        let view = |logs: &Logs| match without {
            Some(w) => drop_object(&logs.0, &logs.1, w),
            None => (logs.0.clone(), logs.1.clone()),
        };
        let (names, seen_observed) = view(seen);
        let (unseen_names, unseen_observed) = view(unseen);
        for days in 1..=config.observe_days {
            let training: Vec<ObservationRecord> =
                seen_observed.iter().filter(|r| r.time_secs < days as f64 * 86_400.0).cloned().collect();
            let mut learner = Learner::new(&names);
            learner.observe(&training);
            for (method_name, method, learn_config) in variants(config.learn) {
                let Ok(report) = learner.learn(method, &learn_config) else { continue };
                let splits = [
                    ("same_weather", &names, &seen_observed, &seen.2, observe_secs),
                    ("new_cues", &unseen_names, &unseen_observed, &unseen.2, 0.0),
                ];
                for (split, split_names, observed, truth, from_secs) in splits {
                    let Ok(score) = score_habit(&report.model, split_names, observed, truth, habit, from_secs) else {
                        continue;
                    };
                    rows.push(ResultRow {
                        habit: habit.name.clone(),
                        objects: objects.clone(),
                        split: split.to_string(),
                        method: method_name.to_string(),
                        days,
                        seed,
                        samples: report.samples.kept,
                        r_a: score.r_a,
                        r_d: score.r_d,
                        states: score.states,
                        decision_points: score.decision_points,
                    });
                }
            }
        }
    }
    rows
}

/// Writes the experiment's curves and claims as a rerun recording at `path`.
pub fn record_experiment(
    config: &ExperimentConfig,
    summary: &[SummaryRow],
    claims: &[ClaimRow],
    path: &Path,
) -> Result<(), Error> {
    let target = RecordingTarget::File(path.to_path_buf());
    let recorder = Recorder::open_for("habitbot-experiment", &target, "experiment", config.first_seed)?;
    recorder.log_experiment(summary, claims)?;
    Ok(recorder.flush()?)
}

/// Reads a `summary.csv` an experiment wrote.
pub fn read_summary(path: &Path) -> Result<Vec<SummaryRow>, Error> {
    let bad = |message: String| Error::Learn { path: path.to_path_buf(), message };
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    reader.deserialize().enumerate().map(|(i, row)| row.map_err(|e| bad(format!("row {}: {e}", i + 2)))).collect()
}

/// Writes `rows` as CSV to `path`.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), Error> {
    let fail =
        |e: &dyn std::fmt::Display| Error::Learn { path: path.to_path_buf(), message: format!("cannot write: {e}") };
    let mut writer = csv::Writer::from_path(path).map_err(|e| fail(&e))?;
    for row in rows {
        writer.serialize(row).map_err(|e| fail(&e))?;
    }
    writer.flush().map_err(|e| fail(&e))
}
