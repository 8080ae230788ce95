//! The descent's Newton polish: the free shares moved to the least ‖z‖² they can reach, by
//! Cholesky with diagonal pivoting on the null space of the constraint that keeps their sum.

use rayon::prelude::*;

use super::State;

/// The trailing block's size from which its update is split between threads.
const PARALLEL_FROM: usize = 256;

/// Tries of a polish, each with the shares the last would have taken past a bound held.
const POLISH_ATTEMPTS: usize = 4;

impl State<'_> {
    /// The shares of the working rows strictly between their bounds moved, the others held,
    /// towards the least ‖z‖ that moving them can reach: the point where every moved row's
    /// gradient is θ (0 if weakly held) and their margin shares keep their sum. The pairs'
    /// first-order steps crawl near the optimum; once they have found which shares are free this
    /// lands on it. A move that would take shares past their bounds is tried again with those
    /// held: where more shares are free than the rows have dimensions the optimum's z is one
    /// point but its shares are not, and the others can make up for them. Failing that the move
    /// goes only as far as the first bound (the objective falls all along it). `None` when no
    /// share moves. `scratch` holds the system between polishes (megabytes in a year's learn,
    /// which the allocator would hand back to the kernel and have zeroed again each time).
    pub(super) fn polish(
        &self,
        alpha: &[f64],
        gradient: &[f64],
        margin: &[bool],
        upper: &[f64],
        scratch: &mut Vec<f64>,
    ) -> Option<Vec<f64>> {
        let n = alpha.len();
        let mut moving: Vec<usize> = (0..n).filter(|&a| alpha[a] > 0.0 && alpha[a] < upper[a]).collect();
        for attempt in 1..=POLISH_ATTEMPTS {
            if moving.is_empty() {
                return None;
            }
            let moves = self.moves(&moving, gradient, margin, scratch);
            let inside = |(&a, &m): (&usize, &f64)| (0.0..=upper[a]).contains(&(alpha[a] + m));
            if attempt < POLISH_ATTEMPTS && !moving.iter().zip(&moves).all(inside) {
                let keep: Vec<bool> = moving.iter().zip(&moves).map(inside).collect();
                let mut kept = keep.iter();
                moving.retain(|_| kept.next() == Some(&true));
                continue;
            }
            // As far as the first bound.
            let mut reach = 1.0;
            let mut blocking = None;
            for (&a, &m) in moving.iter().zip(&moves) {
                let room = if m > 0.0 {
                    (upper[a] - alpha[a]) / m
                } else if m < 0.0 {
                    alpha[a] / -m
                } else {
                    f64::INFINITY
                };
                if room < reach {
                    (reach, blocking) = (room, Some((a, m > 0.0)));
                }
            }
            if reach <= 0.0 || moves.iter().all(|&m| m == 0.0) {
                return None;
            }
            let mut polished = alpha.to_vec();
            for (&a, &m) in moving.iter().zip(&moves) {
                polished[a] = (alpha[a] + reach * m).clamp(0.0, upper[a]);
            }
            if let Some((a, up)) = blocking {
                polished[a] = if up { upper[a] } else { 0.0 };
            }
            return Some(polished);
        }
        None
    }

    /// The moves Δ of the shares `moving` (working rows), the others held, to the least ‖z‖²
    /// they can reach keeping their margin shares' sum: minimise ½ΔᵀQΔ + GᵀΔ subject to
    /// Σ_{b held to the margin} Δ_b = 0. The constraint is taken out by letting the first
    /// margin row r make up for the others, Δ = Z y (Δ_r = −Σ y_b over the other margin rows):
    /// then H y = −Zᵀ G with H = ZᵀQZ positive semidefinite, solved by Cholesky with diagonal
    /// pivoting. H is singular when more rows move than they have dimensions; the system is
    /// consistent all the same (the objective is bounded below), and the moves beyond its
    /// numerical rank are 0.
    fn moves(&self, moving: &[usize], gradient: &[f64], margin: &[bool], h: &mut Vec<f64>) -> Vec<f64> {
        let f = moving.len();
        // The row that makes up for the others (index into `moving`), if any is held to the margin.
        let reference = moving.iter().position(|&a| margin[a]);
        let q = |i: usize, j: usize| self.gram[moving[i]][moving[j]];
        // Column j of Z is e_j, less e_r for a margin row j ≠ r; the reference's own column is
        // dropped (its y is 0).
        let columns: Vec<usize> = (0..f).filter(|&j| Some(j) != reference).collect();
        let is_margin = |j: usize| margin[moving[j]];
        let m = columns.len();
        h.clear();
        h.resize(m * m, 0.0);
        let mut rhs = vec![0.0; m];
        for (x, &i) in columns.iter().enumerate() {
            let ri = reference.filter(|_| is_margin(i));
            rhs[x] = -(gradient[moving[i]] - ri.map_or(0.0, |r| gradient[moving[r]]));
            for (y, &j) in columns.iter().enumerate().skip(x) {
                let rj = reference.filter(|_| is_margin(j));
                let mut value = q(i, j);
                if let Some(r) = rj {
                    value -= q(i, r);
                }
                if let Some(r) = ri {
                    value -= q(r, j);
                }
                if let (Some(r), Some(_)) = (ri, rj) {
                    value += q(r, r);
                }
                h[x * m + y] = value;
            }
        }
        let y = solve_semidefinite(h, &rhs, m);
        let mut moves = vec![0.0; f];
        for (x, &j) in columns.iter().enumerate() {
            moves[j] = y[x];
            if let Some(r) = reference.filter(|_| is_margin(j)) {
                moves[r] -= y[x];
            }
        }
        moves
    }
}

/// Solves H x = b for a positive semidefinite `m` × `m` H (row-major, its upper triangle read
/// and overwritten) and b in its range, by Cholesky factorisation with diagonal pivoting: the
/// pivots are taken largest first and stop once the largest left is negligible, the unknowns
/// beyond that numerical rank 0 — a basic solution (the leading block holds H's whole rank, and
/// b lies in H's range).
fn solve_semidefinite(h: &mut [f64], b: &[f64], m: usize) -> Vec<f64> {
    let largest = (0..m).map(|i| h[i * m + i]).fold(0.0f64, f64::max);
    let negligible = 1e-12 * largest;
    // order[k]: the unknown pivoted k-th. After step k, row k of h (columns k..) holds L's
    // column k, scaled: L_kk at (k, k) and L_jk at (k, j) in the pivoted order. Only the upper
    // triangle is kept: half the work of the trailing updates, which are most of it.
    let mut order: Vec<usize> = (0..m).collect();
    let mut rank = 0;
    for k in 0..m {
        let Some(p) = (k..m).max_by(|&a, &c| h[a * m + a].total_cmp(&h[c * m + c])) else { break };
        if h[p * m + p] <= negligible {
            break;
        }
        if p != k {
            // Symmetric swap of unknowns k and p (k < p) in the upper triangle: the factored
            // rows' columns k and p; in the trailing block (k, c) with (c, p) between them (the
            // entry (p, c) lies below the diagonal) and with (p, c) beyond p.
            for r in 0..k {
                h.swap(r * m + k, r * m + p);
            }
            h.swap(k * m + k, p * m + p);
            for c in k + 1..p {
                h.swap(k * m + c, c * m + p);
            }
            for c in p + 1..m {
                h.swap(k * m + c, p * m + c);
            }
            order.swap(k, p);
        }
        let pivot = h[k * m + k].sqrt();
        h[k * m + k] = pivot;
        for j in k + 1..m {
            h[k * m + j] /= pivot;
        }
        // The trailing block less the outer product of row k's tail, on and above the diagonal.
        // Rows apart, on both cores where one is free and the block is large enough to pay.
        let (head, tail) = h.split_at_mut((k + 1) * m);
        let row_k = &head[k * m..];
        let update = |(offset, row): (usize, &mut [f64])| {
            let i = k + 1 + offset;
            let lik = row_k[i];
            if lik != 0.0 {
                for (entry, &lkj) in row[i..].iter_mut().zip(&row_k[i..]) {
                    *entry -= lik * lkj;
                }
            }
        };
        if m - k > PARALLEL_FROM {
            tail.par_chunks_exact_mut(m).enumerate().with_min_len(PARALLEL_FROM / 4).for_each(update);
        } else {
            tail.chunks_exact_mut(m).enumerate().for_each(update);
        }
        rank += 1;
    }
    // Lᵀ x = L⁻¹ b on the leading `rank` unknowns (L's columns are h's rows).
    let mut x: Vec<f64> = order.iter().take(rank).map(|&u| b[u]).collect();
    for k in 0..rank {
        x[k] /= h[k * m + k];
        for j in k + 1..rank {
            x[j] -= h[k * m + j] * x[k];
        }
    }
    for k in (0..rank).rev() {
        let tail: f64 = (k + 1..rank).map(|j| h[k * m + j] * x[j]).sum();
        x[k] = (x[k] - tail) / h[k * m + k];
    }
    let mut solution = vec![0.0; m];
    for (k, &u) in order.iter().take(rank).enumerate() {
        solution[u] = x[k];
    }
    solution
}
