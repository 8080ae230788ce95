//! The soft form's start: shares close to the optimum, found without any Gram matrix by dual
//! coordinate descent (Hsieh, Chang, Lin, Keerthi & Sundararajan, ICML 2008: LIBLINEAR's
//! solver) on the program with its one equality priced instead of held,
//!
//!   P(θ):  min ½‖z‖² − θ Σ_{k held to the margin} α_k,   0 ≤ α_k ≤ u_k,
//!
//! and a search over θ for the price at which the shares sum to 1. P(θ)'s optimal sum s(θ)
//! never falls as θ grows (its optimal value is concave in θ, and −s(θ) is its slope), and
//! where s(θ*) = 1 the optimum of P(θ*) is the soft form's, θ* its common gradient. Each
//! coordinate step costs two passes over one row (its gradient d_k·z, then z moved), so an
//! epoch is linear in the rows; the working-set rounds that follow start from the bound and
//! zero rows this finds, and land on the exact optimum. Without it the rounds began from a
//! guess of which rows are bound, and for thirty rounds moved thousands of rows in and out.

use super::super::problem::{Problem, dot};

/// Epochs of one descent at most (each a pass over the rows still active).
const MAX_EPOCHS: usize = 400;
/// Prices tried at most in the search for s(θ) = 1.
const MAX_PRICES: usize = 40;
/// How far the shares' sum may be from 1 at the price taken (the rounds start from a ranking,
/// not from these shares).
const SUM_WITHIN: f64 = 1e-2;
/// β of s(θ) ≈ c θ^β before two prices measure it: 0.18–0.33 on a year's programs at the
/// first two prices (1 would be shares that all move with the price, none at a bound).
const FIRST_EXPONENT: f64 = 0.25;
/// A descent stops when its rows' projected gradients are within this many θ of each other.
const EPOCH_TOLERANCE: f64 = 1.0;

/// What the search found.
pub(super) enum Start {
    /// Shares near the optimum (their margin sum within `SUM_WITHIN` of 1) and their z: most
    /// of the optimum's bound and zero shares are where they are (the rounds that follow
    /// settle the rest exactly).
    Estimate { alpha: Vec<f64>, z: Vec<f64> },
    /// Feasible shares (summing to 1, within their bounds) whose ‖z‖² is at most the
    /// caller's `near_origin`: the least norm is too.
    NearOrigin { alpha: Vec<f64>, z: Vec<f64> },
}

/// The search for the price θ* at which P(θ)'s shares sum to 1. Where they sum to s ≥ 1 at a
/// price, α/s is feasible for the soft form and its ‖z‖²/s² bounds the least norm from above:
/// once that is at most `near_origin`, [`Start::NearOrigin`] (the optimum at the origin,
/// θ* = 0, is found by prices falling towards 0). `None` when the search does not settle.
pub(super) fn search(problem: &Problem, upper: &[f64], near_origin: f64) -> Option<Start> {
    let k = problem.len();
    let mut descent = Descent::new(problem, upper, near_origin);
    // A first price: the mean gradient at which a share's own step fills its bound.
    let mut theta = upper.iter().zip(&descent.norms).map(|(u, q)| u * q).sum::<f64>() / k as f64;
    let (mut below, mut above) = (0.0f64, f64::INFINITY);
    let mut last: Option<(f64, f64)> = None;
    for _ in 0..MAX_PRICES {
        let sum = descent.solve(theta);
        if descent.proves_near_origin() {
            let alpha = descent.alpha.iter().map(|a| a / sum).collect();
            return Some(Start::NearOrigin { alpha, z: descent.z.iter().map(|v| v / sum).collect() });
        }
        // Rows set aside may be wrong about it; the rounds that follow check every row.
        if (sum - 1.0).abs() <= SUM_WITHIN {
            return Some(Start::Estimate { alpha: descent.alpha, z: descent.z });
        }
        if sum <= 0.0 {
            return None;
        }
        if sum < 1.0 {
            below = below.max(theta);
        } else {
            above = above.min(theta);
        }
        // s(θ) ≈ c θ^β near θ*: Newton's step on ln s against ln θ, β from the last two prices
        // (at first `FIRST_EXPONENT`), kept inside the bracket.
        let slope = match last {
            Some((t0, s0)) if (sum.ln() - s0.ln()).abs() > 1e-12 => (sum.ln() - s0.ln()) / (theta.ln() - t0.ln()),
            _ => FIRST_EXPONENT,
        };
        let mut next = theta * (-sum.ln() / slope.max(1e-3)).exp();
        if !(next > below && next < above) {
            next = match (below > 0.0, above.is_finite()) {
                (true, true) => (below * above).sqrt(),
                (true, false) => 2.0 * theta,
                _ => 0.5 * theta,
            };
        }
        last = Some((theta, sum));
        descent.reprice(next / theta);
        theta = next;
    }
    None
}

struct Descent<'a> {
    problem: &'a Problem,
    upper: &'a [f64],
    /// ‖d_k‖², each share's own curvature.
    norms: Vec<f64>,
    alpha: Vec<f64>,
    /// Σ α_k d_k, kept as the shares move.
    z: Vec<f64>,
    /// The rows not set aside.
    active: Vec<usize>,
    /// The largest and smallest projected gradient of the last epoch: a zero share whose
    /// gradient is above `high`, or a bound one below `low`, is set aside.
    high: f64,
    low: f64,
    /// The visiting order's generator state.
    order: u64,
    /// The caller's threshold on ‖z‖²: a descent stops as soon as its shares prove the least
    /// norm below it (see [`search`]), converged or not.
    near_origin: f64,
}

impl<'a> Descent<'a> {
    /// Every share at zero, every row active.
    fn new(problem: &'a Problem, upper: &'a [f64], near_origin: f64) -> Self {
        let k = problem.len();
        Self {
            problem,
            upper,
            norms: (0..k).map(|r| problem.row(r).norm_squared()).collect(),
            alpha: vec![0.0; k],
            z: vec![0.0; problem.d],
            active: (0..k).collect(),
            high: f64::INFINITY,
            low: f64::NEG_INFINITY,
            order: 0x9e37_79b9_7f4a_7c15,
            near_origin,
        }
    }

    /// The free shares scaled with the price (where no bound binds, P(θ)'s shares are θ times
    /// P(1)'s), and z with them; shares at a bound stay there. Every row is taken back: at
    /// another price a row set aside may move (the last epoch's thresholds still set most of
    /// them aside again at their first visit).
    fn reprice(&mut self, scale: f64) {
        self.active = (0..self.problem.len()).collect();
        for (a, u) in self.alpha.iter_mut().zip(self.upper) {
            if *a < *u {
                *a = (*a * scale).min(*u);
            }
        }
        self.z.iter_mut().for_each(|v| *v = 0.0);
        for (r, &a) in self.alpha.iter().enumerate() {
            if a != 0.0 {
                self.problem.row(r).add_to(a, &mut self.z);
            }
        }
    }

    /// P(θ) descended from the current shares until the projected gradients of the active
    /// rows are within `EPOCH_TOLERANCE`·θ of each other; the margin shares' sum. Rows whose
    /// share sits at a bound with the gradient pushing it there harder than any other row's
    /// last violation are set aside (LIBLINEAR's shrinking): most rows are, and an epoch then
    /// touches only the rest.
    fn solve(&mut self, theta: f64) -> f64 {
        let problem = self.problem;
        let tol = (EPOCH_TOLERANCE * theta).max(1e-9 * problem.scale().sqrt());
        for _ in 0..MAX_EPOCHS {
            shuffle(&mut self.active, &mut self.order);
            let (mut epoch_high, mut epoch_low) = (f64::NEG_INFINITY, f64::INFINITY);
            let mut i = 0;
            while i < self.active.len() {
                let r = self.active[i];
                let row = problem.row(r);
                let price = if problem.margin[r] { theta } else { 0.0 };
                let gradient = row.dot(&self.z) - price;
                let (a, u) = (self.alpha[r], self.upper[r]);
                let projected = if a <= 0.0 {
                    if gradient > self.high {
                        self.active.swap_remove(i);
                        continue;
                    }
                    gradient.min(0.0)
                } else if a >= u {
                    if gradient < self.low {
                        self.active.swap_remove(i);
                        continue;
                    }
                    gradient.max(0.0)
                } else {
                    gradient
                };
                i += 1;
                epoch_high = epoch_high.max(projected);
                epoch_low = epoch_low.min(projected);
                if projected == 0.0 || self.norms[r] == 0.0 {
                    continue;
                }
                let next = (a - gradient / self.norms[r]).clamp(0.0, u);
                let step = next - a;
                self.alpha[r] = next;
                row.add_to(step, &mut self.z);
            }
            if epoch_high - epoch_low <= tol || self.proves_near_origin() {
                break;
            }
            self.high = if epoch_high > 0.0 { epoch_high } else { f64::INFINITY };
            self.low = if epoch_low < 0.0 { epoch_low } else { f64::NEG_INFINITY };
        }
        self.margin_sum()
    }

    /// Σ α over the rows held to the margin.
    fn margin_sum(&self) -> f64 {
        (0..self.problem.len()).filter(|&r| self.problem.margin[r]).map(|r| self.alpha[r]).sum()
    }

    /// Whether the shares, scaled to sum to 1, are a feasible point with ‖z‖² at most
    /// `near_origin` (a sum below 1 cannot be scaled up: its shares would leave their bounds).
    fn proves_near_origin(&self) -> bool {
        let sum = self.margin_sum();
        sum >= 1.0 && dot(&self.z, &self.z) <= self.near_origin * sum * sum
    }
}

/// A Fisher–Yates shuffle of `order` by a fixed sequence (SplitMix64): the descent's visiting
/// order, the same on every run.
fn shuffle(order: &mut [usize], state: &mut u64) {
    for i in (1..order.len()).rev() {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut x = *state;
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x ^= x >> 31;
        order.swap(i, (x % (i as u64 + 1)) as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::habits::irl::Posed;

    /// Rows on both sides of a plane through the origin, one in five against it: an inseparable
    /// program whose soft optimum is away from the origin. Weights 1, so u_k = 1 / (ν k).
    fn noisy(k: usize, d: usize) -> (Problem, Vec<f64>) {
        let mut state = 2_912_u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let rows: Vec<Vec<f64>> = (0..k)
            .map(|i| {
                let mut row: Vec<f64> = (0..d).map(|_| next()).collect();
                row[0] = if i % 5 == 0 { -row[0].abs() } else { row[0].abs() + 0.2 };
                row
            })
            .collect();
        let problem = Problem::new(&rows, &vec![Posed::default(); k]).unwrap();
        let upper = problem.upper(true, k as f64);
        (problem, upper)
    }

    /// P(θ)'s optimal value is the least of functions affine in θ, so it is concave and its
    /// slope −s(θ) never rises: the descent's sums must never fall as the price grows. A sign
    /// wrong in the price, or a step that stops short of a bound, breaks the order.
    #[test]
    fn the_shares_sum_grows_with_the_price() {
        let (problem, upper) = noisy(400, 6);
        let mut sums = Vec::new();
        for theta in [0.05, 0.1, 0.2, 0.4, 0.8, 1.6] {
            let mut descent = Descent::new(&problem, &upper, 0.0);
            // Far tighter than the search's tolerance, so that the sums are P(θ)'s to 10⁻⁶.
            for _ in 0..50 {
                descent.solve(theta * 1e-6 / EPOCH_TOLERANCE);
                descent.reprice(1.0);
            }
            sums.push(descent.alpha.iter().sum::<f64>());
        }
        assert!(sums.windows(2).all(|w| w[1] >= w[0] - 1e-6), "{sums:?}");
        // And they do grow, never past every share at its bound (Σ u = 1/ν = 5).
        assert!(sums[0] < sums[5] && sums[5] <= 5.0 + 1e-9, "{sums:?}");
    }

    /// Each row and its negation: every feasible share vector with pairs of equal shares gives
    /// z = 0, so the least norm is 0. The search must say so with shares that prove it: their
    /// sum 1, each within its bound, their z within the threshold.
    #[test]
    fn where_the_hull_holds_the_origin_the_search_returns_feasible_shares_that_show_it() {
        let (half, _) = noisy(100, 5);
        let rows: Vec<Vec<f64>> = (0..half.len())
            .flat_map(|r| [half.row(r).to_dense(), half.row(r).values().map(|v| -v).collect()])
            .collect();
        let problem = Problem::new(&rows, &vec![Posed::default(); rows.len()]).unwrap();
        let upper = problem.upper(true, rows.len() as f64);
        let near_origin = 1e-10;
        match search(&problem, &upper, near_origin) {
            Some(Start::NearOrigin { alpha, z }) => {
                assert!((alpha.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                assert!(alpha.iter().zip(&upper).all(|(a, u)| (0.0..=*u).contains(a)));
                let mut again = vec![0.0; problem.d];
                for (r, a) in alpha.iter().enumerate() {
                    problem.row(r).add_to(*a, &mut again);
                }
                assert!(dot(&again, &again) <= near_origin, "{again:?}");
                assert!(again.iter().zip(&z).all(|(a, b)| (a - b).abs() < 1e-9));
            }
            Some(Start::Estimate { .. }) => panic!("an estimate where the optimum is the origin"),
            None => panic!("no answer"),
        }
    }
}
