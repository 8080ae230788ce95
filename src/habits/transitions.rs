//! The robot's model of how the cues move: for each cue cluster, the probability of its next
//! bin given its bin now and the home's settings (an AC that is on cools the thermometer), fitted
//! from consecutive patrols of the robot's own observations.
//!
//! Counts are smoothed twice: the settings-free transition P(b′ | b) adds `smoothing` to every
//! count, and the transition under settings σ is pulled towards it with the weight of `prior`
//! observations, P(b′ | b, σ) = (n(b, σ, b′) + prior · P(b′ | b)) / (n(b, σ) + prior), so a
//! setting seen rarely borrows from what the cue does anyway. A home with more than
//! [`MAX_CONDITIONS`] setting combinations is modelled without conditioning on them.

use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::state::View;

/// Above this many setting combinations, cue transitions are not conditioned on the settings.
pub const MAX_CONDITIONS: usize = 64;

/// How transitions are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransitionConfig {
    /// Added to every count of the settings-free transition.
    pub smoothing: f64,
    /// Weight, in observations, of the settings-free transition in each conditioned one.
    pub prior: f64,
}

impl Default for TransitionConfig {
    fn default() -> Self {
        Self { smoothing: 0.5, prior: 2.0 }
    }
}

/// Row-stochastic matrices per cue cluster and setting combination: `matrices[c][σ][b][b′]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transitions {
    /// The levels of each setting cluster (the mixed radix of σ).
    pub setting_levels: Vec<usize>,
    /// Whether σ is used (false: one matrix per cue cluster).
    pub conditioned: bool,
    /// The matrices.
    pub matrices: Vec<Vec<Vec<Vec<f64>>>>,
}

impl Transitions {
    /// Fits the model to consecutive `views`.
    pub fn fit(abstraction: &Abstraction, views: &[View], config: &TransitionConfig) -> Self {
        let setting_levels: Vec<usize> = abstraction.settings.iter().map(|s| s.levels).collect();
        let combos: usize = setting_levels.iter().product();
        let conditioned = combos <= MAX_CONDITIONS;
        let combos = if conditioned { combos } else { 1 };
        let bins = abstraction.cue_bin_counts();
        let mut counts: Vec<Vec<Vec<Vec<f64>>>> = bins.iter().map(|&n| vec![vec![vec![0.0; n]; n]; combos]).collect();
        let mut free: Vec<Vec<Vec<f64>>> = bins.iter().map(|&n| vec![vec![0.0; n]; n]).collect();
        for pair in views.windows(2) {
            let (before, after) = (&pair[0].values, &pair[1].values);
            let levels = abstraction.setting_levels(before);
            // Settings changed during the step: which held is unknown, so only the free count.
            let sigma = (levels == abstraction.setting_levels(after))
                .then(|| if conditioned { combination(&setting_levels, &levels) } else { 0 });
            let (from, to) = (abstraction.cue_bins(before), abstraction.cue_bins(after));
            for c in 0..bins.len() {
                free[c][from[c]][to[c]] += 1.0;
                if let Some(sigma) = sigma {
                    counts[c][sigma][from[c]][to[c]] += 1.0;
                }
            }
        }
        let matrices = counts
            .iter()
            .zip(&free)
            .map(|(by_sigma, free)| {
                let free: Vec<Vec<f64>> = free
                    .iter()
                    .enumerate()
                    .map(|(b, row)| {
                        let total: f64 = row.iter().sum::<f64>() + config.smoothing * row.len() as f64;
                        if total > 0.0 {
                            row.iter().map(|n| (n + config.smoothing) / total).collect()
                        } else {
                            // Never seen and no smoothing: the cue is taken to stay.
                            (0..row.len()).map(|k| if k == b { 1.0 } else { 0.0 }).collect()
                        }
                    })
                    .collect();
                by_sigma
                    .iter()
                    .map(|rows| {
                        rows.iter()
                            .zip(&free)
                            .map(|(row, free_row)| {
                                let total: f64 = row.iter().sum::<f64>() + config.prior;
                                if total > 0.0 {
                                    row.iter().zip(free_row).map(|(n, p)| (n + config.prior * p) / total).collect()
                                } else {
                                    free_row.clone()
                                }
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Self { setting_levels, conditioned, matrices }
    }

    /// The distribution of cue cluster `c` one step after `p`, the settings at `levels`.
    pub fn step(&self, c: usize, levels: &[usize], p: &[f64]) -> Vec<f64> {
        let sigma = if self.conditioned { combination(&self.setting_levels, levels) } else { 0 };
        let matrix = &self.matrices[c][sigma];
        let mut next = vec![0.0; p.len()];
        for (pb, row) in p.iter().zip(matrix) {
            if *pb != 0.0 {
                for (n, t) in next.iter_mut().zip(row) {
                    *n += pb * t;
                }
            }
        }
        next
    }
}

/// The index of a setting combination in mixed radix.
fn combination(radix: &[usize], levels: &[usize]) -> usize {
    radix.iter().zip(levels).fold(0, |acc, (r, l)| acc * r + l)
}
