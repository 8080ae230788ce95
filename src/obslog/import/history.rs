//! A home's history as it is exported: Home Assistant's history (the panel's CSV download,
//! `entity_id,state,last_changed`, or the REST API's `/api/history/period` JSON, one array per
//! entity) and smart-home event files of the CASAS form (`2010-11-04 00:03:50.209589 D001 OPEN`).
//! Each becomes the same list of state changes; nothing is interpreted here.

use std::path::{Path, PathBuf};

use chrono::{DateTime, NaiveDateTime, Utc};

use super::ImportError;

/// The formats `habitbot import --from` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HistoryFormat {
    /// Home Assistant: its history CSV, or the REST API's JSON (told apart by the first
    /// character that is not a space: `[` is JSON).
    HomeAssistant,
    /// Event lines `DATE TIME SENSOR VALUE`, in the home's local time (CASAS).
    Events,
}

/// One state an entity took, as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    /// The entity (`binary_sensor.front_door`, a CASAS sensor `D001`).
    pub entity: String,
    /// When, in UTC.
    pub time: DateTime<Utc>,
    /// The state as written (`on`, `21.5`, `unavailable`).
    pub state: String,
    /// The attributes the JSON history gives with the state (none in CSV and event files).
    pub attributes: Option<serde_json::Map<String, serde_json::Value>>,
    /// Where: the file's index in the list read, and its line (JSON: the entry's number in its
    /// entity's array, from 1).
    pub at: (usize, usize),
}

/// A time as the file writes it: with a zone (Home Assistant writes UTC, `…+00:00` or `…Z`), or
/// without (an event file's local clock, which `local` turns into UTC).
pub(super) fn parse_time(
    text: &str,
    local: Option<&dyn Fn(NaiveDateTime) -> Option<DateTime<Utc>>>,
) -> Result<DateTime<Utc>, String> {
    let text = text.trim();
    if let Ok(t) = DateTime::parse_from_rfc3339(text) {
        return Ok(t.with_timezone(&Utc));
    }
    // RFC 3339 with a space for the T, as some exports write it.
    if let Ok(t) = DateTime::parse_from_str(text, "%Y-%m-%d %H:%M:%S%.f%:z") {
        return Ok(t.with_timezone(&Utc));
    }
    let naive = NaiveDateTime::parse_from_str(text, "%Y-%m-%d %H:%M:%S%.f")
        .or_else(|_| NaiveDateTime::parse_from_str(text, "%Y-%m-%dT%H:%M:%S%.f"))
        .map_err(|_| format!("\"{text}\" is not a time (RFC 3339, e.g. 2024-03-01T08:00:00+00:00)"))?;
    match local {
        Some(local) => {
            local(naive).ok_or_else(|| format!("{text} does not exist on the home's clock (a daylight-saving gap)"))
        }
        None => Err(format!(
            "\"{text}\" has no zone: Home Assistant writes UTC with one (…+00:00); a local time is ambiguous"
        )),
    }
}

/// The changes of `path` (the `index`-th file read) in `format`, in file order. Event files'
/// local times become UTC by `local`.
pub fn read_history(
    path: &Path,
    index: usize,
    format: HistoryFormat,
    local: &dyn Fn(NaiveDateTime) -> Option<DateTime<Utc>>,
) -> Result<Vec<Change>, ImportError> {
    let text = std::fs::read_to_string(path).map_err(|error| ImportError::Read { file: path.to_path_buf(), error })?;
    match format {
        HistoryFormat::HomeAssistant if text.trim_start().starts_with('[') => read_json(path, index, &text),
        HistoryFormat::HomeAssistant => read_csv(path, index, &text),
        HistoryFormat::Events => read_events(path, index, &text, local),
    }
}

fn bad(file: &Path, line: usize, entity: &str, problem: String) -> ImportError {
    ImportError::Line { file: file.to_path_buf(), line, entity: entity.to_string(), problem }
}

fn not_format(file: &Path, problem: String) -> ImportError {
    ImportError::NotFormat { file: PathBuf::from(file), problem }
}

/// The history panel's CSV: a header naming `entity_id`, `state` and `last_changed` (in any
/// order; other columns are left alone), one change a line.
fn read_csv(path: &Path, index: usize, text: &str) -> Result<Vec<Change>, ImportError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| not_format(path, format!("no CSV header: {e}")))?.clone();
    let column = |name: &str| header.iter().position(|h| h == name);
    let (Some(entity), Some(state), Some(time)) = (column("entity_id"), column("state"), column("last_changed")) else {
        return Err(not_format(
            path,
            format!(
                "not a Home Assistant history CSV: its header must name entity_id, state and last_changed (it has {})",
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    };
    let mut changes = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| not_format(path, e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let get = |c: usize| record.get(c).unwrap_or("");
        let name = get(entity);
        let time = parse_time(get(time), None).map_err(|problem| bad(path, line, name, problem))?;
        changes.push(Change {
            entity: name.to_string(),
            time,
            state: get(state).to_string(),
            attributes: None,
            at: (index, line),
        });
    }
    Ok(changes)
}

/// The REST API's history: an array of arrays, each one entity's changes; with
/// `minimal_response` only the first of an array names its entity and carries attributes.
fn read_json(path: &Path, index: usize, text: &str) -> Result<Vec<Change>, ImportError> {
    let arrays: Vec<Vec<serde_json::Value>> = serde_json::from_str(text)
        .map_err(|e| not_format(path, format!("not a Home Assistant history (an array of arrays of states): {e}")))?;
    let mut changes = Vec::new();
    for array in arrays {
        let mut entity = String::new();
        for (k, entry) in array.iter().enumerate() {
            let entry_no = k + 1;
            let field = |name: &str| entry.get(name).and_then(serde_json::Value::as_str);
            if let Some(id) = field("entity_id") {
                entity = id.to_string();
            }
            if entity.is_empty() {
                return Err(not_format(path, format!("an entity's array whose entry {entry_no} names no entity_id")));
            }
            let at_entry = |problem: String| bad(path, entry_no, &entity, format!("entry {entry_no}: {problem}"));
            let state = field("state").ok_or_else(|| at_entry("no state".into()))?;
            // An attribute's change moves last_updated only: that is when the entry's values hold.
            let when = field("last_updated")
                .or_else(|| field("last_changed"))
                .ok_or_else(|| at_entry("no last_changed".into()))?;
            let time = parse_time(when, None).map_err(at_entry)?;
            let attributes = entry.get("attributes").and_then(serde_json::Value::as_object).cloned();
            changes.push(Change {
                entity: entity.clone(),
                time,
                state: state.to_string(),
                attributes,
                at: (index, entry_no),
            });
        }
    }
    Ok(changes)
}

/// CASAS event lines: date, time (local, fractions allowed), sensor, value, and anything after
/// (an activity label) left alone. Blank lines are skipped.
fn read_events(
    path: &Path,
    index: usize,
    text: &str,
    local: &dyn Fn(NaiveDateTime) -> Option<DateTime<Utc>>,
) -> Result<Vec<Change>, ImportError> {
    let mut changes = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.is_empty() {
            continue;
        }
        let [date, clock, sensor, value, ..] = words[..] else {
            return Err(not_format(
                path,
                format!(
                    "line {line_no}: not an event line (DATE TIME SENSOR VALUE, e.g. 2010-11-04 00:03:50.209589 D001 OPEN)"
                ),
            ));
        };
        let time = parse_time(&format!("{date} {clock}"), Some(local)).map_err(|problem| {
            if changes.is_empty() && line_no == 1 {
                not_format(path, format!("line 1: not an event line: {problem}"))
            } else {
                bad(path, line_no, sensor, problem)
            }
        })?;
        changes.push(Change {
            entity: sensor.to_string(),
            time,
            state: value.to_string(),
            attributes: None,
            at: (index, line_no),
        });
    }
    Ok(changes)
}
