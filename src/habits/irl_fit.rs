//! IRL's fit, one max-margin program: from the kept samples and their abstraction, the basis
//! (and the cells grown from the samples), the cue model, the comparisons and their max-margin
//! weights.

use super::basis::{Basis, BasisKind};
use super::cells::{grow, raw_cuts};
use super::clusters::Abstraction;
use super::comparisons::comparisons;
use super::fit::{Fit, FitReport, IrlReport, Training};
use super::footprints::Sample;
use super::irl::max_margin_of_span_rows;
use super::learn::{LearnConfig, LearnError, Learned};
use super::model::IrlHabit;
use super::rollouts::Kept;
use super::state::View;
use super::transitions::Transitions;

/// IRL's fit: the reward whose choices beat their alternatives by the widest margin.
pub struct MaxMargin;

impl Fit for MaxMargin {
    fn fit(&self, training: Training<'_>) -> Result<(Learned, FitReport), LearnError> {
        let kept = training.kept_or_error()?;
        let (model, report) =
            fit_irl(training.abstraction, training.views, kept, training.config, training.step_hours)?;
        Ok((Learned::Irl(model), FitReport::Irl(report)))
    }
}

/// Fits the IRL reward on the kept samples: basis functions, the cue transitions, the feature
/// expectations' comparisons and the max-margin weights.
fn fit_irl(
    mut abstraction: Abstraction,
    views: &[View],
    kept: &[&Sample],
    config: &LearnConfig,
    step_hours: f64,
) -> Result<(IrlHabit, IrlReport), LearnError> {
    if config.basis != BasisKind::Pairs && config.cells.raw_cuts {
        abstraction.add_edges(&raw_cuts(&abstraction, kept, &config.cells));
    }
    let mut basis = Basis::of(&abstraction, config.coding);
    if config.basis != BasisKind::Pairs {
        basis.cells = grow(&abstraction, kept, &config.cells);
        basis.pairs = config.basis == BasisKind::Grown;
    }
    let transitions = Transitions::fit(&abstraction, views, &config.transitions);
    let discount = config.discount.per_step(step_hours);
    let mut model = IrlHabit {
        abstraction,
        basis,
        transitions,
        discount,
        weights: Vec::new(),
        better_by: 0.0,
        rollouts: Kept::default(),
    };
    let program = comparisons(&model, kept, config);
    let posed = program.len();
    let solution = max_margin_of_span_rows(program.rows, &program.posed, config.solver)?;
    model.weights.clone_from(&solution.weights);
    // Within rounding of t: the support vectors' own gains are t.
    model.better_by = config.decision * solution.margin.max(0.0) * (1.0 - 1e-6);
    let report = IrlReport {
        basis: model.basis.describe(&model.abstraction),
        weights: solution.weights,
        margin: solution.margin,
        soft_margin: solution.soft_margin,
        status: if posed > 0 { solution.status } else { "none".into() },
        decision_gain: model.better_by,
        comparisons: posed,
        solve_secs: solution.solve_secs,
    };
    Ok((model, report))
}
