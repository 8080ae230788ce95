//! An experiment in shards, for the schedulers researchers already have (Slurm job arrays,
//! Kubernetes Indexed Jobs, HTCondor, GNU parallel): `--shard I/N` runs only the I-th of N
//! slices of the experiment's jobs (one job: a habit and a seed, both of its simulations and
//! everything learned from them) and writes their logs, their result rows and a manifest into
//! its folder; `experiment merge` checks that the shards belong together and writes what the
//! unsharded run writes (byte for byte, the recording as `rerun rrd compare` judges it). docs/SWEEPS.md shows the schedulers' side.
//!
//! Job j (habits outermost, then seeds, as the unsharded run orders its rows) belongs to shard
//! j mod N: the slices differ by at most one job, and (with no more shards than seeds) each holds
//! jobs of every habit.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::{ExperimentConfig, ExperimentError, NotLearned};
use crate::Error;
use crate::eval::ResultRow;
use crate::scenario::Scenario;

/// The I-th (from 0) of N slices of an experiment's jobs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which, 0 … count − 1.
    pub index: usize,
    /// How many.
    pub count: usize,
}

impl Shard {
    fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 || index >= count {
            return Err(format!("shard {index}/{count}: the index counts from 0 and must be below the count"));
        }
        Ok(Self { index, count })
    }

    /// Whether job `job` (its place in the experiment's order) is this shard's.
    pub fn holds(&self, job: usize) -> bool {
        job % self.count == self.index
    }

    /// The shard a scheduler has started this process as, from its environment: a Slurm job
    /// array task's `SLURM_ARRAY_TASK_ID` with `count`, or the array's size if it runs 0 … N − 1
    /// (`SLURM_ARRAY_TASK_MIN` 0, `SLURM_ARRAY_TASK_MAX` N − 1: a task resubmitted alone, as
    /// `--array=2`, is an array of one and needs `count`); else a Kubernetes Indexed Job's
    /// `JOB_COMPLETION_INDEX` with `count` (its `completions`, which the pod is not told). None
    /// outside an array.
    pub fn from_environment(count: Option<usize>) -> Result<Option<Shard>, String> {
        let var = |name: &str| std::env::var(name).ok().filter(|v| !v.trim().is_empty());
        let number = |name: &str| -> Result<Option<usize>, String> {
            var(name)
                .map(|text| text.trim().parse().map_err(|_| format!("{name}={text:?} is not a whole number")))
                .transpose()
        };
        if let Some(index) = number("SLURM_ARRAY_TASK_ID")? {
            let range =
                (number("SLURM_ARRAY_TASK_MIN")?, number("SLURM_ARRAY_TASK_MAX")?, number("SLURM_ARRAY_TASK_COUNT")?);
            let whole_array = match range {
                (Some(0), Some(max), Some(tasks)) if max + 1 == tasks => Some(tasks),
                _ => None,
            };
            let count = count.or(whole_array).ok_or_else(|| {
                "SLURM_ARRAY_TASK_ID is set, but the array does not run 0 … N − 1 (a task resubmitted alone?): \
                 give --shards N"
                    .to_string()
            })?;
            return Self::new(index, count).map(Some).map_err(|e| format!("from SLURM_ARRAY_TASK_ID: {e}"));
        }
        match (number("JOB_COMPLETION_INDEX")?, count) {
            (Some(index), Some(count)) => {
                Self::new(index, count).map(Some).map_err(|e| format!("from JOB_COMPLETION_INDEX: {e}"))
            }
            (Some(_), None) => Err("JOB_COMPLETION_INDEX is set but not how many shards there are: give --shards N \
                 (the Job's completions)"
                .into()),
            (None, _) => Ok(None),
        }
    }
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("{text:?} is not a shard: write I/N, as 0/4 for the first of four");
        let (index, count) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (index.trim().parse().map_err(|_| bad())?, count.trim().parse().map_err(|_| bad())?);
        Self::new(index, count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One job of an experiment: a habit and a seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    /// Its place in the experiment's order.
    pub index: usize,
    /// The habit's place in the config.
    pub habit: usize,
    /// The seed.
    pub seed: u64,
}

/// Every job of `config`, habits outermost.
pub fn jobs(config: &ExperimentConfig) -> Vec<Job> {
    (0..config.habits.len())
        .flat_map(|habit| (config.first_seed..config.first_seed + config.seeds).map(move |seed| (habit, seed)))
        .enumerate()
        .map(|(index, (habit, seed))| Job { index, habit, seed })
        .collect()
}

/// A job done, as a shard's manifest lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobDone {
    /// Its place in the experiment's order.
    pub index: usize,
    /// The habit's file, by its stem.
    pub habit_file: String,
    /// The seed.
    pub seed: u64,
    /// How many rows of the shard's results.csv are its own (they follow the jobs before it).
    pub rows: usize,
    /// Its models that could not be learned.
    pub not_learned: Vec<NotLearned>,
}

/// What a shard's folder holds besides its logs and results.csv: which experiment and shard it
/// is, and what it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`experiment_digest`] of the experiment.
    pub digest: String,
    /// The binary's version.
    pub version: String,
    /// `I/N`.
    pub shard: String,
    /// I.
    pub index: usize,
    /// N.
    pub count: usize,
    /// Jobs in the whole experiment.
    pub total_jobs: usize,
    /// The experiment, as the shard read it.
    pub config: ExperimentConfig,
    /// The shard's jobs, in order.
    pub jobs: Vec<JobDone>,
    /// SHA-256 of the shard's results.csv, so that a file cut short does not pass.
    pub results_sha256: String,
}

/// The manifest's file in a shard's folder.
pub const MANIFEST: &str = "shard.json";

/// A digest of what decides an experiment's results, wherever its files lie: the binary (its
/// version and its executable's bytes), the config's settings, and the contents of every file it reads (the scenario, its
/// map and weather, the habits, the new-cue weather).
pub fn experiment_digest(config: &ExperimentConfig) -> Result<String, Error> {
    let scenario = Scenario::load(&config.scenario)?;
    // The map's image path is resolved as it is read; the weather's is the scenario's own.
    let scenario_dir = config.scenario.parent().unwrap_or(Path::new("."));
    let mut files: Vec<PathBuf> = vec![config.scenario.clone(), scenario.map.source.clone()];
    files.push(scenario.map.metadata.image.clone());
    files.extend(scenario.file.household.iter().map(|h| scenario_dir.join(&h.weather)));
    files.extend(
        scenario.file.household.iter().filter_map(|h| h.weather_mapping.as_ref()).map(|m| scenario_dir.join(m)),
    );
    files.extend(config.habits.iter().cloned());
    files.push(config.new_cues.weather.clone());
    let mut settings = config.clone();
    settings.scenario = PathBuf::new();
    settings.habits = Vec::new();
    settings.new_cues.weather = PathBuf::new();
    let mut hash = Sha256::new();
    hash.update(format!("habitbot {}\n", env!("CARGO_PKG_VERSION")));
    // The version alone changes too seldom (results change with the code between releases): the
    // executable's own bytes stand for the build.
    let exe =
        std::env::current_exe().map_err(|error| ExperimentError::Read { path: PathBuf::from("habitbot"), error })?;
    hash.update(file_sha256(&exe)?);
    hash.update(serde_json::to_vec(&settings).map_err(Error::Print)?);
    for file in &files {
        let bytes = std::fs::read(file).map_err(|error| ExperimentError::Read { path: file.clone(), error })?;
        hash.update(Sha256::digest(&bytes));
    }
    Ok(hex(&hash.finalize()))
}

/// The start of a digest, enough to tell two apart in a message.
fn short(digest: &str) -> String {
    digest.chars().take(12).collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The SHA-256 of a file's bytes.
pub fn file_sha256(path: &Path) -> Result<String, ExperimentError> {
    let bytes = std::fs::read(path).map_err(|error| ExperimentError::Read { path: path.to_path_buf(), error })?;
    Ok(hex(&Sha256::digest(&bytes)))
}

/// Reads the manifest in `folder` and checks that its results.csv is whole.
pub fn read_manifest(folder: &Path) -> Result<Manifest, ExperimentError> {
    let path = folder.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => ExperimentError::Invalid {
            path: path.clone(),
            problem: "not there: this folder holds no finished shard (`experiment --shard I/N` writes it last)".into(),
        },
        _ => ExperimentError::Read { path: path.clone(), error },
    })?;
    let manifest = parse_manifest(&path, &text)?;
    check_results(folder, &manifest)?;
    Ok(manifest)
}

/// The manifest `text` of the file `path`, if its index, count and jobs fit one another.
fn parse_manifest(path: &Path, text: &str) -> Result<Manifest, ExperimentError> {
    let bad = |problem: String| ExperimentError::Invalid { path: path.to_path_buf(), problem };
    let manifest: Manifest = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let fits = manifest.count >= 1
        && manifest.index < manifest.count
        && manifest.shard == format!("{}/{}", manifest.index, manifest.count)
        && manifest.total_jobs == jobs(&manifest.config).len()
        && manifest.jobs.iter().all(|j| j.index < manifest.total_jobs && j.index % manifest.count == manifest.index);
    if !fits {
        return Err(bad(format!("shard {}: its index, count and jobs do not fit one another", manifest.shard)));
    }
    Ok(manifest)
}

/// Whether the results.csv in `folder` is the one `manifest`'s shard wrote.
fn check_results(folder: &Path, manifest: &Manifest) -> Result<(), ExperimentError> {
    let results = folder.join("results.csv");
    if file_sha256(&results)? != manifest.results_sha256 {
        return Err(ExperimentError::Invalid {
            path: results,
            problem: "is not the file the shard wrote (its SHA-256 differs from shard.json's)".into(),
        });
    }
    Ok(())
}

/// What a shard's folder holds.
pub enum Found {
    /// Nothing finished (no manifest, one cut short, or this shard's with its results.csv
    /// changed since): the shard is run.
    Nothing,
    /// That shard, done: it is not run again.
    Done,
    /// A finished shard of another index or experiment, and what to do: it is kept, and the
    /// run refused.
    Other(String),
}

/// What `folder` holds of shard `shard` of the experiment with `digest`. A manifest that cannot
/// be read (not one that is not there) is an error: the folder may hold a shard worth keeping.
pub fn found(folder: &Path, digest: &str, shard: Shard) -> Result<Found, ExperimentError> {
    let path = folder.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(Found::Nothing),
        Err(error) => return Err(ExperimentError::Read { path, error }),
    };
    // The manifest is renamed into place whole, so one that does not parse was not habitbot's.
    let Ok(m) = parse_manifest(&path, &text) else { return Ok(Found::Nothing) };
    let own_folder = "kept: give each shard a folder of its own";
    Ok(match (m.digest == digest, (m.index, m.count) == (shard.index, shard.count)) {
        // Its results.csv changed since: the shard's own folder, so it is run again.
        (true, true) if check_results(folder, &m).is_err() => Found::Nothing,
        (true, true) => Found::Done,
        (true, false) => Found::Other(format!("shard {} of this experiment, {own_folder}", m.shard)),
        (false, true) => Found::Other(format!(
            "shard {} of another experiment or binary (rebuilt, or a file it reads edited since), kept: \
             delete the folder to run the shard again",
            m.shard
        )),
        (false, false) => Found::Other(format!("shard {} of another experiment or binary, {own_folder}", m.shard)),
    })
}

/// The file a shard claims its folder with as it starts (its `I/N`), so that a second shard
/// started in the same folder (two array tasks given one `--out`) is refused, not mixed in.
pub const CLAIM: &str = "shard.claim";

/// Claims `folder` (which must exist) for `shard`: refused if another shard has. The claim is
/// written whole to a file of this process's own, then linked into place (which fails if a claim
/// is there), so that no claim is ever seen half written.
pub fn claim(folder: &Path, shard: Shard) -> Result<(), Error> {
    let path = folder.join(CLAIM);
    let mine = shard.to_string();
    let own = folder.join(format!("{CLAIM}.{}", std::process::id()));
    std::fs::write(&own, &mine).map_err(|error| Error::Write { path: own.clone(), error })?;
    let linked = std::fs::hard_link(&own, &path);
    // The link, if made, is the claim; this process's own name for it goes either way.
    std::fs::remove_file(&own).map_err(|error| Error::Write { path: own.clone(), error })?;
    match linked {
        Ok(()) => Ok(()),
        Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => {
            let held =
                std::fs::read_to_string(&path).map_err(|error| ExperimentError::Read { path: path.clone(), error })?;
            if held.trim() == mine {
                return Ok(()); // this shard's, from a run that did not finish
            }
            let problem = format!(
                "the folder is shard {}'s (it ran or runs there): give each shard a folder of its own",
                held.trim()
            );
            Err(ExperimentError::Invalid { path, problem }.into())
        }
        Err(error) => Err(Error::Write { path, error }),
    }
}

/// Writes the manifest: to a temporary file first, then renamed into place, so that a shard
/// killed while writing it leaves none (and is run again).
pub fn write_manifest(folder: &Path, manifest: &Manifest) -> Result<(), Error> {
    let path = folder.join(MANIFEST);
    let partial = folder.join(format!("{MANIFEST}.partial"));
    let write = |error| Error::Write { path: partial.clone(), error };
    let mut file = std::fs::File::create(&partial).map_err(write)?;
    let text = serde_json::to_string_pretty(manifest).map_err(|error| Error::Json { path: partial.clone(), error })?;
    file.write_all(text.as_bytes()).and_then(|()| file.sync_all()).map_err(write)?;
    std::fs::rename(&partial, &path).map_err(|error| Error::Write { path, error })
}

/// The shards in `folders` put back together: every job's rows and models not learned in the
/// experiment's order, and the config. A folder without a finished shard, a shard of another
/// experiment or binary, a shard given twice and a shard missing are refused, naming it.
pub fn gather(folders: &[PathBuf]) -> Result<(ExperimentConfig, Vec<ResultRow>, Vec<NotLearned>), Error> {
    let Some(first_folder) = folders.first() else {
        return Err(ExperimentError::Shards("no shard folders given".into()).into());
    };
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    for folder in folders {
        shards.push((folder.clone(), read_manifest(folder)?));
    }
    let (_, first) = &shards[0];
    let mismatch =
        |folder: &Path, problem: String| Error::from(ExperimentError::Invalid { path: folder.join(MANIFEST), problem });
    for (folder, manifest) in &shards {
        if manifest.digest != first.digest || manifest.version != first.version {
            return Err(mismatch(
                folder,
                format!(
                    "a shard of another experiment or binary (digest {}…, habitbot {}) than {}'s (digest {}…, habitbot {})",
                    short(&manifest.digest),
                    manifest.version,
                    first_folder.display(),
                    short(&first.digest),
                    first.version
                ),
            ));
        }
        if manifest.count != first.count {
            return Err(mismatch(
                folder,
                format!(
                    "shard {} is one of {}, but {} is one of {}",
                    manifest.shard, manifest.count, first.shard, first.count
                ),
            ));
        }
    }
    let mut by_index: Vec<Option<&PathBuf>> = vec![None; first.count];
    for (folder, manifest) in &shards {
        if manifest.index >= manifest.count || manifest.total_jobs != first.total_jobs {
            return Err(mismatch(
                folder,
                format!("shard {} does not fit {} of {} jobs", manifest.shard, first.shard, first.total_jobs),
            ));
        }
        if let Some(earlier) = by_index[manifest.index] {
            return Err(mismatch(
                folder,
                format!("shard {} given twice: here and in {}", manifest.shard, earlier.display()),
            ));
        }
        by_index[manifest.index] = Some(folder);
    }
    let missing: Vec<String> =
        (0..first.count).filter(|&i| by_index[i].is_none()).map(|i| format!("{i}/{}", first.count)).collect();
    if !missing.is_empty() {
        return Err(ExperimentError::Shards(format!(
            "shard {} missing (of {} given; every shard 0/{n} … {}/{n} is needed)",
            missing.join(", "),
            shards.len(),
            first.count - 1,
            n = first.count
        ))
        .into());
    }
    // Each job's rows, from the shard that ran it.
    let mut done: Vec<Option<(Vec<ResultRow>, Vec<NotLearned>)>> = vec![None; first.total_jobs];
    for (folder, manifest) in &shards {
        let results = folder.join("results.csv");
        let mut rows = crate::eval::read_results(&results)
            .map_err(|problem| ExperimentError::Invalid { path: results.clone(), problem })?
            .into_iter();
        for job in &manifest.jobs {
            let own: Vec<ResultRow> = rows.by_ref().take(job.rows).collect();
            match done.get_mut(job.index) {
                Some(slot @ None) if own.len() == job.rows => *slot = Some((own, job.not_learned.clone())),
                _ => {
                    return Err(mismatch(
                        folder,
                        format!("job {} does not fit the experiment or results.csv", job.index),
                    ));
                }
            }
        }
        if rows.next().is_some() {
            return Err(mismatch(folder, "its results.csv has more rows than its jobs".into()));
        }
    }
    let (mut rows, mut not_learned) = (Vec::new(), Vec::new());
    for (index, job) in done.into_iter().enumerate() {
        let (own, failed) = job.ok_or_else(|| ExperimentError::Shards(format!("no shard ran job {index}")))?;
        rows.extend(own);
        not_learned.extend(failed);
    }
    // The config as shard 0 read it (its paths are that machine's), whatever the order given.
    let zero = shards.iter().find(|(_, m)| m.index == 0).map_or(first, |(_, m)| m);
    Ok((zero.config.clone(), rows, not_learned))
}

/// The experiment's jobs and how `count` shards split them, as JSON: counts and the simulated
/// days (each job simulates the observed and same-weather test days, then the new-cue days), so
/// that a user can size a job array; `this`, the shard this process would run, if it knows.
pub fn plan(config: &ExperimentConfig, count: usize, this: Option<Shard>) -> serde_json::Value {
    let all = jobs(config);
    let days_per_job = config.observe_days as f64 + 2.0 * config.test_days;
    let name = |job: &Job| habit_name(&config.habits[job.habit]);
    let shards: Vec<serde_json::Value> = (0..count.max(1))
        .map(|index| {
            let shard = Shard { index, count: count.max(1) };
            let mine: Vec<&Job> = all.iter().filter(|job| shard.holds(job.index)).collect();
            serde_json::json!({
                "shard": shard.to_string(),
                "jobs": mine.len(),
                "simulated_days": mine.len() as f64 * days_per_job,
                "runs": mine.iter().map(|job| serde_json::json!({
                    "job": job.index, "habit": name(job), "seed": job.seed
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "habits": config.habits.iter().map(|h| h.display().to_string()).collect::<Vec<_>>(),
        "seeds": { "first": config.first_seed, "count": config.seeds },
        "jobs": all.len(),
        "simulations": 2 * all.len(),
        "simulated_days_per_job": days_per_job,
        "simulated_days": all.len() as f64 * days_per_job,
        "shard_count": count.max(1),
        "this_shard": this.map(|s| s.to_string()),
        "shards": shards,
    })
}

/// The name a habit's jobs go by in manifests and plans: its file's stem.
pub(super) fn habit_name(path: &Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}
