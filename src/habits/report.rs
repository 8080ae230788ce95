//! What learning reports beside the model: the derived cues tried, the samples kept and
//! dropped, the clusters, the solve — the JSON `habitbot learn` writes (docs/FORMATS.md).

use serde::{Deserialize, Serialize};

use super::clusters::Abstraction;
use super::fit::{FitReport, IrlReport};
use super::learn::{LearnConfig, Learned, Method};
use super::regularity::BehaviourRegularity;
#[cfg(doc)]
use super::state::DerivedCues;

/// One choice of derived cues tried, and how it predicted the log's held-out quarter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CueChoice {
    /// The cues of the model learned with it.
    pub cues: Vec<String>,
    /// The pairs of rows scored.
    pub held_out_pairs: usize,
    /// The balanced accuracy of its judgements there.
    pub balanced_accuracy: f64,
}

/// A sample the model learned from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeptSample {
    /// Its log row (the header is not a row; the first patrol is row 0).
    pub row: usize,
    /// When \[s\].
    pub time_secs: f64,
    /// The behaviour (`nothing` for an agreeable sample).
    pub behaviour: String,
}

/// A sample the filter dropped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DroppedSample {
    /// Its log row (the header is not a row; the first patrol is row 0).
    pub row: usize,
    /// When \[s\].
    pub time_secs: f64,
    /// The behaviour.
    pub behaviour: String,
    /// Why.
    pub reason: String,
}

/// A cluster, for the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterReport {
    /// Its members' names joined by `+`.
    pub name: String,
    /// Its members.
    pub members: Vec<String>,
    /// `cue` or `setting`.
    pub kind: String,
    /// A cue's bin edges (empty for a setting).
    pub edges: Vec<f64>,
}

/// The samples, counted.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SampleCounts {
    /// Rows of the log.
    pub patrols: usize,
    /// Footprints (disagreeable samples).
    pub footprints: usize,
    /// Agreeable samples.
    pub agreeable: usize,
    /// Samples kept by the filter.
    pub kept: usize,
    /// Samples dropped.
    pub dropped: usize,
}

/// Everything learning did: the model and how it came to be.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnReport {
    /// The method.
    pub method: Method,
    /// The parameters.
    pub config: LearnConfig,
    /// The cues learned from: every dimension that is not a setting, by name.
    #[serde(default)]
    pub cues: Vec<String>,
    /// What the log lacks (columns empty throughout, derived cues it cannot give), in words;
    /// `learn` prints each on stderr too.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The choices of derived cues tried ([`DerivedCues::select`]; empty when none were).
    #[serde(default)]
    pub cue_choices: Vec<CueChoice>,
    /// The samples.
    pub samples: SampleCounts,
    /// The samples the filter dropped, and why.
    pub dropped: Vec<DroppedSample>,
    /// The samples learned from.
    pub kept: Vec<KeptSample>,
    /// What the filter made of each behaviour.
    pub behaviours: Vec<BehaviourRegularity>,
    /// The clusters.
    pub clusters: Vec<ClusterReport>,
    /// What the method reports of its fit (IRL: the basis, ω, t, the solver's status), beside
    /// the rest.
    #[serde(flatten)]
    pub fit: FitReport,
    /// The model.
    pub model: Learned,
}

impl LearnReport {
    /// IRL's fit (none for the other methods).
    pub fn irl(&self) -> Option<&IrlReport> {
        match &self.fit {
            FitReport::Irl(irl) => Some(irl),
            FitReport::Model {} => None,
        }
    }

    /// What the method fitted, in words (`habitbot learn` prints it): IRL's basis, margin and
    /// solver status; the trees grown; the pairs memorised.
    pub fn fitted(&self) -> String {
        match &self.model {
            Learned::Irl(_) => {
                let irl = self.irl();
                format!(
                    "{} basis functions, margin {:.4}{} ({})",
                    irl.map_or(0, |irl| irl.weights.len()),
                    irl.map_or(0.0, |irl| irl.margin),
                    if irl.is_some_and(|irl| irl.soft_margin) { " (soft margin)" } else { "" },
                    irl.map_or("none", |irl| irl.status.as_str())
                )
            }
            Learned::DecisionTree(trees) => {
                let (grown, clusters) = trees.grown();
                let rest = if grown < clusters { " (the rest: one level seen)" } else { "" };
                format!("a tree for {grown} of {clusters} setting clusters{rest}")
            }
            Learned::Baseline(memory) => format!("{} cue → behaviour pairs remembered", memory.records.len()),
        }
    }
}

/// The clusters in words.
pub(super) fn cluster_report(abstraction: &Abstraction) -> Vec<ClusterReport> {
    let names = |members: &[usize]| members.iter().map(|&m| abstraction.dims[m].name.clone()).collect();
    let cues = abstraction.cues.iter().map(|c| ClusterReport {
        name: abstraction.name(&c.members),
        members: names(&c.members),
        kind: "cue".into(),
        edges: c.edges.clone(),
    });
    let settings = abstraction.settings.iter().map(|c| ClusterReport {
        name: abstraction.name(&c.members),
        members: names(&c.members),
        kind: "setting".into(),
        edges: Vec::new(),
    });
    cues.chain(settings).collect()
}
