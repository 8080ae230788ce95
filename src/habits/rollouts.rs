//! Each cue cluster's roll-out by the robot's cue model: from one of its bins, under one setting
//! combination, its discounted occupancy of its bins (coded as the basis codes them) and, for
//! the cells, its distribution at each step. Feature expectations are put together from these
//! ([`super::basis::Basis::expectations`]).
//!
//! A model keeps every roll-out it can be asked for ([`Rollouts`]: each cluster × bin × setting
//! combination, at most [`super::transitions::MAX_CONDITIONS`] combinations): judging a week
//! asks V of every setting combination at every patrol, and each V rolled out every cue cluster
//! again — a fifth of the paper experiment's scoring pass.

use std::sync::OnceLock;

use super::basis::{Coding, Discount};
use super::transitions::Transitions;

/// One cue cluster's roll-out from one bin under one setting combination.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Σ_{t<H} γ^t P(bin at step t), coded as the basis codes the bins.
    pub occupancy: Vec<f64>,
    /// The distribution at each step t < H; empty unless asked for (the cells need it).
    pub steps: Vec<Vec<f64>>,
    /// The sum of each step's distribution (1 but for rounding), where `steps` are kept: what
    /// a cell that spans the whole cluster reads, summed once for all of them.
    pub totals: Vec<f64>,
}

impl Rollout {
    /// Cue cluster `c` of `bins` bins, from bin `bin`, the settings at `levels`.
    pub fn new(
        transitions: &Transitions,
        discount: &Discount,
        coding: Coding,
        keep_steps: bool,
        (c, bins, bin): (usize, usize, usize),
        levels: &[usize],
    ) -> Self {
        let mut occupancy = vec![0.0; bins];
        let mut steps = Vec::new();
        let mut totals = Vec::new();
        let mut p = vec![0.0; bins];
        p[bin] = 1.0;
        let mut weight = 1.0;
        for t in 0..discount.horizon {
            if t > 0 {
                p = transitions.step(c, levels, &p);
                weight *= discount.gamma;
            }
            for (o, pb) in occupancy.iter_mut().zip(&p) {
                *o += weight * pb;
            }
            if keep_steps {
                totals.push(p.iter().sum());
                steps.push(p.clone());
            }
        }
        if coding == Coding::Steps {
            // Entry 0 of the cluster: the constant (all the occupancy); entry k: the occupancy
            // above edge k − 1, a suffix sum.
            let total: f64 = occupancy.iter().sum();
            for k in (1..bins.saturating_sub(1)).rev() {
                occupancy[k] += occupancy[k + 1];
            }
            occupancy[0] = total;
        }
        Self { occupancy, steps, totals }
    }
}

/// Every roll-out of a model: `table[c][σ · bins_c + b]`, σ the setting combination (0 when the
/// cue model does not condition on the settings).
#[derive(Debug, Clone, PartialEq)]
pub struct Rollouts {
    table: Vec<Vec<Rollout>>,
    bins: Vec<usize>,
    transitions_conditioned: bool,
    setting_levels: Vec<usize>,
}

impl Rollouts {
    /// The roll-outs of cue clusters of `bins` bins each by `transitions`.
    pub fn new(
        transitions: &Transitions,
        discount: &Discount,
        coding: Coding,
        keep_steps: bool,
        bins: &[usize],
    ) -> Self {
        let combinations: usize = if transitions.conditioned { transitions.setting_levels.iter().product() } else { 1 };
        let mut levels = vec![0; transitions.setting_levels.len()];
        let mut table: Vec<Vec<Rollout>> = bins.iter().map(|&n| Vec::with_capacity(combinations * n)).collect();
        for _ in 0..combinations {
            for (c, &n) in bins.iter().enumerate() {
                let from = |b| Rollout::new(transitions, discount, coding, keep_steps, (c, n, b), &levels);
                table[c].extend((0..n).map(from));
            }
            super::model::advance(&mut levels, &transitions.setting_levels);
        }
        Self {
            table,
            bins: bins.to_vec(),
            transitions_conditioned: transitions.conditioned,
            setting_levels: transitions.setting_levels.clone(),
        }
    }

    /// Cue cluster `c`'s roll-out from bin `bin`, the settings at `levels`.
    pub fn get(&self, c: usize, bin: usize, levels: &[usize]) -> &Rollout {
        let sigma = if self.transitions_conditioned {
            self.setting_levels.iter().zip(levels).fold(0, |acc, (r, l)| acc * r + l)
        } else {
            0
        };
        &self.table[c][sigma * self.bins[c] + bin]
    }
}

/// A model's roll-outs, made at its first question (a model read from a file has none yet).
/// Not part of what the model is: never written, and equal whatever it holds. Boxed, so that a
/// model without them is no larger.
#[derive(Debug, Clone, Default)]
pub struct Kept(OnceLock<Box<Rollouts>>);

impl Kept {
    /// The roll-outs, made by `make` the first time.
    pub fn get_or_make(&self, make: impl FnOnce() -> Rollouts) -> &Rollouts {
        self.0.get_or_init(|| Box::new(make()))
    }
}

impl PartialEq for Kept {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
