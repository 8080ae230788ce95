//! Learning a habit from observation logs: footprints → regularity filter → clusters → basis →
//! feature expectations → max-margin weights (or the baseline's memory), with a report of every
//! step.
//!
//! [`Learner`] keeps every patrol it was given; [`Learner::observe`] adds more and the next
//! [`Learner::learn`] re-solves with the old samples kept (the filter and clusters must see all
//! samples anyway).

use std::sync::{Mutex, PoisonError};

use serde::{Deserialize, Serialize};

use super::baseline::Memory;
use super::basis::{BasisKind, Coding, DiscountConfig};
use super::cells::CellConfig;
use super::clusters::{Abstraction, ClusterConfig};
use super::cue_choice::choose_cues;
use super::fit::{FitReport, Training};
use super::footprints::{Sample, samples};
use super::irl::{IrlError, Solver};
use super::model::{HabitModel, IrlHabit};
use super::regularity::{BehaviourRegularity, Filtered, RegularityConfig, filter};
use super::report::{DroppedSample, KeptSample, LearnReport, SampleCounts, cluster_report};
use super::state::{DerivedCues, Dimension, View, dimensions, missing, views};
use super::transitions::TransitionConfig;
use super::tree::{TreeError, TreeHabit};
use crate::obslog::ObservationRecord;

/// Which habit model to learn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Max-margin inverse reinforcement learning.
    Irl,
    /// The memorising baseline, exact match of the discretised cue.
    BaselineExact,
    /// The memorising baseline, nearest normalised cue.
    BaselineNearest,
    /// The supervised peer: a decision tree per setting cluster.
    DecisionTree,
}

impl Method {
    /// Every method: the one list the command line, the experiment and the tests read.
    pub const ALL: [Self; 4] = [Self::Irl, Self::BaselineExact, Self::BaselineNearest, Self::DecisionTree];

    /// Its name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Irl => "irl",
            Self::BaselineExact => "baseline-exact",
            Self::BaselineNearest => "baseline-nearest",
            Self::DecisionTree => "decision-tree",
        }
    }

    /// What it is, in a line (the command line's help).
    pub fn describe(self) -> &'static str {
        match self {
            Self::Irl => "Max-margin inverse reinforcement learning",
            Self::BaselineExact => "The memorising baseline, exact match of the discretised cue",
            Self::BaselineNearest => "The memorising baseline, nearest normalised cue",
            Self::DecisionTree => "The supervised peer: a decision tree per setting",
        }
    }
}

/// Every parameter of learning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnConfig {
    /// Drop irregular behaviour first, by the regularity filter (off by default: on the
    /// development split it dropped more of the habit than of the irregular changes;
    /// docs/METHOD.md).
    pub filter: bool,
    /// The regularity filter.
    pub regularity: RegularityConfig,
    /// Clustering and discretisation (`relation` above 1 turns clustering off).
    pub clusters: ClusterConfig,
    /// The cue transition model.
    pub transitions: TransitionConfig,
    /// The discount and the horizon, in time.
    pub discount: DiscountConfig,
    /// The cues derived from each row.
    pub cues: DerivedCues,
    /// The IRL model judges a state disagreeable, and changes it, only when a change raises V by
    /// at least this share of the learned margin t: as clearly as the occupant's own choices
    /// were separated from their alternatives.
    pub decision: f64,
    /// In the soft-margin form, weigh each distinct comparison by the number of times the kept
    /// samples posed it (false: every distinct comparison weighs one).
    pub count_repeats: bool,
    /// How cue bins enter the basis functions: one indicator per bin, or threshold steps.
    pub coding: Coding,
    /// Which basis functions: the pairs, the pairs and cells grown from the samples, or the
    /// cells alone (the default, with `decision` 0.25: docs/METHOD.md, issue 30).
    pub basis: BasisKind,
    /// How the cells are grown (`basis` other than `pairs`).
    pub cells: CellConfig,
    /// Hold only the settings the occupant changed to the margin, and those they left as they
    /// were (every setting of an agreeable sample) weakly: not worse than the alternative.
    pub weak_agreeable: bool,
    /// A footprint's weather cues are the weather when the occupant acted, as far as the feed
    /// tells: the patrol before's carried on at its trend by half the interval to the patrol
    /// that saw the change (`footprints::samples`); false: the patrol before's, as the paper.
    pub weather_at_change: bool,
    /// How the max-margin program is solved (every solver gives its optimum; `clarabel` on
    /// all comparisons, the default, is the reference).
    pub solver: Solver,
}

impl Default for LearnConfig {
    fn default() -> Self {
        Self {
            filter: false,
            regularity: RegularityConfig::default(),
            clusters: ClusterConfig::default(),
            transitions: TransitionConfig::default(),
            discount: DiscountConfig::default(),
            cues: DerivedCues::default(),
            decision: 0.25,
            count_repeats: false,
            coding: Coding::Bins,
            basis: BasisKind::Cells,
            cells: CellConfig::default(),
            weak_agreeable: false,
            weather_at_change: false,
            solver: Solver::default(),
        }
    }
}

/// Why nothing could be learned.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// No patrol saw every dimension.
    #[error("no patrol in the log saw every object and the weather: nothing to learn from")]
    NoViews,
    /// Nothing the occupant could set.
    #[error("the log has no door or switch: there is no behaviour to learn")]
    NoSettings,
    /// Neither footprints nor agreeable samples.
    #[error("no samples: the occupant was never seen and nothing was changed ({patrols} patrols)")]
    NoSamples {
        /// Patrols in the log.
        patrols: usize,
    },
    /// The filter found no regular behaviour, and there are no agreeable samples.
    #[error(
        "all {footprints} footprints were dropped as irregular and the occupant was never seen leaving the home as it was"
    )]
    AllIrregular {
        /// Footprints found.
        footprints: usize,
    },
    /// The max-margin problem failed.
    #[error(transparent)]
    Irl(#[from] IrlError),
    /// The decision trees could not be grown.
    #[error(transparent)]
    Tree(TreeError),
}

/// A learned model of either method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum Learned {
    /// The IRL reward.
    Irl(IrlHabit),
    /// The baseline's memory.
    Baseline(Memory),
    /// The supervised peer's trees.
    DecisionTree(TreeHabit),
}

impl HabitModel for Learned {
    fn best_action(&self, values: &[f64]) -> Vec<(usize, usize)> {
        match self {
            Self::Irl(m) => m.best_action(values),
            Self::Baseline(m) => m.best_action(values),
            Self::DecisionTree(m) => m.best_action(values),
        }
    }
}

impl Learned {
    /// The dimensions the model reads, in the order `values` must have.
    pub fn dims(&self) -> &[Dimension] {
        &self.abstraction().dims
    }

    /// Its clusters, bins and the scale of what it learned from.
    pub fn abstraction(&self) -> &Abstraction {
        match self {
            Self::Irl(m) => &m.abstraction,
            Self::Baseline(m) => &m.abstraction,
            Self::DecisionTree(m) => m.abstraction(),
        }
    }
}

/// Fewer changes than this in the held-out quarter, and derived cues are not chosen.
pub const MIN_HELD_OUT_CHANGES: usize = 3;

/// Learns from observation logs of one home, given in order.
#[derive(Debug, Clone)]
pub struct Learner {
    pub(super) names: Vec<String>,
    pub(super) records: Vec<ObservationRecord>,
}

impl Learner {
    /// A learner for a home whose log has objects `names` (in column order).
    pub fn new(names: &[String]) -> Self {
        Self { names: names.to_vec(), records: Vec::new() }
    }

    /// Adds patrols, after those already observed.
    pub fn observe(&mut self, records: &[ObservationRecord]) {
        self.records.extend_from_slice(records);
    }

    /// Learns a model by `method` from every patrol observed, with the derived cues chosen as
    /// [`DerivedCues::select`] says.
    pub fn learn(&self, method: Method, config: &LearnConfig) -> Result<LearnReport, LearnError> {
        self.learn_with(method, config, None)
    }

    /// [`Self::learn`], fitting no model twice that `fits` holds: one made before from the same
    /// inputs (the experiment's ablations learn on the same log, and a clustering that joins
    /// nothing or a filter that drops nothing leaves the fit as it was).
    pub fn learn_sharing(&self, method: Method, config: &LearnConfig, fits: &Fits) -> Result<LearnReport, LearnError> {
        self.learn_with(method, config, Some(fits))
    }

    fn learn_with(&self, method: Method, config: &LearnConfig, fits: Option<&Fits>) -> Result<LearnReport, LearnError> {
        let (chosen, choices) = choose_cues(self, method, config, fits);
        let mut report = self.learn_configured(method, &chosen, fits, Report::Whole)?;
        report.config.cues.select = config.cues.select;
        report.cue_choices = choices;
        Ok(report)
    }

    /// Learns a model by `method` from every patrol observed, with the derived cues `config`
    /// names (no choosing).
    pub(super) fn learn_configured(
        &self,
        method: Method,
        config: &LearnConfig,
        fits: Option<&Fits>,
        report: Report,
    ) -> Result<LearnReport, LearnError> {
        let prepared = self.prepare(config, report)?;
        let step_hours = row_spacing_hours(&self.records);
        let inputs = fits.map(|_| FitInputs::of(method, config, step_hours, &prepared));
        let made_before = fits.zip(inputs.as_ref()).and_then(|(fits, inputs)| fits.find(inputs));
        let Prepared { dims, views, samples, kept, dropped, counts, behaviours, abstraction } = prepared;
        let kept: Vec<&Sample> = kept.iter().map(|&i| &samples[i]).collect();
        let clusters = cluster_report(&abstraction);
        let kept_report =
            kept.iter().map(|s| KeptSample { row: s.row, time_secs: s.time_secs, behaviour: s.behaviour(&dims) });
        let kept_report: Vec<KeptSample> = kept_report.collect();
        let (model, fit) = match made_before {
            Some(made) => made,
            None => {
                let training = Training { abstraction, views: &views, kept: &kept, counts, config, step_hours };
                let made = method.fitter().fit(training)?;
                if let (Some(fits), Some(inputs)) = (fits, inputs) {
                    fits.keep(inputs, &made);
                }
                made
            }
        };
        Ok(LearnReport {
            method,
            config: *config,
            cues: dims.iter().filter(|d| !d.kind.is_setting()).map(|d| d.name.clone()).collect(),
            warnings: missing(&self.names, &self.records, &config.cues, &dims),
            cue_choices: Vec::new(),
            samples: counts,
            dropped,
            kept: kept_report,
            behaviours,
            clusters,
            fit,
            model,
        })
    }

    /// The steps before fitting a model: the log's dimensions and views, the samples, the
    /// regularity filter (if on, or for the report's `behaviours`) and the clusters of the kept
    /// samples.
    fn prepare(&self, config: &LearnConfig, report: Report) -> Result<Prepared, LearnError> {
        let dims = dimensions(&self.names, &self.records, &config.cues);
        let views = views(&dims, &self.names, &self.records);
        if views.is_empty() {
            return Err(LearnError::NoViews);
        }
        if !dims.iter().any(|d| d.kind.is_setting()) {
            return Err(LearnError::NoSettings);
        }
        let all = samples(&dims, &views, config.weather_at_change);
        if all.is_empty() {
            return Err(LearnError::NoSamples { patrols: self.records.len() });
        }
        let filtered = if config.filter || report == Report::Whole {
            filter(&dims, &all, &views, &config.regularity)
        } else {
            Filtered { dropped: vec![None; all.len()], behaviours: Vec::new() }
        };
        let kept: Vec<usize> = (0..all.len()).filter(|&i| !config.filter || filtered.dropped[i].is_none()).collect();
        let kept_samples: Vec<&Sample> = kept.iter().map(|&i| &all[i]).collect();
        let abstraction = Abstraction::partition(&dims, &views, &kept_samples, &config.clusters);
        let dropped: Vec<DroppedSample> = all
            .iter()
            .zip(&filtered.dropped)
            .filter(|_| config.filter)
            .filter_map(|(s, why)| {
                why.as_ref().map(|reason| DroppedSample {
                    row: s.row,
                    time_secs: s.time_secs,
                    behaviour: s.behaviour(&dims),
                    reason: reason.clone(),
                })
            })
            .collect();
        let counts = SampleCounts {
            patrols: self.records.len(),
            footprints: all.iter().filter(|s| !s.agreeable()).count(),
            agreeable: all.iter().filter(|s| s.agreeable()).count(),
            kept: kept.len(),
            dropped: dropped.len(),
        };
        Ok(Prepared { dims, views, samples: all, kept, dropped, counts, behaviours: filtered.behaviours, abstraction })
    }
}

/// How much of a [`LearnReport`] is wanted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Report {
    /// All of it.
    Whole,
    /// The model and what it was learned with, but not what the regularity filter would make of
    /// each behaviour where it is off (`behaviours` empty): a derived-cue choice's model is
    /// scored and dropped, and the filter was a seventh of a year's learn.
    ForChoice,
}

/// What learning has before it fits a model.
struct Prepared {
    dims: Vec<Dimension>,
    views: Vec<View>,
    /// Every sample, and which of them are kept (indices).
    samples: Vec<Sample>,
    kept: Vec<usize>,
    dropped: Vec<DroppedSample>,
    counts: SampleCounts,
    behaviours: Vec<BehaviourRegularity>,
    abstraction: Abstraction,
}

/// Everything a fit is made from. The filter's, the regularity's and the clustering's
/// parameters act only through the kept samples and the abstraction, so they are left out: two
/// configs that keep the same samples and cluster alike fit the same model.
#[derive(PartialEq)]
struct FitInputs {
    method: Method,
    config: LearnConfig,
    step_hours: f64,
    views: Vec<View>,
    kept: Vec<usize>,
    abstraction: Abstraction,
}

impl FitInputs {
    fn of(method: Method, config: &LearnConfig, step_hours: f64, prepared: &Prepared) -> Self {
        let config = LearnConfig {
            filter: false,
            regularity: RegularityConfig::default(),
            clusters: ClusterConfig::default(),
            ..*config
        };
        Self {
            method,
            config,
            step_hours,
            views: prepared.views.clone(),
            kept: prepared.kept.clone(),
            abstraction: prepared.abstraction.clone(),
        }
    }
}

/// The fits made so far, for [`Learner::learn_sharing`]: each kept with all it was made from,
/// and handed out again only for inputs equal in every part.
#[derive(Default)]
pub struct Fits(Mutex<Vec<(FitInputs, (Learned, FitReport))>>);

impl Fits {
    /// How many fits were made.
    pub fn made(&self) -> usize {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).len()
    }

    fn find(&self, inputs: &FitInputs) -> Option<(Learned, FitReport)> {
        let fits = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        fits.iter().find(|(made_from, _)| made_from == inputs).map(|(_, made)| made.clone())
    }

    fn keep(&self, inputs: FitInputs, made: &(Learned, FitReport)) {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).push((inputs, made.clone()));
    }
}

/// The log's step: the median spacing of its consecutive rows \[h\] (0 for fewer than two).
/// The cue transitions are fitted from row to row, so the discount is counted in these steps.
pub fn row_spacing_hours(records: &[ObservationRecord]) -> f64 {
    let mut gaps: Vec<f64> =
        records.windows(2).map(|w| (w[1].time_secs - w[0].time_secs) / 3600.0).filter(|g| *g > 0.0).collect();
    gaps.sort_by(f64::total_cmp);
    gaps.get(gaps.len() / 2).copied().unwrap_or(0.0)
}
