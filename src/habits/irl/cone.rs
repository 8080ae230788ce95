//! The max-margin program as clarabel's second-order cone program, on all the comparisons or on
//! a working set of them (Joachims' cutting planes: solve on a subset, add every comparison the
//! solution violates, solve again until none is).
//!
//! Clarabel solves min ½xᵀPx + qᵀx subject to Ax + s = b, s in a product of cones, with
//! x = [w; t] (hard) or [w; t; ξ] (soft), q = [0; −1; c/(ν Σ c)], P = 0. Each margin row is
//! −d_k·w + t + s_k = 0 with s_k ≥ 0 (a "≥" row enters negated; weakly held rows have no t);
//! the soft form's rows carry −ξ_k and k more rows ξ_k ≥ 0; the norm bound is one second-order
//! cone of size d + 1 whose head is the constant 1: rows [0; −I]·x + s = [1; 0], so s = [1; w].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT, SupportedConeT::NonnegativeConeT,
    SupportedConeT::SecondOrderConeT,
};

use super::problem::Problem;
use super::{IrlError, Posed, SOFT_NU};

/// A solution of the cone program.
#[derive(Debug, Clone)]
pub(super) struct Cone {
    /// ω.
    pub weights: Vec<f64>,
    /// t.
    pub margin: f64,
    /// Clarabel's status for the last program solved.
    pub status: SolverStatus,
    /// Programs solved.
    pub rounds: usize,
    /// Rows in the last.
    pub working_set: usize,
    /// Rows added after the first.
    pub rows_added: usize,
    /// The rows of the last program at its margin or inside it.
    pub support: Vec<usize>,
}

/// Solves the program on every row of `problem`, as posed.
pub(super) fn full(problem: &Problem, soft: bool, total_weight: f64) -> Result<Cone, IrlError> {
    let all: Vec<usize> = (0..problem.len()).collect();
    let (x, status) = solve_rows(problem, &all, soft, total_weight, Accuracy::Default)?;
    let (weights, margin) = (x[..problem.d].to_vec(), x[problem.d]);
    let support = support(problem, &weights, margin, &all);
    Ok(Cone { weights, margin, status, rounds: 1, working_set: all.len(), rows_added: 0, support })
}

/// The rows among `rows` at the margin of (ω, t) or inside it, to clarabel's accuracy.
fn support(problem: &Problem, weights: &[f64], margin: f64, rows: &[usize]) -> Vec<usize> {
    let tol = 1e-7 * problem.scale().sqrt();
    problem.violated(weights, margin, -tol, rows.iter().copied())
}

/// Solves the program on a working set: `first`, or the rows with the smallest w·d_k at the
/// weighted mean of the margin rows (as many as 2ν of the weight in the soft form, for its
/// slacks, and at least d), then every row the solution violates — or nearly meets, to
/// clarabel's accuracy — added, until none is.
pub(super) fn working_set(problem: &Problem, soft: bool, total_weight: f64, first: &[usize]) -> Result<Cone, IrlError> {
    let k = problem.len();
    let d = problem.d;
    let mut mean = vec![0.0; d];
    for r in (0..k).filter(|&r| problem.margin[r]) {
        problem.row(r).add_to(problem.weight[r], &mut mean);
    }
    let mut ranked: Vec<(f64, usize)> = (0..k).map(|r| (problem.row(r).dot(&mean), r)).collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut rows = first.to_vec();
    let mut weight = 0.0;
    for &(_, r) in ranked.iter().filter(|_| first.is_empty()) {
        if rows.len() >= d.max(16) && (!soft || weight >= 2.0 * SOFT_NU * total_weight) {
            break;
        }
        rows.push(r);
        weight += if problem.margin[r] { problem.weight[r] } else { 0.0 };
    }
    let first_rows = rows.len();
    // Clarabel's answer is feasible to about 10⁻⁸ of the data's scale: a row outside the set
    // that is within 10⁻⁷ of it of the margin joins too (it may bind, to that accuracy).
    let near = 1e-7 * problem.scale().sqrt();
    let mut rounds = 0;
    loop {
        rows.sort_unstable();
        let (x, status) = solve_rows(problem, &rows, soft, total_weight, Accuracy::Tight)?;
        rounds += 1;
        let (weights, margin) = (x[..d].to_vec(), x[d]);
        let inside: std::collections::HashSet<usize> = rows.iter().copied().collect();
        let violated = if weights.iter().chain([&margin]).all(|v| v.is_finite()) {
            problem.violated(&weights, margin, -near, (0..k).filter(|r| !inside.contains(r)))
        } else {
            (0..k).filter(|r| !inside.contains(r)).collect()
        };
        if violated.is_empty() {
            let working_set = rows.len();
            let support = support(problem, &weights, margin, &rows);
            return Ok(Cone {
                weights,
                margin,
                status,
                rounds,
                working_set,
                rows_added: working_set - first_rows,
                support,
            });
        }
        rows.extend(violated);
    }
}

/// Clarabel's stopping tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Accuracy {
    /// Its defaults (gap and feasibility 10⁻⁸): the reference, as solved before issue 29.
    Default,
    /// 10⁻¹¹: a working set's program is small, and its t must match the whole program's to
    /// 10⁻⁶ (t is the margin of one row, so an ω off by ε moves it by up to ε·‖d‖).
    Tight,
}

/// One cone program on `rows` of `problem`: hard margin, or soft with a slack per row, each
/// slack's cost c_k / (ν · `total_weight`) as in the whole program.
fn solve_rows(
    problem: &Problem,
    rows: &[usize],
    soft: bool,
    total_weight: f64,
    accuracy: Accuracy,
) -> Result<(Vec<f64>, SolverStatus), IrlError> {
    let (diffs, posed) = problem.rows_posed(rows);
    let diffs: Vec<&[f64]> = diffs.iter().map(Vec::as_slice).collect();
    solve(&diffs, &posed, problem.d, soft, total_weight, accuracy)
}

/// One cone program: hard margin, or soft with a slack per comparison.
fn solve(
    diffs: &[&[f64]],
    posed: &[Posed],
    d: usize,
    soft: bool,
    total_weight: f64,
    accuracy: Accuracy,
) -> Result<(Vec<f64>, SolverStatus), IrlError> {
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
        if posed[row].margin {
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
        for (c, p) in q[d + 1..].iter_mut().zip(posed) {
            *c = p.weight / (SOFT_NU * total_weight);
        }
    }
    let p = CscMatrix::zeros((n, n));
    let cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(k + slack_rows), SecondOrderConeT(d + 1)];
    let mut settings = DefaultSettingsBuilder::default();
    settings.verbose(false);
    if accuracy == Accuracy::Tight {
        settings.tol_gap_abs(1e-10).tol_gap_rel(1e-10).tol_feas(1e-10);
    }
    let settings = settings.build().map_err(|e| IrlError::Solver(e.to_string()))?;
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
