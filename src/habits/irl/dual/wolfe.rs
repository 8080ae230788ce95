//! The hard form's dual by Wolfe's least-norm-point algorithm (Wolfe 1976, "Finding the nearest
//! point in a polytope"): an exact active-set method. It keeps a *corral* — rows whose lifted
//! vectors (d_k, c_k), c_k = 1 for a row held to the margin and 0 for a weakly held one, are
//! linearly independent — and the point z = Σ α_k d_k with every α_k > 0 on it. A major step adds
//! the row that most violates the optimality conditions at z (a margin row with d_k·z < ‖z‖², a
//! weak row with d_k·z < 0); minor steps move z to the least-norm point of the corral's affine
//! span (its margin shares summing to 1, the weak ones unsigned), and where that point has a
//! share ≤ 0, go only as far as the first share reaches 0 and drop that row. The corral's
//! lifted Gram matrix is kept as a Cholesky factor, updated in O(s²) as rows join and leave.
//!
//! Where every row of the optimum's support is free — the hard form's case — this lands on the
//! optimum in about as many major steps as the support has rows, each one pass over the
//! comparisons; the pairs of [`super::State::descend`] need tens of thousands of steps there.
//! `None` when rounding stalls it (a row that joins with no independent direction, or that is
//! dropped before it moved): the caller then runs the pair descent.

use super::super::problem::{Problem, dot};
use super::Dual;

/// Major steps allowed per dimension before giving up: the corral holds at most d + 1 rows,
/// and the major steps are about as many as its rows were at the end (122 for d = 64 on the
/// solver bench).
const MAJOR_STEPS_PER_DIMENSION: usize = 10;

/// The hard form's least ‖z‖ over z = Σ α_k d_k, α ≥ 0, the margin rows' shares summing to 1.
/// Stops early once ‖z‖² ≤ `near_origin`.
pub(super) fn solve(problem: &Problem, near_origin: f64) -> Option<Dual> {
    let k = problem.len();
    // The lift's length is the rows' scale, so that it weighs in R as much as the rows do
    // (R = G + μccᵀ still gives α ∝ R⁻¹c: Rα = (λ + μ)c).
    let mu = problem.scale();
    let lift = |r: usize| if problem.margin[r] { mu.sqrt() } else { 0.0 };
    // The first corral: the shortest margin row.
    let first = (0..k)
        .filter(|&r| problem.margin[r])
        .min_by(|&a, &b| problem.row(a).norm_squared().total_cmp(&problem.row(b).norm_squared()).then(a.cmp(&b)))?;
    let mut corral = Corral { rows: vec![first], alpha: vec![1.0], factor: Vec::new() };
    corral.factor.push(vec![(problem.row(first).norm_squared() + mu).sqrt()]);
    let tol = 2e-12 * mu;
    let most_majors = MAJOR_STEPS_PER_DIMENSION * (problem.d + 1) + 100;
    // ‖z‖² falls at every major step (by less than it can show, near the end); where it rises,
    // rounding has rows cycling in and out.
    let mut last_norm = f64::INFINITY;
    let (mut majors, mut added, mut largest) = (0, 0, 1);
    let mut in_corral = vec![false; k];
    in_corral[first] = true;
    loop {
        majors += 1;
        let z = corral.point(problem);
        let norm = dot(&z, &z);
        if majors > most_majors || norm > last_norm {
            return None;
        }
        last_norm = norm;
        let finish = |corral: &Corral, z: Vec<f64>, near_origin: bool| {
            let mut support: Vec<usize> = corral.rows.clone();
            support.sort_unstable();
            Some(Dual { z, rounds: majors, largest_working_set: largest, rows_added: added, support, near_origin })
        };
        if norm <= near_origin {
            return finish(&corral, z, true);
        }
        // The most violated row outside the corral.
        let mut entering = None;
        let mut worst = tol;
        for r in (0..k).filter(|&r| !in_corral[r]) {
            let floor = if problem.margin[r] { norm } else { 0.0 };
            let violation = floor - problem.row(r).dot(&z);
            if violation > worst {
                (worst, entering) = (violation, Some(r));
            }
        }
        let Some(entering) = entering else { return finish(&corral, z, false) };
        if !corral.join(problem, entering, lift) {
            return None;
        }
        in_corral[entering] = true;
        added += 1;
        largest = largest.max(corral.rows.len());
        // Minor steps: towards the affine least-norm point, dropping rows whose share reaches 0.
        loop {
            let target = corral.affine_minimum(problem)?;
            if target.iter().all(|&y| y > 0.0) {
                corral.alpha = target;
                break;
            }
            // As far as the first share to reach 0 (one with y ≤ 0 exists, so `leaving` does).
            let (mut reach, mut leaving) = (f64::INFINITY, 0);
            for (a, (&now, &y)) in corral.alpha.iter().zip(&target).enumerate() {
                let room = if now > 0.0 { now / (now - y) } else { 0.0 };
                if y <= 0.0 && room < reach {
                    (reach, leaving) = (room, a);
                }
            }
            if corral.rows[leaving] == entering && reach <= 0.0 {
                // Rounding: the row that joined would leave before it moved, and the major step
                // would pick it again.
                return None;
            }
            for (now, &y) in corral.alpha.iter_mut().zip(&target) {
                *now += reach * (y - *now);
            }
            in_corral[corral.rows[leaving]] = false;
            corral.leave(leaving);
            // Others the step brought to 0 (up to rounding) leave in the next minor step.
        }
    }
}

/// The corral: its rows, their shares, and the lower Cholesky factor of their lifted Gram
/// matrix R_ab = d_a·d_b + c_a c_b (row i of `factor` holds L's entries (i, 0..=i)).
struct Corral {
    rows: Vec<usize>,
    alpha: Vec<f64>,
    factor: Vec<Vec<f64>>,
}

impl Corral {
    /// z = Σ α_a d_a.
    fn point(&self, problem: &Problem) -> Vec<f64> {
        let mut z = vec![0.0; problem.d];
        for (&r, &a) in self.rows.iter().zip(&self.alpha) {
            problem.row(r).add_to(a, &mut z);
        }
        z
    }

    /// Row `r` joins with share 0: the factor grows by one row. `false` when its lifted vector
    /// is (numerically) in the span of the corral's.
    fn join(&mut self, problem: &Problem, r: usize, lift: impl Fn(usize) -> f64) -> bool {
        let row = problem.row(r);
        let whole = row.to_dense();
        let mut l: Vec<f64> = self.rows.iter().map(|&q| problem.row(q).dot(&whole) + lift(q) * lift(r)).collect();
        for i in 0..l.len() {
            let sum: f64 = self.factor[i][..i].iter().zip(&l[..i]).map(|(a, b)| a * b).sum();
            l[i] = (l[i] - sum) / self.factor[i][i];
        }
        let diagonal = row.norm_squared() + lift(r) * lift(r);
        let pivot = diagonal - dot(&l, &l);
        if pivot <= 1e-14 * diagonal {
            return false;
        }
        l.push(pivot.sqrt());
        self.factor.push(l);
        self.rows.push(r);
        self.alpha.push(0.0);
        true
    }

    /// Row `a` of the corral leaves: its row and column of the factor go, and the rows after
    /// it take back what its column held by a rank-one update.
    fn leave(&mut self, a: usize) {
        self.rows.remove(a);
        self.alpha.remove(a);
        self.factor.remove(a);
        let mut w: Vec<f64> = self.factor[a..].iter_mut().map(|row| row.remove(a)).collect();
        // The trailing block L₃₃ (rows and columns a..) becomes the factor of L₃₃L₃₃ᵀ + wwᵀ.
        let s = self.factor.len();
        for j in a..s {
            let ljj = self.factor[j][j];
            let wj = w[j - a];
            let r = ljj.hypot(wj);
            let (c, sn) = (r / ljj, wj / ljj);
            self.factor[j][j] = r;
            for i in j + 1..s {
                let lij = (self.factor[i][j] + sn * w[i - a]) / c;
                w[i - a] = c * w[i - a] - sn * lij;
                self.factor[i][j] = lij;
            }
        }
    }

    /// The shares of the least-norm point of the corral's affine span: α ∝ R⁻¹c (c the margin
    /// rows' indicator), scaled so that cᵀα = 1 (R's lifted part makes the constraint's
    /// multiplier fall out). `None` if the corral holds no margin row.
    fn affine_minimum(&self, problem: &Problem) -> Option<Vec<f64>> {
        let s = self.rows.len();
        let mut v: Vec<f64> = self.rows.iter().map(|&r| if problem.margin[r] { 1.0 } else { 0.0 }).collect();
        let c = v.clone();
        for i in 0..s {
            let sum: f64 = self.factor[i][..i].iter().zip(&v[..i]).map(|(a, b)| a * b).sum();
            v[i] = (v[i] - sum) / self.factor[i][i];
        }
        for i in (0..s).rev() {
            v[i] /= self.factor[i][i];
            let vi = v[i];
            for (vj, lij) in v[..i].iter_mut().zip(&self.factor[i][..i]) {
                *vj -= lij * vi;
            }
        }
        let total: f64 = c.iter().zip(&v).map(|(a, b)| a * b).sum();
        (total > 0.0).then(|| v.iter().map(|x| x / total).collect())
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::super::{Posed, problem::Problem};
    use super::*;

    fn problem(rows: &[Vec<f64>], margin: &[bool]) -> Problem {
        let posed: Vec<Posed> = margin.iter().map(|&margin| Posed { weight: 1.0, margin }).collect();
        Problem::new(rows, &posed).unwrap()
    }

    fn assert_close(z: &[f64], expected: &[f64]) {
        for (a, b) in z.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{z:?} against {expected:?}");
        }
    }

    #[test]
    fn the_least_norm_point_of_a_segment_is_its_midpoint_when_the_ends_are_alike() {
        // By hand: the segment from (1, 0) to (0, 1) comes closest to the origin at (½, ½).
        let found = solve(&problem(&[vec![1.0, 0.0], vec![0.0, 1.0]], &[true, true]), 0.0).unwrap();
        assert_close(&found.z, &[0.5, 0.5]);
        assert_eq!(found.support, vec![0, 1]);
    }

    #[test]
    fn a_weakly_held_row_moves_the_point_along_its_ray_until_it_is_perpendicular() {
        // By hand: z = (2, 1) + β(−1, 1), β ≥ 0; ‖z‖² = (2 − β)² + (1 + β)² is least at β = ½.
        let found = solve(&problem(&[vec![2.0, 1.0], vec![-1.0, 1.0]], &[true, false]), 0.0).unwrap();
        assert_close(&found.z, &[1.5, 1.5]);
    }

    #[test]
    fn the_row_that_started_the_corral_leaves_it_when_the_optimum_is_an_edge_without_it() {
        // By hand: the segment from (1, 1) to (1, −1) comes closest at (1, 0), ‖z‖ = 1, and
        // (1.2, 0.3) — the shortest row, so the first corral — lies beyond it ((1.2, 0.3)·(1, 0)
        // = 1.2 > 1). Its corral with both others spans the plane, whose least-norm point (the
        // origin) has a negative share for it: it must leave.
        let rows = [vec![1.2, 0.3], vec![1.0, 1.0], vec![1.0, -1.0]];
        let found = solve(&problem(&rows, &[true; 3]), 0.0).unwrap();
        assert_close(&found.z, &[1.0, 0.0]);
        assert_eq!(found.support, vec![1, 2]);
        assert_eq!(found.rows_added, 2);
    }

    #[test]
    fn wolfe_meets_the_optimality_conditions_and_agrees_with_the_pairs_on_random_hard_problems() {
        let mut rng = ChaCha8Rng::seed_from_u64(1976);
        for (d, k, weak_share) in [(2, 10, 0.0), (5, 60, 0.2), (12, 300, 0.0), (30, 400, 0.3), (64, 1000, 0.0)] {
            let normal: Vec<f64> = (0..d).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut rows = Vec::new();
            let mut margin = Vec::new();
            while rows.len() < k {
                let row: Vec<f64> = (0..d).map(|_| rng.random_range(-1.0..1.0)).collect();
                if dot(&row, &normal) > 0.1 {
                    rows.push(row);
                    margin.push(!rng.random_bool(weak_share) || margin.is_empty());
                }
            }
            let problem = problem(&rows, &margin);
            let wolfe = solve(&problem, 0.0).unwrap();
            // No row on the wrong side of the plane through z, and the corral's on it: with z
            // in the set, the conditions that make it the least-norm point.
            let norm = dot(&wolfe.z, &wolfe.z);
            for (r, row) in rows.iter().enumerate() {
                let floor = if margin[r] { norm } else { 0.0 };
                let gradient = dot(row, &wolfe.z);
                assert!(gradient >= floor - 1e-9, "d {d}, row {r}: {gradient} below {floor}");
                if wolfe.support.contains(&r) {
                    assert!((gradient - floor).abs() < 1e-9, "d {d}, row {r} of the corral off its plane");
                }
            }
            // The pairs end on the smaller ones (on the largest they run out of steps, the
            // reason Wolfe's algorithm solves the hard form).
            // Also from a first working set of rows far beyond the margin only, which the pairs'
            // rounds must leave for the binding ones.
            if d < 64 {
                let mut beyond: Vec<(f64, usize)> = (0..k).map(|r| (-dot(&rows[r], &wolfe.z), r)).collect();
                beyond.sort_by(|a, b| a.0.total_cmp(&b.0));
                let outside = |r: usize| margin[r] && !wolfe.support.contains(&r);
                let seed: Vec<usize> =
                    beyond.iter().filter(|b| outside(b.1)).take(10.min(k / 2)).map(|b| b.1).collect();
                for first in [None, Some(&seed[..])] {
                    let pairs = super::super::pairs(&problem, &vec![f64::INFINITY; k], first, 0.0).unwrap();
                    let difference: f64 = wolfe.z.iter().zip(&pairs.z).map(|(a, b)| (a - b) * (a - b)).sum();
                    assert!(difference.sqrt() <= 1e-9 * norm.sqrt(), "d {d}, k {k}: {wolfe:?} against {pairs:?}");
                    assert!(first.is_none() || pairs.rows_added > 0, "d {d}: the seed held the binding rows");
                }
            }
        }
    }
}
