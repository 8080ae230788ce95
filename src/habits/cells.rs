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
//! the occupant's answer changes — only where a cut parts the answers by more than a little
//! (`raw_cut_gain`): in a large log of noise, a home with no habit, every raw value parts a few
//! more samples one way, and cutting there makes a wide program with nothing to learn.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::footprints::Sample;

/// How cells are grown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CellConfig {
    /// The most cuts from the whole cue space to a cell.
    pub depth: usize,
    /// Each side of a cut keeps at least this many samples.
    pub min_samples: usize,
    /// Cut the cue clusters at the raw values where the samples' answers change (added to their
    /// bin edges), not only between their bins.
    pub raw_cuts: bool,
    /// With `raw_cuts`, a raw value is cut only where the cut lowers the impurity of the samples
    /// it parts by at least this share of it: where the occupant's answer changes, not where a
    /// large log's noise happens to part a few more samples one way (docs/METHOD.md).
    #[serde(deserialize_with = "share")]
    pub raw_cut_gain: f64,
    /// The cells themselves (on the bins, raw cuts among their edges) are grown in full and
    /// pruned back where the cuts below a node lower the impurity of its samples by less than
    /// this share of it (0, the default: none pruned). The cuts are judged together, so the first
    /// cut of a conjunction that parts nothing by itself (open when warm and dry or cool and
    /// humid) stays where the next parts the answers (docs/METHOD.md, session 30).
    #[serde(deserialize_with = "share")]
    pub cut_gain: f64,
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

/// A share: a number from 0 to 1.
fn share<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    let value = f64::deserialize(deserializer)?;
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(serde::de::Error::custom(format!("must be a share from 0 to 1, got {value}")))
    }
}

/// The rows chosen on the development split by rules written before the seeds that judged them
/// were looked at (docs/METHOD.md, issue 30): the level found read, every change allowed, the
/// raw values cut where a cut removes at least 5 % of its node's impurity (seeds 117–122); the
/// cells' own cuts not pruned.
impl Default for CellConfig {
    fn default() -> Self {
        Self {
            depth: 4,
            min_samples: 2,
            raw_cuts: true,
            raw_cut_gain: 0.05,
            cut_gain: 0.0,
            supported_only: false,
            found_level: true,
        }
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
    leaves(abstraction, samples, config, Gain::Subtree(config.cut_gain), features)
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
    for leaves in leaves(abstraction, samples, config, Gain::EachCut(config.raw_cut_gain), features) {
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

/// How a tree's cuts must pay for themselves, as a share of the impurity of the node they part.
#[derive(Debug, Clone, Copy)]
enum Gain {
    /// Each cut removes at least the share, or is not made.
    EachCut(f64),
    /// The cuts below a node remove at least the share together, or are pruned once grown: a
    /// cut that parts nothing by itself is kept where the cuts under it part the answers (the
    /// first cut of a conjunction, as CART prunes after growing).
    Subtree(f64),
}

/// Each setting cluster's tree over the samples' `features` (and, with `found_level`, the level
/// the setting was found at, as one more feature after them), as its leaves, its cuts paying
/// for themselves as `gain` says.
fn leaves(
    abstraction: &Abstraction,
    samples: &[&Sample],
    config: &CellConfig,
    gain: Gain,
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
    let sorted: Vec<Vec<(f64, usize)>> = columns.iter().map(|column| by_value(column)).collect();
    let levels_of = |values: &[f64]| abstraction.setting_levels(values);
    let found: Vec<Vec<usize>> = samples.iter().map(|s| levels_of(&s.cue)).collect();
    let chosen: Vec<Vec<usize>> = samples.iter().map(|s| levels_of(&s.chosen())).collect();
    let all: Vec<usize> = (0..samples.len()).collect();
    // One tree per setting cluster, on both cores where one is free (a learn's last fit runs
    // alone; its cue choices' fits share the cores already).
    (0..abstraction.settings.len())
        .into_par_iter()
        .map(|s| {
            let levels = abstraction.settings[s].levels;
            let found: Vec<usize> = found.iter().map(|f| f[s]).collect();
            let found_column: Vec<f64> = found.iter().map(|&l| l as f64).collect();
            let grower = Grower {
                columns: &columns,
                by_value: &sorted,
                found_column,
                found,
                chosen: chosen.iter().map(|c| c[s]).collect(),
                levels,
                config,
                gain,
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
    /// Each column's known values and their samples, in the order of the values: sorted once
    /// for every large node of every setting's tree (each keeps its members', in that order).
    /// The level found, a few values, is sorted where it is read.
    by_value: &'a [Vec<(f64, usize)>],
    /// The level the setting was found at, as a feature.
    found_column: Vec<f64>,
    /// The level the setting was found at, each sample.
    found: Vec<usize>,
    /// The level the occupant left it at.
    chosen: Vec<usize>,
    levels: usize,
    config: &'a CellConfig,
    /// The least share of a node's impurity its cuts must remove.
    gain: Gain,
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
        weighted_gini(self.counts(members), members.len())
    }

    /// Cuts `members` (reached by `path`) as [`Gain`] allows, the leaves into `out`; returns
    /// the impurity of the leaves (times their samples).
    fn split(&self, members: &[usize], path: &mut Vec<(usize, f64, bool)>, depth: usize, out: &mut Vec<Leaf>) -> f64 {
        let min = self.config.min_samples.max(1);
        let here = self.weighted_gini(members);
        if depth == 0 || members.len() < 2 * min || here <= 1e-12 {
            out.push((path.clone(), self.moves(members)));
            return here;
        }
        // The best cut (feature, value), the first of equals: midway between two values held.
        let features = self.columns.len() + usize::from(self.config.found_level);
        let mut best: Option<(f64, usize, f64)> = None;
        let all = self.counts(members);
        // A node of many samples keeps its members from the orders sorted once (a pass over every
        // sample); a small one sorts its own.
        let member = (members.len() * PRESORTED_FROM >= self.chosen.len()).then(|| {
            let mut member = vec![false; self.chosen.len()];
            members.iter().for_each(|&m| member[m] = true);
            member
        });
        // (value, level chosen) of the members, one feature after another in one buffer (a
        // year's nodes are large, and each new buffer is fresh pages to fault in).
        let mut sorted: Vec<(f64, usize)> = Vec::with_capacity(members.len());
        for c in 0..features {
            // A value not known (not finite) is no place to cut; its sample goes to the high side
            // (NaN is never ≤ a cut, −∞ always is). The cuts are swept in order over the
            // samples sorted by value: each side's counts are those of a partition at the cut
            // (equal values in any order: the sweep counts them all at once).
            sorted.clear();
            if let (Some(by_value), Some(member)) = (self.by_value.get(c), &member) {
                sorted.extend(by_value.iter().filter(|(_, m)| member[*m]).map(|&(v, m)| (v, self.chosen[m])));
            } else {
                let values = members.iter().map(|&m| (self.feature(m, c), self.chosen[m]));
                sorted.extend(values.filter(|(v, _)| !v.is_nan()));
                sorted.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            }
            let (mut low, mut below) = (vec![0usize; self.levels], 0);
            let mut finite = sorted.iter().map(|p| p.0).filter(|v| v.is_finite());
            let Some(mut previous) = finite.next() else { continue };
            for value in finite {
                if value == previous {
                    continue;
                }
                let at = 0.5 * (previous + value);
                previous = value;
                while below < sorted.len() && sorted[below].0 <= at {
                    low[sorted[below].1] += 1;
                    below += 1;
                }
                let above = members.len() - below;
                if below < min || above < min {
                    continue;
                }
                let rest = all.iter().zip(&low).map(|(a, l)| a - l);
                let impurity = weighted_gini(low.iter().copied(), below) + weighted_gini(rest, above);
                if best.is_none_or(|b| impurity < b.0 - 1e-12) {
                    best = Some((impurity, c, at));
                }
            }
        }
        let each_cut = if let Gain::EachCut(share) = self.gain { share } else { 0.0 };
        let least_gain = (each_cut * here).max(1e-12);
        let Some((_, c, at)) = best.filter(|b| b.0 < here - least_gain) else {
            out.push((path.clone(), self.moves(members)));
            return here;
        };
        let (low, high): (Vec<usize>, Vec<usize>) = members.iter().partition(|&&m| self.feature(m, c) <= at);
        let first = out.len();
        let mut below = 0.0;
        for (side, on_low) in [(low, true), (high, false)] {
            path.push((c, at, on_low));
            below += self.split(&side, path, depth - 1, out);
            path.pop();
        }
        if let Gain::Subtree(share) = self.gain
            && here - below < share * here
        {
            out.truncate(first);
            out.push((path.clone(), self.moves(members)));
            return here;
        }
        below
    }
}

/// A node of at least 1/`PRESORTED_FROM` of the samples reads its members' values from the
/// orders sorted once ([`by_value`]); a smaller one sorts its own (scanning every sample costs
/// it more than sorting its few).
const PRESORTED_FROM: usize = 2;

/// The known (not NaN) values of `column` and their samples, in the order of the values (equal
/// values in any order: a tree's sweep counts them all at once).
fn by_value(column: &[f64]) -> Vec<(f64, usize)> {
    let mut sorted: Vec<(f64, usize)> =
        column.iter().copied().enumerate().map(|(m, v)| (v, m)).filter(|(v, _)| !v.is_nan()).collect();
    sorted.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    sorted
}

/// Gini impurity of `n` samples that chose the levels `counts` times each, times n (so that
/// sides add).
fn weighted_gini(counts: impl IntoIterator<Item = usize>, n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let n = n as f64;
    n - counts.into_iter().map(|k| (k * k) as f64).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::habits::clusters::{CueCluster, SettingCluster};
    use crate::habits::state::{Dimension, DimensionKind, Scale};

    /// A door (dimension 0, closed 0 or open 1) and one cue (dimension 1) with no bin edges.
    fn door_and_cue() -> Abstraction {
        Abstraction {
            dims: vec![
                Dimension { name: "door".into(), kind: DimensionKind::Door },
                Dimension { name: "outdoor_c".into(), kind: DimensionKind::Weather },
            ],
            cues: vec![CueCluster { members: vec![1], edges: Vec::new() }],
            settings: vec![SettingCluster { members: vec![0], levels: 2, follow: vec![vec![0, 1]] }],
            scale: Scale { mean: vec![0.0; 2], std: vec![1.0; 2], median: vec![0.0; 2] },
        }
    }

    /// Samples that found the door closed at cue `value`: `kept` of them left it closed, `opened`
    /// opened it.
    fn at(value: f64, kept: usize, opened: usize) -> Vec<Sample> {
        let sample = |changes: Vec<(usize, usize)>| Sample { row: 0, time_secs: 0.0, cue: vec![0.0, value], changes };
        (0..kept).map(|_| sample(Vec::new())).chain((0..opened).map(|_| sample(vec![(0, 1)]))).collect()
    }

    fn cuts(samples: &[Sample], raw_cut_gain: f64) -> Vec<Vec<f64>> {
        let samples: Vec<&Sample> = samples.iter().collect();
        let config = CellConfig { raw_cuts: true, raw_cut_gain, ..CellConfig::default() };
        raw_cuts(&door_and_cue(), &samples, &config)
    }

    #[test]
    fn a_cell_is_cut_only_where_the_cut_removes_its_least_share() {
        // The cue's bins part at 1.5 °C; 10 of 20 opened in bin 0, 9 of 20 in bin 1: the cut
        // removes 0.25 % of the impurity (by hand, below).
        let mut abstraction = door_and_cue();
        abstraction.cues[0].edges = vec![1.5];
        let samples = [at(1.0, 10, 10), at(2.0, 11, 9)].concat();
        let samples: Vec<&Sample> = samples.iter().collect();
        let cells = |cut_gain| {
            let config = CellConfig { raw_cuts: false, found_level: false, cut_gain, ..CellConfig::default() };
            grow(&abstraction, &samples, &config)[0].len()
        };
        assert_eq!((cells(0.0), cells(0.002)), (2, 2));
        assert_eq!((cells(0.003), cells(0.1)), (1, 1));
    }

    #[test]
    fn the_first_cut_of_a_conjunction_stays_where_the_next_parts_the_answers() {
        // The door opened when warm and dry or cool and humid (a sultry day aired out): 10 or 11
        // samples at each of the four (°C, %) corners. By hand (Gini times n, 41 samples, 21
        // opened): the node 41 − (20² + 21²)/41 = 20.49; cut at 20 °C, the sides 20 − (10² + 10²)/20
        // = 10 and 21 − (10² + 11²)/21 = 10.48 — 0.06 % of the impurity removed, so a gate on
        // each cut of any share above it makes none; cut again at 50 %, every side is pure: the
        // two cuts remove all of it, and pruning at a tenth keeps both.
        let mut abstraction = door_and_cue();
        abstraction.dims.push(Dimension { name: "humidity_pct".into(), kind: DimensionKind::Weather });
        abstraction.cues = vec![
            CueCluster { members: vec![1], edges: vec![20.0] },
            CueCluster { members: vec![2], edges: vec![50.0] },
        ];
        for d in [&mut abstraction.scale.mean, &mut abstraction.scale.std, &mut abstraction.scale.median] {
            d.push(0.0);
        }
        let corner = |c: f64, pct: f64, kept: usize, opened: usize| {
            let sample =
                |changes: Vec<(usize, usize)>| Sample { row: 0, time_secs: 0.0, cue: vec![0.0, c, pct], changes };
            (0..kept).map(|_| sample(Vec::new())).chain((0..opened).map(|_| sample(vec![(0, 1)]))).collect::<Vec<_>>()
        };
        let samples = [
            corner(15.0, 30.0, 10, 0),
            corner(15.0, 80.0, 0, 11),
            corner(25.0, 30.0, 0, 10),
            corner(25.0, 80.0, 10, 0),
        ]
        .concat();
        let samples: Vec<&Sample> = samples.iter().collect();
        let config = CellConfig { found_level: false, cut_gain: 0.1, raw_cut_gain: 0.1, ..CellConfig::default() };
        assert_eq!(grow(&abstraction, &samples, &config)[0].len(), 4, "pruned after growing: both cuts kept");
        assert_eq!(raw_cuts(&abstraction, &samples, &config), vec![Vec::<f64>::new(); 2], "gated at each cut: none");
    }

    #[test]
    fn a_threshold_the_answers_change_at_is_cut_whatever_the_least_gain() {
        // Left closed at 1 °C, opened at 2 °C: the cut midway parts the answers purely (all of
        // the impurity removed, more than any share asked).
        let samples = [at(1.0, 20, 0), at(2.0, 0, 20)].concat();
        assert_eq!(cuts(&samples, 0.0), vec![vec![1.5]]);
        assert_eq!(cuts(&samples, 0.05), vec![vec![1.5]]);
    }

    #[test]
    fn a_cut_that_parts_the_answers_barely_is_made_only_without_a_least_gain() {
        // 10 of 20 opened at 1 °C, 9 of 20 at 2 °C. By hand (Gini times n): the node 40 − (21² +
        // 19²)/40 = 19.95; the sides 20 − (10² + 10²)/20 = 10 and 20 − (11² + 9²)/20 = 9.9. The
        // cut removes 0.05, 0.25 % of the impurity: below 5 %, above nothing.
        let samples = [at(1.0, 10, 10), at(2.0, 11, 9)].concat();
        assert_eq!(cuts(&samples, 0.0), vec![vec![1.5]]);
        assert_eq!(cuts(&samples, 0.002), vec![vec![1.5]]);
        assert_eq!(cuts(&samples, 0.003), vec![Vec::<f64>::new()]);
        assert_eq!(cuts(&samples, 0.05), vec![Vec::<f64>::new()]);
    }
}
