//! The supervised peer: what a practitioner would try first. For each setting cluster a decision
//! tree (smartcore's CART, Gini impurity, grown in full — the crate's defaults, seeded) learns,
//! from the same kept samples as IRL, the level the occupant left the cluster at given the home
//! they met — every cue and every setting's level, as numbers. For a new home state the trees
//! predict each cluster's level; where a prediction differs from the level now, that is the
//! change.
//!
//! No reward, no horizon and no margin: it answers "what would they set now" directly, so it is
//! the fair yardstick for how much the IRL model's structure buys. The model keeps the samples it
//! was grown on and, read back from a file, grows the same trees again (the fit is deterministic).

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::tree::decision_tree_classifier::{DecisionTreeClassifier, DecisionTreeClassifierParameters};

use super::clusters::Abstraction;
use super::fit::{Fit, FitReport, Training};
use super::footprints::Sample;
use super::learn::{LearnError, Learned};
use super::model::HabitModel;

/// The seed of the trees' feature order (all features are tried at every split).
const TREE_SEED: u64 = 2015;

type Tree = DecisionTreeClassifier<f64, u32, DenseMatrix<f64>, Vec<u32>>;

/// The decision-tree peer.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "TreeData", into = "TreeData")]
pub struct TreeHabit {
    data: TreeData,
    /// One tree per setting cluster; `None` where the samples show one level only (shared by
    /// clones: a grown tree never changes).
    trees: Arc<Vec<Option<Tree>>>,
}

/// What the trees are grown from, as a learned habit's file keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeData {
    /// The dimensions, clusters and scale of what it learned from (the same as IRL's).
    pub abstraction: Abstraction,
    /// Each kept sample's home, in the abstraction's dimensions.
    pub records: Vec<Vec<f64>>,
    /// Per setting cluster, the level each sample left it at.
    pub labels: Vec<Vec<u32>>,
}

impl PartialEq for TreeHabit {
    fn eq(&self, other: &Self) -> bool {
        self.data == other.data
    }
}

impl From<TreeHabit> for TreeData {
    fn from(habit: TreeHabit) -> Self {
        habit.data
    }
}

impl TryFrom<TreeData> for TreeHabit {
    type Error = TreeError;

    fn try_from(data: TreeData) -> Result<Self, TreeError> {
        // A habit file may have been edited: every shape must fit the abstraction.
        let (dims, settings) = (data.abstraction.dims.len(), &data.abstraction.settings);
        if data.labels.len() != settings.len() {
            return Err(TreeError(format!("{} label lists for {} settings", data.labels.len(), settings.len())));
        }
        if let Some(row) = data.records.iter().position(|r| r.len() != dims) {
            return Err(TreeError(format!("record {row} has not the {dims} dimensions")));
        }
        for (labels, setting) in data.labels.iter().zip(settings) {
            if labels.len() != data.records.len() || labels.iter().any(|&l| l as usize >= setting.levels) {
                return Err(TreeError("a label list does not fit its records or its setting's levels".into()));
            }
        }
        let fit = |labels: &Vec<u32>| -> Result<Option<Tree>, TreeError> {
            if labels.iter().all(|l| Some(l) == labels.first()) {
                return Ok(None);
            }
            let x = DenseMatrix::from_2d_vec(&data.records).map_err(|e| TreeError(e.to_string()))?;
            let parameters = DecisionTreeClassifierParameters { seed: Some(TREE_SEED), ..Default::default() };
            Tree::fit(&x, labels, parameters).map(Some).map_err(|e| TreeError(e.to_string()))
        };
        let trees = data.labels.iter().map(fit).collect::<Result<_, _>>()?;
        Ok(Self { data, trees: Arc::new(trees) })
    }
}

/// The peer's fit: a tree per setting cluster on the kept samples.
pub struct GrowTrees;

impl Fit for GrowTrees {
    fn fit(&self, training: Training<'_>) -> Result<(Learned, FitReport), LearnError> {
        let kept = training.kept_or_error()?;
        let trees = TreeHabit::fit(training.abstraction, kept).map_err(LearnError::Tree)?;
        Ok((Learned::DecisionTree(trees), FitReport::Model {}))
    }
}

/// Why the trees could not be grown.
#[derive(Debug, thiserror::Error)]
#[error("the decision tree could not be grown: {0}")]
pub struct TreeError(String);

impl TreeHabit {
    /// Grows the trees on `samples` (each: the home met, and the settings chosen).
    pub fn fit(abstraction: Abstraction, samples: &[&Sample]) -> Result<Self, TreeError> {
        let records = samples.iter().map(|s| s.cue.clone()).collect();
        let labels = (0..abstraction.settings.len())
            .map(|c| samples.iter().map(|s| abstraction.setting_levels(&s.chosen())[c] as u32).collect())
            .collect();
        Self::try_from(TreeData { abstraction, records, labels })
    }

    /// The dimensions, clusters and scale it learned with.
    pub fn abstraction(&self) -> &Abstraction {
        &self.data.abstraction
    }

    /// How many setting clusters have a tree (the others' samples show one level only), of how
    /// many.
    pub fn grown(&self) -> (usize, usize) {
        (self.trees.iter().filter(|t| t.is_some()).count(), self.trees.len())
    }

    /// The level each setting cluster should be at in `values`.
    pub fn predicted_levels(&self, values: &[f64]) -> Vec<usize> {
        let x = DenseMatrix::from_2d_vec(&vec![values.to_vec()]);
        self.trees
            .iter()
            .zip(&self.data.labels)
            .zip(self.abstraction().setting_levels(values))
            .map(|((tree, labels), now)| {
                let predicted = match (tree, &x) {
                    (Some(tree), Ok(x)) => tree.predict(x).ok().and_then(|p| p.first().copied()),
                    _ => labels.first().copied(),
                };
                // Nothing to predict from (a shape smartcore refuses): leave the setting as it is.
                predicted.map_or(now, |level| level as usize)
            })
            .collect()
    }
}

impl HabitModel for TreeHabit {
    fn best_action(&self, values: &[f64]) -> Vec<(usize, usize)> {
        let abstraction = self.abstraction();
        let now = abstraction.setting_levels(values);
        let mut changes: Vec<(usize, usize)> = self
            .predicted_levels(values)
            .into_iter()
            .enumerate()
            .filter(|&(s, level)| level != now[s])
            .flat_map(|(s, level)| abstraction.set(values, s, level))
            .collect();
        changes.sort_unstable();
        changes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::habits::clusters::ClusterConfig;
    use crate::habits::state::{Dimension, DimensionKind, View};

    #[test]
    fn the_trees_learn_a_threshold_rule_from_the_samples() {
        // A switch the occupant turns on above 27 °C and off below 25 °C (a hand-made rule).
        let dims = vec![
            Dimension { name: "indoor".into(), kind: DimensionKind::Reading },
            Dimension { name: "ac".into(), kind: DimensionKind::Switch },
        ];
        let mut views = Vec::new();
        let mut samples = Vec::new();
        for i in 0..60 {
            let reading = 22.0 + f64::from(i % 30) * 0.3; // 22.0 … 30.7 °C
            let ac = f64::from(u8::from(i % 2 == 0));
            let want = if reading > 27.0 {
                Some(1)
            } else if reading < 25.0 {
                Some(0)
            } else {
                None
            };
            let changes = match want {
                Some(level) if level as f64 != ac => vec![(1, level)],
                _ => vec![],
            };
            views.push(View {
                row: i as usize,
                time_secs: f64::from(i) * 1800.0,
                values: vec![reading, ac],
                occupant_seen: true,
                robot_set: vec![],
            });
            samples.push(Sample { row: i as usize, time_secs: f64::from(i) * 1800.0, cue: vec![reading, ac], changes });
        }
        let kept: Vec<&Sample> = samples.iter().collect();
        let abstraction = Abstraction::partition(&dims, &views, &kept, &ClusterConfig::default());
        let model = TreeHabit::fit(abstraction, &kept).unwrap();
        assert_eq!(model.best_action(&[29.0, 0.0]), vec![(1, 1)], "hot and off: switch on");
        assert_eq!(model.best_action(&[23.0, 1.0]), vec![(1, 0)], "cool and on: switch off");
        assert!(model.best_action(&[29.0, 1.0]).is_empty(), "hot and on: as wanted");
        assert!(model.best_action(&[26.0, 1.0]).is_empty() && model.best_action(&[26.0, 0.0]).is_empty(), "the band");
        // Written to a habit file and read back, it grows the same trees.
        let json = serde_json::to_string(&model).unwrap();
        let again: TreeHabit = serde_json::from_str(&json).unwrap();
        assert_eq!(again, model);
        for t in [23.0, 26.0, 29.0] {
            for ac in [0.0, 1.0] {
                assert_eq!(again.best_action(&[t, ac]), model.best_action(&[t, ac]));
            }
        }
        // A file whose labels do not fit its setting (a switch has levels 0 and 1) is an error.
        let mut data: TreeData = serde_json::from_str(&json).unwrap();
        data.labels[0][0] = 7;
        let error = TreeHabit::try_from(data).unwrap_err().to_string();
        assert!(error.contains("levels"), "{error}");
    }
}
