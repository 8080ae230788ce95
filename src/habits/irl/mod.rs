//! The max-margin problem of inverse reinforcement learning, as a second-order cone program.
//!
//! Given comparisons d_k = μ_chosen − μ_alternative (feature expectations of the occupant's
//! choice minus an alternative's), find the reward weights w that make every choice better than
//! its alternative by the largest margin t:
//!
//!   maximise t   subject to   w·d_k ≥ t for every k,   ‖w‖₂ ≤ 1.
//!
//! `cone.rs` poses this as clarabel's second-order cone program; `dual/` solves its dual, the
//! point of least norm in the convex hull of the d_k (`problem.rs`), by coordinate descent on a
//! working set of the comparisons — a home's log poses thousands of dense comparisons of which
//! a few hundred bind, and an interior-point step costs k·d² on all of them (docs/PERFORMANCE.md,
//! issue 29). They give the same optimum; [`Solver::Clarabel`] on every comparison is the
//! reference the tests hold the others to, the coordinate descent the default.
//!
//! When the data cannot be separated the hard form's optimum is t ≤ 0 (clarabel may report
//! success with t ≈ 0 and a meaningless w); then (t ≤ ε) the soft-margin form is solved
//! instead, with a slack ξ_k ≥ 0 per comparison: maximise t − Σ ξ_k / (ν k) subject to
//! w·d_k ≥ t − ξ_k, ‖w‖₂ ≤ 1 — the ν form of
//! the soft-margin SVM, in which at most a share ν of the comparisons ends up inside the margin
//! (with a slack weight of 1 instead, a few contradictions are enough to make w = 0, t = 0 the
//! optimum).
//!
//! The same direction is what a hard-margin linear SVM through the origin finds: w/‖w‖ is the
//! direction of the point of least norm in the convex hull of the d_k, and t its norm.

mod cone;
mod dual;
mod problem;
mod rows;

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use problem::Problem;
pub use rows::{Row, SpanRows};

/// Margins at or below this are "not separable".
pub const SEPARABLE_ABOVE: f64 = 1e-6;

/// ν of the soft-margin form: the largest share of comparisons allowed inside the margin.
pub const SOFT_NU: f64 = 0.2;

/// An optimum whose value (the margin t; in the soft form t less the slacks' cost, the least
/// norm of the dual) is within this share of the longest comparison of 0 is left to clarabel on
/// the program as posed. At 0 the optimum is not one point but a face of them (the origin in the
/// reduced hull: ω = 0 among them, which never acts), the decisions depend on which point a
/// solver returns, and the reference's — the interior-point method's central point of that
/// face — is the one taken, so that every solver answers alike (docs/PERFORMANCE.md). Near 0 the
/// coordinate descent crawls, and clarabel on these small values of t is the faster anyway.
const NEAR_ORIGIN: f64 = 1e-3;

/// The largest program (comparisons × basis functions, as solved) whose optimum at the origin
/// is still left to the reference; above it the answer there is ω = 0 (status `AtOrigin`).
/// The paper experiment's programs are far below (a week: about 600 × 300).
const REFERENCE_AT_ORIGIN_UP_TO: usize = 2_000_000;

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
    /// The solver that gave it ([`Solver::name`]).
    pub solver: String,
    /// Distinct comparisons in the program solved (rows equal up to a positive scale posed
    /// once, [`max_margin_with`]).
    pub comparisons: usize,
    /// Rounds of solve-and-check on a working set (1 for the full solve; the hard form's
    /// Wolfe steps), in the form whose solution this is.
    pub rounds: usize,
    /// The largest working set (the hard form's: Wolfe's largest corral).
    pub working_set: usize,
    /// Comparisons that joined the working set after its first round: the ones the first set
    /// missed (the hard form's: every join of Wolfe's corral).
    pub rows_added: usize,
    /// The comparisons (indices into those given) at the margin or inside it: the ones that
    /// bind. The rest could be dropped without changing the optimum.
    pub support: Vec<usize>,
}

/// How the max-margin program is solved. All three give its optimum; they differ in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// Pairwise coordinate descent on the least-norm dual (SMO, as libsvm; Platt 1998) on a
    /// working set of the comparisons, checked against every comparison each round: linear in
    /// the comparisons a round, the Gram matrix only of the working rows; the hard form by
    /// Wolfe's least-norm-point algorithm first (an exact active set). The default: 70×
    /// faster than `clarabel` on a 90-day log; in the paper's experiment its results differ
    /// from clarabel's on 14 of 1,792 rows, each explained (docs/PERFORMANCE.md).
    #[default]
    CoordinateDescent,
    /// Clarabel's interior-point method on a working set (cutting planes, Joachims 2006).
    ClarabelWorkingSet,
    /// Clarabel on every comparison as posed: the reference the tests hold the others to (the
    /// solver before issue 29, its answers bit for bit).
    Clarabel,
}

impl Solver {
    /// Its name in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::CoordinateDescent => "coordinate-descent",
            Self::ClarabelWorkingSet => "clarabel-working-set",
            Self::Clarabel => "clarabel",
        }
    }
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
    max_margin_with(diffs, posed, Solver::default())
}

/// [`max_margin_posed`] by `solver`. The working-set solvers pose each comparison once: rows
/// identical and posed alike as one of their summed weight (exact in both forms), and in the
/// hard form of the rows equal up to a positive scale only the shortest (the others then hold
/// whenever it does). When the coordinate descent stalls (its rounds or steps run out, or its
/// working set outgrows what the pairs can solve) clarabel's working set takes the program on
/// from the rows that were working; where the soft form's bounds leave no dual point (t
/// unbounded) clarabel solves the whole program, and so it does for either working-set solver
/// when the optimum is near the origin (`NEAR_ORIGIN`) and the program is not too big for it
/// (`REFERENCE_AT_ORIGIN_UP_TO`; above, ω = 0).
pub fn max_margin_with(diffs: &[Vec<f64>], posed: &[Posed], solver: Solver) -> Result<MarginSolution, IrlError> {
    max_margin_seeded(diffs, posed, solver, &[])
}

/// [`max_margin_with`], the working set's first round on the comparisons `seed` (indices into
/// `diffs`; empty: the solver's own choice) — the [`MarginSolution::support`] of a related
/// program, say. Any seed gives the same optimum; a good one saves rounds.
pub fn max_margin_seeded(
    diffs: &[Vec<f64>],
    posed: &[Posed],
    solver: Solver,
    seed: &[usize],
) -> Result<MarginSolution, IrlError> {
    solve_program(Problem::new(diffs, posed)?, solver, seed)
}

/// [`max_margin_with`] on comparisons stored row after row in `rows`, `d` numbers each.
pub fn max_margin_of_rows(d: usize, rows: &[f64], posed: &[Posed], solver: Solver) -> Result<MarginSolution, IrlError> {
    solve_program(Problem::of_rows(d, rows, posed)?, solver, &[])
}

/// [`max_margin_with`] on comparisons held by their spans: taken, not copied (a year's log
/// poses hundreds of megabytes of them).
pub fn max_margin_of_span_rows(rows: SpanRows, posed: &[Posed], solver: Solver) -> Result<MarginSolution, IrlError> {
    solve_program(Problem::of_span_rows(rows, posed)?, solver, &[])
}

/// [`max_margin_seeded`] on the program as checked.
fn solve_program(problem: Problem, solver: Solver, seed: &[usize]) -> Result<MarginSolution, IrlError> {
    let total_weight: f64 = problem.weight.iter().sum();
    let started = Instant::now();
    let merged = |soft: bool| -> (Cow<'_, Problem>, Vec<usize>) {
        let as_posed = || (Cow::Borrowed(&problem), (0..problem.len()).collect());
        match solver {
            Solver::Clarabel => as_posed(),
            _ => problem.merged(soft).map_or_else(as_posed, |(merged, stands_for)| (Cow::Owned(merged), stands_for)),
        }
    };
    let first = |stands_for: &[usize]| {
        let mut first: Vec<usize> = seed.iter().filter_map(|&k| stands_for.get(k).copied()).collect();
        first.sort_unstable();
        first.dedup();
        first
    };
    // One form, by `solver` or, where it hands the program on, by the reference on the program
    // as posed (near the origin its answer must be the reference's, NEAR_ORIGIN).
    let solve = |soft: bool| -> Result<(Found, Vec<usize>), IrlError> {
        let (posed_once, stands_for) = merged(soft);
        match solve_form(&posed_once, soft, total_weight, solver, &first(&stands_for))? {
            Some(found) => Ok((found, stands_for)),
            None => {
                let reference = cone::full(&problem, soft, total_weight)?;
                Ok((Found::from_cone(reference, problem.len()), (0..problem.len()).collect()))
            }
        }
    };
    if !problem.contradicted() {
        let (found, stands_for) = solve(false)?;
        if found.margin > SEPARABLE_ABOVE && found.solved {
            return Ok(found.into_solution(false, solver, started, &stands_for));
        }
    }
    let (found, stands_for) = solve(true)?;
    let mut solution = found.into_solution(true, solver, started, &stands_for);
    for w in &mut solution.weights {
        if !w.is_finite() {
            *w = 0.0;
        }
    }
    if !solution.margin.is_finite() {
        solution.margin = 0.0;
    }
    Ok(solution)
}

/// One form's answer, from whichever solver.
struct Found {
    weights: Vec<f64>,
    margin: f64,
    solved: bool,
    status: String,
    comparisons: usize,
    rounds: usize,
    working_set: usize,
    rows_added: usize,
    /// Rows of the program solved with a positive dual share.
    support: Vec<usize>,
}

impl Found {
    /// The solution, its support as rows of the program as given (`stands_for` maps them to
    /// the rows solved).
    fn into_solution(
        self,
        soft_margin: bool,
        solver: Solver,
        started: Instant,
        stands_for: &[usize],
    ) -> MarginSolution {
        let support = (0..stands_for.len()).filter(|&k| self.support.binary_search(&stands_for[k]).is_ok()).collect();
        MarginSolution {
            weights: self.weights,
            margin: self.margin,
            soft_margin,
            status: self.status,
            solve_secs: started.elapsed().as_secs_f64(),
            solver: solver.name().into(),
            comparisons: self.comparisons,
            rounds: self.rounds,
            working_set: self.working_set,
            rows_added: self.rows_added,
            support,
        }
    }

    /// What a working-set solver answers where the optimum's value is within [`NEAR_ORIGIN`]
    /// of 0, having found this (its statistics kept): `None`, the program left to the
    /// reference, up to [`REFERENCE_AT_ORIGIN_UP_TO`]; ω = 0 (status `AtOrigin`) above it.
    /// The reference's point of the optimal face costs an interior-point solve on every
    /// comparison; on a big program (an imported home of twenty objects: 18,000 × 2,950) that
    /// took gigabytes and ended in a numerical error. There ω = 0, the face's point that
    /// changes nothing, is the answer.
    fn at_origin(self, d: usize) -> Option<Self> {
        (self.comparisons * d > REFERENCE_AT_ORIGIN_UP_TO).then(|| Self {
            weights: vec![0.0; d],
            margin: 0.0,
            solved: true,
            status: "AtOrigin".into(),
            ..self
        })
    }

    fn from_cone(cone: cone::Cone, comparisons: usize) -> Self {
        Self {
            weights: cone.weights,
            margin: cone.margin,
            solved: cone.status == clarabel::solver::SolverStatus::Solved,
            status: format!("{:?}", cone.status),
            comparisons,
            rounds: cone.rounds,
            working_set: cone.working_set,
            rows_added: cone.rows_added,
            support: cone.support,
        }
    }
}

/// Solves one form of `problem` by `solver`; `None` where it leaves the program to the
/// reference: the optimum's value within [`NEAR_ORIGIN`] of 0 (on a program small enough for
/// it, [`Found::at_origin`]), or bounds that leave the descent no feasible share. A descent
/// that stalls hands its working set to clarabel's working-set solve.
fn solve_form(
    problem: &Problem,
    soft: bool,
    total_weight: f64,
    solver: Solver,
    first: &[usize],
) -> Result<Option<Found>, IrlError> {
    let comparisons = problem.len();
    let near_origin = || NEAR_ORIGIN * problem.scale().sqrt();
    match solver {
        Solver::Clarabel => Ok(Some(Found::from_cone(cone::full(problem, soft, total_weight)?, comparisons))),
        Solver::ClarabelWorkingSet => clarabel_working_set(problem, soft, total_weight, first, near_origin()),
        Solver::CoordinateDescent => {
            let upper = problem.upper(soft, total_weight);
            let near_origin = near_origin();
            let found =
                match dual::solve(problem, &upper, (!first.is_empty()).then_some(first), near_origin * near_origin) {
                    Ok(found) => found,
                    Err(dual::Unsolved::Infeasible) => return Ok(None),
                    // Clarabel takes the program on from the rows that were working.
                    Err(dual::Unsolved::Stalled(working)) => {
                        return clarabel_working_set(problem, soft, total_weight, &working, near_origin);
                    }
                };
            // The least ‖z‖ is the optimum's value, ω = z/‖z‖ its direction.
            let norm = problem::dot(&found.z, &found.z).sqrt();
            let found_at = |weights: Vec<f64>, margin: f64| Found {
                weights,
                margin,
                solved: true,
                status: "Solved".into(),
                comparisons,
                rounds: found.rounds,
                working_set: found.largest_working_set,
                rows_added: found.rows_added,
                support: found.support.clone(),
            };
            if found.near_origin || norm <= near_origin {
                return Ok(found_at(Vec::new(), 0.0).at_origin(problem.d));
            }
            let weights: Vec<f64> = found.z.iter().map(|v| v / norm).collect();
            let margin = if soft { problem.soft_margin_of(&weights, &upper) } else { norm };
            Ok(Some(found_at(weights, margin)))
        }
    }
}

/// [`Solver::ClarabelWorkingSet`] on one form of `problem`, from the working set `first`;
/// `None` where its optimum's value is within `near_origin` of 0 (left to the reference).
fn clarabel_working_set(
    problem: &Problem,
    soft: bool,
    total_weight: f64,
    first: &[usize],
    near_origin: f64,
) -> Result<Option<Found>, IrlError> {
    let upper = problem.upper(soft, total_weight);
    let found = Found::from_cone(cone::working_set(problem, soft, total_weight, first)?, problem.len());
    let value = if soft { problem.soft_value(&found.weights, found.margin, &upper) } else { found.margin };
    Ok(if value > near_origin { Some(found) } else { found.at_origin(problem.d) })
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
