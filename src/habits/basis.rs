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
//! What a sum over pairs cannot say is a preference that turns on how two cues combine: "open
//! when it is warm and dry, or cool and humid" needs f(warm) + g(dry) and f(cool) + g(humid)
//! above 0, f(warm) + g(humid) and f(cool) + g(dry) below, the same sum both ways.
//! [`BasisKind::Grown`] adds, per setting cluster, indicators of cells of the cue space grown
//! from the samples (`cells.rs`): φ_(s,l,cell)(S) = [s = l]·[cue ∈ cell].
//!
//! The feature expectation of taking settings σ at a cue is μ = Σ_{t<H} γ^t E[φ(S_t)]: the
//! settings stay as chosen, and each cue cluster's bin moves by the robot's transition model
//! ([`Transitions`]), from the bin it is in now — independently of the other clusters, so a
//! cell's probability at step t is the product of each cluster's probability of its range.

use serde::{Deserialize, Serialize};

use super::cells::Cell;
use super::clusters::Abstraction;
use super::rollouts::{Rollout, Rollouts};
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

/// Which basis functions a model has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BasisKind {
    /// (setting level, one cue cluster's bin) pairs: the paper's.
    Pairs,
    /// The pairs and, per setting cluster, cells grown from the samples (`cells.rs`).
    Grown,
    /// The grown cells alone (the default: docs/METHOD.md).
    #[default]
    Cells,
}

/// The probability of each setting cluster's cells at each step of the roll-out from one cue,
/// each made when first read ([`Basis::cell_steps`]): writing a setting's functions at several
/// levels, or for several alternatives at one cue, reads the same ones (judging a year's log:
/// half of its learn made them again). Valid for one cue's bins only (and, for a cue model
/// that reads the settings, one combination of them).
#[derive(Debug, Clone)]
pub struct CellSteps {
    horizon: usize,
    /// Per setting cluster, cell j's at step t at `j · horizon + t`; NaN: not made yet.
    p: Vec<Vec<f64>>,
}

/// The basis: which index each (setting cluster, level, cue cluster, bin) has, then each
/// (setting cluster, level, cell).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basis {
    /// Levels of each setting cluster.
    pub levels: Vec<usize>,
    /// Bins of each cue cluster.
    pub bins: Vec<usize>,
    /// How the bins are coded.
    #[serde(default)]
    pub coding: Coding,
    /// Whether the pairs are functions of it.
    #[serde(default = "yes")]
    pub pairs: bool,
    /// The cells of each setting cluster (none: no cell functions).
    #[serde(default)]
    pub cells: Vec<Vec<Cell>>,
}

fn yes() -> bool {
    true
}

impl Basis {
    /// The basis of an abstraction, its bins coded by `coding`.
    pub fn of(abstraction: &Abstraction, coding: Coding) -> Self {
        Self {
            levels: abstraction.settings.iter().map(|s| s.levels).collect(),
            bins: abstraction.cue_bin_counts(),
            coding,
            pairs: true,
            cells: Vec::new(),
        }
    }

    /// The number of basis functions.
    pub fn len(&self) -> usize {
        self.pairs_len() + self.cells.iter().zip(&self.levels).map(|(cells, l)| cells.len() * l).sum::<usize>()
    }

    /// The number of pair functions (they come first).
    fn pairs_len(&self) -> usize {
        if self.pairs { self.levels.iter().sum::<usize>() * self.bins.iter().sum::<usize>().max(1) } else { 0 }
    }

    /// The index of the first cell function of setting cluster `s` at level `l` (its cells
    /// follow in order).
    fn cell_start(&self, s: usize, l: usize) -> usize {
        let before: usize = self.cells[..s].iter().zip(&self.levels).map(|(cells, l)| cells.len() * l).sum();
        self.pairs_len() + before + l * self.cells[s].len()
    }

    /// Whether there are none (a home with nothing to set).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The functions of setting cluster `s` at level `l`: its pairs, then its cells (either
    /// range empty where the basis has none).
    pub fn blocks(&self, s: usize, l: usize) -> [std::ops::Range<usize>; 2] {
        let per_setting = self.bins.iter().sum::<usize>().max(1);
        let pairs = if self.pairs { self.start(s, l)..self.start(s, l) + per_setting } else { 0..0 };
        let cells = match self.cells.get(s) {
            Some(cells) => self.cell_start(s, l)..self.cell_start(s, l) + cells.len(),
            None => 0..0,
        };
        [pairs, cells]
    }

    /// A range that holds every function of setting cluster `s`, at any level.
    pub fn setting_span(&self, s: usize) -> std::ops::Range<usize> {
        let (first, last) = (self.blocks(s, 0), self.blocks(s, self.levels[s].saturating_sub(1)));
        first
            .into_iter()
            .zip(last)
            .filter(|(a, _)| !a.is_empty())
            .map(|(a, b)| a.start..b.end)
            .reduce(|x, y| x.start.min(y.start)..x.end.max(y.end))
            .unwrap_or(0..0)
    }

    /// The index of the first function of setting cluster `s` at level `l` (its cue pairs follow).
    fn start(&self, s: usize, l: usize) -> usize {
        (self.levels[..s].iter().sum::<usize>() + l) * self.bins.iter().sum::<usize>().max(1)
    }

    /// μ for settings `levels` from cue bins `cue_bins`, each cue cluster rolled out, the
    /// settings found at `found` before the choice (read only by cells cut on the level found).
    pub fn expectations(
        &self,
        transitions: &Transitions,
        discount: &Discount,
        cue_bins: &[usize],
        found: &[usize],
        levels: &[usize],
    ) -> Vec<f64> {
        let keep_steps = !self.cells.is_empty();
        let rollouts: Vec<Rollout> = (0..self.bins.len())
            .map(|c| {
                Rollout::new(transitions, discount, self.coding, keep_steps, (c, self.bins[c], cue_bins[c]), levels)
            })
            .collect();
        self.put_together(|c| &rollouts[c], discount, &mut self.cell_steps(discount), found, levels)
    }

    /// Every roll-out [`Self::expectations_from`] can be asked for.
    pub fn rollouts(&self, transitions: &Transitions, discount: &Discount) -> Rollouts {
        Rollouts::new(transitions, discount, self.coding, !self.cells.is_empty(), &self.bins)
    }

    /// [`Self::expectations`] from roll-outs made before (`rollouts` of the same transitions
    /// and discount): the same numbers, bit for bit.
    pub fn expectations_from(
        &self,
        rollouts: &Rollouts,
        discount: &Discount,
        cue_bins: &[usize],
        found: &[usize],
        levels: &[usize],
    ) -> Vec<f64> {
        let mut steps = self.cell_steps(discount);
        self.expectations_with(rollouts, discount, &mut steps, (cue_bins, found, levels))
    }

    /// [`Self::expectations_from`] keeping the cells' probabilities it made in `steps` (made by
    /// [`Self::cell_steps`] for these cue bins, or kept from a question at the same ones) for
    /// the next questions at the same cue.
    pub fn expectations_with(
        &self,
        rollouts: &Rollouts,
        discount: &Discount,
        steps: &mut CellSteps,
        (cue_bins, found, levels): (&[usize], &[usize], &[usize]),
    ) -> Vec<f64> {
        self.put_together(|c| rollouts.get(c, cue_bins[c], levels), discount, steps, found, levels)
    }

    /// Room for the cells' probabilities at each step of one cue's roll-out, none made yet.
    pub fn cell_steps(&self, discount: &Discount) -> CellSteps {
        CellSteps {
            horizon: discount.horizon,
            p: self.cells.iter().map(|c| vec![f64::NAN; c.len() * discount.horizon]).collect(),
        }
    }

    /// The cue clusters setting cluster `s`'s functions read: every one with the pairs, else
    /// those some cell of s cuts (the others' bins change none of its functions).
    pub fn clusters_read(&self, s: usize) -> Vec<usize> {
        let cells = self.cells.get(s).map_or(&[][..], Vec::as_slice);
        (0..self.bins.len())
            .filter(|&c| self.pairs || cells.iter().any(|cell| cell.low[c] != 0 || cell.high[c] + 1 != self.bins[c]))
            .collect()
    }

    /// Whether some cell is cut on the level its setting was found at (then μ depends on it,
    /// and an alternative's μ is not the choice's moved to another level).
    pub fn reads_found(&self) -> bool {
        self.cells.iter().flatten().any(|cell| cell.found.is_some())
    }

    /// μ from each cue cluster's roll-out: its occupancy laid out for each setting's chosen
    /// level (the pairs), and each cell's probability at each step, discounted — a cell cut on
    /// the level found counting at the first step if its setting was found in its range, and
    /// at the later ones if it was set in it.
    fn put_together<'a>(
        &self,
        rollout: impl Fn(usize) -> &'a Rollout,
        discount: &Discount,
        steps: &mut CellSteps,
        found: &[usize],
        levels: &[usize],
    ) -> Vec<f64> {
        let mut mu = vec![0.0; self.len()];
        for (s, &l) in levels.iter().enumerate() {
            self.write_setting(&rollout, discount, steps, (s, found[s], l), &mut mu);
        }
        mu
    }

    /// Writes setting cluster `s`'s functions, found at level `found` and set to `l`, into `mu`
    /// (zero there before): the numbers [`Self::expectations_from`] gives them, rolled out
    /// from cue bins `cue_bins` under settings `levels`. Where the cue model does not read the
    /// settings, they are all of μ that depends on s, whatever the other settings are: μ of
    /// other settings for s is μ with s's functions at its level cleared and these written, bit
    /// for bit (the comparisons and the best settings of a big home rely on it).
    pub fn setting_expectations(
        &self,
        (rollouts, discount, steps): (&Rollouts, &Discount, &mut CellSteps),
        (cue_bins, levels): (&[usize], &[usize]),
        (s, found, l): (usize, usize, usize),
        mu: &mut [f64],
    ) {
        self.write_setting(&|c| rollouts.get(c, cue_bins[c], levels), discount, steps, (s, found, l), mu);
    }

    /// Writes the functions of setting cluster `s`, found at level `found` and set to `l`, into
    /// `mu`: the pairs' occupancies and the cells' sums Σ_t γ^t P(cue_t ∈ cell), the clusters'
    /// distributions at step t taken as independent (each cell's, at each step, taken from
    /// `steps` where made before, and kept there).
    fn write_setting<'a>(
        &self,
        rollout: &impl Fn(usize) -> &'a Rollout,
        discount: &Discount,
        steps: &mut CellSteps,
        (s, found, l): (usize, usize, usize),
        mu: &mut [f64],
    ) {
        if self.pairs {
            if self.bins.iter().sum::<usize>() == 0 {
                mu[self.start(s, l)] = (0..discount.horizon).map(|t| discount.gamma.powi(t as i32)).sum();
            }
            let mut at = self.start(s, l);
            for c in 0..self.bins.len() {
                mu[at..at + self.bins[c]].copy_from_slice(&rollout(c).occupancy);
                at += self.bins[c];
            }
        }
        let Some(cells) = self.cells.get(s) else { return };
        let start = self.cell_start(s, l);
        let sums = &mut mu[start..start + cells.len()];
        sums.fill(0.0);
        debug_assert_eq!(steps.horizon, discount.horizon);
        let made = &mut steps.p[s];
        // The cells whose probability is made at a step, and their products so far: made
        // cluster by cluster for all of them at once (each cell's product in the clusters'
        // order, as [`Cell::probability`] takes it, but no cell waits on its own last product).
        let (mut making, mut products) = (Vec::with_capacity(cells.len()), Vec::with_capacity(cells.len()));
        let mut weight = 1.0;
        for t in 0..discount.horizon {
            if t > 0 {
                weight *= discount.gamma;
            }
            let level = if t == 0 { found } else { l };
            let at = |j: usize| j * discount.horizon + t;
            making.clear();
            making.extend((0..cells.len()).filter(|&j| cells[j].found_at(level) && made[at(j)].is_nan()));
            if !making.is_empty() {
                products.clear();
                products.resize(making.len(), 1.0);
                for c in 0..self.bins.len() {
                    let (p, total) = (rollout(c).steps[t].as_slice(), rollout(c).totals[t]);
                    for (product, &j) in products.iter_mut().zip(&making) {
                        *product *= cells[j].factor(c, p, total);
                    }
                }
                for (&product, &j) in products.iter().zip(&making) {
                    made[at(j)] = product;
                }
            }
            for (j, (sum, cell)) in sums.iter_mut().zip(cells).enumerate() {
                if cell.found_at(level) {
                    *sum += weight * made[at(j)];
                }
            }
        }
    }

    /// What each basis function is, in words: `front_door=open & outdoor_c bin 2 (21.7 … 24.4)`.
    pub fn describe(&self, abstraction: &Abstraction) -> Vec<String> {
        let mut names = Vec::with_capacity(self.len());
        let bin_range = |cue: &super::clusters::CueCluster, low: usize, high: usize| {
            let from = if low == 0 { "−∞".to_string() } else { format!("{:.2}", cue.edges[low - 1]) };
            let to = cue.edges.get(high).map_or("∞".to_string(), |e| format!("{e:.2}"));
            format!("{} in ({from}, {to}]", abstraction.name(&cue.members))
        };
        for (s, cluster) in abstraction.settings.iter().enumerate().filter(|_| self.pairs) {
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
        for (s, cells) in self.cells.iter().enumerate() {
            let cluster = &abstraction.settings[s];
            let kind = abstraction.dims[cluster.members[0]].kind;
            for l in 0..self.levels[s] {
                for cell in cells {
                    let mut name = format!("{}={}", abstraction.name(&cluster.members), kind.level_name(l));
                    for (c, cue) in abstraction.cues.iter().enumerate() {
                        if cell.low[c] > 0 || cell.high[c] < cue.edges.len() {
                            name.push_str(&format!(" & {}", bin_range(cue, cell.low[c], cell.high[c])));
                        }
                    }
                    if let Some([low, high]) = cell.found {
                        let found: Vec<&str> = (low..=high).map(|f| kind.level_name(f)).collect();
                        name.push_str(&format!(" & found {}", found.join(" or ")));
                    }
                    names.push(name);
                }
            }
        }
        names
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Settings of 2 and 3 levels, cue clusters of 2 and 1 bins (3 pairs a level), the second
    /// setting with two cells: 15 pairs, then 0 cells of the first setting and 3 × 2 of the
    /// second. By hand: setting 1 at level 2 has pairs 12..15 ((2 + 2) · 3) and cells 19..21
    /// (15 + 2 · 2); all of setting 1 lies in 6..21, all of setting 0 in 0..6.
    #[test]
    fn a_settings_blocks_are_where_its_functions_are_laid_out() {
        let cell = Cell { low: vec![0, 0], high: vec![1, 0], moves: Vec::new(), found: None };
        let basis = Basis {
            levels: vec![2, 3],
            bins: vec![2, 1],
            coding: Coding::Bins,
            pairs: true,
            cells: vec![Vec::new(), vec![cell.clone(), cell]],
        };
        assert_eq!(basis.len(), 21);
        assert_eq!(basis.blocks(1, 2), [12..15, 19..21]);
        assert_eq!(basis.blocks(0, 1), [3..6, 15..15]);
        assert_eq!(basis.setting_span(1), 6..21);
        assert_eq!(basis.setting_span(0), 0..6);
        let cells_only = Basis { pairs: false, ..basis };
        assert_eq!(cells_only.blocks(1, 0), [0..0, 0..2]);
        assert_eq!(cells_only.setting_span(1), 0..6);
    }
}
