//! What a learned habit can do for the robot, and the IRL model.
//!
//! [`HabitModel`] is the interface both the learned reward and the memorising baseline offer:
//! given the home as the robot believes it (one value per dimension, [`super::Dimension`]),
//! which settings would the occupant change, and so is the home agreeable as it is.
//!
//! [`IrlHabit`] ranks the settings the home could be put in by V = ω·μ, μ the feature
//! expectations of holding those settings from the current cue; it changes something only when
//! that beats leaving the home as it is.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::basis::{Basis, CellSteps, Discount};
use super::cells::Cell;
use super::clusters::Abstraction;
use super::rollouts::Kept;
use super::transitions::Transitions;

/// A learned habit: what to change in a home state.
pub trait HabitModel {
    /// The changes (dimension, level) the occupant would make to `values`; empty: none.
    fn best_action(&self, values: &[f64]) -> Vec<(usize, usize)>;

    /// Whether the occupant would leave `values` as it is.
    fn agreeable(&self, values: &[f64]) -> bool {
        self.best_action(values).is_empty()
    }
}

/// Above this many setting combinations the best one is found cluster by cluster.
const MAX_ENUMERATED: usize = 4096;

/// A value must beat leaving the home as it is by more than this, at least, to be worth a
/// change (ties are not reasons to act).
const TIE: f64 = 1e-9;

/// The reward learned by max-margin IRL, with what it needs to rank actions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IrlHabit {
    /// Clusters and bins.
    pub abstraction: Abstraction,
    /// The basis functions' layout.
    pub basis: Basis,
    /// The robot's model of the cues.
    pub transitions: Transitions,
    /// γ and H.
    pub discount: Discount,
    /// ω, one per basis function.
    pub weights: Vec<f64>,
    /// A change must raise V by more than this: the learned margin t times
    /// [`super::LearnConfig::decision`].
    pub better_by: f64,
    /// The cue model's roll-outs, made at the first question from `basis`, `transitions` and
    /// `discount` as they are then (a model changed in those afterwards must be built anew;
    /// the weights and the threshold may change).
    #[serde(skip)]
    pub(super) rollouts: Kept,
}

impl IrlHabit {
    /// μ of holding settings `levels` from cue bins `cue_bins`, the settings found at `found`.
    pub fn expectations(&self, cue_bins: &[usize], found: &[usize], levels: &[usize]) -> Vec<f64> {
        let rollouts = self.rollouts.get_or_make(|| self.basis.rollouts(&self.transitions, &self.discount));
        self.basis.expectations_from(rollouts, &self.discount, cue_bins, found, levels)
    }

    /// Setting cluster `s`'s part of μ, found at level `found` and set to `l`, from cue bins
    /// `cue_bins`, written into `mu` (zero there before): for a cue model that does not read
    /// the settings, whose roll-outs are alike under any settings (`levels`, whatever they are).
    pub(super) fn setting_expectations(
        &self,
        steps: &mut CellSteps,
        (cue_bins, levels): (&[usize], &[usize]),
        (s, found, l): (usize, usize, usize),
        mu: &mut [f64],
    ) {
        debug_assert!(!self.transitions.conditioned);
        let rollouts = self.rollouts();
        self.basis.setting_expectations((rollouts, &self.discount, steps), (cue_bins, levels), (s, found, l), mu);
    }

    /// [`Self::expectations`], the cells' probabilities kept in `steps` (of these cue bins).
    pub(super) fn expectations_with(
        &self,
        steps: &mut CellSteps,
        (cue_bins, found, levels): (&[usize], &[usize], &[usize]),
    ) -> Vec<f64> {
        self.basis.expectations_with(self.rollouts(), &self.discount, steps, (cue_bins, found, levels))
    }

    /// The cue model's roll-outs, made at the first question.
    fn rollouts(&self) -> &super::rollouts::Rollouts {
        self.rollouts.get_or_make(|| self.basis.rollouts(&self.transitions, &self.discount))
    }

    /// V = ω·μ of putting the settings found at `found` to `levels` and holding them, from cue
    /// bins `cue_bins`.
    pub fn value(&self, cue_bins: &[usize], found: &[usize], levels: &[usize]) -> f64 {
        let mu = self.expectations(cue_bins, found, levels);
        mu.iter().zip(&self.weights).map(|(m, w)| m * w).sum()
    }

    /// The best settings (one level per setting cluster) at `values`, and how much V they gain
    /// over the settings as they are. With grown cells that count their samples, a setting moves
    /// only to a level some sample in the cue's cell chose.
    pub fn best_levels(&self, values: &[f64]) -> (Vec<usize>, f64) {
        self.best_levels_at(&self.abstraction.cue_bins(values), &self.abstraction.setting_levels(values))
    }

    /// [`Self::best_levels`] of a state with cue bins `bins` and settings at levels `now`: all
    /// the answer depends on.
    pub fn best_levels_at(&self, bins: &[usize], now: &[usize]) -> (Vec<usize>, f64) {
        self.best_levels_with(bins, now, &mut SettingChoices::default())
    }

    /// [`Self::best_levels_at`], each setting's choice kept in `choices` for the next states
    /// asked that share what it depends on (one pass of questions to this model).
    pub fn best_levels_with(&self, bins: &[usize], now: &[usize], choices: &mut SettingChoices) -> (Vec<usize>, f64) {
        // Each setting's cell at this cue (none without cells).
        let cell: Vec<Option<&Cell>> = (0..now.len())
            .map(|s| self.basis.cells.get(s).and_then(|cells| cells.iter().find(|c| c.holds_found(bins, Some(now[s])))))
            .collect();
        let allowed = |s: usize, l: usize| l == now[s] || cell[s].is_none_or(|c| c.allows(now[s], l));
        let combos: usize = self.basis.levels.iter().product();
        if combos > MAX_ENUMERATED {
            // A cue model reads the settings only of a home of few combinations
            // (`transitions.rs`, MAX_CONDITIONS).
            debug_assert!(!self.transitions.conditioned);
            return self.best_levels_setting_by_setting(bins, now, allowed, choices);
        }
        let current = self.value(bins, now, now);
        let mut best = (current, now.to_vec());
        let mut levels = vec![0; now.len()];
        for _ in 0..combos {
            if levels.iter().enumerate().all(|(s, &l)| allowed(s, l)) {
                let v = self.value(bins, now, &levels);
                if v > best.0 + TIE {
                    best = (v, levels.clone());
                }
            }
            advance(&mut levels, &self.basis.levels);
        }
        (best.1, best.0 - current)
    }

    /// The best settings of a home of many where the cue model does not read the settings.
    /// There V = Σ_s ω_s·μ_s is a sum over the settings, each term read from setting s's own
    /// functions, which depend only on its level found and set and on the bins of the cue
    /// clusters they read: the best settings are each setting's best level, searched apart —
    /// each level in turn, kept where it raises V_s by more than a tie, as the search of all
    /// settings together would keep it — and each kept by what it depends on. Judging a year's
    /// log, most settings' cells read a few of its sixteen cue clusters, and most of the
    /// searches are found kept. (Kept up to rounding: a cluster a cell spans whole counts by
    /// its distribution's sum, 1 within a few ulps that depend on its bin.)
    fn best_levels_setting_by_setting(
        &self,
        bins: &[usize],
        now: &[usize],
        allowed: impl Fn(usize, usize) -> bool,
        choices: &mut SettingChoices,
    ) -> (Vec<usize>, f64) {
        if choices.reads.is_empty() {
            choices.reads = (0..now.len()).map(|s| self.basis.clusters_read(s)).collect();
        }
        let mut steps = None;
        let mut part = vec![0.0; self.basis.len()];
        let (mut best, mut gain) = (now.to_vec(), 0.0);
        for s in 0..now.len() {
            let key = (s, choices.reads[s].iter().map(|&c| bins[c]).collect::<Vec<_>>(), now[s]);
            let (level, gained) = *choices.kept.entry(key).or_insert_with(|| {
                let steps = steps.get_or_insert_with(|| self.basis.cell_steps(&self.discount));
                let span = self.basis.setting_span(s);
                let mut value_at = |l: usize| {
                    part[span.clone()].fill(0.0);
                    self.setting_expectations(steps, (bins, now), (s, now[s], l), &mut part);
                    part[span.clone()].iter().zip(&self.weights[span.clone()]).map(|(m, w)| m * w).sum::<f64>()
                };
                let current = value_at(now[s]);
                let mut best = (current, now[s]);
                for l in (0..self.basis.levels[s]).filter(|&l| l != now[s] && allowed(s, l)) {
                    let v = value_at(l);
                    if v > best.0 + TIE {
                        best = (v, l);
                    }
                }
                (best.1, best.0 - current)
            });
            best[s] = level;
            gain += gained;
        }
        (best, gain)
    }
}

/// Each setting's best level at the cues asked so far, for one model (see
/// [`IrlHabit::best_levels_with`]): by (setting, the bins of the cue clusters its functions
/// read, its level found), the level and the V it gains.
#[derive(Debug, Default)]
pub struct SettingChoices {
    /// The cue clusters each setting's functions read.
    reads: Vec<Vec<usize>>,
    kept: HashMap<(usize, Vec<usize>, usize), (usize, f64)>,
}

impl IrlHabit {
    /// The best action at `values` when a change must gain more than `better_by` in V (the
    /// model's own threshold is [`Self::better_by`]; the error analysis asks with 0).
    pub fn best_action_gaining(&self, values: &[f64], better_by: f64) -> Vec<(usize, usize)> {
        self.best_action_and_gain(values, better_by).0
    }

    /// [`Self::best_action_gaining`], and the gain in V of the best settings over the settings
    /// as they are (whether or not it is enough to act on).
    pub fn best_action_and_gain(&self, values: &[f64], better_by: f64) -> (Vec<(usize, usize)>, f64) {
        let (best, gain) = self.best_levels(values);
        (self.changes_to(values, &best, gain, better_by), gain)
    }

    /// The changes (dimension, level) that put `values` in settings `best`, which gain `gain`
    /// in V over them, if that is more than `better_by`; none otherwise.
    pub fn changes_to(&self, values: &[f64], best: &[usize], gain: f64, better_by: f64) -> Vec<(usize, usize)> {
        if gain <= better_by {
            return Vec::new();
        }
        let now = self.abstraction.setting_levels(values);
        let mut changes = Vec::new();
        for (s, (&b, &n)) in best.iter().zip(&now).enumerate() {
            if b != n {
                changes.extend(self.abstraction.set(values, s, b));
            }
        }
        changes.sort_unstable();
        changes
    }
}

impl HabitModel for IrlHabit {
    fn best_action(&self, values: &[f64]) -> Vec<(usize, usize)> {
        self.best_action_gaining(values, self.better_by)
    }
}

/// The next combination in mixed radix `radix` (wrapping to all zeros).
pub(crate) fn advance(levels: &mut [usize], radix: &[usize]) {
    for (l, r) in levels.iter_mut().zip(radix).rev() {
        *l += 1;
        if *l < *r {
            return;
        }
        *l = 0;
    }
}
