//! The occupant's own log of changes (ground truth, for analysis only): every change they made,
//! when, and whether their habit asked for it. A simulated run writes it beside the truth log;
//! the error decomposition ([`super::causes`]) reads it to tell the changes the patrols never saw
//! and the irregular ones from the rest. The robot never reads it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// One change the occupant made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OccupantChange {
    /// Sim time \[s\].
    pub time_secs: f64,
    /// The object.
    pub object: String,
    /// Its new state, as the observation log writes it (`open`, `on`, …).
    pub state: String,
    /// Whether the habit asked for it (false: an irregular change).
    pub regular: bool,
}

/// Why an occupant log cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("{}: {error}", path.display())]
pub struct OccupantLogError {
    /// The file.
    pub path: PathBuf,
    /// Why (the CSV reader names the row and field).
    pub error: csv::Error,
}

/// Reads an occupant log.
pub fn read_occupant_log(path: &Path) -> Result<Vec<OccupantChange>, OccupantLogError> {
    let fail = |error: csv::Error| OccupantLogError { path: path.to_path_buf(), error };
    let mut reader = csv::Reader::from_path(path).map_err(fail)?;
    reader.deserialize().map(|row| row.map_err(fail)).collect()
}
