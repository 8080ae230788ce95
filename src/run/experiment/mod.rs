//! The paper's experiment (`habitbot experiment`): for each habit and seed the robot observes the
//! home for a week and is then tested on days it did not learn from — the days right after, in
//! the same weather (`same_weather`), and days of another city's summer it never saw
//! (`new_cues`). Learning is done from the first N = 1 … `observe_days` days, for every method
//! and ablation, with and without the thermometer; each model is scored with r_A and r_D on the
//! test days. The simulations (the expensive part) run once per habit, seed and split, in
//! parallel; everything after them is read from their logs.

mod evaluate;
mod shard;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use self::evaluate::{Evaluated, evaluate};
use self::shard::{
    CLAIM, Found, JobDone, MANIFEST, Manifest, claim, experiment_digest, file_sha256, found, gather, habit_name,
    write_manifest,
};
pub use self::shard::{Job, Shard, jobs, plan};
use super::patrol::{PatrolOptions, run_patrol};
use crate::Error;
use crate::eval::{
    ClaimRow, OccupantChange, ResultRow, Split, SummaryRow, Variant, claims, experiment_tables, plot_curves,
    read_occupant_log, read_summary_rows, summarise,
};
use crate::habits::LearnConfig;
use crate::household::Habit;
use crate::log::{Recorder, RecordingTarget};
use crate::obslog::{ObservationRecord, read_observations};
use crate::scenario::Scenario;

/// Why an experiment's files cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A file could not be read.
    #[error("{}: cannot read: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A file that is not what it should be: where, and what is wrong.
    #[error("{}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where and what, as `line 6 (`repeats = 3`): unknown field ...`.
        problem: String,
    },
    /// Shards that do not make one experiment (a message naming which).
    #[error("experiment merge: {0}")]
    Shards(String),
}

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

/// Reads an experiment file.
pub fn read_experiment(path: &Path) -> Result<ExperimentConfig, ExperimentError> {
    let bad = |problem: String| ExperimentError::Invalid { path: path.to_path_buf(), problem };
    let text =
        std::fs::read_to_string(path).map_err(|error| ExperimentError::Read { path: path.to_path_buf(), error })?;
    let mut config: ExperimentConfig =
        toml::from_str(&text).map_err(|e| bad(crate::toml_error::describe_toml_error(&e, &text)))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    config.scenario = folder.join(&config.scenario);
    config.habits = config.habits.iter().map(|h| absolute(&folder.join(h))).collect();
    config.new_cues.weather = absolute(&folder.join(&config.new_cues.weather));
    if config.habits.is_empty() || config.seeds == 0 || config.observe_days == 0 || config.test_days <= 0.0 {
        return Err(bad("habits, seeds, observe_days and test_days must not be empty or zero".into()));
    }
    if !config.test_days.is_finite() {
        return Err(bad(format!("test_days: {} is not a finite number of days", config.test_days)));
    }
    // Every run's seed must be one a scenario file can hold (a TOML integer), so that any run
    // can be repeated on its own by writing its seed into the scenario.
    let largest = i64::MAX.unsigned_abs();
    if config.first_seed.checked_add(config.seeds - 1).is_none_or(|last| last > largest) {
        return Err(bad(format!(
            "seeds: {} seeds from first_seed {} run past the largest seed a scenario can hold, {largest}",
            config.seeds, config.first_seed
        )));
    }
    Ok(config)
}

fn absolute(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The scenario with another habit and seed, and for the new-cue split another weather.
fn variant(config: &ExperimentConfig, habit: &Path, seed: u64, split: Split) -> Result<Scenario, Error> {
    let path = &config.scenario;
    let bad = |problem: String| ExperimentError::Invalid { path: path.clone(), problem };
    let text = std::fs::read_to_string(path).map_err(|error| ExperimentError::Read { path: path.clone(), error })?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let household = table
        .get_mut("household")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| bad("an experiment needs a scenario with a [household]".into()))?;
    if split == Split::NewCues {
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

/// Whether an experiment simulates its runs or reads the logs an earlier one left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Runs {
    /// Simulate every run.
    Simulate,
    /// Read the runs' logs where both are already there (to learn and score anew; they must
    /// come from the same scenario, habits, seeds and days), simulate the others.
    Reuse,
}

/// One simulated run's logs.
struct Logs {
    /// The objects, in column order.
    names: Vec<String>,
    /// What the robot perceived.
    observed: Vec<ObservationRecord>,
    /// The truth at the same patrols.
    truth: Vec<ObservationRecord>,
    /// The truth log's file, to name in errors.
    truth_path: PathBuf,
    /// The occupant's own changes (analysis only).
    occupant: Vec<OccupantChange>,
}

/// Runs the scenario for `days` observing only, with its logs under `folder/<name>_*.csv` —
/// or, with [`Runs::Reuse`], reads those logs if an earlier run left both.
fn simulate(scenario: &Scenario, days: f64, folder: &Path, name: &str, runs: Runs) -> Result<Logs, Error> {
    let observations = folder.join(format!("{name}_observations.csv"));
    let truth_path = folder.join(format!("{name}_truth.csv"));
    let occupant_path = folder.join(format!("{name}_occupant.csv"));
    let logged = [&observations, &truth_path, &occupant_path].iter().all(|p| p.exists());
    if !(runs == Runs::Reuse && logged) {
        let options = PatrolOptions {
            days,
            observations: Some(observations.clone()),
            truth: Some(truth_path.clone()),
            occupant_log: Some(occupant_path.clone()),
            ..Default::default()
        };
        run_patrol(scenario, &options, &AtomicBool::new(false))?;
    }
    let (names, observed) = read_observations(&observations)?;
    let (_, truth) = read_observations(&truth_path)?;
    let occupant = read_occupant_log(&occupant_path)?;
    Ok(Logs { names, observed, truth, truth_path, occupant })
}

/// What an experiment came to: every result row, the claims, the figures drawn, and the models
/// that could not be learned.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentRun {
    /// Simulated runs (each habit and seed, both splits).
    pub runs: u64,
    /// One row per model and split, in a fixed order.
    pub rows: Vec<ResultRow>,
    /// The paper's claims at the full observation period.
    pub claims: Vec<ClaimRow>,
    /// The figures written.
    pub figures: Vec<PathBuf>,
    /// Models with no result row because nothing could be learned.
    pub not_learned: Vec<NotLearned>,
}

/// A model of the experiment that could not be learned, and why (too few days to see a
/// footprint, say).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotLearned {
    /// The habit.
    pub habit: String,
    /// The object set.
    pub objects: String,
    /// The method.
    pub method: Variant,
    /// Days observed.
    pub days: usize,
    /// The seed.
    pub seed: u64,
    /// Why.
    pub reason: String,
}

/// Runs the experiment of `config` into `out`: the runs' logs under `out/runs/`, then
/// results.csv (one row per model and split), summary.csv (means and 95 % intervals),
/// report.json (the config, claims, summary and the models not learned), experiment.rrd and the
/// figures; the recording with its layout if `blueprint`. With [`Runs::Reuse`], runs whose logs
/// are already there are read, not simulated again.
pub fn run_experiment(
    config: &ExperimentConfig,
    out: &Path,
    runs: Runs,
    blueprint: bool,
) -> Result<ExperimentRun, Error> {
    for file in [MANIFEST, CLAIM] {
        refuse_other_kind(out, file, "a shard")?;
    }
    let (mut rows, mut not_learned) = (Vec::new(), Vec::new());
    for evaluated in evaluate_jobs(config, out, runs, &jobs(config))? {
        rows.extend(evaluated.rows);
        not_learned.extend(evaluated.not_learned);
    }
    write_outputs(config, out, rows, not_learned, blueprint)
}

/// Runs shard `shard` of the experiment of `config` into `out`: its jobs' logs under
/// `out/runs/`, their result rows in `out/results.csv` and, last, `out/shard.json` (the
/// experiment's digest, the shard, its jobs). A shard `out` already holds, done and of the same
/// experiment and binary, is not run again.
pub fn run_shard(config: &ExperimentConfig, out: &Path, shard: Shard, runs: Runs) -> Result<ShardRun, Error> {
    let digest = experiment_digest(config)?;
    let all = jobs(config);
    let mine: Vec<Job> = all.iter().copied().filter(|job| shard.holds(job.index)).collect();
    match found(out, &digest, shard)? {
        Found::Done => return Ok(ShardRun { shard, jobs: mine.len(), skipped: true }),
        Found::Other(what) => {
            return Err(ExperimentError::Invalid { path: out.join(MANIFEST), problem: format!("holds {what}") }.into());
        }
        Found::Nothing => {}
    }
    refuse_other_kind(out, "summary.csv", "an unsharded experiment")?;
    std::fs::create_dir_all(out).map_err(|error| Error::Write { path: out.to_path_buf(), error })?;
    claim(out, shard)?;
    if out.join(MANIFEST).exists() {
        // Cut short, or its results.csv changed since: the shard is run again.
        std::fs::remove_file(out.join(MANIFEST)).map_err(|error| Error::Write { path: out.join(MANIFEST), error })?;
    }
    let evaluated = evaluate_jobs(config, out, runs, &mine)?;
    let mut rows = Vec::new();
    let mut done = Vec::new();
    for (job, evaluated) in mine.iter().zip(evaluated) {
        done.push(JobDone {
            index: job.index,
            habit_file: habit_name(&config.habits[job.habit]),
            seed: job.seed,
            rows: evaluated.rows.len(),
            not_learned: evaluated.not_learned,
        });
        rows.extend(evaluated.rows);
    }
    let results = out.join("results.csv");
    write_csv(&results, &rows)?;
    let manifest = Manifest {
        digest,
        version: env!("CARGO_PKG_VERSION").into(),
        shard: shard.to_string(),
        index: shard.index,
        count: shard.count,
        total_jobs: all.len(),
        config: config.clone(),
        jobs: done,
        results_sha256: file_sha256(&results)?,
    };
    write_manifest(out, &manifest)?;
    Ok(ShardRun { shard, jobs: mine.len(), skipped: false })
}

/// Refused if `out` holds `file`, the mark of another kind of run (`kind`): a shard and an
/// unsharded run both write results.csv and runs/, so one would write over the other's.
fn refuse_other_kind(out: &Path, file: &str, kind: &str) -> Result<(), Error> {
    if out.join(file).exists() {
        let problem = format!("is {kind}'s, kept: give this run a folder of its own");
        return Err(ExperimentError::Invalid { path: out.join(file), problem }.into());
    }
    Ok(())
}

/// What a shard run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardRun {
    /// Which shard.
    pub shard: Shard,
    /// Its jobs.
    pub jobs: usize,
    /// Whether it was already done, and so not run again.
    pub skipped: bool,
}

/// Puts the shards in `folders` together into `out`: the same results.csv, summary.csv,
/// report.json, experiment.rrd and figures as the unsharded run writes. Shards of another
/// experiment or binary, shards given twice or missing are refused, naming which.
pub fn merge_shards(folders: &[PathBuf], out: &Path, blueprint: bool) -> Result<ExperimentRun, Error> {
    let target = absolute(out);
    if let Some(folder) = folders.iter().find(|f| absolute(f) == target) {
        return Err(ExperimentError::Shards(format!(
            "--out {} is one of the shards: its results.csv would be written over",
            folder.display()
        ))
        .into());
    }
    for file in [MANIFEST, CLAIM] {
        refuse_other_kind(out, file, "a shard")?;
    }
    let (config, rows, not_learned) = gather(folders)?;
    std::fs::create_dir_all(out).map_err(|error| Error::Write { path: out.to_path_buf(), error })?;
    write_outputs(&config, out, rows, not_learned, blueprint)
}

/// Writes an experiment's results.csv, summary.csv, report.json, experiment.rrd, figures and
/// tables (`tables/*.md`).
fn write_outputs(
    config: &ExperimentConfig,
    out: &Path,
    rows: Vec<ResultRow>,
    not_learned: Vec<NotLearned>,
    blueprint: bool,
) -> Result<ExperimentRun, Error> {
    let summary = summarise(&rows);
    write_csv(&out.join("results.csv"), &rows)?;
    write_csv(&out.join("summary.csv"), &summary)?;
    let claims = claims(&rows, config.observe_days);
    let report = serde_json::json!({
        "config": config, "claims": claims, "summary": summary, "not_learned": not_learned
    });
    crate::write_json(&out.join("report.json"), &report)?;
    record_experiment(config, &summary, &claims, &out.join("experiment.rrd"), blueprint)?;
    let figures = plot_curves(&summary, out)?;
    experiment_tables(&summary, &claims, config.observe_days).write(&out.join("tables"))?;
    let runs = config.habits.len() as u64 * config.seeds * 2;
    Ok(ExperimentRun { runs, rows, claims, figures, not_learned })
}

/// `jobs` simulated (their logs under `out/runs/`), learned from and scored, in parallel; in
/// their order.
fn evaluate_jobs(config: &ExperimentConfig, out: &Path, runs: Runs, jobs: &[Job]) -> Result<Vec<Evaluated>, Error> {
    let runs_folder = out.join("runs");
    std::fs::create_dir_all(&runs_folder).map_err(|error| Error::Write { path: runs_folder.clone(), error })?;
    jobs.par_iter()
        .map(|&Job { habit: h, seed, .. }| {
            let habit_path = &config.habits[h];
            let same = variant(config, habit_path, seed, Split::SameWeather)?;
            // `variant` puts the habit into the scenario's occupant, so it is there.
            let habit: Habit = same.habit.clone().ok_or_else(|| ExperimentError::Invalid {
                path: config.scenario.clone(),
                problem: "an experiment needs a scenario with an occupant".into(),
            })?;
            let name = format!("{}_seed{seed}", habit.name);
            let days = config.observe_days as f64 + config.test_days;
            let seen = simulate(&same, days, &runs_folder, &format!("{name}_same"), runs)?;
            let new = variant(config, habit_path, seed, Split::NewCues)?;
            let unseen = simulate(&new, config.test_days, &runs_folder, &format!("{name}_new"), runs)?;
            evaluate(config, &habit, seed, &seen, &unseen)
        })
        .collect()
}

/// Writes the experiment's curves and claims as a rerun recording at `path`, with its layout if
/// `blueprint`.
pub fn record_experiment(
    config: &ExperimentConfig,
    summary: &[SummaryRow],
    claims: &[ClaimRow],
    path: &Path,
    blueprint: bool,
) -> Result<(), Error> {
    let target = RecordingTarget::File(path.to_path_buf());
    let recorder = Recorder::open_for("habitbot-experiment", &target, "experiment", config.first_seed)?;
    recorder.log_experiment(summary, claims, blueprint)?;
    Ok(recorder.flush()?)
}

/// Reads a `summary.csv` an experiment wrote.
pub fn read_summary(path: &Path) -> Result<Vec<SummaryRow>, ExperimentError> {
    read_summary_rows(path).map_err(|problem| ExperimentError::Invalid { path: path.to_path_buf(), problem })
}

/// The claims of the `report.json` an experiment wrote.
pub fn read_claims(path: &Path) -> Result<Vec<ClaimRow>, ExperimentError> {
    let invalid = |problem: String| ExperimentError::Invalid { path: path.to_path_buf(), problem };
    let text =
        std::fs::read_to_string(path).map_err(|error| ExperimentError::Read { path: path.to_path_buf(), error })?;
    #[derive(Deserialize)]
    struct Report {
        claims: Vec<ClaimRow>,
    }
    let report: Report = serde_json::from_str(&text).map_err(|e| invalid(format!("`claims`: {e}")))?;
    Ok(report.claims)
}

/// Writes `rows` as CSV to `path`.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), Error> {
    let fail = |error: csv::Error| Error::Csv { path: path.to_path_buf(), error };
    let mut writer = csv::Writer::from_path(path).map_err(fail)?;
    for row in rows {
        writer.serialize(row).map_err(fail)?;
    }
    writer.flush().map_err(|e| fail(e.into()))
}
