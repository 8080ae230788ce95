//! The seam between learning and its methods: what every method is given ([`Training`]) and
//! what it gives back (a [`Learned`] model and its own [`FitReport`]). [`Learner`] prepares the
//! samples and the clusters once and hands them to the method [`Method::fitter`] names; each
//! method lives in its own file (`irl_fit.rs`, `baseline.rs`, `tree.rs`), so a new one is a new
//! file, a variant of [`Method`] and of [`Learned`], and nothing else.
//!
//! [`Learner`]: super::Learner

use serde::{Deserialize, Serialize};

use super::baseline::{Match, Memorise};
use super::clusters::Abstraction;
use super::footprints::Sample;
use super::irl_fit::MaxMargin;
use super::learn::{LearnConfig, LearnError, Learned, Method};
use super::report::SampleCounts;
use super::state::View;
use super::tree::GrowTrees;

/// What a method learns from.
pub struct Training<'a> {
    /// The clusters and bins of the kept samples (the method may refine them: IRL cuts raw
    /// values).
    pub abstraction: Abstraction,
    /// Every patrol as the robot believed it (the cue model is fitted on them).
    pub views: &'a [View],
    /// The samples kept by the filter.
    pub kept: &'a [&'a Sample],
    /// The samples counted (for the error when none is kept).
    pub counts: SampleCounts,
    /// The parameters.
    pub config: &'a LearnConfig,
    /// The log's step \[h\].
    pub step_hours: f64,
}

impl<'a> Training<'a> {
    /// The kept samples, or the error that the filter dropped them all.
    pub fn kept_or_error(&self) -> Result<&'a [&'a Sample], LearnError> {
        if self.kept.is_empty() {
            return Err(LearnError::AllIrregular { footprints: self.counts.footprints });
        }
        Ok(self.kept)
    }
}

/// A way of learning a habit from the kept samples.
pub trait Fit: Sync {
    /// The model and what the method reports of its fit.
    fn fit(&self, training: Training<'_>) -> Result<(Learned, FitReport), LearnError>;
}

/// What a method reports of its fit beside the model (in the learned JSON, at the top level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FitReport {
    /// IRL's max-margin program and its solution.
    Irl(IrlReport),
    /// A method that solves no program: its model (the memory, the trees) says it all.
    Model {},
}

/// IRL's fit: the basis, the program and its solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IrlReport {
    /// The basis functions in words.
    pub basis: Vec<String>,
    /// ω.
    pub weights: Vec<f64>,
    /// The margin t.
    pub margin: f64,
    /// Whether the soft-margin form was needed.
    pub soft_margin: bool,
    /// The solver's status (`none` where there was nothing to compare).
    pub status: String,
    /// The gain in V above which the model judges a state disagreeable.
    pub decision_gain: f64,
    /// Comparisons μ_chosen − μ_alternative, after removing duplicates.
    pub comparisons: usize,
    /// Solve time \[s\].
    pub solve_secs: f64,
}

impl Method {
    /// The method's fit.
    pub fn fitter(self) -> &'static dyn Fit {
        match self {
            Self::Irl => &MaxMargin,
            Self::BaselineExact => &Memorise(Match::Exact),
            Self::BaselineNearest => &Memorise(Match::Nearest),
            Self::DecisionTree => &GrowTrees,
        }
    }
}
