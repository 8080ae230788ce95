//! The least-norm dual of [`super::problem`] solved by pairwise coordinate descent (SMO, as
//! libsvm does; Platt 1998, Keerthi et al. 2001) on a working set of the comparisons.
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

use super::problem::{Problem, dot};

/// The optimum of the dual, and how it was reached.
#[derive(Debug, Clone)]
pub(super) struct Dual {
    /// z = Σ α_k d_k (ω = z/‖z‖).
    pub z: Vec<f64>,
    /// Rounds of solve-and-check.
    pub rounds: usize,
    /// The largest working set.
    pub largest_working_set: usize,
    /// Rows that joined the working set after the first round's check.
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
const SHRINK_ROUNDS: usize = 10;
/// Rounds before giving up (the caller then solves with clarabel).
const MAX_ROUNDS: usize = 200;

/// How a round's descent ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Descent {
    /// No pair of working rows violates the optimality conditions.
    Converged,
    /// ‖z‖² fell to `near_origin`: the least norm is below it too, which is all the caller
    /// needs to know — and a descent towards the origin crawls (the gradients shrink with z,
    /// and where the hull holds the origin the polish's system is singular).
    NearOrigin,
    /// The steps ran out.
    TooLong,
}

/// Solves the dual of `problem` with share bounds `upper`, from the working set `first` (the
/// rows with the smallest gradients at the weighted mean of the margin rows when `None`).
/// `None` when the bounds leave no feasible share (Σ u over the margin rows < 1: the soft form's
/// t is then unbounded) or the rounds do not end. Stops early once ‖z‖² ≤ `near_origin`.
pub(super) fn solve(problem: &Problem, upper: &[f64], first: Option<&[usize]>, near_origin: f64) -> Option<Dual> {
    let k = problem.len();
    let margin_mass: f64 = (0..k).filter(|&r| problem.margin[r]).map(|r| upper[r]).sum();
    if margin_mass < 1.0 - 1e-12 {
        return None;
    }
    let mut state = State::start(problem, upper, first);
    // The gradients' scale: G = d·z with ‖z‖ ≤ the longest row (a convex combination, in the
    // hard form plus weakly held rows that only shorten it).
    let tol = 1e-12 * problem.scale();
    let mut rows_added = 0;
    for round in 1..=MAX_ROUNDS {
        let descent = state.descend(tol, near_origin);
        if descent == Descent::TooLong {
            return None;
        }
        let z = state.z();
        let near_origin = descent == Descent::NearOrigin;
        let answer = |state: &State, z: Vec<f64>| {
            let support = (0..k).filter(|&r| state.alpha[r] > 0.0).collect();
            Some(Dual { z, rounds: round, largest_working_set: state.largest, rows_added, support, near_origin })
        };
        if near_origin {
            return answer(&state, z);
        }
        let gradients: Vec<f64> = (0..k).map(|r| dot(problem.row(r), &z)).collect();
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
            return answer(&state, z);
        }
        if round < SHRINK_ROUNDS {
            state.shrink(&gradients, theta, tol);
        }
        // The most violated first, at most twice as many as already work.
        violators.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        violators.truncate((2 * state.working.len()).max(256));
        rows_added += violators.len();
        state.join(violators.iter().map(|v| v.1));
    }
    None
}

/// The shares, where each sits, and the working rows' Gram matrix.
struct State<'a> {
    problem: &'a Problem,
    upper: &'a [f64],
    alpha: Vec<f64>,
    place: Vec<Place>,
    /// The working rows, and `gram[a][b]` = d_{working[a]}·d_{working[b]}.
    working: Vec<usize>,
    gram: Vec<Vec<f64>>,
    largest: usize,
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
            gram: Vec::new(),
            largest: 0,
        };
        let margin_rows: Vec<usize> = (0..k).filter(|&r| problem.margin[r]).collect();
        let weight: f64 = margin_rows.iter().map(|&r| problem.weight[r]).sum();
        let mut mean = vec![0.0; d];
        for &r in &margin_rows {
            for (m, v) in mean.iter_mut().zip(problem.row(r)) {
                *m += problem.weight[r] / weight * v;
            }
        }
        let mut ranked: Vec<(f64, usize)> = margin_rows.iter().map(|&r| (dot(problem.row(r), &mean), r)).collect();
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

    /// Rows join the working set, their shares as they are.
    fn join(&mut self, rows: impl Iterator<Item = usize>) {
        for r in rows {
            if self.place[r] == Place::Working {
                continue;
            }
            self.place[r] = Place::Working;
            let row = self.problem.row(r);
            let mut own: Vec<f64> = self.working.iter().map(|&other| dot(row, self.problem.row(other))).collect();
            for (entries, &value) in self.gram.iter_mut().zip(&own) {
                entries.push(value);
            }
            own.push(dot(row, row));
            self.working.push(r);
            self.gram.push(own);
        }
        self.largest = self.largest.max(self.working.len());
    }

    /// Working rows clearly on their side of θ leave the set: a share at its bound whose
    /// gradient is well below θ (it is inside the margin), a zero share well above it.
    fn shrink(&mut self, gradients: &[f64], theta: f64, tol: f64) {
        let band = 0.25 * theta.abs() + 1e3 * tol;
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
        let mut a = 0;
        self.gram.retain(|_| {
            a += 1;
            keep[a - 1]
        });
        for row in &mut self.gram {
            let mut b = 0;
            row.retain(|_| {
                b += 1;
                keep[b - 1]
            });
        }
    }

    /// Σ α_k d_k over the rows outside the working set (only bound shares are not zero).
    fn fixed(&self) -> Vec<f64> {
        let mut fixed = vec![0.0; self.problem.d];
        for r in (0..self.problem.len()).filter(|&r| self.place[r] == Place::Bound) {
            for (f, v) in fixed.iter_mut().zip(self.problem.row(r)) {
                *f += self.alpha[r] * v;
            }
        }
        fixed
    }

    /// z = Σ α_k d_k.
    fn z(&self) -> Vec<f64> {
        let mut z = self.fixed();
        for &r in &self.working {
            for (f, v) in z.iter_mut().zip(self.problem.row(r)) {
                *f += self.alpha[r] * v;
            }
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

    /// The shares of the working rows strictly between their bounds solved for exactly, the
    /// others held: at the optimum every such row's gradient is θ (0 if weakly held) and their
    /// margin shares keep their sum — a linear system in those shares and θ,
    ///   Σ_b Q_ab α_b − m_a θ = −h_a,   Σ_{b held to the margin} α_b = their sum now,
    /// h_a the gradient the held shares and the bound rows outside give. The pairs' first-order
    /// steps crawl near the optimum; once they have found which shares are free this lands on
    /// it. `None` when the system is singular or its answer leaves the bounds (the pairs then
    /// go on).
    fn polish(&self, alpha: &[f64], offset: &[f64], margin: &[bool], upper: &[f64]) -> Option<Vec<f64>> {
        let n = alpha.len();
        let free: Vec<usize> = (0..n).filter(|&a| alpha[a] > 0.0 && alpha[a] < upper[a]).collect();
        if free.is_empty() {
            return None;
        }
        let is_free = {
            let mut is_free = vec![false; n];
            free.iter().for_each(|&a| is_free[a] = true);
            is_free
        };
        let held_margin = free.iter().any(|&a| margin[a]);
        let size = free.len() + usize::from(held_margin);
        // The system, row-major, with its right-hand side as the last column.
        let mut system = vec![0.0; size * (size + 1)];
        let at = |r: usize, c: usize| r * (size + 1) + c;
        for (r, &a) in free.iter().enumerate() {
            for (c, &b) in free.iter().enumerate() {
                system[at(r, c)] = self.gram[a][b];
            }
            let held: f64 = (0..n).filter(|&b| !is_free[b]).map(|b| self.gram[a][b] * alpha[b]).sum();
            system[at(r, size)] = -(offset[a] + held);
            if held_margin && margin[a] {
                system[at(r, size - 1)] = -1.0;
            }
        }
        if held_margin {
            for (c, &b) in free.iter().enumerate() {
                if margin[b] {
                    system[at(size - 1, c)] = 1.0;
                }
            }
            system[at(size - 1, size)] = free.iter().filter(|&&b| margin[b]).map(|&b| alpha[b]).sum();
        }
        let solved = gauss(&mut system, size)?;
        let mut polished = alpha.to_vec();
        for (c, &a) in free.iter().enumerate() {
            let value = solved[c];
            let slack = 1e-12 * (1.0 + upper[a].min(1.0));
            if value < -slack || value > upper[a] + slack {
                return None;
            }
            polished[a] = value.clamp(0.0, upper[a]);
        }
        Some(polished)
    }

    /// Pairwise steps on the working rows until no pair violates the optimality conditions by
    /// more than `tol`, or ‖z‖² is at most `near_origin`; [`Descent::TooLong`] if that takes
    /// too long (rounding, at a tolerance too tight).
    fn descend(&mut self, tol: f64, near_origin: f64) -> Descent {
        let n = self.working.len();
        let fixed = self.fixed();
        let fixed_norm = dot(&fixed, &fixed);
        let offset: Vec<f64> = self.working.iter().map(|&r| dot(self.problem.row(r), &fixed)).collect();
        let alpha: Vec<f64> = self.working.iter().map(|&r| self.alpha[r]).collect();
        let upper: Vec<f64> = self.working.iter().map(|&r| self.upper[r]).collect();
        let margin: Vec<bool> = self.working.iter().map(|&r| self.problem.margin[r]).collect();
        let mut alpha = alpha;
        let exact = |alpha: &[f64]| -> Vec<f64> {
            (0..n).map(|a| offset[a] + self.gram[a].iter().zip(alpha).map(|(q, x)| q * x).sum::<f64>()).collect()
        };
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
        loop {
            // The pair of margin rows: mass from the largest gradient (that has some) to the
            // smallest (that has room).
            let (mut take, mut give) = (usize::MAX, usize::MAX);
            let (mut low, mut up) = (f64::NEG_INFINITY, f64::INFINITY);
            let (mut weak, mut weak_violation) = (usize::MAX, 0.0);
            for a in 0..n {
                let g = gradient[a];
                if margin[a] {
                    if alpha[a] < upper[a] && g < up {
                        (up, take) = (g, a);
                    }
                    if alpha[a] > 0.0 && g > low {
                        (low, give) = (g, a);
                    }
                } else {
                    let violation = if alpha[a] < upper[a] && g < 0.0 {
                        -g
                    } else if alpha[a] > 0.0 && g > 0.0 {
                        g
                    } else {
                        0.0
                    };
                    if violation > weak_violation {
                        (weak_violation, weak) = (violation, a);
                    }
                }
            }
            let pair_violation = if take != usize::MAX && give != usize::MAX && take != give { low - up } else { 0.0 };
            if pair_violation > tol {
                // The row to give mass by the second-order rule (Fan, Chen & Lin 2005): of the
                // rows whose gradient exceeds the taker's, the one whose pair step lowers the
                // objective most, (G_j − G_i)² / η_ij — the first-order pair crawls where rows
                // nearly repeat.
                let i = take;
                let mut best_gain = 0.0;
                for a in 0..n {
                    if margin[a] && alpha[a] > 0.0 && gradient[a] > up && a != i {
                        let gap = gradient[a] - up;
                        let curvature = (self.gram[i][i] + self.gram[a][a] - 2.0 * self.gram[i][a]).max(1e-12 * tol);
                        let gain = gap * gap / curvature;
                        if gain > best_gain {
                            (best_gain, give) = (gain, a);
                        }
                    }
                }
            }
            let violation = pair_violation.max(weak_violation);
            if violation > tol && polishes < 64 && steps >= next_polish {
                // A polish costs about f³/3 for f free shares, a step about n: one every
                // f³/(3n) steps (at least n) keeps the two about even.
                polishes += 1;
                let free = (0..n).filter(|&a| alpha[a] > 0.0 && alpha[a] < upper[a]).count();
                next_polish = steps + n.max(free * free * free / (3 * n.max(1)));
                if let Some(polished) = self.polish(&alpha, &offset, &margin, &upper) {
                    alpha = polished;
                    gradient = exact(&alpha);
                    continue;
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
                for (g, q) in gradient.iter_mut().zip(0..n) {
                    *g += step * (self.gram[q][i] - self.gram[q][j]);
                }
            } else {
                let a = weak;
                let curvature = self.gram[a][a];
                let target = (alpha[a] - gradient[a] / curvature).clamp(0.0, upper[a]);
                let step = target - alpha[a];
                alpha[a] = target;
                for (g, q) in gradient.iter_mut().zip(0..n) {
                    *g += step * self.gram[q][a];
                }
            }
            steps += 1;
            if steps % refresh == 0 {
                gradient = exact(&alpha);
                if norm(&alpha, &gradient) <= near_origin {
                    self.keep(&alpha);
                    return Descent::NearOrigin;
                }
            }
            if steps > limit {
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

/// Solves the `size` × `size` system whose augmented rows (the right-hand side last) are
/// `system`, by Gaussian elimination with partial pivoting. `None` if a pivot is negligible.
fn gauss(system: &mut [f64], size: usize) -> Option<Vec<f64>> {
    let width = size + 1;
    let largest = system.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..size {
        let pivot =
            (col..size).max_by(|&a, &b| system[a * width + col].abs().total_cmp(&system[b * width + col].abs()))?;
        if system[pivot * width + col].abs() <= 1e-13 * largest {
            return None;
        }
        if pivot != col {
            for c in 0..width {
                system.swap(pivot * width + c, col * width + c);
            }
        }
        let (above, below) = system.split_at_mut((col + 1) * width);
        let pivot_row = &above[col * width..];
        for row in below.chunks_exact_mut(width) {
            let factor = row[col] / pivot_row[col];
            if factor != 0.0 {
                for c in col..width {
                    row[c] -= factor * pivot_row[c];
                }
            }
        }
    }
    let mut x = vec![0.0; size];
    for r in (0..size).rev() {
        let tail: f64 = (r + 1..size).map(|c| system[r * width + c] * x[c]).sum();
        x[r] = (system[r * width + size] - tail) / system[r * width + r];
    }
    Some(x)
}
