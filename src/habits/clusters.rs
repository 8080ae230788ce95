//! Dimension clustering, the paper's (cst_1, …, cst_n) = partition(S, RLT), and the discrete
//! state of each cluster.
//!
//! Two dimensions whose values are correlated over the observed patrols with |ρ| ≥ RLT (Pearson)
//! join one cluster (single linkage: correlation is followed through chains), once each has
//! changed often enough for the correlation to mean something ([`MIN_CHANGES_TO_MERGE`]). Cues (weather,
//! readings) cluster with cues and settings with settings: a setting is what an action changes,
//! so it must not dissolve into the weather it answers. A cluster is represented by its first
//! dimension: a cue cluster's state is that dimension's quantile bin (over the observed patrols,
//! or over the cues of the occupant's footprints: [`EdgesAt`]), a setting cluster's is its level
//! — and one action on the cluster sets every member to the level it was seen with most often
//! alongside. A dimension that duplicates another therefore adds nothing to the basis; one that
//! varies on its own adds a cluster; a removed object simply is not in the log.

use serde::{Deserialize, Serialize};

use super::footprints::Sample;
use super::state::{Dimension, Scale, View};

/// A dimension is merged with another only once it has changed on this many patrols: a door
/// and an AC switched once, together, are correlated perfectly and by chance.
pub const MIN_CHANGES_TO_MERGE: usize = 3;

/// How to cluster and discretise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClusterConfig {
    /// RLT: dimensions correlated at least this strongly (|ρ|) are one cluster.
    pub relation: f64,
    /// Quantile bins of a cue cluster (with [`EdgesAt::Patrols`] and [`EdgesAt::Footprints`]).
    pub bins: usize,
    /// Which values the bins' quantiles are taken over.
    #[serde(default)]
    pub edges_at: EdgesAt,
}

/// Which values a cue cluster's bin edges are the quantiles of.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgesAt {
    /// Every observed patrol: equal shares of the home's time in each bin.
    Patrols,
    /// The cues of the footprints kept: the resolution goes where the occupant acts (patrols
    /// again while there are fewer footprints than bins).
    Footprints,
    /// Where the kept samples' answers change: for each setting, the cue values at which the
    /// level the occupant left it at changes, found by recursive entropy splits with Fayyad and
    /// Irani's MDL stopping rule (no bin count: as many edges as the samples support).
    Actions,
    /// The cuts of [`EdgesAt::Actions`], and also where the occupant's changes are: the same
    /// splits on each setting labelled "left as it was" or "changed to level l". The default
    /// since issue 13 (docs/METHOD.md).
    #[default]
    ActionsAndChanges,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        // Outdoor and indoor temperature correlate at 0.77–0.90 over a week of a July heat wave;
        // only near-duplicates should merge (docs/METHOD.md).
        Self { relation: 0.95, bins: 4, edges_at: EdgesAt::ActionsAndChanges }
    }
}

/// A cluster of cue dimensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CueCluster {
    /// Its dimensions; the first represents it.
    pub members: Vec<usize>,
    /// Bin edges of the representative (a value above k edges is in bin k).
    pub edges: Vec<f64>,
}

/// A cluster of setting dimensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingCluster {
    /// Its dimensions; the first represents it.
    pub members: Vec<usize>,
    /// The representative's number of levels.
    pub levels: usize,
    /// For each member, the level it takes with each of the representative's levels.
    pub follow: Vec<Vec<usize>>,
}

/// The abstracted home: the dimensions, their clusters, and the scale of the observations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Abstraction {
    /// The log's dimensions.
    pub dims: Vec<Dimension>,
    /// Cue clusters.
    pub cues: Vec<CueCluster>,
    /// Setting clusters.
    pub settings: Vec<SettingCluster>,
    /// Mean and spread of each dimension over the observations.
    pub scale: Scale,
}

impl Abstraction {
    /// Clusters and discretises `dims` as observed in `views`; `kept` are the samples learned
    /// from, for [`EdgesAt::Footprints`] and [`EdgesAt::Actions`].
    pub fn partition(dims: &[Dimension], views: &[View], kept: &[&Sample], config: &ClusterConfig) -> Self {
        let footprint_cues: Vec<&[f64]> = kept.iter().filter(|s| !s.agreeable()).map(|s| s.cue.as_slice()).collect();
        let n = dims.len();
        let scale = Scale::of(n, views);
        let z: Vec<Vec<f64>> = views.iter().map(|v| scale.normalise(&v.values)).collect();
        let changes: Vec<usize> =
            (0..n).map(|d| views.windows(2).filter(|w| w[0].values[d] != w[1].values[d]).count()).collect();
        let mut parent: Vec<usize> = (0..n).collect();
        for a in 0..n {
            for b in a + 1..n {
                let evidence = changes[a].min(changes[b]) >= MIN_CHANGES_TO_MERGE;
                if dims[a].kind.is_setting() != dims[b].kind.is_setting() || !evidence {
                    continue;
                }
                let rho = z.iter().map(|v| v[a] * v[b]).sum::<f64>() / views.len() as f64;
                if rho.abs() >= config.relation {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    parent[ra.max(rb)] = ra.min(rb);
                }
            }
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for d in 0..n {
            let r = root(&mut parent, d);
            match groups.iter_mut().find(|g| g[0] == r) {
                Some(g) => g.push(d),
                None => groups.push(vec![d]),
            }
        }
        // Every kept sample's labels for the cut points, per setting dimension: the level it
        // was left at, then (`ActionsAndChanges`) whether and to what it was changed. Read here once, and not once
        // per cue cluster from each sample's own vectors (a year's log: 49,516 samples, whose
        // scattered reads were a quarter of its learn).
        let by_actions = matches!(config.edges_at, EdgesAt::Actions | EdgesAt::ActionsAndChanges);
        let changes_too = config.edges_at == EdgesAt::ActionsAndChanges;
        let labels: Vec<Vec<usize>> = (0..n)
            .filter(|&d| by_actions && dims[d].kind.is_setting())
            .flat_map(|d| {
                let left_at = kept.iter().map(|s| s.chosen_at(d).max(0.0) as usize).collect();
                let changed = changes_too
                    .then(|| kept.iter().map(|s| s.changes.iter().find(|c| c.0 == d).map_or(0, |c| 1 + c.1)).collect());
                std::iter::once(left_at).chain(changed)
            })
            .collect();
        let mut cues = Vec::new();
        let mut settings = Vec::new();
        for members in groups {
            let rep = members[0];
            if dims[rep].kind.is_setting() {
                let levels = dims[rep].kind.levels();
                let follow = members.iter().map(|&m| follow(views, rep, m, levels, dims[m].kind.levels())).collect();
                settings.push(SettingCluster { members, levels, follow });
            } else if by_actions {
                let mut edges: Vec<f64> = Vec::new();
                // The samples in the order of this cue, once for every label: where they tie on
                // the cue, their order does not matter to the splits, which fall only between
                // values.
                let mut by_cue: Vec<(f64, usize)> = kept.iter().enumerate().map(|(i, s)| (s.cue[rep], i)).collect();
                by_cue.sort_by(|a, b| a.0.total_cmp(&b.0));
                let runs = Runs::of(by_cue.iter().map(|p| p.0));
                for label in &labels {
                    let classes = label.iter().max().map_or(1, |m| m + 1);
                    let counts = runs.counts(classes, by_cue.iter().map(|&(_, i)| label[i]));
                    split_runs(&runs.values, &counts, classes, &mut edges);
                }
                edges.sort_by(f64::total_cmp);
                edges.dedup();
                cues.push(CueCluster { members, edges });
            } else {
                let mut values: Vec<f64> = match config.edges_at {
                    EdgesAt::Footprints if footprint_cues.len() >= config.bins => {
                        footprint_cues.iter().map(|cue| cue[rep]).collect()
                    }
                    _ => views.iter().map(|v| v.values[rep]).collect(),
                };
                values.sort_by(f64::total_cmp);
                let mut edges: Vec<f64> = (1..config.bins.max(1))
                    .filter_map(|k| values.get(k * values.len() / config.bins))
                    .copied()
                    .collect();
                edges.dedup();
                // An edge at the home's maximum separates nothing.
                let max = views.iter().map(|v| v.values[rep]).fold(f64::NEG_INFINITY, f64::max);
                edges.retain(|e| *e < max);
                cues.push(CueCluster { members, edges });
            }
        }
        Self { dims: dims.to_vec(), cues, settings, scale }
    }

    /// The bin of each cue cluster for a state's `values`.
    pub fn cue_bins(&self, values: &[f64]) -> Vec<usize> {
        self.cues.iter().map(|c| c.edges.iter().filter(|&&e| values[c.members[0]] > e).count()).collect()
    }

    /// Adds `cuts[c]` to cue cluster c's bin edges (those within 10⁻⁹ of an edge it has are
    /// that edge).
    pub fn add_edges(&mut self, cuts: &[Vec<f64>]) {
        for (cue, cuts) in self.cues.iter_mut().zip(cuts) {
            for &cut in cuts {
                if !cue.edges.iter().any(|e| (e - cut).abs() <= 1e-9 * (1.0 + e.abs())) {
                    cue.edges.push(cut);
                }
            }
            cue.edges.sort_by(f64::total_cmp);
        }
    }

    /// The level of each setting cluster for a state's `values`.
    pub fn setting_levels(&self, values: &[f64]) -> Vec<usize> {
        self.settings.iter().map(|c| (values[c.members[0]].max(0.0) as usize).min(c.levels - 1)).collect()
    }

    /// The changes (dimension, level) that set cluster `cluster` to `level` in `values`.
    pub fn set(&self, values: &[f64], cluster: usize, level: usize) -> Vec<(usize, usize)> {
        let c = &self.settings[cluster];
        c.members
            .iter()
            .zip(&c.follow)
            .filter(|(m, f)| values[**m] as usize != f[level])
            .map(|(m, f)| (*m, f[level]))
            .collect()
    }

    /// The number of bins of each cue cluster.
    pub fn cue_bin_counts(&self) -> Vec<usize> {
        self.cues.iter().map(|c| c.edges.len() + 1).collect()
    }

    /// A cluster's name: its members' names joined by `+`.
    pub fn name(&self, members: &[usize]) -> String {
        members.iter().map(|&m| self.dims[m].name.as_str()).collect::<Vec<_>>().join("+")
    }
}

/// The cut points of `points` (value, class; sorted by value) by recursive minimum-entropy
/// splits, each accepted only if its information gain passes Fayyad and Irani's (1993) MDL
/// criterion: gain > (log2(n − 1) + log2(3^k − 2) − (k·E − k1·E1 − k2·E2)) / n. A cut lies midway
/// between the two values it separates. (`Abstraction::partition` counts its runs itself.)
#[cfg(test)]
fn mdl_splits(points: &[(f64, usize)], edges: &mut Vec<f64>) {
    let runs = Runs::of(points.iter().map(|p| p.0));
    let classes = points.iter().map(|p| p.1).max().unwrap_or(0) + 1;
    split_runs(&runs.values, &runs.counts(classes, points.iter().map(|p| p.1)), classes, edges);
}

/// Sorted values as runs of equal ones: a cut can fall only between two runs, so the splits
/// count each run's classes once (a year's log: 49,516 samples, a few hundred temperatures).
struct Runs {
    /// Each run's value.
    values: Vec<f64>,
    /// Each value's run, in order.
    run_of: Vec<usize>,
}

impl Runs {
    fn of(sorted: impl Iterator<Item = f64>) -> Self {
        let (mut values, mut run_of): (Vec<f64>, Vec<usize>) = (Vec::new(), Vec::new());
        for value in sorted {
            // As the splits compare: a value not equal to the one before (NaN to NaN too)
            // starts a run.
            if values.last().is_none_or(|&last| last != value) {
                values.push(value);
            }
            run_of.push(values.len() - 1);
        }
        Self { values, run_of }
    }

    /// How many of each run's values have each class, `[run · classes + class]`, the classes
    /// given in the values' order.
    fn counts(&self, classes: usize, labels: impl Iterator<Item = usize>) -> Vec<usize> {
        let mut counts = vec![0; self.values.len() * classes];
        for (&run, label) in self.run_of.iter().zip(labels) {
            counts[run * classes + label] += 1;
        }
        counts
    }
}

/// The recursive MDL splits on runs of sorted values (`counts[run · classes + class]`): each
/// candidate cut lies between two runs, and the classes counted on each side of it are those of
/// its points, so the runs give the cuts the points would, by the same sums.
fn split_runs(values: &[f64], counts: &[usize], classes: usize, edges: &mut Vec<f64>) {
    let runs = values.len();
    let count = |part: &[usize]| {
        let mut c = vec![0usize; classes];
        for run in part.chunks(classes) {
            c.iter_mut().zip(run).for_each(|(c, r)| *c += r);
        }
        c
    };
    let total = count(counts);
    let n: usize = total.iter().sum();
    if n < 2 {
        return;
    }
    let entropy = |c: &[usize], m: usize| -> f64 {
        c.iter().filter(|&&x| x > 0).map(|&x| x as f64 / m as f64).map(|p| -p * p.log2()).sum()
    };
    let distinct = |c: &[usize]| c.iter().filter(|&&x| x > 0).count() as f64;
    let whole = entropy(&total, n);
    let mut left = vec![0usize; classes];
    let mut right = total.clone();
    let mut i = 0;
    // (entropy of the split, the run it starts the high side at, points below)
    let mut best: Option<(f64, usize, usize)> = None;
    for r in 1..runs {
        let run = &counts[(r - 1) * classes..r * classes];
        left.iter_mut().zip(run).for_each(|(l, k)| *l += k);
        right.iter_mut().zip(run).for_each(|(h, k)| *h -= k);
        i += run.iter().sum::<usize>();
        let split = (i as f64 * entropy(&left, i) + (n - i) as f64 * entropy(&right, n - i)) / n as f64;
        if best.is_none_or(|b| split < b.0) {
            best = Some((split, r, i));
        }
    }
    let Some((split, r, i)) = best else { return };
    let left = count(&counts[..r * classes]);
    let right = count(&counts[r * classes..]);
    let (k, k1, k2) = (distinct(&total), distinct(&left), distinct(&right));
    let delta = (3f64.powf(k) - 2.0).log2() - (k * whole - k1 * entropy(&left, i) - k2 * entropy(&right, n - i));
    if whole - split <= ((n as f64 - 1.0).log2() + delta) / n as f64 {
        return;
    }
    edges.push((values[r - 1] + values[r]) / 2.0);
    split_runs(&values[..r], &counts[..r * classes], classes, edges);
    split_runs(&values[r..], &counts[r * classes..], classes, edges);
}

/// The root of `d` in the union-find forest, compressing the path.
fn root(parent: &mut [usize], d: usize) -> usize {
    let mut r = d;
    while parent[r] != r {
        r = parent[r];
    }
    let mut x = d;
    while parent[x] != r {
        let next = parent[x];
        parent[x] = r;
        x = next;
    }
    r
}

/// For each level of `rep`, the level of `member` seen with it most often (the same level,
/// clipped, where they were never seen together).
fn follow(views: &[View], rep: usize, member: usize, rep_levels: usize, member_levels: usize) -> Vec<usize> {
    (0..rep_levels)
        .map(|l| {
            let mut counts = vec![0usize; member_levels];
            for v in views.iter().filter(|v| v.values[rep] as usize == l) {
                counts[(v.values[member] as usize).min(member_levels - 1)] += 1;
            }
            let best = (0..member_levels).max_by_key(|&m| (counts[m], usize::from(m == l))).unwrap_or(0);
            if counts[best] == 0 { l.min(member_levels - 1) } else { best }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::mdl_splits;

    fn cuts(points: &[(f64, usize)]) -> Vec<f64> {
        let mut edges = Vec::new();
        mdl_splits(points, &mut edges);
        edges.sort_by(f64::total_cmp);
        edges
    }

    #[test]
    fn entropy_splits_cut_where_the_answer_changes_and_nowhere_else() {
        // Off below 25 °C, a band of either, on above 27 °C (22.0, 22.2, … 29.8).
        let points: Vec<(f64, usize)> = (0..40)
            .map(|i| {
                let t = 22.0 + 0.2 * f64::from(i);
                (
                    t,
                    if t < 25.0 {
                        0
                    } else if t > 27.0 {
                        1
                    } else {
                        i as usize % 2
                    },
                )
            })
            .collect();
        // The band's last value, 27.0 °C, happens to be "on" (label 1), and 26.8 "off": the cuts
        // are midway, 24.9 and 26.9 (checked with a Python transcription of the rule).
        let found = cuts(&points);
        assert_eq!(found.len(), 2, "{found:?}");
        assert!((found[0] - 24.9).abs() < 1e-9 && (found[1] - 26.9).abs() < 1e-9, "{found:?}");
        // One answer everywhere: nothing to cut.
        assert!(cuts(&points.iter().map(|&(t, _)| (t, 1)).collect::<Vec<_>>()).is_empty());
        // Answers alternating with no order in the cue: no cut passes the MDL rule.
        assert!(cuts(&points.iter().enumerate().map(|(i, &(t, _))| (t, i % 2)).collect::<Vec<_>>()).is_empty());
    }
}
