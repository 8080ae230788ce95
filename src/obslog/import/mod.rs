//! `habitbot import`: a home's own history (Home Assistant, smart-home event files) as an
//! observation log the learner reads like a patrol's.
//!
//! Each column of the log is filled from one entity by the mapping (`mapping.rs`); a row holds
//! every entity's state as of its instant. Rows stand on a grid (`--every`) and, so that no
//! change the history holds is lost, at the changes of an object that changed more than once
//! between two grid instants: a door opened and shut again between them is two changes the
//! learner sees, where the grid's rows alone show none (one change shows between the grid's
//! two rows, and needs no row of its own, so the log stays about the grid's size). The report
//! counts, per object, the changes the grid alone would have missed, and the grid that would
//! have kept them.

mod history;
mod mapping;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use chrono::{DateTime, NaiveDateTime, TimeZone, Utc};
use serde::Serialize;

pub use history::{Change, HistoryFormat, read_history};
pub use mapping::{Checked, Kind, Mapping, Reading, Source, Target, suggest};

/// Why a history could not be imported: one message naming the file, its line and the entity.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file could not be read.
    #[error("{}: cannot read: {error}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A file that is not the format named.
    #[error("{}: {problem}", file.display())]
    NotFormat {
        /// The file.
        file: PathBuf,
        /// What it is not.
        problem: String,
    },
    /// A line of a history that cannot be read.
    #[error("{}: line {line}: {entity}: {problem}", file.display())]
    Line {
        /// The file.
        file: PathBuf,
        /// Its line (a JSON history: the entry's number in its entity's array).
        line: usize,
        /// The entity.
        entity: String,
        /// What is wrong.
        problem: String,
    },
    /// A mapping file that cannot be used.
    #[error("{}: {problem}", file.display())]
    Mapping {
        /// The mapping file.
        file: PathBuf,
        /// What is wrong, naming the field.
        problem: String,
    },
    /// An entity the mapping names that no file holds.
    #[error("{}: {column} reads {entity}, which the history does not hold ({known})", file.display())]
    Absent {
        /// The mapping file.
        file: PathBuf,
        /// The object or column.
        column: String,
        /// The entity.
        entity: String,
        /// What the history holds, for the user to pick from.
        known: String,
    },
    /// An `--every` that is no interval.
    #[error("--every: {0}")]
    Every(String),
    /// The log could not be written (nothing is left half written).
    #[error("{}: cannot write: {error}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// `habitbot import`'s report (JSON on standard output).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportReport {
    /// The log written.
    pub out: PathBuf,
    /// State changes read, of every entity.
    pub changes_read: usize,
    /// Entities the history holds that the mapping leaves out.
    pub entities_not_mapped: usize,
    /// The first and the last row, UTC (RFC 3339).
    pub from: String,
    /// See `from`.
    pub to: String,
    /// Rows written: on the grid, and at the changes of an object that changed more than once
    /// between two grid instants.
    pub rows: usize,
    /// Of them, on the grid.
    pub grid_rows: usize,
    /// Per object: its changes, and those the grid alone would have missed.
    pub objects: Vec<ObjectChanges>,
}

/// What became of one object's changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectChanges {
    /// The object.
    pub name: String,
    /// Its changes in the history (a state unlike the one before it).
    pub changes: usize,
    /// Of them, how many the grid's rows alone would not show (changed and changed back, or
    /// several changes, between two grid instants); the rows at the changes keep them.
    pub between_grid_instants: usize,
    /// The shortest time between two of its changes \[s\]: a grid at most that fine would
    /// have kept them on its own.
    pub shortest_gap_secs: Option<f64>,
}

/// Reads `--every` (`30m`, `1h`, `90s`, `15min`, `1d`) in seconds.
pub fn parse_every(text: &str) -> Result<f64, ImportError> {
    let text = text.trim();
    let split = text.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let scale = match unit.trim() {
        "s" | "sec" => 1.0,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        "d" => 86_400.0,
        other => {
            return Err(ImportError::Every(format!("\"{text}\": unknown unit \"{other}\" (s, m, h or d, as in 30m)")));
        }
    };
    match number.parse::<f64>() {
        Ok(n) if n > 0.0 && n.is_finite() => Ok(n * scale),
        _ => Err(ImportError::Every(format!("\"{text}\" is not a positive interval (as in 30m)"))),
    }
}

/// Every change in `files`, read in `format`, in file order; event files' local times in the
/// mapping's zone.
pub fn read_all(files: &[PathBuf], format: HistoryFormat, zone: chrono_tz::Tz) -> Result<Vec<Change>, ImportError> {
    let local = |naive: NaiveDateTime| zone.from_local_datetime(&naive).earliest().map(|t| t.with_timezone(&Utc));
    let mut changes = Vec::new();
    for (index, file) in files.iter().enumerate() {
        changes.extend(read_history(file, index, format, &local)?);
    }
    Ok(changes)
}

/// One column's values through time, each from its change on.
struct Timeline {
    name: String,
    target: Target,
    values: Vec<(DateTime<Utc>, Reading)>,
}

/// Writes the observation log of `changes` (read from `files`) to `out`, by `mapping`, with rows
/// every `every_secs` and at each change of an object.
pub fn import(
    files: &[PathBuf],
    changes: &[Change],
    mapping: &Checked,
    every_secs: f64,
    out: &Path,
) -> Result<ImportReport, ImportError> {
    let mut by_entity: HashMap<&str, Vec<&Change>> = HashMap::new();
    for change in changes {
        let list = by_entity.entry(&change.entity).or_default();
        if let Some(previous) = list.last()
            && change.time < previous.time
        {
            return Err(ImportError::Line {
                file: files[change.at.0].clone(),
                line: change.at.1,
                entity: change.entity.clone(),
                problem: format!(
                    "{} is before its change at {} (line {} of {}): times out of order",
                    change.time.to_rfc3339(),
                    previous.time.to_rfc3339(),
                    previous.at.1,
                    files[previous.at.0].display()
                ),
            });
        }
        list.push(change);
    }
    let mut timelines = Vec::new();
    for (name, source, target) in &mapping.columns {
        let Some(list) = by_entity.get(source.entity()) else {
            let mut known: Vec<&str> = by_entity.keys().copied().collect();
            known.sort_unstable();
            let shown = known.iter().take(12).copied().collect::<Vec<_>>().join(", ");
            return Err(ImportError::Absent {
                file: mapping.file.clone(),
                column: name.clone(),
                entity: source.entity().to_string(),
                known: format!("{} entities: {shown}{}", known.len(), if known.len() > 12 { ", …" } else { "" }),
            });
        };
        if let Some(attribute) = source.attribute()
            && list.iter().all(|c| c.attributes.is_none())
        {
            return Err(ImportError::Mapping {
                file: mapping.file.clone(),
                problem: format!(
                    "{name} reads attribute {attribute} of {}, of which the history gives no attributes (only Home Assistant's JSON history has them)",
                    source.entity()
                ),
            });
        }
        let mut values: Vec<(DateTime<Utc>, Reading)> = Vec::with_capacity(list.len());
        for change in list {
            let reading = mapping::read(source, target, change).map_err(|problem| ImportError::Line {
                file: files[change.at.0].clone(),
                line: change.at.1,
                entity: change.entity.clone(),
                problem,
            })?;
            let Some(reading) = reading else { continue };
            // A state repeated (an attribute changed) is no change.
            if values.last().is_none_or(|(_, last)| *last != reading) {
                values.push((change.time, reading));
            }
        }
        timelines.push(Timeline { name: name.clone(), target: target.clone(), values });
    }
    let first = timelines.iter().filter_map(|t| t.values.first().map(|v| v.0)).min();
    let last = timelines.iter().filter_map(|t| t.values.last().map(|v| v.0)).max();
    let (Some(first), Some(last)) = (first, last) else {
        return Err(ImportError::Mapping {
            file: mapping.file.clone(),
            problem: "maps no entity with a change".into(),
        });
    };
    // The grid stands on whole multiples of `every` since the epoch (a 30 min grid on :00 and
    // :30), from the first change on; the log's clock starts at its first row.
    let every_ms = ((every_secs * 1000.0).round() as i64).max(1);
    let grid_start = first.timestamp_millis().div_euclid(every_ms) * every_ms;
    let grid_start = if grid_start < first.timestamp_millis() { grid_start + every_ms } else { grid_start };
    // … to the first instant at or after the last change, so that the last states are in a row.
    let steps = (last.timestamp_millis() - grid_start).max(0).div_euclid(every_ms);
    let steps = if grid_start + steps * every_ms < last.timestamp_millis() { steps + 1 } else { steps };
    let grid: Vec<i64> = (0..=steps).map(|k| grid_start + k * every_ms).collect();
    let mut instants: Vec<i64> = grid.clone();
    // An object's one change between two grid instants shows between their rows; two or more
    // (opened and shut again) would not: then each of them gets a row of its own.
    for timeline in timelines.iter().filter(|t| matches!(t.target, Target::Object(_))) {
        let interval = |ms: i64| {
            (ms - grid_start).max(0).div_euclid(every_ms) + i64::from((ms - grid_start).rem_euclid(every_ms) > 0)
        };
        let times: Vec<i64> = timeline.values.iter().map(|(t, _)| t.timestamp_millis()).collect();
        for run in times.chunk_by(|a, b| interval(*a) == interval(*b)) {
            if run.len() >= 2 {
                instants.extend_from_slice(run);
            }
        }
    }
    instants.sort_unstable();
    instants.dedup();
    let start_ms = instants[0];
    let objects =
        timelines.iter().filter(|t| matches!(t.target, Target::Object(_))).map(|t| object_changes(t, &grid)).collect();
    write_log(out, &timelines, &instants, start_ms, mapping.zone)?;
    let mapped: std::collections::HashSet<&str> = mapping.columns.iter().map(|(_, s, _)| s.entity()).collect();
    let utc = |ms: i64| DateTime::<Utc>::from_timestamp_millis(ms).map_or_else(String::new, |t| t.to_rfc3339());
    Ok(ImportReport {
        out: out.to_path_buf(),
        changes_read: changes.len(),
        entities_not_mapped: by_entity.keys().filter(|e| !mapped.contains(*e)).count(),
        from: utc(instants[0]),
        to: utc(*instants.last().unwrap_or(&start_ms)),
        rows: instants.len(),
        grid_rows: grid.len(),
        objects,
    })
}

/// The value of `timeline` at `ms`: its last change at or before it (none before the first).
fn value_at(timeline: &Timeline, next: &mut usize, ms: i64) -> Option<Reading> {
    while *next < timeline.values.len() && timeline.values[*next].0.timestamp_millis() <= ms {
        *next += 1;
    }
    (*next > 0).then(|| timeline.values[*next - 1].1)
}

/// An object's changes, and how many the grid alone would show.
fn object_changes(timeline: &Timeline, grid: &[i64]) -> ObjectChanges {
    let changes: Vec<&(DateTime<Utc>, Reading)> =
        timeline.values.iter().filter(|(_, r)| *r != Reading::Missing).collect();
    let real = changes.windows(2).filter(|w| w[0].1 != w[1].1).count();
    let mut next = 0;
    let sampled: Vec<Reading> =
        grid.iter().filter_map(|&ms| value_at(timeline, &mut next, ms)).filter(|r| *r != Reading::Missing).collect();
    let shown = sampled.windows(2).filter(|w| w[0] != w[1]).count();
    let shortest = changes
        .windows(2)
        .filter(|w| w[0].1 != w[1].1)
        .map(|w| (w[1].0 - w[0].0).num_milliseconds() as f64 / 1000.0)
        .min_by(f64::total_cmp);
    ObjectChanges {
        name: timeline.name.clone(),
        changes: real,
        between_grid_instants: real.saturating_sub(shown),
        shortest_gap_secs: shortest,
    }
}

/// Writes the rows to a file beside `out` and renames it into place: an import that fails leaves
/// no log half written, and an earlier one as it was.
fn write_log(
    out: &Path,
    timelines: &[Timeline],
    instants: &[i64],
    start_ms: i64,
    zone: chrono_tz::Tz,
) -> Result<(), ImportError> {
    let partial = out.with_extension("csv.partial");
    let fail = |error: std::io::Error| ImportError::Write { file: out.to_path_buf(), error };
    let write = || -> Result<(), csv::Error> {
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)?;
        }
        let mut writer = csv::Writer::from_path(&partial)?;
        let mut header = vec!["time_secs".to_string(), "local_time".to_string()];
        for timeline in timelines {
            header.push(timeline.name.clone());
            if matches!(timeline.target, Target::Object(_)) {
                header.push(format!("{}_confidence", timeline.name));
            }
        }
        writer.write_record(&header)?;
        let mut next = vec![0usize; timelines.len()];
        let mut row: Vec<String> = Vec::with_capacity(header.len());
        for &ms in instants {
            row.clear();
            row.push(format!("{:.3}", (ms - start_ms) as f64 / 1000.0));
            let local = DateTime::<Utc>::from_timestamp_millis(ms).map(|t| t.with_timezone(&zone).naive_local());
            row.push(local.map_or_else(String::new, |t| t.format("%Y-%m-%dT%H:%M:%S").to_string()));
            for (timeline, next) in timelines.iter().zip(next.iter_mut()) {
                let value = value_at(timeline, next, ms);
                match (value, &timeline.target) {
                    (Some(Reading::Object(state)), _) => {
                        row.push(state.text());
                        // A sensor's state is known, not guessed from pixels.
                        row.push("1.000".into());
                    }
                    (_, Target::Object(_)) => row.extend([String::new(), String::new()]),
                    (Some(Reading::Number(v)), _) => row.push(format!("{v}")),
                    (Some(Reading::Seen(seen)), _) => row.push(u8::from(seen).to_string()),
                    _ => row.push(String::new()),
                }
            }
            writer.write_record(&row)?;
        }
        writer.flush()?;
        Ok(())
    };
    if let Err(error) = write() {
        let _ = std::fs::remove_file(&partial);
        return Err(fail(std::io::Error::other(error)));
    }
    std::fs::rename(&partial, out).map_err(fail)
}
