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
    /// Quantile bins of a cue cluster.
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
    #[default]
    Patrols,
    /// The cues of the footprints kept: the resolution goes where the occupant acts (patrols
    /// again while there are fewer footprints than bins).
    Footprints,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        // Outdoor and indoor temperature correlate at 0.77–0.90 over a week of a July heat wave;
        // only near-duplicates should merge (docs/METHOD.md).
        Self { relation: 0.95, bins: 4, edges_at: EdgesAt::Patrols }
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
    /// Clusters and discretises `dims` as observed in `views`; `footprint_cues` are the cues of
    /// the occupant's (kept) footprints, for [`EdgesAt::Footprints`].
    pub fn partition(dims: &[Dimension], views: &[View], footprint_cues: &[&[f64]], config: &ClusterConfig) -> Self {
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
        let mut cues = Vec::new();
        let mut settings = Vec::new();
        for members in groups {
            let rep = members[0];
            if dims[rep].kind.is_setting() {
                let levels = dims[rep].kind.levels();
                let follow = members.iter().map(|&m| follow(views, rep, m, levels, dims[m].kind.levels())).collect();
                settings.push(SettingCluster { members, levels, follow });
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
