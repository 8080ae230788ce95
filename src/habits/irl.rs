//! The max-margin problem of inverse reinforcement learning, as a second-order cone program.
//!
//! Given comparisons d_k = μ_chosen − μ_alternative (feature expectations of the occupant's
//! choice minus an alternative's), find the reward weights w that make every choice better than
//! its alternative by the largest margin t:
//!
//!   maximise t   subject to   w·d_k ≥ t for every k,   ‖w‖₂ ≤ 1.
//!
//! Clarabel solves min ½xᵀPx + qᵀx subject to Ax + s = b, s in a product of cones, with
//! x = [w; t], q = [0; −1], P = 0. Each margin row is −d_k·w + t + s_k = 0 with s_k ≥ 0 (a
//! "≥" row enters negated); the norm bound is one second-order cone of size d + 1 whose head is
//! the constant 1: rows [0; −I]·x + s = [1; 0], so s = [1; w].
//!
//! When the data cannot be separated the solver may still report success with t ≈ 0 and a
//! meaningless w; then (t ≤ ε) the soft-margin form is solved instead, with a slack ξ_k ≥ 0 per
//! comparison: maximise t − Σ ξ_k / (ν k) subject to w·d_k ≥ t − ξ_k, ‖w‖₂ ≤ 1 — the ν form of
//! the soft-margin SVM, in which at most a share ν of the comparisons ends up inside the margin
//! (with a slack weight of 1 instead, a few contradictions are enough to make w = 0, t = 0 the
//! optimum).
//!
//! The same direction is what a hard-margin linear SVM through the origin finds: w/‖w‖ is the
//! direction of the point of least norm in the convex hull of the d_k, and t its norm.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT, SupportedConeT::NonnegativeConeT,
    SupportedConeT::SecondOrderConeT,
};
use serde::Serialize;

/// Margins at or below this are "not separable".
pub const SEPARABLE_ABOVE: f64 = 1e-6;

/// ν of the soft-margin form: the largest share of comparisons allowed inside the margin.
pub const SOFT_NU: f64 = 0.2;

/// What the max-margin problem gave.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct MarginSolution {
    /// The reward weights ω (‖ω‖₂ ≤ 1).
    pub weights: Vec<f64>,
    /// The margin t.
    pub margin: f64,
    /// Whether the soft-margin form had to be solved (the comparisons are not separable).
    pub soft_margin: bool,
    /// Clarabel's status for the problem whose solution this is.
    pub status: String,
    /// Solve time, both problems if both were solved \[s\].
    pub solve_secs: f64,
}

/// Why the problem could not be posed or solved.
#[derive(Debug, thiserror::Error)]
pub enum IrlError {
    /// No comparisons.
    #[error("no comparisons to learn from")]
    Empty,
    /// Comparisons of different lengths.
    #[error("comparison {row} has {got} numbers, the first has {expected}")]
    Ragged {
        /// Which comparison (from 0).
        row: usize,
        /// Its length.
        got: usize,
        /// The first one's.
        expected: usize,
    },
    /// A value is not finite.
    #[error("comparison {row} has a value that is not a finite number")]
    NotFinite {
        /// Which comparison (from 0).
        row: usize,
    },
    /// Not one `Posed` per comparison.
    #[error("{posed} ways of posing for {comparisons} comparisons")]
    Posed {
        /// How many were given.
        posed: usize,
        /// How many comparisons there are.
        comparisons: usize,
    },
    /// The solver refused the problem or failed.
    #[error("the cone solver failed: {0}")]
    Solver(String),
    /// A diffs file could not be read.
    #[error("{}: cannot read: {error}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        error: csv::Error,
    },
    /// A row of a diffs file is not CSV.
    #[error("{}: row {row}: {error}", file.display())]
    Row {
        /// The file.
        file: PathBuf,
        /// The row, from 1.
        row: usize,
        /// Why.
        error: csv::Error,
    },
    /// A value of a diffs file is not a number.
    #[error("{}: row {row}, column {column}: \"{value}\" is not a number", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// The row, from 1.
        row: usize,
        /// The column, from 1.
        column: usize,
        /// The value as written.
        value: String,
    },
}

impl IrlError {
    /// Whether the input is at fault (rather than the solver).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Solver(_))
    }
}

/// Solves the max-margin problem on `diffs` (one comparison each, all the same length).
pub fn max_margin(diffs: &[Vec<f64>]) -> Result<MarginSolution, IrlError> {
    max_margin_posed(diffs, &vec![Posed::default(); diffs.len()])
}

/// How one comparison enters the max-margin problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posed {
    /// Its weight in the soft form's slack cost, Σ c_k ξ_k / (ν Σ c_k): a comparison posed by
    /// many samples can cost as much to violate as that many (the hard form ignores it).
    pub weight: f64,
    /// Whether it must hold by the margin, w·d_k ≥ t; otherwise only weakly, w·d_k ≥ 0 (the
    /// occupant accepted the choice, but may not mind the alternative either).
    pub margin: bool,
}

impl Default for Posed {
    fn default() -> Self {
        Self { weight: 1.0, margin: true }
    }
}

/// [`max_margin`] with each comparison posed as `posed` says (one per comparison). With no
/// comparison held to the margin, every one is.
pub fn max_margin_posed(diffs: &[Vec<f64>], posed: &[Posed]) -> Result<MarginSolution, IrlError> {
    if posed.len() != diffs.len() {
        return Err(IrlError::Posed { posed: posed.len(), comparisons: diffs.len() });
    }
    let all_strict;
    let posed = if posed.iter().any(|p| p.margin) {
        posed
    } else {
        all_strict = posed.iter().map(|p| Posed { margin: true, ..*p }).collect::<Vec<_>>();
        &all_strict
    };
    let Some(first) = diffs.first() else { return Err(IrlError::Empty) };
    let d = first.len();
    for (row, diff) in diffs.iter().enumerate() {
        if diff.len() != d {
            return Err(IrlError::Ragged { row, got: diff.len(), expected: d });
        }
        if diff.iter().any(|v| !v.is_finite()) {
            return Err(IrlError::NotFinite { row });
        }
    }
    let started = Instant::now();
    if !contradicted(diffs, posed) {
        let (x, status) = solve(diffs, posed, d, false)?;
        let margin = x[d];
        if margin > SEPARABLE_ABOVE && status == SolverStatus::Solved {
            return Ok(MarginSolution {
                weights: x[..d].to_vec(),
                margin,
                soft_margin: false,
                status: format!("{status:?}"),
                solve_secs: started.elapsed().as_secs_f64(),
            });
        }
    }
    let (x, status) = solve(diffs, posed, d, true)?;
    Ok(MarginSolution {
        weights: x[..d].iter().map(|w| if w.is_finite() { *w } else { 0.0 }).collect(),
        margin: if x[d].is_finite() { x[d] } else { 0.0 },
        soft_margin: true,
        status: format!("{status:?}"),
        solve_secs: started.elapsed().as_secs_f64(),
    })
}

/// Whether some comparison held to the margin is posed negated too: then w·d ≥ t and
/// w·(−d) ≥ t (or ≥ 0) force t ≤ 0, the comparisons cannot be separated, and the hard form
/// need not be solved to find out. (The occupant's "don't care" states pose exactly this: the
/// door left open at a cue on one day and left closed at the same cue on another.)
fn contradicted(diffs: &[Vec<f64>], posed: &[Posed]) -> bool {
    // Bits of each value, with −0 as +0 so that a zero's negation is itself.
    let bits = |row: &[f64], sign: f64| -> Vec<u64> { row.iter().map(|v| (sign * v + 0.0).to_bits()).collect() };
    let rows: std::collections::HashSet<Vec<u64>> = diffs.iter().map(|row| bits(row, 1.0)).collect();
    diffs.iter().zip(posed).any(|(row, p)| p.margin && rows.contains(&bits(row, -1.0)))
}

/// One cone program: hard margin, or soft with a slack per comparison.
fn solve(diffs: &[Vec<f64>], posed: &[Posed], d: usize, soft: bool) -> Result<(Vec<f64>, SolverStatus), IrlError> {
    let k = diffs.len();
    let n = d + 1 + if soft { k } else { 0 };
    // Rows: k margin rows, then (soft) k rows ξ ≥ 0, then the cone's d + 1 rows.
    let slack_rows = if soft { k } else { 0 };
    let m = k + slack_rows + d + 1;
    let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
    for (row, diff) in diffs.iter().enumerate() {
        for (col, &v) in diff.iter().enumerate() {
            if v != 0.0 {
                triplets.push((row, col, -v));
            }
        }
        if posed.get(row).is_none_or(|p| p.margin) {
            triplets.push((row, d, 1.0));
        }
        if soft {
            triplets.push((row, d + 1 + row, -1.0));
            triplets.push((k + row, d + 1 + row, -1.0));
        }
    }
    let cone_start = k + slack_rows;
    for j in 0..d {
        triplets.push((cone_start + 1 + j, j, -1.0));
    }
    let a = csc(m, n, triplets);
    let mut b = vec![0.0; m];
    b[cone_start] = 1.0;
    let mut q = vec![0.0; n];
    q[d] = -1.0;
    if soft {
        let total: f64 = posed.iter().map(|p| p.weight).sum();
        for (c, p) in q[d + 1..].iter_mut().zip(posed) {
            *c = p.weight / (SOFT_NU * total);
        }
    }
    let p = CscMatrix::zeros((n, n));
    let cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(k + slack_rows), SecondOrderConeT(d + 1)];
    let settings =
        DefaultSettingsBuilder::default().verbose(false).build().map_err(|e| IrlError::Solver(e.to_string()))?;
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| IrlError::Solver(e.to_string()))?;
    solver.solve();
    Ok((solver.solution.x.clone(), solver.solution.status))
}

/// A compressed-column matrix from (row, column, value) entries.
fn csc(m: usize, n: usize, mut triplets: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    triplets.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; n + 1];
    for &(_, c, _) in &triplets {
        colptr[c + 1] += 1;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    let rowval = triplets.iter().map(|&(r, _, _)| r).collect();
    let nzval = triplets.iter().map(|&(_, _, v)| v).collect();
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

/// Reads comparisons from a CSV file: one per row, d numbers, an optional header row.
pub fn read_diffs(path: &Path) -> Result<Vec<Vec<f64>>, IrlError> {
    let file = || path.to_path_buf();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|error| IrlError::Read { file: file(), error })?;
    let mut diffs = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|error| IrlError::Row { file: file(), row: i + 1, error })?;
        let parsed: Result<Vec<f64>, usize> =
            record.iter().enumerate().map(|(c, v)| v.parse::<f64>().map_err(|_| c)).collect();
        match parsed {
            Ok(values) => diffs.push(values),
            // A first row that is not numbers is a header.
            Err(_) if i == 0 => {}
            Err(c) => {
                let value = record[c].to_string();
                return Err(IrlError::Value { file: file(), row: i + 1, column: c + 1, value });
            }
        }
    }
    Ok(diffs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_comparison_posed_both_ways_is_a_contradiction() {
        let strict = vec![Posed::default(); 2];
        // (1, 0) and (−1, −0): w·d ≥ t both ways; the zero's sign does not matter.
        assert!(contradicted(&[vec![1.0, 0.0], vec![-1.0, -0.0]], &strict));
        // (1, 0) and (2, 0) point the same way: separable.
        assert!(!contradicted(&[vec![1.0, 0.0], vec![2.0, 0.0]], &strict));
        // A weak row's negation held to the margin: w·d ≥ 0 and w·(−d) ≥ t > 0 cannot both hold…
        let weak_first = [Posed { weight: 1.0, margin: false }, Posed::default()];
        assert!(contradicted(&[vec![1.0, 0.0], vec![-1.0, 0.0]], &weak_first));
        // …but two weak rows can (w·d = 0).
        let weak = [Posed { weight: 1.0, margin: false }; 2];
        assert!(!contradicted(&[vec![1.0, 0.0], vec![-1.0, 0.0]], &weak));
        // The shortcut's answer is the soft form's, solved here directly, weight for weight.
        let diffs = [vec![1.0, 0.0], vec![-1.0, 0.0], vec![0.0, 1.0]];
        let solution = max_margin(&diffs).unwrap();
        let (soft, _) = solve(&diffs, &[Posed::default(); 3], 2, true).unwrap();
        assert!(solution.soft_margin, "{solution:?}");
        assert_eq!(solution.weights, soft[..2].to_vec());
        // The origin is the midpoint of the first two: no margin above 0 exists.
        assert!(solution.margin.abs() < 1e-6, "{solution:?}");
    }
}
