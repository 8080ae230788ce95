//! Asking a learned habit about the rows of a log: the log believed forward, and the model's
//! answers for one pass of questions.
//!
//! Judging a week's log, scoring its pairs or explaining its errors asks the same model about
//! hundreds of states, of which far fewer differ in what IRL's answer depends on (each cue
//! cluster's bin and each setting's level). [`Asking`] borrows the model for the pass, so the
//! model cannot change while its answers are kept, and searches each such state once.

use std::collections::HashMap;

use super::learn::Learned;
use super::model::{HabitModel, IrlHabit, SettingChoices};
use super::state::{Belief, Dimension};
use crate::obslog::ObservationRecord;

/// One row of a log as the robot would believe the home there.
#[derive(Debug, Clone, PartialEq)]
pub struct Believed {
    /// The row (the first patrol is row 0).
    pub row: usize,
    /// Whether every setting has been seen by this row.
    pub settings_known: bool,
    /// The home's values in the model's dimensions; what was never given is taken as usual
    /// (the model's median of it).
    pub values: Vec<f64>,
}

/// Each row of `records` (objects `names`) with the home as believed there: the log believed
/// forward in `dims`, what was never given taken as `median`.
pub fn believed_forward<'a>(
    dims: &'a [Dimension],
    names: &'a [String],
    records: &'a [ObservationRecord],
    median: &'a [f64],
) -> impl Iterator<Item = Believed> + 'a {
    let mut belief = Belief::default();
    records.iter().enumerate().map(move |(row, record)| {
        belief.update(dims, names, row, record);
        let settings_known = dims.iter().enumerate().all(|(d, dim)| !dim.kind.is_setting() || belief.is_known(d));
        Believed { row, settings_known, values: belief.values_or(median) }
    })
}

/// What the model reading `dims` will take as usual in `records` (objects `names`): each dimension
/// no row gives, with the value it stands at there (the model's median of it) — said, not
/// silently assumed, by the commands that judge a log.
pub fn never_given(dims: &[Dimension], names: &[String], records: &[ObservationRecord], median: &[f64]) -> Vec<String> {
    let mut belief = Belief::default();
    for (row, record) in records.iter().enumerate() {
        belief.update(dims, names, row, record);
    }
    (0..dims.len())
        .filter(|&d| !belief.is_known(d))
        .map(|d| format!("{}: no value in any row; the habit reads it, taken as its usual {}", dims[d].name, median[d]))
        .collect()
}

/// A model asked about many states in one pass, IRL's searches each made once per state that
/// differs in what they depend on.
pub struct Asking<'m> {
    model: &'m Learned,
    /// IRL's best settings and their gain, by (cue bins, setting levels).
    searched: HashMap<(Vec<usize>, Vec<usize>), BestLevels>,
    /// Where a search goes setting by setting, each setting's choices.
    choices: SettingChoices,
}

/// The best settings (a level per setting cluster) and how much they gain in V.
type BestLevels = (Vec<usize>, f64);

impl<'m> Asking<'m> {
    /// A pass of questions to `model`.
    pub fn new(model: &'m Learned) -> Self {
        Self { model, searched: HashMap::new(), choices: SettingChoices::default() }
    }

    /// The model asked.
    pub fn model(&self) -> &'m Learned {
        self.model
    }

    /// The model's changes (dimension, level) to `values`: [`HabitModel::best_action`].
    pub fn best_action(&mut self, values: &[f64]) -> Vec<(usize, usize)> {
        self.best_action_and_gain(values).0
    }

    /// The model's changes to `values`, and how much its best settings gain in V over the
    /// settings as they are (IRL; none for the other methods, which rank nothing).
    pub fn best_action_and_gain(&mut self, values: &[f64]) -> (Vec<(usize, usize)>, Option<f64>) {
        match self.model {
            Learned::Irl(irl) => {
                let (changes, gain) = self.irl_gaining(irl, values, irl.better_by);
                (changes, Some(gain))
            }
            model => (model.best_action(values), None),
        }
    }

    /// IRL's changes to `values` when a change must gain more than `better_by` in V (the error
    /// analysis asks with 0); none for the other methods.
    pub fn best_action_gaining(&mut self, values: &[f64], better_by: f64) -> Option<Vec<(usize, usize)>> {
        let Learned::Irl(irl) = self.model else { return None };
        Some(self.irl_gaining(irl, values, better_by).0)
    }

    fn irl_gaining(&mut self, irl: &IrlHabit, values: &[f64], better_by: f64) -> (Vec<(usize, usize)>, f64) {
        let key = (irl.abstraction.cue_bins(values), irl.abstraction.setting_levels(values));
        let (best, gain) = match self.searched.get(&key) {
            Some(found) => found,
            None => {
                let found = irl.best_levels_with(&key.0, &key.1, &mut self.choices);
                self.searched.entry(key).or_insert(found)
            }
        };
        (irl.changes_to(values, best, *gain, better_by), *gain)
    }
}
