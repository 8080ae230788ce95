//! Cells of the cue space grown from the samples: conjunctions of cue clusters' bin ranges, for
//! the preferences a reward additive over (setting, one cluster's bin) pairs cannot hold — "the
//! door open when it is warm and dry, or cool and humid" (`basis.rs` says why).
//!
//! For each setting cluster the kept samples are split as a classification tree splits them
//! (CART, Breiman et al. 1984): a cell is cut where one cue cluster's bin ≤ k parts the levels the
//! occupant chose for that setting best by Gini impurity, each side keeping at least
//! `min_samples`, until the cells are pure or `depth` cuts deep. The leaves become basis
//! functions [s = l]·[cue ∈ cell] (`basis.rs`), as FIRL (Levine, Popović & Koltun 2010) makes a
//! regression tree's leaves the next basis; the reward over them is still found by max-margin
//! IRL, with the cue model's look ahead, so a cell is a region of the cue space and not a memory
//! of one cue: a cue never seen falls in the cell whose ranges hold its bins.
//!
//! Bins alone put the occupant's thresholds inside a bin (on the development split most wrong
//! decisions were of that kind, docs/METHOD.md); with `raw_cuts` the same trees are first grown
//! on the clusters' raw values and their cuts join the bin edges, so that a cell can end where
//! the occupant's answer changes.

use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::footprints::Sample;

/// How cells are grown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CellConfig {
    /// The most cuts from the whole cue space to a cell.
    pub depth: usize,
    /// Each side of a cut keeps at least this many samples.
    pub min_samples: usize,
    /// Cut the cue clusters at the raw values where the samples' answers change (added to their
    /// bin edges), not only between their bins.
    pub raw_cuts: bool,
    /// The model changes a setting from the level it is at only to a level some sample in the
    /// cue's cell changed it to from there: no change where the samples show nobody asked for
    /// it.
    pub supported_only: bool,
    /// A cell may also be cut on the level its setting is found at, before the occupant's
    /// choice: the state then holds the level just before, and the reward can say "here, leave
    /// it as it is" where the occupant leaves either level alone — an inertia that a reward of
    /// the settings after the choice alone cannot hold (it prefers one level in every cell).
    pub found_level: bool,
}

/// The row chosen on the development split by the rule written before its second half was
/// looked at (docs/METHOD.md, issue 30): bins only, every change allowed, the level found read.
impl Default for CellConfig {
    fn default() -> Self {
        Self { depth: 4, min_samples: 2, raw_cuts: false, supported_only: false, found_level: true }
    }
}

/// A box of the cue clusters' bins: cluster c's bin in `low[c] ..= high[c]`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cell {
    /// The lowest bin of each cue cluster in the cell.
    pub low: Vec<usize>,
    /// The highest.
    pub high: Vec<usize>,
    /// How many of the samples it was grown on found its setting at level a and left it at b,
    /// `moves[a][b]` (empty: not counted, every change allowed).
    #[serde(default)]
    pub moves: Vec<Vec<usize>>,
    /// The levels its setting may have been found at, `low ..= high` (none: any). At the
    /// decision that is the level before the choice; at every later step the level chosen.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub found: Option<[usize; 2]>,
}

impl Cell {
    /// Every bin of clusters with `bins` bins each.
    pub fn whole(bins: &[usize]) -> Self {
        Self {
            low: vec![0; bins.len()],
            high: bins.iter().map(|n| n.saturating_sub(1)).collect(),
            moves: Vec::new(),
            found: None,
        }
    }

    /// Whether a setting found at level `level` lies in it.
    pub fn found_at(&self, level: usize) -> bool {
        self.found.is_none_or(|[low, high]| (low..=high).contains(&level))
    }

    /// Whether the samples support changing its setting from level `from` to `to` here: some
    /// sample in the cell found it at `from` and left it at `to`.
    pub fn allows(&self, from: usize, to: usize) -> bool {
        self.moves.is_empty() || self.moves.get(from).and_then(|m| m.get(to)).is_some_and(|&n| n > 0)
    }

    /// Whether cue bins `cue_bins` lie in it.
    pub fn holds(&self, cue_bins: &[usize]) -> bool {
        self.holds_found(cue_bins, None)
    }

    /// [`Self::holds`], and its setting found at `found` (if given) in its range of levels.
    pub fn holds_found(&self, cue_bins: &[usize], found: Option<usize>) -> bool {
        found.is_none_or(|level| self.found_at(level)) && self.holds_cue(cue_bins)
    }

    fn holds_cue(&self, cue_bins: &[usize]) -> bool {
        cue_bins.iter().enumerate().all(|(c, &b)| (self.low[c]..=self.high[c]).contains(&b))
    }

    /// The probability that cue cluster `c`, its bin distributed as `p` (summing to `total`),
    /// lies in the cell's range of it: `total` where the cell spans the whole cluster (most
    /// do: a cell cuts a few), summed once for all cells. The cell's probability, the clusters
    /// moving independently (as the cue model moves them), is the product of its clusters'
    /// factors, in their order.
    pub fn factor(&self, c: usize, p: &[f64], total: f64) -> f64 {
        if self.low[c] == 0 && self.high[c] + 1 == p.len() { total } else { p[self.low[c]..=self.high[c]].iter().sum() }
    }
}

/// For each setting cluster of `abstraction`, the cells of its tree's leaves grown on `samples`
/// over the cue clusters' bins, and with `found_level` the level the setting was found at (the
/// whole cue space alone where no cut helps).
pub fn grow(abstraction: &Abstraction, samples: &[&Sample], config: &CellConfig) -> Vec<Vec<Cell>> {
    let bins = abstraction.cue_bin_counts();
    let features = |s: &Sample| abstraction.cue_bins(&s.cue).iter().map(|&b| b as f64).collect();
    leaves(abstraction, samples, config, features)
        .into_iter()
        .zip(&abstraction.settings)
        .map(|(leaves, setting)| {
            leaves
                .into_iter()
                .map(|(path, moves)| {
                    let mut cell = Cell::whole(&bins);
                    // A cut between bins (or levels) k and k + 1 sits at k + ½; the feature after
                    // the cue clusters' is the level found.
                    for (c, at, low_side) in path {
                        let k = at.floor() as usize;
                        let (low, high) = match c.checked_sub(bins.len()) {
                            None => (&mut cell.low[c], &mut cell.high[c]),
                            Some(_) => {
                                let [low, high] = cell.found.get_or_insert([0, setting.levels - 1]);
                                (low, high)
                            }
                        };
                        if low_side {
                            *high = (*high).min(k);
                        } else {
                            *low = (*low).max(k + 1);
                        }
                    }
                    if config.supported_only {
                        cell.moves = moves;
                    }
                    cell
                })
                .collect()
        })
        .collect()
}

/// The values at which the same trees, grown on the cue clusters' raw values (their first
/// members'), cut each cue cluster — midway between two values the samples hold. Added to the
/// clusters' bin edges, they let [`grow`] cut where the occupant's answer changes rather than
/// only at the quantiles or cuts the clustering chose.
pub fn raw_cuts(abstraction: &Abstraction, samples: &[&Sample], config: &CellConfig) -> Vec<Vec<f64>> {
    let features = |s: &Sample| abstraction.cues.iter().map(|c| s.cue[c.members[0]]).collect();
    let mut cuts = vec![Vec::new(); abstraction.cues.len()];
    for leaves in leaves(abstraction, samples, config, features) {
        for (path, _) in leaves {
            // Cuts on the level found (the feature after the cue clusters') are no cue's.
            for (c, at, _) in path {
                if let Some(cut) = cuts.get_mut(c) {
                    cut.push(at);
                }
            }
        }
    }
    for values in &mut cuts {
        values.sort_by(f64::total_cmp);
        values.dedup();
    }
    cuts
}

/// A leaf: the cuts on the way to it (feature, value, whether on the low side: ≤), and how many
/// of its samples found the setting at level a and left it at b, `[a][b]`.
type Leaf = (Vec<(usize, f64, bool)>, Vec<Vec<usize>>);

/// Each setting cluster's tree over the samples' `features` (and, with `found_level`, the level
/// the setting was found at, as one more feature after them), as its leaves.
fn leaves(
    abstraction: &Abstraction,
    samples: &[&Sample],
    config: &CellConfig,
    features: impl Fn(&Sample) -> Vec<f64>,
) -> Vec<Vec<Leaf>> {
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for (m, sample) in samples.iter().enumerate() {
        for (c, value) in features(sample).into_iter().enumerate() {
            if m == 0 {
                columns.push(Vec::with_capacity(samples.len()));
            }
            columns[c].push(value);
        }
    }
    let levels_of = |values: &[f64]| abstraction.setting_levels(values);
    let found: Vec<Vec<usize>> = samples.iter().map(|s| levels_of(&s.cue)).collect();
    let chosen: Vec<Vec<usize>> = samples.iter().map(|s| levels_of(&s.chosen())).collect();
    let all: Vec<usize> = (0..samples.len()).collect();
    (0..abstraction.settings.len())
        .map(|s| {
            let levels = abstraction.settings[s].levels;
            let found: Vec<usize> = found.iter().map(|f| f[s]).collect();
            let grower = Grower {
                columns: &columns,
                found_column: found.iter().map(|&l| l as f64).collect(),
                found,
                chosen: chosen.iter().map(|c| c[s]).collect(),
                levels,
                config,
            };
            let mut out = Vec::new();
            grower.split(&all, &mut Vec::new(), config.depth, &mut out);
            out
        })
        .collect()
}

/// The samples as one setting cluster's tree sees them: a column per feature (read at the
/// samples a node holds, in order: one array, not a vector per sample), and the setting's
/// levels.
struct Grower<'a> {
    /// What the samples are cut on, `columns[feature][sample]`.
    columns: &'a [Vec<f64>],
    /// The level the setting was found at, as a feature.
    found_column: Vec<f64>,
    /// The level the setting was found at, each sample.
    found: Vec<usize>,
    /// The level the occupant left it at.
    chosen: Vec<usize>,
    levels: usize,
    config: &'a CellConfig,
}

impl Grower<'_> {
    /// Sample `m`'s feature `c`: one of its features, or past them the level its setting was
    /// found at.
    fn feature(&self, m: usize, c: usize) -> f64 {
        self.columns.get(c).unwrap_or(&self.found_column)[m]
    }

    /// How many of `members` chose each level.
    fn counts(&self, members: &[usize]) -> Vec<usize> {
        let mut counts = vec![0usize; self.levels];
        for &m in members {
            counts[self.chosen[m]] += 1;
        }
        counts
    }

    /// How many of `members` found the setting at level a and left it at b, `[a][b]`.
    fn moves(&self, members: &[usize]) -> Vec<Vec<usize>> {
        let mut moves = vec![vec![0usize; self.levels]; self.levels];
        for &m in members {
            moves[self.found[m]][self.chosen[m]] += 1;
        }
        moves
    }

    /// Gini impurity of the chosen levels of `members`, times their number (so that sides add).
    fn weighted_gini(&self, members: &[usize]) -> f64 {
        weighted_gini(&self.counts(members), members.len())
    }

    /// Cuts `members` (reached by `path`) while a cut lowers the impurity, the leaves into `out`.
    fn split(&self, members: &[usize], path: &mut Vec<(usize, f64, bool)>, depth: usize, out: &mut Vec<Leaf>) {
        let min = self.config.min_samples.max(1);
        let here = self.weighted_gini(members);
        if depth == 0 || members.len() < 2 * min || here <= 1e-12 {
            out.push((path.clone(), self.moves(members)));
            return;
        }
        // The best cut (feature, value), the first of equals: midway between two values held.
        let features = self.columns.len() + usize::from(self.config.found_level);
        let mut best: Option<(f64, usize, f64)> = None;
        let all = self.counts(members);
        for c in 0..features {
            // A value not known (not finite) is no place to cut; its sample goes to the high side
            // (NaN is never ≤ a cut, −∞ always is). The cuts are swept in order over the
            // samples sorted by value: each side's counts are those of a partition at the cut.
            let mut sorted: Vec<(f64, usize)> =
                members.iter().map(|&m| (self.feature(m, c), self.chosen[m])).filter(|(v, _)| !v.is_nan()).collect();
            // Equal values' order is no matter: the sweep counts them all at once.
            sorted.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let mut values: Vec<f64> = sorted.iter().map(|p| p.0).filter(|v| v.is_finite()).collect();
            values.dedup();
            let (mut low, mut below) = (vec![0usize; self.levels], 0);
            for pair in values.windows(2) {
                let at = 0.5 * (pair[0] + pair[1]);
                while below < sorted.len() && sorted[below].0 <= at {
                    low[sorted[below].1] += 1;
                    below += 1;
                }
                let above = members.len() - below;
                if below < min || above < min {
                    continue;
                }
                let high: Vec<usize> = all.iter().zip(&low).map(|(a, l)| a - l).collect();
                let impurity = weighted_gini(&low, below) + weighted_gini(&high, above);
                if best.is_none_or(|b| impurity < b.0 - 1e-12) {
                    best = Some((impurity, c, at));
                }
            }
        }
        let Some((_, c, at)) = best.filter(|b| b.0 < here - 1e-12) else {
            out.push((path.clone(), self.moves(members)));
            return;
        };
        let (low, high): (Vec<usize>, Vec<usize>) = members.iter().partition(|&&m| self.feature(m, c) <= at);
        for (side, on_low) in [(low, true), (high, false)] {
            path.push((c, at, on_low));
            self.split(&side, path, depth - 1, out);
            path.pop();
        }
    }
}

/// Gini impurity of `n` samples that chose the levels `counts` times each, times n (so that
/// sides add).
fn weighted_gini(counts: &[usize], n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let n = n as f64;
    n - counts.iter().map(|&k| (k * k) as f64).sum::<f64>() / n
}
