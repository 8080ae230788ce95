//! The paper's baseline: remember every (cue → behaviour) pair, and for a new home state replay
//! the behaviour of the best-matching record; with no match, do nothing.
//!
//! A record's cue is the whole home the occupant met — weather, readings and settings — and its
//! behaviour the changes they made (none for an agreeable sample). [`Match::Exact`] takes the
//! records whose discretised cue (the same cluster bins and levels the IRL model uses, and every
//! setting's level) equals the state's, and replays the behaviour most of them show (the
//! earliest among equals); [`Match::Nearest`] replays the record nearest in normalised cue.

use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::fit::{Fit, FitReport, Training};
use super::footprints::Sample;
use super::learn::{LearnError, Learned};
use super::model::HabitModel;

/// The baseline's fit: remembering the kept samples, matched as the field says (none kept: a
/// memory that matches nothing).
pub struct Memorise(pub Match);

impl Fit for Memorise {
    fn fit(&self, training: Training<'_>) -> Result<(Learned, FitReport), LearnError> {
        Ok((Learned::Baseline(Memory::new(self.0, training.abstraction, training.kept)), FitReport::Model {}))
    }
}

/// How a state is matched to the records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Match {
    /// The same discretised cue.
    Exact,
    /// The nearest normalised cue.
    Nearest,
}

/// One remembered pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The cue, normalised.
    pub cue: Vec<f64>,
    /// The cue, discretised.
    pub key: Vec<usize>,
    /// The behaviour: the changes made (dimension, level).
    pub changes: Vec<(usize, usize)>,
}

/// The memorising baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// How states are matched.
    pub matching: Match,
    /// The discretisation and scale.
    pub abstraction: Abstraction,
    /// Every pair, in the order seen.
    pub records: Vec<Record>,
}

impl Memory {
    /// Remembers `samples`.
    pub fn new(matching: Match, abstraction: Abstraction, samples: &[&Sample]) -> Self {
        let records = samples
            .iter()
            .map(|s| Record {
                cue: abstraction.scale.normalise(&s.cue),
                key: key(&abstraction, &s.cue),
                changes: s.changes.clone(),
            })
            .collect();
        Self { matching, abstraction, records }
    }

    /// The record whose behaviour is replayed for `values`, if any matches.
    fn matching_record(&self, values: &[f64]) -> Option<&Record> {
        match self.matching {
            Match::Exact => {
                let key = key(&self.abstraction, values);
                let matches: Vec<&Record> = self.records.iter().filter(|r| r.key == key).collect();
                let votes = |r: &Record| matches.iter().filter(|m| m.changes == r.changes).count();
                // The most frequent behaviour; max_by_key keeps the last of equals, so go backwards.
                matches.iter().rev().max_by_key(|r| votes(r)).copied()
            }
            Match::Nearest => {
                let z = self.abstraction.scale.normalise(values);
                let distance = |r: &Record| r.cue.iter().zip(&z).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
                self.records.iter().min_by(|a, b| distance(a).total_cmp(&distance(b)))
            }
        }
    }
}

impl HabitModel for Memory {
    fn best_action(&self, values: &[f64]) -> Vec<(usize, usize)> {
        self.matching_record(values).map_or_else(Vec::new, |r| {
            r.changes.iter().filter(|&&(d, level)| values[d] as usize != level).copied().collect()
        })
    }
}

/// The discretised cue: each cue cluster's bin, then every setting's level.
fn key(abstraction: &Abstraction, values: &[f64]) -> Vec<usize> {
    let mut key = abstraction.cue_bins(values);
    key.extend(abstraction.dims.iter().zip(values).filter(|(d, _)| d.kind.is_setting()).map(|(_, v)| *v as usize));
    key
}
