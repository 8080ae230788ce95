//! The least-norm dual of [`super::problem`] solved by pairwise coordinate descent (SMO, as
//! libsvm does; Platt 1998, Keerthi et al. 2001) on a working set of the comparisons; the hard
//! form, where every support row is free and the pairs crawl, by Wolfe's algorithm first
//! (`wolfe.rs`); the soft form from the shares a Gram-free coordinate descent finds
//! (`start.rs`). The working rows' Gram matrix is kept in `gram.rs`, the polish in `polish.rs`.
//!
//! Every dual share α_k is in one of three places: **working** (free to move, with the Gram
//! matrix of the working rows kept), **bound** (α_k = u_k, fixed: its u_k d_k summed into one
//! vector) or **zero** (α_k = 0, fixed). A round solves the working rows exactly — at each step
//! a pair moves mass from the row of the larger gradient G_k = d_k·z to the one of the smaller
//! (the taker of the smallest gradient, the giver by the second-order rule; or a weakly held
//! row's share moves alone), and now and then the free shares are solved for exactly by their
//! linear system (a Newton polish: the pairs find which shares are free, the polish lands) —
//! then computes every comparison's gradient once (k·d) and checks them all: with θ the common
//! gradient of the free shares, a zero row held to the margin must have G_k ≥ θ, a bound one
//! G_k ≤ θ (weakly held rows: 0 in place of θ). Rows that break this join the working set;
//! working rows far on the right side of θ leave it (a bound or zero share kept as it is). The
//! objective falls at every round and no partition repeats, so the rounds end, at the optimum
//! of the whole program. A row's Gram entries are computed only while it works: in the soft
//! form most of the mass sits at its bounds (the comparisons inside the margin), and those rows
//! cost one dot product a round.

use std::cell::RefCell;

mod gram;
mod polish;
mod start;
mod wolfe;

use rayon::prelude::*;

use super::problem::{Problem, dot};
use gram::Gram;
use start::Start;

/// The optimum of the dual, and how it was reached.
#[derive(Debug, Clone)]
pub(super) struct Dual {
    /// z = Σ α_k d_k (ω = z/‖z‖).
    pub z: Vec<f64>,
    /// Rounds of solve-and-check (Wolfe's algorithm: its major steps).
    pub rounds: usize,
    /// The largest working set (Wolfe's: the largest corral).
    pub largest_working_set: usize,
    /// Rows that joined the working set after the first round's check (Wolfe's: rows that
    /// joined the corral, each time they did).
    pub rows_added: usize,
    /// The rows whose share is positive: the comparisons at the margin or inside it.
    pub support: Vec<usize>,
    /// Whether the descent stopped at ‖z‖² ≤ `near_origin` rather than at the optimum.
    pub near_origin: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    Working,
    Bound,
    Zero,
}

/// Rounds before the working set stops shrinking (it then only grows, and the rounds must end).
const SHRINK_ROUNDS: usize = 30;
/// Rounds before giving up (the caller then solves with clarabel).
const MAX_ROUNDS: usize = 200;

/// The most working rows, per basis function, the soft form's descent keeps before handing
/// them to clarabel: a Gram matrix costs n²·d to fill, an interior-point step n·d², and beyond
/// 2·d rows the pairs also stall (a soft program near the origin, cells cut on the level found,
/// in an imported week: a working set grown to 20,000 rows, 3 GB and 90 s, where clarabel's
/// took 4 s). The paper's programs work on at most 120 rows of d ≥ 105. A small program may
/// work on up to [`WORKING_AT_LEAST`] rows whatever its d (its Gram matrix is cheap). The hard
/// form's pairs are Wolfe's fallback, and are left to their rounds.
const WORKING_PER_DIMENSION: usize = 2;
/// See [`WORKING_PER_DIMENSION`].
const WORKING_AT_LEAST: usize = 256;

/// The most work (pair steps × working rows) a round's descent may take before it is taken
/// as stalled and its working set handed to clarabel. Where more shares are free than their
/// rows have independent directions (cells cut on the level found, in an imported year: 350
/// free of 1,450 working rows at d = 641) the polish's basic solutions leave their bounds and
/// the pairs crawl: 2.8 million steps, 7 s, for a round clarabel solves in 0.3 s. The
/// paper's programs take at most 2.5 million (48,000 steps on 51 rows).
const STALLED_AFTER: usize = 100_000_000;

/// How a round's descent ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Descent {
    /// No pair of working rows violates the optimality conditions.
    Converged,
    /// ‖z‖² fell to `near_origin`: the least norm is below it too, which is all the caller
    /// needs to know — and a descent towards the origin crawls (the gradients shrink with z,
    /// and where the hull holds the origin the polish's system is singular).
    NearOrigin,
    /// The steps ran out, or their work passed [`STALLED_AFTER`].
    TooLong,
}

/// Why [`solve`] gave no optimum.
#[derive(Debug, Clone)]
pub(super) enum Unsolved {
    /// The bounds leave no feasible share (the soft form's t is then unbounded).
    Infeasible,
    /// The descent stalled or its rounds ran out, on this working set (rows of the problem).
    Stalled(Vec<usize>),
}

/// Solves the dual of `problem` with share bounds `upper`: the hard form (no bound finite) by
/// Wolfe's algorithm, and where rounding stalls that, or in the soft form, by the pairs. They
/// start from the working set `first` if given; else in the soft form from the shares of
/// `start.rs`; else (or where that search does not settle) from the rows with the smallest
/// gradients at the weighted mean of the margin rows (Wolfe's corral starts from one row
/// whatever the seed). [`Unsolved::Infeasible`] when the bounds leave no feasible share (Σ u
/// over the margin rows < 1: the soft form's t is then unbounded), [`Unsolved::Stalled`] with
/// the working set when the rounds do not end, the steps run out or the soft form's working set
/// outgrows [`WORKING_PER_DIMENSION`]. Stops early once ‖z‖² ≤ `near_origin`.
pub(super) fn solve(
    problem: &Problem,
    upper: &[f64],
    first: Option<&[usize]>,
    near_origin: f64,
) -> Result<Dual, Unsolved> {
    let margin_mass: f64 = (0..problem.len()).filter(|&r| problem.margin[r]).map(|r| upper[r]).sum();
    if margin_mass < 1.0 - 1e-12 {
        return Err(Unsolved::Infeasible);
    }
    let hard = upper.iter().all(|u| u.is_infinite());
    match hard.then(|| wolfe::solve(problem, near_origin)).flatten() {
        Some(dual) => Ok(dual),
        None => pairs(problem, upper, first, near_origin),
    }
}

/// [`solve`] by pairwise descent on a working set.
fn pairs(problem: &Problem, upper: &[f64], first: Option<&[usize]>, near_origin: f64) -> Result<Dual, Unsolved> {
    let k = problem.len();
    let soft = upper.iter().any(|u| u.is_finite());
    let mut state = match (soft && first.is_none()).then(|| start::search(problem, upper, near_origin)).flatten() {
        Some(Start::Estimate { alpha, z }) => State::from_shares(problem, upper, alpha, &z),
        Some(Start::NearOrigin { alpha, z }) => {
            let support = (0..k).filter(|&r| alpha[r] > 0.0).collect();
            return Ok(Dual { z, rounds: 0, largest_working_set: 0, rows_added: 0, support, near_origin: true });
        }
        None => State::start(problem, upper, first),
    };
    // The gradients' scale: G = d·z with ‖z‖ ≤ the longest row (a convex combination, in the
    // hard form plus weakly held rows that only shorten it).
    let tol = 1e-12 * problem.scale();
    let mut rows_added = 0;
    // Early rounds descend only as far as the rows outside say is worth it: a tenth of the
    // largest violation the last check found (the last round, at `tol`, decides).
    let mut round_tol = 1e-6 * problem.scale();
    for round in 1..=MAX_ROUNDS {
        if soft && state.working.len() > (WORKING_PER_DIMENSION * problem.d).max(WORKING_AT_LEAST) {
            return Err(Unsolved::Stalled(state.working));
        }
        // The bound rows' sum, which neither the descent nor z changes (one pass over k rows).
        let fixed = state.fixed();
        let descent = state.descend(&fixed, round_tol, near_origin);
        if descent == Descent::TooLong {
            return Err(Unsolved::Stalled(state.working));
        }
        let z = state.z(&fixed);
        let near_origin = descent == Descent::NearOrigin;
        let answer = |state: &State, z: Vec<f64>| {
            let support = (0..k).filter(|&r| state.alpha[r] > 0.0).collect();
            Ok(Dual { z, rounds: round, largest_working_set: state.largest, rows_added, support, near_origin })
        };
        if near_origin {
            return answer(&state, z);
        }
        // Every row's gradient, on both cores where one is free (each the same dot product).
        let gradients: Vec<f64> = (0..k).into_par_iter().with_min_len(1024).map(|r| problem.row(r).dot(&z)).collect();
        let theta = state.theta(&gradients);
        let mut violators: Vec<(f64, usize)> = (0..k)
            .filter(|&r| state.place[r] != Place::Working)
            .filter_map(|r| {
                let floor = if problem.margin[r] { theta } else { 0.0 };
                let wrong_side =
                    if state.place[r] == Place::Bound { gradients[r] - floor } else { floor - gradients[r] };
                (wrong_side > 2.0 * tol).then_some((wrong_side, r))
            })
            .collect();
        if violators.is_empty() {
            if round_tol <= tol {
                return answer(&state, z);
            }
            round_tol = tol;
            continue;
        }
        round_tol = (0.1 * violators.iter().map(|v| v.0).fold(0.0, f64::max)).clamp(tol, round_tol);
        if round < SHRINK_ROUNDS {
            state.shrink(&gradients, theta, tol);
        }
        // The most violated first, at most half as many as already work (a year's learn: the
        // largest working set, and its Gram matrix, two thirds and under half of what twice
        // as many gave).
        violators.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        violators.truncate((state.working.len() / 2).max(256));
        rows_added += violators.len();
        state.join(violators.iter().map(|v| v.1));
    }
    Err(Unsolved::Stalled(state.working))
}

/// The shares, where each sits, and the working rows' Gram matrix.
struct State<'a> {
    problem: &'a Problem,
    upper: &'a [f64],
    alpha: Vec<f64>,
    place: Vec<Place>,
    /// The working rows, and `gram[a][b]` = d_{working[a]}·d_{working[b]}.
    working: Vec<usize>,
    gram: Gram,
    largest: usize,
    /// The polish's system, kept from one polish to the next.
    scratch: RefCell<Vec<f64>>,
}

impl<'a> State<'a> {
    /// A feasible start. The margin rows ranked by their gradient at the weighted mean of them
    /// all; in the soft form the lowest fill their bounds up to three quarters of the mass (they
    /// are inside the margin), the next share the rest and work; in the hard form the lowest
    /// work. Weakly held rows start at zero.
    fn start(problem: &'a Problem, upper: &'a [f64], first: Option<&[usize]>) -> Self {
        let k = problem.len();
        let d = problem.d;
        let mut state = Self {
            problem,
            upper,
            alpha: vec![0.0; k],
            place: vec![Place::Zero; k],
            working: Vec::new(),
            gram: Gram::new(problem.d),
            largest: 0,
            scratch: RefCell::new(Vec::new()),
        };
        let margin_rows: Vec<usize> = (0..k).filter(|&r| problem.margin[r]).collect();
        let weight: f64 = margin_rows.iter().map(|&r| problem.weight[r]).sum();
        let mut mean = vec![0.0; d];
        for &r in &margin_rows {
            problem.row(r).add_to(problem.weight[r] / weight, &mut mean);
        }
        let mut ranked: Vec<(f64, usize)> = margin_rows.iter().map(|&r| (problem.row(r).dot(&mean), r)).collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let soft = upper.iter().any(|u| u.is_finite());
        let least = (d / 4).clamp(8, 256);
        let mut chosen: Vec<usize> = first.map(<[usize]>::to_vec).unwrap_or_default();
        let mut bound_mass = 0.0;
        if first.is_none() && soft {
            let mut ranked_rows = ranked.iter().map(|r| r.1).peekable();
            while let Some(&r) = ranked_rows.peek() {
                if bound_mass + upper[r] > 0.75 {
                    break;
                }
                bound_mass += upper[r];
                state.alpha[r] = upper[r];
                state.place[r] = Place::Bound;
                ranked_rows.next();
            }
            let mut room = 0.0;
            for r in ranked_rows {
                if room >= 2.0 * (1.0 - bound_mass) && chosen.len() >= least {
                    break;
                }
                room += upper[r];
                chosen.push(r);
            }
        } else if first.is_none() {
            chosen.extend(ranked.iter().take(least).map(|r| r.1));
        }
        // A given first set too small to hold the margin's mass is filled up in rank order.
        let mut taken = vec![false; k];
        chosen.iter().for_each(|&r| taken[r] = true);
        let mut room: f64 = chosen.iter().filter(|&&r| problem.margin[r]).map(|&r| upper[r]).sum();
        for &(_, r) in &ranked {
            if room >= 1.0 - bound_mass {
                break;
            }
            if state.place[r] == Place::Zero && !taken[r] {
                taken[r] = true;
                room += upper[r];
                chosen.push(r);
            }
        }
        let mass = 1.0 - bound_mass;
        let held: Vec<usize> = chosen.iter().copied().filter(|&r| problem.margin[r]).collect();
        if soft {
            for &r in &held {
                state.alpha[r] = (mass * upper[r] / room).min(upper[r]);
            }
        } else {
            for &r in &held {
                state.alpha[r] = mass / held.len() as f64;
            }
        }
        state.join(chosen.into_iter());
        state
    }

    /// The working set from the search's shares (see `start.rs`): a share at a bound or at
    /// zero stays there, the free ones work. Their margin sum, within 10⁻² of 1, is made 1 by
    /// the working margin rows (or, where they lack the room, by rows joining them in the order
    /// of their gradient: the lowest take first, the highest give first).
    fn from_shares(problem: &'a Problem, upper: &'a [f64], mut alpha: Vec<f64>, z: &[f64]) -> Self {
        let k = problem.len();
        let place: Vec<Place> = (0..k)
            .map(|r| match alpha[r] {
                a if a >= upper[r] => Place::Bound,
                a if a <= 0.0 => Place::Zero,
                _ => Place::Working,
            })
            .collect();
        let mut joining: Vec<usize> = (0..k).filter(|&r| place[r] == Place::Working).collect();
        let mut rest = 1.0 - (0..k).filter(|&r| problem.margin[r]).map(|r| alpha[r]).sum::<f64>();
        let give = if rest < 0.0 { -1.0 } else { 1.0 };
        let mut ranked: Vec<(bool, f64, usize)> = (0..k)
            .filter(|&r| problem.margin[r])
            .map(|r| (place[r] != Place::Working, give * problem.row(r).dot(z), r))
            .collect();
        ranked.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        for &(_, _, r) in &ranked {
            if rest == 0.0 {
                break;
            }
            let change = if rest > 0.0 { (upper[r] - alpha[r]).min(rest) } else { -alpha[r].min(-rest) };
            if change != 0.0 {
                alpha[r] += change;
                rest -= change;
                if place[r] != Place::Working {
                    joining.push(r);
                }
            }
        }
        let mut state = Self {
            problem,
            upper,
            alpha,
            place,
            working: Vec::new(),
            gram: Gram::new(problem.d),
            largest: 0,
            scratch: RefCell::new(Vec::new()),
        };
        for &r in &joining {
            state.place[r] = Place::Zero;
        }
        state.join(joining.into_iter());
        state
    }

    /// Rows join the working set, their shares as they are.
    fn join(&mut self, rows: impl Iterator<Item = usize>) {
        let before = self.working.len();
        for r in rows {
            if self.place[r] != Place::Working {
                self.place[r] = Place::Working;
                self.working.push(r);
            }
        }
        self.gram.join(self.problem, &self.working[before..]);
        self.largest = self.largest.max(self.working.len());
    }

    /// Working rows clearly on their side of θ leave the set: a share at its bound whose
    /// gradient is well below θ (it is inside the margin), a zero share well above it.
    fn shrink(&mut self, gradients: &[f64], theta: f64, tol: f64) {
        let band = 0.1 * theta.abs() + 1e3 * tol;
        let keep: Vec<bool> = self
            .working
            .iter()
            .map(|&r| {
                let floor = if self.problem.margin[r] { theta } else { 0.0 };
                let bound = self.alpha[r] >= self.upper[r] && gradients[r] < floor - band;
                let zero = self.alpha[r] <= 0.0 && gradients[r] > floor + band;
                if bound {
                    self.place[r] = Place::Bound;
                } else if zero {
                    self.place[r] = Place::Zero;
                }
                !(bound || zero)
            })
            .collect();
        let mut a = 0;
        self.working.retain(|_| {
            a += 1;
            keep[a - 1]
        });
        self.gram.retain(&keep);
    }

    /// Σ α_k d_k over the rows outside the working set (only bound shares are not zero).
    fn fixed(&self) -> Vec<f64> {
        let mut fixed = vec![0.0; self.problem.d];
        for r in (0..self.problem.len()).filter(|&r| self.place[r] == Place::Bound) {
            self.problem.row(r).add_to(self.alpha[r], &mut fixed);
        }
        fixed
    }

    /// z = Σ α_k d_k, from the bound rows' sum `fixed`.
    fn z(&self, fixed: &[f64]) -> Vec<f64> {
        let mut z = fixed.to_vec();
        for &r in &self.working {
            self.problem.row(r).add_to(self.alpha[r], &mut z);
        }
        z
    }

    /// The common gradient of the free margin shares: between the largest gradient of a share
    /// that could give mass and the smallest of one that could take it (equal at the optimum).
    fn theta(&self, gradients: &[f64]) -> f64 {
        let held = || self.working.iter().copied().filter(|&r| self.problem.margin[r]);
        let give = held().filter(|&r| self.alpha[r] > 0.0).map(|r| gradients[r]);
        let take = held().filter(|&r| self.alpha[r] < self.upper[r]).map(|r| gradients[r]);
        let low = give.fold(f64::NEG_INFINITY, f64::max);
        let up = take.fold(f64::INFINITY, f64::min);
        match (low.is_finite(), up.is_finite()) {
            (true, true) => 0.5 * (low + up),
            (true, false) => low,
            (false, true) => up,
            (false, false) => (0..self.problem.len())
                .filter(|&r| self.problem.margin[r] && self.place[r] == Place::Bound)
                .map(|r| gradients[r])
                .fold(0.0, f64::max),
        }
    }

    /// Pairwise steps on the working rows until no pair violates the optimality conditions by
    /// more than `tol`, or ‖z‖² is at most `near_origin`; [`Descent::TooLong`] if that takes
    /// too long (rounding, at a tolerance too tight).
    fn descend(&mut self, fixed: &[f64], tol: f64, near_origin: f64) -> Descent {
        let n = self.working.len();
        let fixed_norm = dot(fixed, fixed);
        let offset: Vec<f64> = self.working.iter().map(|&r| self.problem.row(r).dot(fixed)).collect();
        let alpha: Vec<f64> = self.working.iter().map(|&r| self.alpha[r]).collect();
        let upper: Vec<f64> = self.working.iter().map(|&r| self.upper[r]).collect();
        let margin: Vec<bool> = self.working.iter().map(|&r| self.problem.margin[r]).collect();
        let mut alpha = alpha;
        let diagonal: Vec<f64> = (0..n).map(|a| self.gram[a][a]).collect();
        let exact = |alpha: &[f64]| -> Vec<f64> { (0..n).map(|a| offset[a] + dot(&self.gram[a], alpha)).collect() };
        let mut gradient = exact(&alpha);
        // ‖z‖² = ‖fixed‖² + Σ_a α_a (d_a·fixed + G_a), G_a = d_a·z: no vector needed.
        let norm = |alpha: &[f64], gradient: &[f64]| {
            fixed_norm + (0..n).map(|a| alpha[a] * (offset[a] + gradient[a])).sum::<f64>()
        };
        let refresh = 4 * n + 100;
        let limit = 5000 * n + 200_000;
        let mut steps = 0;
        let mut checked = false;
        // Newton polish, tried now and then (the pairs find the free shares, it lands on them).
        let (mut polishes, mut next_polish) = (0, 0);
        // The next step's pick, found while the last one updated the gradients (one pass
        // over the working rows fewer a step); `None` after the gradients were recomputed.
        let mut picked: Option<Pick> = None;
        loop {
            let Pick { take, up, mut give, low, weak, weak_violation } =
                picked.take().unwrap_or_else(|| Pick::of(&gradient, &alpha, &upper, &margin));
            let pair_violation = if take != usize::MAX && give != usize::MAX && take != give { low - up } else { 0.0 };
            if pair_violation > tol {
                // The row to give mass by the second-order rule (Fan, Chen & Lin 2005): of the
                // rows whose gradient exceeds the taker's, the one whose pair step lowers the
                // objective most, (G_j − G_i)² / η_ij — the first-order pair crawls where rows
                // nearly repeat.
                let i = take;
                let mut best_gain = 0.0;
                for (a, &qia) in self.gram[i].iter().enumerate() {
                    if margin[a] && alpha[a] > 0.0 && gradient[a] > up && a != i {
                        let gap = gradient[a] - up;
                        let curvature = (diagonal[i] + diagonal[a] - 2.0 * qia).max(1e-12 * tol);
                        let gain = gap * gap / curvature;
                        if gain > best_gain {
                            (best_gain, give) = (gain, a);
                        }
                    }
                }
            }
            let violation = pair_violation.max(weak_violation);
            if violation > tol && polishes < 256 && steps >= next_polish {
                // A polish costs about f³/6 for f free shares, a step about n: one every
                // f³/(6n) steps (at least n) keeps the two about even.
                polishes += 1;
                let free = (0..n).filter(|&a| alpha[a] > 0.0 && alpha[a] < upper[a]).count();
                next_polish = steps + n.max(free * free * free / (6 * n.max(1)));
                if let Some(polished) = self.polish(&alpha, &gradient, &margin, &upper, &mut self.scratch.borrow_mut())
                {
                    let polished_gradient = exact(&polished);
                    // Kept only if it lowers ‖z‖² (rounding in a near-singular system can
                    // make a move that does not).
                    if norm(&polished, &polished_gradient) <= norm(&alpha, &gradient) {
                        alpha = polished;
                        gradient = polished_gradient;
                        continue;
                    }
                }
            }
            if violation <= tol {
                // Converged on running sums: confirm on exact gradients once.
                if checked {
                    break;
                }
                gradient = exact(&alpha);
                checked = true;
                continue;
            }
            checked = false;
            if pair_violation >= weak_violation {
                let (i, j) = (take, give);
                let curvature = self.gram[i][i] + self.gram[j][j] - 2.0 * self.gram[i][j];
                let gap = gradient[j] - gradient[i];
                let best = if curvature > 0.0 { gap / curvature } else { f64::INFINITY };
                let step = best.min(upper[i] - alpha[i]).min(alpha[j]);
                alpha[i] = if step == upper[i] - alpha[i] { upper[i] } else { alpha[i] + step };
                alpha[j] = if step == alpha[j] { 0.0 } else { alpha[j] - step };
                // Q is symmetric: row i and row j are contiguous, columns i and j are not.
                let mut next = Pick::none();
                for (q, ((g, qi), qj)) in gradient.iter_mut().zip(&self.gram[i]).zip(&self.gram[j]).enumerate() {
                    *g += step * (qi - qj);
                    next.consider(q, *g, alpha[q], upper[q], margin[q]);
                }
                picked = Some(next);
            } else {
                let a = weak;
                let curvature = self.gram[a][a];
                let target = (alpha[a] - gradient[a] / curvature).clamp(0.0, upper[a]);
                let step = target - alpha[a];
                alpha[a] = target;
                let mut next = Pick::none();
                for (q, (g, qa)) in gradient.iter_mut().zip(&self.gram[a]).enumerate() {
                    *g += step * qa;
                    next.consider(q, *g, alpha[q], upper[q], margin[q]);
                }
                picked = Some(next);
            }
            steps += 1;
            if steps % refresh == 0 {
                gradient = exact(&alpha);
                picked = None;
                if norm(&alpha, &gradient) <= near_origin {
                    self.keep(&alpha);
                    return Descent::NearOrigin;
                }
            }
            if steps > limit || steps.saturating_mul(n) > STALLED_AFTER {
                return Descent::TooLong;
            }
        }
        self.keep(&alpha);
        Descent::Converged
    }

    /// The working rows' shares written back.
    fn keep(&mut self, alpha: &[f64]) {
        for (a, &r) in self.working.iter().enumerate() {
            self.alpha[r] = alpha[a];
        }
    }
}

/// What a step of the descent works on, found in one pass over the working rows: the margin
/// row of the smallest gradient with room to take mass (`take`, its gradient `up`), the one of
/// the largest with mass to give (`give`, `low`), and the weakly held row that most violates
/// its condition (`weak`, by `weak_violation`). Ties go to the first row.
#[derive(Debug, Clone, Copy)]
struct Pick {
    take: usize,
    up: f64,
    give: usize,
    low: f64,
    weak: usize,
    weak_violation: f64,
}

impl Pick {
    /// Nothing picked yet.
    fn none() -> Self {
        Self {
            take: usize::MAX,
            up: f64::INFINITY,
            give: usize::MAX,
            low: f64::NEG_INFINITY,
            weak: usize::MAX,
            weak_violation: 0.0,
        }
    }

    /// Every working row considered.
    fn of(gradient: &[f64], alpha: &[f64], upper: &[f64], margin: &[bool]) -> Self {
        let mut pick = Self::none();
        for (a, &g) in gradient.iter().enumerate() {
            pick.consider(a, g, alpha[a], upper[a], margin[a]);
        }
        pick
    }

    /// Row `a`, of gradient `g`, share `alpha` and bound `upper`, considered.
    fn consider(&mut self, a: usize, g: f64, alpha: f64, upper: f64, margin: bool) {
        if margin {
            if alpha < upper && g < self.up {
                (self.up, self.take) = (g, a);
            }
            if alpha > 0.0 && g > self.low {
                (self.low, self.give) = (g, a);
            }
        } else {
            let violation = if alpha < upper && g < 0.0 {
                -g
            } else if alpha > 0.0 && g > 0.0 {
                g
            } else {
                0.0
            };
            if violation > self.weak_violation {
                (self.weak_violation, self.weak) = (violation, a);
            }
        }
    }
}
