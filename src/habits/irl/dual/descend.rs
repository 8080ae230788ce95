//! A round's descent: pairwise steps on the working rows (and now and then the polish), and
//! the pick of each step's pair.

use super::{State, dot};

/// The most work (pair steps × working rows) a round's descent may take before it is taken
/// as stalled and its working set handed to clarabel. Where more shares are free than their
/// rows have independent directions (cells cut on the level found, in an imported year: 350
/// free of 1,450 working rows at d = 641) the polish's basic solutions leave their bounds and
/// the pairs crawl: 2.8 million steps, 7 s, for a round clarabel solves in 0.3 s. The
/// paper's programs take at most 2.5 million (48,000 steps on 51 rows).
const STALLED_AFTER: usize = 100_000_000;

/// How a round's descent ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Descent {
    /// No pair of working rows violates the optimality conditions.
    Converged,
    /// ‖z‖² fell to `near_origin`: the least norm is below it too, which is all the caller
    /// needs to know — and a descent towards the origin crawls (the gradients shrink with z,
    /// and where the hull holds the origin the polish's system is singular).
    NearOrigin,
    /// The steps ran out, or their work passed [`STALLED_AFTER`].
    TooLong,
}

impl State<'_> {
    /// Pairwise steps on the working rows until no pair violates the optimality conditions by
    /// more than `tol`, or ‖z‖² is at most `near_origin`; [`Descent::TooLong`] if that takes
    /// too long (rounding, at a tolerance too tight).
    pub(super) fn descend(&mut self, fixed: &[f64], tol: f64, near_origin: f64) -> Descent {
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
