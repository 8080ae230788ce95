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

impl Default for CellConfig {
    fn default() -> Self {
        Self { depth: 3, min_samples: 3, raw_cuts: true, supported_only: true, found_level: false }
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

    /// The probability that the cue lies in it when each cluster's bin is distributed as
    /// `p[c]`, the clusters independently (as the cue model moves them).
    pub fn probability(&self, p: &[&[f64]]) -> f64 {
        p.iter().enumerate().map(|(c, pc)| pc[self.low[c]..=self.high[c]].iter().sum::<f64>()).product()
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
    let points: Vec<Point> = samples
        .iter()
        .map(|s| Point {
            features: features(s),
            found: abstraction.setting_levels(&s.cue),
            chosen: abstraction.setting_levels(&s.chosen()),
        })
        .collect();
    let all: Vec<usize> = (0..points.len()).collect();
    (0..abstraction.settings.len())
        .map(|s| {
            let levels = abstraction.settings[s].levels;
            let grower = Grower { points: &points, setting: s, levels, config };
            let mut out = Vec::new();
            grower.split(&all, &mut Vec::new(), config.depth, &mut out);
            out
        })
        .collect()
}

/// One sample as the trees see it.
struct Point {
    /// What it is cut on.
    features: Vec<f64>,
    /// The settings' levels at its cue.
    found: Vec<usize>,
    /// The levels the occupant left them at.
    chosen: Vec<usize>,
}

/// The samples, and the setting whose tree is grown.
struct Grower<'a> {
    points: &'a [Point],
    setting: usize,
    levels: usize,
    config: &'a CellConfig,
}

impl Grower<'_> {
    /// Point `m`'s feature `c`: one of its features, or past them the level its setting was
    /// found at.
    fn feature(&self, m: usize, c: usize) -> f64 {
        let point = &self.points[m];
        point.features.get(c).copied().unwrap_or(point.found[self.setting] as f64)
    }

    /// How many of `members` chose each level.
    fn counts(&self, members: &[usize]) -> Vec<usize> {
        let mut counts = vec![0usize; self.levels];
        for &m in members {
            counts[self.points[m].chosen[self.setting]] += 1;
        }
        counts
    }

    /// How many of `members` found the setting at level a and left it at b, `[a][b]`.
    fn moves(&self, members: &[usize]) -> Vec<Vec<usize>> {
        let mut moves = vec![vec![0usize; self.levels]; self.levels];
        for &m in members {
            moves[self.points[m].found[self.setting]][self.points[m].chosen[self.setting]] += 1;
        }
        moves
    }

    /// Gini impurity of the chosen levels of `members`, times their number (so that sides add).
    fn weighted_gini(&self, members: &[usize]) -> f64 {
        let counts = self.counts(members);
        let n = members.len() as f64;
        if n == 0.0 {
            return 0.0;
        }
        n - counts.iter().map(|&k| (k * k) as f64).sum::<f64>() / n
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
        let features = self.points.first().map_or(0, |p| p.features.len()) + usize::from(self.config.found_level);
        let mut best: Option<(f64, usize, f64)> = None;
        for c in 0..features {
            // A value not known (not finite) is no place to cut; its sample goes to the high side.
            let mut values: Vec<f64> = members.iter().map(|&m| self.feature(m, c)).filter(|v| v.is_finite()).collect();
            values.sort_by(f64::total_cmp);
            values.dedup();
            for pair in values.windows(2) {
                let at = 0.5 * (pair[0] + pair[1]);
                let (low, high): (Vec<usize>, Vec<usize>) = members.iter().partition(|&&m| self.feature(m, c) <= at);
                if low.len() < min || high.len() < min {
                    continue;
                }
                let impurity = self.weighted_gini(&low) + self.weighted_gini(&high);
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
