//! What a learned habit can do for the robot, and the IRL model.
//!
//! [`HabitModel`] is the interface both the learned reward and the memorising baseline offer:
//! given the home as the robot believes it (one value per dimension, [`super::Dimension`]),
//! which settings would the occupant change, and so is the home agreeable as it is.
//!
//! [`IrlHabit`] ranks the settings the home could be put in by V = ω·μ, μ the feature
//! expectations of holding those settings from the current cue; it changes something only when
//! that beats leaving the home as it is.

use serde::{Deserialize, Serialize};

use super::basis::{Basis, Discount};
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
        // Each setting's cell at this cue (none without cells).
        let cell: Vec<Option<&Cell>> = (0..now.len())
            .map(|s| self.basis.cells.get(s).and_then(|cells| cells.iter().find(|c| c.holds_found(bins, Some(now[s])))))
            .collect();
        let allowed = |s: usize, l: usize| l == now[s] || cell[s].is_none_or(|c| c.allows(now[s], l));
        let current = self.value(bins, now, now);
        let mut best = (current, now.to_vec());
        let combos: usize = self.basis.levels.iter().product();
        if combos <= MAX_ENUMERATED {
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
        } else if !self.transitions.conditioned {
            // Setting by setting, as below; the cue model does not read the settings, so μ of
            // each alternative is μ of the best so far with one setting's functions rewritten
            // (the same numbers, and V the same sum), not put together again (a year's log:
            // judging its last quarter asked this 40 times a row, a third of its learn).
            let rollouts = self.rollouts.get_or_make(|| self.basis.rollouts(&self.transitions, &self.discount));
            let mut mu = self.expectations(bins, now, now);
            let value = |mu: &[f64]| -> f64 { mu.iter().zip(&self.weights).map(|(m, w)| m * w).sum() };
            for s in 0..now.len() {
                for l in (0..self.basis.levels[s]).filter(|&l| allowed(s, l)) {
                    let was = best.1[s];
                    // The level it is at gains nothing over itself.
                    if l == was {
                        continue;
                    }
                    self.basis.move_setting(rollouts, &self.discount, (bins, now), (&best.1, s, l), &mut mu);
                    best.1[s] = l;
                    let v = value(&mu);
                    if v > best.0 + TIE {
                        best.0 = v;
                    } else {
                        self.basis.move_setting(rollouts, &self.discount, (bins, now), (&best.1, s, was), &mut mu);
                        best.1[s] = was;
                    }
                }
            }
        } else {
            for s in 0..now.len() {
                for l in (0..self.basis.levels[s]).filter(|&l| allowed(s, l)) {
                    let mut levels = best.1.clone();
                    levels[s] = l;
                    let v = self.value(bins, now, &levels);
                    if v > best.0 + TIE {
                        best = (v, levels);
                    }
                }
            }
        }
        (best.1, best.0 - current)
    }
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
