//! The least-norm dual of [`super::problem`] solved by pairwise coordinate descent (SMO, as
//! libsvm does; Platt 1998, Keerthi et al. 2001) on a working set of the comparisons; the hard
//! form, where every support row is free and the pairs crawl, by Wolfe's algorithm first
//! (`wolfe.rs`); the soft form from the shares a Gram-free coordinate descent finds
//! (`start.rs`). A round's descent is in `descend.rs`, the working rows' Gram matrix in `gram.rs`,
//! the polish in `polish.rs`.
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

mod descend;
mod gram;
mod polish;
mod start;
mod wolfe;

use rayon::prelude::*;

use super::problem::{Problem, dot};
use descend::Descent;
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
/// (or its start's free shares) outgrows [`WORKING_PER_DIMENSION`]. Stops early once
/// ‖z‖² ≤ `near_origin`.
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
    let most_working = (WORKING_PER_DIMENSION * problem.d).max(WORKING_AT_LEAST);
    let mut state = match (soft && first.is_none()).then(|| start::search(problem, upper, near_origin)).flatten() {
        Some(Start::Estimate { alpha, z }) => {
            // An estimate with more free shares than a working set may hold is handed on as it
            // is, before their Gram matrix is made (with cells cut at the raw values, ten days
            // of the imported year started from 20,000 of them: 3 GB).
            let free: Vec<usize> = (0..k).filter(|&r| alpha[r] > 0.0 && alpha[r] < upper[r]).collect();
            if free.len() > most_working {
                return Err(Unsolved::Stalled(free));
            }
            State::from_shares(problem, upper, alpha, &z)
        }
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
        if soft && state.working.len() > most_working {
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
}
