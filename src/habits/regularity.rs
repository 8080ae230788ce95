//! The regularity filter: a habit is a behaviour repeated on a consistent cue.
//!
//! Cues are compared in the home's own units: each cue value is replaced by its rank among the
//! observed patrols (the share of them below it, ties counted half), so a spread of 0.1 means
//! "a tenth of what this home sees", whatever the dimension, and a cue that is nearly always the
//! same (rain is mostly 0 mm) has no spread to hide behind.
//!
//! For each kind of behaviour A (one setting changed one way; a sample that changed several
//! settings is a sample of each) and each cue dimension j, r_j(A) is the spread of A's
//! normalised cues — the paper's r(A), taken robustly as 1.4826 × the median absolute deviation
//! (the standard deviation of a normal sample, not inflated by the very outliers it must find).
//! The dimension is a consistent cue of A when A's median cue ± r_j(A) holds at most
//! `threshold` of the home's patrols: A happens in conditions the home is not usually in (a cue
//! spread over the whole range, or stuck where the home nearly always is, is no cue). A sample
//! further than `outlier_factor` · r_j(A) from the median in one of A's consistent dimensions is
//! irregular and dropped; so is every sample of a behaviour with
//! no consistent dimension, or seen fewer than `min_repeats` times. Agreeable samples are not
//! behaviours and are all kept.

use serde::{Deserialize, Serialize};

use super::footprints::{Sample, change_text};
use super::state::{Dimension, View};

/// The filter's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RegularityConfig {
    /// A cue dimension is consistent for a behaviour when the median of its cues ± their
    /// spread holds at most this share of the home's patrols.
    pub threshold: f64,
    /// Distance from the median cue, in spreads r_j(A), beyond which a sample is irregular.
    pub outlier_factor: f64,
    /// Behaviours seen fewer times than this are not habits.
    pub min_repeats: usize,
    /// Drop every sample of a behaviour with no consistent cue (the paper's reading of r(A));
    /// false keeps them: a behaviour with several reasons (a door shut for rain, for wind, for
    /// heat) has no one consistent cue, yet is a habit, and the reward can learn it against the
    /// agreeable samples.
    pub drop_without_cue: bool,
}

impl Default for RegularityConfig {
    fn default() -> Self {
        // Chosen by experiment (docs/METHOD.md, "Regularity filter").
        Self { threshold: 0.4, outlier_factor: 2.5, min_repeats: 2, drop_without_cue: true }
    }
}

/// A spread below this (in ranks) is taken as this: one patrol in fifty.
const SPREAD_FLOOR: f64 = 0.02;

/// What the filter made of one kind of behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourRegularity {
    /// The behaviour, `front_door closed→open`.
    pub behaviour: String,
    /// Its samples.
    pub count: usize,
    /// Those kept.
    pub kept: usize,
    /// r_j(A) for each cue dimension, by name, in ranks.
    pub spread: Vec<(String, f64)>,
    /// The share of the home's patrols within A's median cue ± r_j(A), per cue dimension.
    pub coverage: Vec<(String, f64)>,
    /// The dimensions of its consistent cue.
    pub consistent: Vec<String>,
}

/// The filter's verdict on each sample (`None`: kept; otherwise why it was dropped) and each
/// behaviour.
#[derive(Debug, Clone, PartialEq)]
pub struct Filtered {
    /// Per sample, in order.
    pub dropped: Vec<Option<String>>,
    /// Per behaviour.
    pub behaviours: Vec<BehaviourRegularity>,
}

/// Each cue dimension's observed values, sorted: the home's distribution.
struct Ranks {
    sorted: Vec<Vec<f64>>,
}

impl Ranks {
    fn of(dims: usize, home: &[View]) -> Self {
        let sorted = (0..dims)
            .map(|d| {
                let mut values: Vec<f64> = home.iter().map(|v| v.values[d]).collect();
                values.sort_by(f64::total_cmp);
                values
            })
            .collect();
        Self { sorted }
    }

    /// The rank of `x` in dimension `d`: the share of patrols below it, ties counted half.
    fn rank(&self, d: usize, x: f64) -> f64 {
        let values = &self.sorted[d];
        if values.is_empty() {
            return 0.5;
        }
        let below = values.partition_point(|v| *v < x);
        let not_above = values.partition_point(|v| *v <= x);
        (below as f64 + 0.5 * (not_above - below) as f64) / values.len() as f64
    }

    /// The share of patrols whose rank in `d` lies in [low, high]. A patrol's rank never falls
    /// as its value rises, so those patrols are one run of the sorted values, found by two
    /// binary searches.
    fn coverage(&self, d: usize, low: f64, high: f64) -> f64 {
        let values = &self.sorted[d];
        let from = values.partition_point(|v| self.rank(d, *v) < low);
        let to = values.partition_point(|v| self.rank(d, *v) <= high);
        to.saturating_sub(from) as f64 / values.len().max(1) as f64
    }
}

/// Runs the filter over `samples`, their cues ranked among the `home` patrols.
pub fn filter(dims: &[Dimension], samples: &[Sample], home: &[View], config: &RegularityConfig) -> Filtered {
    let ranks = Ranks::of(dims.len(), home);
    let cue_dims: Vec<usize> = (0..dims.len()).filter(|&d| !dims[d].kind.is_setting()).collect();
    let mut dropped = vec![None; samples.len()];
    // A behaviour is one setting changed one way; a sample that changed several is in each.
    let mut kinds: Vec<((usize, usize, usize), Vec<usize>)> = Vec::new();
    for (i, s) in samples.iter().enumerate() {
        for &(d, to) in &s.changes {
            let key = (d, s.cue[d] as usize, to);
            match kinds.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(i),
                None => kinds.push((key, vec![i])),
            }
        }
    }
    let mut behaviours = Vec::with_capacity(kinds.len());
    for &((d, from, to), ref members) in &kinds {
        let name = change_text(dims, d, from, to);
        let mut spread = Vec::with_capacity(cue_dims.len());
        let mut coverage = Vec::with_capacity(cue_dims.len());
        let mut consistent = Vec::new();
        for &j in &cue_dims {
            let column: Vec<f64> = members.iter().map(|&i| ranks.rank(j, samples[i].cue[j])).collect();
            let centre = median(&column);
            let r = 1.4826 * median(&column.iter().map(|u| (u - centre).abs()).collect::<Vec<_>>());
            let r = r.max(SPREAD_FLOOR);
            let covered = ranks.coverage(j, centre - r, centre + r);
            let half_width = config.outlier_factor * r;
            spread.push((dims[j].name.clone(), r));
            coverage.push((dims[j].name.clone(), covered));
            if covered <= config.threshold {
                consistent.push((j, centre, half_width));
            }
        }
        let mut kept = 0;
        for &i in members {
            let verdict = if members.len() < config.min_repeats {
                Some(format!("seen {} time(s), fewer than {}", members.len(), config.min_repeats))
            } else if consistent.is_empty() {
                config.drop_without_cue.then(|| "no consistent cue".to_string())
            } else {
                consistent
                    .iter()
                    .find(|&&(j, centre, half)| (ranks.rank(j, samples[i].cue[j]) - centre).abs() > half)
                    .map(|&(j, _, _)| format!("{} {} is outside its typical cue", dims[j].name, samples[i].cue[j]))
            };
            kept += usize::from(verdict.is_none());
            // Irregular in one of its changes is irregular.
            if dropped[i].is_none() {
                dropped[i] = verdict.map(|why| format!("{name}: {why}"));
            }
        }
        behaviours.push(BehaviourRegularity {
            behaviour: name,
            count: members.len(),
            kept,
            spread,
            coverage,
            consistent: consistent.iter().map(|&(j, _, _)| dims[j].name.clone()).collect(),
        });
    }
    Filtered { dropped, behaviours }
}

/// The median of `values` (0 for none).
fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    if sorted.len() % 2 == 1 { sorted[mid] } else { 0.5 * (sorted[mid - 1] + sorted[mid]) }
}
