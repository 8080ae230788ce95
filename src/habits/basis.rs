//! Basis functions over the abstracted home, and their feature expectations.
//!
//! Each basis function is the indicator of one combination of cluster states: a setting
//! cluster at one level together with a cue cluster in one bin, φ_(s,l,c,b)(S) = [s = l]·[c = b]
//! (with no cue clusters, [s = l] alone). The reward is R(S) = ω·φ(S). Pairs rather than whole
//! home states keep the basis linear in the number of clusters — a home of 5 cue clusters with 4
//! bins and 3 settings of 2–3 levels has 140 basis functions, where every combination would give
//! 12 · 1,024 — and a reward additive over them can still say "open the door when it is mild,
//! dry and calm outside".
//!
//! The feature expectation of taking settings σ at a cue is μ = Σ_{t<H} γ^t E[φ(S_t)]: the
//! settings stay as chosen, and each cue cluster's bin moves by the robot's transition model
//! ([`Transitions`]), from the bin it is in now.

use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::transitions::Transitions;

/// How far ahead feature expectations look, in time: a log's rows may be 30-minute patrols,
/// hourly meter readings or irregular, and the occupant's foresight does not depend on that.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiscountConfig {
    /// The discount over one hour.
    pub gamma_per_hour: f64,
    /// How far ahead \[h\].
    pub horizon_hours: f64,
}

impl Default for DiscountConfig {
    fn default() -> Self {
        // γ = 0.9 per 30-minute patrol and 4 patrols, as before rows could be any spacing.
        Self { gamma_per_hour: 0.81, horizon_hours: 2.0 }
    }
}

impl DiscountConfig {
    /// The discount per step of a log whose rows are `step_hours` apart: γ = γ_h^step and
    /// H = horizon / step rounded, at least 1.
    pub fn per_step(&self, step_hours: f64) -> Discount {
        let step = if step_hours.is_finite() && step_hours > 0.0 { step_hours } else { 0.5 };
        // Rows seconds apart would make the horizon thousands of steps; beyond MAX_HORIZON the
        // cue model is stepped no further (the discount still follows the step).
        let horizon = (self.horizon_hours / step).round().clamp(1.0, MAX_HORIZON as f64) as usize;
        Discount { gamma: self.gamma_per_hour.powf(step), horizon, step_hours: step }
    }
}

/// The most steps a feature expectation sums.
pub const MAX_HORIZON: usize = 96;

/// The discount per step of the log's rows, as feature expectations use it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Discount {
    /// γ, the discount per step.
    pub gamma: f64,
    /// H, the number of steps summed (t = 0 … H − 1).
    pub horizon: usize,
    /// The step: the median spacing of the rows learned from \[h\].
    pub step_hours: f64,
}

/// How a cue cluster's bins enter the basis functions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coding {
    /// One indicator per bin, \[c = b\].
    #[default]
    Bins,
    /// Threshold features: \[c > edge k\] for each edge, and one constant — the same span as the
    /// bins, but the norm bound ‖ω‖ ≤ 1 then favours rewards that change at few edges, and a
    /// value beyond the outer edges is treated like the nearest ones seen.
    Steps,
}

/// The basis: which index each (setting cluster, level, cue cluster, bin) has.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basis {
    /// Levels of each setting cluster.
    pub levels: Vec<usize>,
    /// Bins of each cue cluster.
    pub bins: Vec<usize>,
    /// How the bins are coded.
    #[serde(default)]
    pub coding: Coding,
}

impl Basis {
    /// The basis of an abstraction, its bins coded by `coding`.
    pub fn of(abstraction: &Abstraction, coding: Coding) -> Self {
        Self {
            levels: abstraction.settings.iter().map(|s| s.levels).collect(),
            bins: abstraction.cue_bin_counts(),
            coding,
        }
    }

    /// The number of basis functions.
    pub fn len(&self) -> usize {
        self.levels.iter().sum::<usize>() * self.bins.iter().sum::<usize>().max(1)
    }

    /// Whether there are none (a home with nothing to set).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index of the first function of setting cluster `s` at level `l` (its cue pairs follow).
    fn start(&self, s: usize, l: usize) -> usize {
        (self.levels[..s].iter().sum::<usize>() + l) * self.bins.iter().sum::<usize>().max(1)
    }

    /// μ for settings `levels` from cue bins `cue_bins`.
    pub fn expectations(
        &self,
        transitions: &Transitions,
        discount: &Discount,
        cue_bins: &[usize],
        levels: &[usize],
    ) -> Vec<f64> {
        let mut mu = vec![0.0; self.len()];
        let per_setting: usize = self.bins.iter().sum();
        if per_setting == 0 {
            let total: f64 = (0..discount.horizon).map(|t| discount.gamma.powi(t as i32)).sum();
            for (s, &l) in levels.iter().enumerate() {
                mu[self.start(s, l)] = total;
            }
            return mu;
        }
        // The discounted occupancy of each cue cluster's bins, laid out as the pairs are.
        let mut occupancy = vec![0.0; per_setting];
        let mut offset = 0;
        for (c, &n) in self.bins.iter().enumerate() {
            let mut p = vec![0.0; n];
            p[cue_bins[c]] = 1.0;
            let mut weight = 1.0;
            for t in 0..discount.horizon {
                if t > 0 {
                    p = transitions.step(c, levels, &p);
                    weight *= discount.gamma;
                }
                for (o, pb) in occupancy[offset..offset + n].iter_mut().zip(&p) {
                    *o += weight * pb;
                }
            }
            if self.coding == Coding::Steps {
                // Entry 0 of the cluster: the constant (all the occupancy); entry k: the
                // occupancy above edge k − 1, a suffix sum.
                let block = &mut occupancy[offset..offset + n];
                let total: f64 = block.iter().sum();
                for k in (1..n.saturating_sub(1)).rev() {
                    block[k] += block[k + 1];
                }
                block[0] = total;
            }
            offset += n;
        }
        for (s, &l) in levels.iter().enumerate() {
            let start = self.start(s, l);
            mu[start..start + per_setting].copy_from_slice(&occupancy);
        }
        mu
    }

    /// What each basis function is, in words: `front_door=open & outdoor_c bin 2 (21.7 … 24.4)`.
    pub fn describe(&self, abstraction: &Abstraction) -> Vec<String> {
        let mut names = Vec::with_capacity(self.len());
        for (s, cluster) in abstraction.settings.iter().enumerate() {
            let kind = abstraction.dims[cluster.members[0]].kind;
            for l in 0..self.levels[s] {
                let setting = format!("{}={}", abstraction.name(&cluster.members), kind.level_name(l));
                if abstraction.cues.is_empty() {
                    names.push(setting.clone());
                }
                for cue in &abstraction.cues {
                    let cue_name = abstraction.name(&cue.members);
                    for b in 0..=cue.edges.len() {
                        let low = if b == 0 { "−∞".to_string() } else { format!("{:.2}", cue.edges[b - 1]) };
                        let high = cue.edges.get(b).map_or("∞".to_string(), |e| format!("{e:.2}"));
                        names.push(match self.coding {
                            Coding::Bins => format!("{setting} & {cue_name} in ({low}, {high}]"),
                            Coding::Steps if b == 0 => format!("{setting} (for {cue_name})"),
                            Coding::Steps => format!("{setting} & {cue_name} > {low}"),
                        });
                    }
                }
            }
        }
        names
    }
}
