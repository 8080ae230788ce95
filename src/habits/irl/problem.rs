//! The max-margin program as both solvers see it: the comparisons (deduplicated), which of them
//! hold to the margin, the slack bounds of the soft form, and the checks that tell whether a
//! candidate (ω, t) is the optimum of the whole program.
//!
//! Both forms have one dual (the Lagrangian of the primal in [`super`]): the point of least norm
//!
//!   min ½‖z‖²,  z = Σ_k α_k d_k,  subject to  Σ_{k held to the margin} α_k = 1,  0 ≤ α_k ≤ u_k,
//!
//! with u_k = ∞ in the hard form and u_k = c_k / (ν Σ c) in the soft form (a reduced convex
//! hull; comparisons held only weakly, w·d_k ≥ 0, are outside the sum: a cone added to the hull).
//! At the optimum ω = z/‖z‖; the hard form's margin is t = ‖z‖.

use std::collections::HashMap;

use foldhash::fast::FixedState;

use super::rows::{Row, SpanRows};
use super::{IrlError, Posed, SOFT_NU};

pub(super) use super::rows::dot;

/// The comparisons of one max-margin program, each row held as the span it touches.
#[derive(Debug, Clone)]
pub(super) struct Problem {
    /// The number of basis functions.
    pub d: usize,
    /// The comparisons.
    pub rows: SpanRows,
    /// Whether row k is held to the margin (w·d_k ≥ t) rather than weakly (w·d_k ≥ 0).
    pub margin: Vec<bool>,
    /// Its weight in the soft form's slack cost (rows merged into it add theirs).
    pub weight: Vec<f64>,
}

impl Problem {
    /// The program of `diffs` posed as `posed`, checked. With no comparison held to the margin,
    /// every one is (else t is unbounded).
    pub fn new(diffs: &[Vec<f64>], posed: &[Posed]) -> Result<Self, IrlError> {
        if posed.len() != diffs.len() {
            return Err(IrlError::Posed { posed: posed.len(), comparisons: diffs.len() });
        }
        let Some(first) = diffs.first() else { return Err(IrlError::Empty) };
        let d = first.len();
        if let Some(row) = diffs.iter().position(|diff| diff.len() != d) {
            return Err(IrlError::Ragged { row, got: diffs[row].len(), expected: d });
        }
        let mut rows = SpanRows::new(d);
        diffs.iter().for_each(|diff| rows.push(diff));
        Self::of_span_rows(rows, posed)
    }

    /// The program of the comparisons stored row after row in `data`, `d` numbers each, posed
    /// as `posed` and checked as [`Self::new`] checks.
    pub fn of_rows(d: usize, data: &[f64], posed: &[Posed]) -> Result<Self, IrlError> {
        if data.len() != posed.len() * d {
            return Err(IrlError::Posed { posed: posed.len(), comparisons: data.len() / d.max(1) });
        }
        Self::of_span_rows(SpanRows::from_dense(d, data), posed)
    }

    /// The program of `rows`, posed as `posed` and checked as [`Self::new`] checks; the rows are
    /// taken, not copied (a year's log poses hundreds of megabytes of them).
    pub fn of_span_rows(rows: SpanRows, posed: &[Posed]) -> Result<Self, IrlError> {
        if rows.len() != posed.len() {
            return Err(IrlError::Posed { posed: posed.len(), comparisons: rows.len() });
        }
        if posed.is_empty() {
            return Err(IrlError::Empty);
        }
        if let Some(row) = rows.first_not_finite() {
            return Err(IrlError::NotFinite { row });
        }
        let any_margin = posed.iter().any(|p| p.margin);
        Ok(Self {
            d: rows.d(),
            rows,
            margin: posed.iter().map(|p| p.margin || !any_margin).collect(),
            weight: posed.iter().map(|p| p.weight).collect(),
        })
    }

    /// The number of comparisons.
    pub fn len(&self) -> usize {
        self.margin.len()
    }

    /// Comparison `k`.
    pub fn row(&self, k: usize) -> Row<'_> {
        self.rows.row(k)
    }

    /// The comparisons as the cone program takes them (whole rows), and how each is posed.
    pub fn rows_posed(&self, rows: &[usize]) -> (Vec<Vec<f64>>, Vec<Posed>) {
        let posed = rows.iter().map(|&k| Posed { weight: self.weight[k], margin: self.margin[k] }).collect();
        (rows.iter().map(|&k| self.row(k).to_dense()).collect(), posed)
    }

    /// The same program with each comparison posed once. Identical rows posed alike are one row
    /// of their summed weight — exact in both forms (their slacks are equal at the optimum, and
    /// so are their dual shares' bounds, summed). In the hard form, of the rows on one ray from
    /// the origin (equal up to a positive scale) only the shortest held to the margin is kept:
    /// with t > 0, w·d ≥ t implies w·(λd) ≥ λt ≥ t for λ ≥ 1, and w·(λd) ≥ 0 for any λ > 0. In
    /// the soft form rows that are only scaled copies keep their own slacks and stay.
    /// Also returns, for each row of `self`, the row of the merged program that stands for it;
    /// `None` when no two rows merge (the program is its own, and is not copied).
    pub fn merged(&self, soft: bool) -> Option<(Self, Vec<usize>)> {
        let mut stands_for = Vec::with_capacity(self.len());
        // The key of a row. Soft: the exact bits and how it is posed. Hard: the ray. Rows are
        // found by the key's hash and told apart by the key itself, recomputed: keys kept whole
        // would be a second copy of every row.
        let key = |k: usize| -> Box<dyn Iterator<Item = u64> + '_> {
            if soft { Box::new(self.row(k).key()) } else { Box::new(ray(self.row(k))) }
        };
        let held = |k: usize| !soft || self.margin[k];
        let mut index: HashMap<(u64, bool), Vec<usize>, FixedState> = HashMap::default();
        // Each kept row: the row of `self` it is, how it is posed, its weight and squared length.
        let mut kept: Vec<(usize, bool, f64, f64)> = Vec::new();
        for k in 0..self.len() {
            let hashed = (hash_of(key(k)), held(k));
            let norm = self.row(k).norm_squared();
            let candidates = index.entry(hashed).or_default();
            match candidates.iter().copied().find(|&at| key(kept[at].0).eq(key(k))) {
                Some(at) => {
                    stands_for.push(at);
                    let (rep, margin, weight, shortest) = &mut kept[at];
                    *weight += self.weight[k];
                    // Hard form: a row held to the margin outranks a weak one, a shorter one a
                    // longer one.
                    let better =
                        !soft && ((self.margin[k] && !*margin) || (self.margin[k] == *margin && norm < *shortest));
                    if better {
                        (*rep, *margin, *shortest) = (k, self.margin[k], norm);
                    }
                }
                None => {
                    stands_for.push(kept.len());
                    candidates.push(kept.len());
                    kept.push((k, self.margin[k], self.weight[k], norm));
                }
            }
        }
        if kept.len() == self.len() {
            return None;
        }
        let mut rows = SpanRows::new(self.d);
        kept.iter().for_each(|&(rep, ..)| rows.push_row(self.row(rep)));
        let merged = Self {
            d: self.d,
            rows,
            margin: kept.iter().map(|k| k.1).collect(),
            weight: kept.iter().map(|k| k.2).collect(),
        };
        Some((merged, stands_for))
    }

    /// The bound u_k of each dual share: unbounded in the hard form, c_k / (ν Σ c) in the soft.
    /// `total_weight` is the whole program's Σ c (merging does not change it).
    pub fn upper(&self, soft: bool, total_weight: f64) -> Vec<f64> {
        self.weight.iter().map(|c| if soft { c / (SOFT_NU * total_weight) } else { f64::INFINITY }).collect()
    }

    /// Whether some comparison held to the margin is posed negated too: then w·d ≥ t and
    /// w·(−d) ≥ t (or ≥ 0) force t ≤ 0, the comparisons cannot be separated, and the hard form
    /// need not be solved to find out. (The occupant's "don't care" states pose exactly this: the
    /// door left open at a cue on one day and left closed at the same cue on another.)
    pub fn contradicted(&self) -> bool {
        // Rows by the hash of their bits, told apart by the bits.
        let mut rows: HashMap<u64, Vec<usize>, FixedState> = HashMap::default();
        (0..self.len()).for_each(|k| rows.entry(hash_of(self.row(k).key())).or_default().push(k));
        (0..self.len()).filter(|&k| self.margin[k]).any(|k| {
            let negated = || self.row(k).key_of(|v| -v);
            rows.get(&hash_of(negated())).is_some_and(|ks| ks.iter().any(|&j| self.row(j).key().eq(negated())))
        })
    }

    /// The soft form's margin for weights ω: the t that maximises t − Σ_k u_k max(0, t − ω·d_k)
    /// over the rows held to the margin. Its slope, 1 − Σ_{ω·d_k < t} u_k, falls by u_k at each
    /// ω·d_k; t is where it turns negative. Where it is 0 over an interval every t there is
    /// optimal, and the middle is taken (an interior-point solver lands inside it too).
    pub fn soft_margin_of(&self, weights: &[f64], upper: &[f64]) -> f64 {
        let mut values: Vec<(f64, f64)> =
            (0..self.len()).filter(|&k| self.margin[k]).map(|k| (self.row(k).dot(weights), upper[k])).collect();
        values.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut sum = 0.0;
        for (i, &(value, u)) in values.iter().enumerate() {
            sum += u;
            if sum >= 1.0 - 1e-12 {
                let flat = (sum - 1.0).abs() <= 1e-12;
                return match values.get(i + 1) {
                    Some(&(next, _)) if flat => 0.5 * (value + next),
                    _ => value,
                };
            }
        }
        values.last().map_or(0.0, |v| v.0)
    }

    /// The soft form's objective at (ω, t): t − Σ_k u_k ξ_k, each slack ξ_k the least it can be
    /// (t − ω·d_k for a row held to the margin, −ω·d_k for a weak one, if positive).
    pub fn soft_value(&self, weights: &[f64], margin: f64, upper: &[f64]) -> f64 {
        let slacks: f64 = (0..self.len())
            .map(|k| {
                let floor = if self.margin[k] { margin } else { 0.0 };
                upper[k] * (floor - self.row(k).dot(weights)).max(0.0)
            })
            .sum();
        margin - slacks
    }

    /// The rows among `rows` that (ω, t) does not satisfy: held to the margin and below t − tol,
    /// or held weakly and below −tol. In the soft form these are the rows that would need a
    /// slack they were not given.
    pub fn violated(&self, weights: &[f64], margin: f64, tol: f64, rows: impl Iterator<Item = usize>) -> Vec<usize> {
        rows.filter(|&k| {
            let floor = if self.margin[k] { margin } else { 0.0 };
            self.row(k).dot(weights) < floor - tol
        })
        .collect()
    }

    /// The largest squared length of a comparison: the scale of every dual gradient.
    pub fn scale(&self) -> f64 {
        (0..self.len()).map(|k| self.row(k).norm_squared()).fold(f64::MIN_POSITIVE, f64::max)
    }
}

/// A key shared by the rows on one ray from the origin: the row over its largest magnitude, each
/// value's mantissa rounded to 40 bits (rows a scale apart differ in the last bits after the
/// division; rows that differ by less than 10⁻¹² of their size would be taken as one). The zero
/// row is its own.
fn ray(row: Row<'_>) -> impl Iterator<Item = u64> + '_ {
    const DROP: u32 = 12;
    let largest = row.span().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = if largest == 0.0 { 1.0 } else { largest };
    // A scale keeps every zero a zero: the rows of one ray have one span.
    let header = [row.first() as u64, row.span().len() as u64];
    header.into_iter().chain(row.span().iter().map(move |v| {
        let bits = (v / scale + 0.0).to_bits();
        bits.wrapping_add(1 << (DROP - 1)) >> DROP
    }))
}

/// The hash of a key's values.
fn hash_of(values: impl Iterator<Item = u64>) -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut hasher = FixedState::default().build_hasher();
    values.for_each(|v| hasher.write_u64(v));
    hasher.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(rows: &[Vec<f64>], margin: &[bool]) -> Problem {
        let posed: Vec<Posed> = margin.iter().map(|&m| Posed { weight: 1.0, margin: m }).collect();
        Problem::new(rows, &posed).unwrap()
    }

    #[test]
    fn rows_on_one_ray_keep_the_shortest_held_to_the_margin_in_the_hard_form_only() {
        let p = problem(
            &[vec![2.0, 4.0], vec![1.0, 2.0], vec![3.0, 6.0], vec![1.0, 2.0], vec![0.0, 1.0]],
            &[true, true, false, true, true],
        );
        let (hard, stands_for) = p.merged(false).unwrap();
        assert_eq!(stands_for, vec![0, 0, 0, 0, 1]);
        assert_eq!(hard.len(), 2);
        assert_eq!(hard.row(0).to_dense(), vec![1.0, 2.0]);
        assert!(hard.margin[0]);
        // The soft form merges only the identical pair (their weights summed).
        let (soft, _) = p.merged(true).unwrap();
        assert_eq!(soft.len(), 4);
        assert_eq!(soft.weight, vec![1.0, 2.0, 1.0, 1.0]);
    }

    /// Rows are told apart by where their numbers are, not only by the numbers their spans hold:
    /// e₃ and e₁₉ of 40 columns both store (0, 0, 0, 1), from columns 0 and 16.
    #[test]
    fn rows_whose_spans_hold_the_same_numbers_at_other_columns_are_other_rows() {
        let unit = |c: usize| (0..40).map(|i| if i == c { 1.0 } else { 0.0 }).collect::<Vec<f64>>();
        let mut signed_zero = unit(3);
        signed_zero[1] = -0.0;
        let negated = |row: Vec<f64>| row.iter().map(|v| -v).collect::<Vec<f64>>();
        let p = problem(&[unit(3), unit(19), signed_zero.clone()], &[true; 3]);
        // e₃ and e₃ with a −0 are one row; e₁₉ is another, in either form.
        assert_eq!(p.merged(true).unwrap().1, vec![0, 1, 0]);
        assert_eq!(p.merged(false).unwrap().1, vec![0, 1, 0]);
        assert!(!p.contradicted());
        assert!(!problem(&[unit(3), negated(unit(19))], &[true; 2]).contradicted());
        assert!(problem(&[unit(3), negated(signed_zero)], &[true; 2]).contradicted());
    }

    #[test]
    fn the_soft_margin_is_where_the_slacks_bounds_add_up_to_one() {
        // Four rows held to the margin, bound 0.4 each; ω·d = 1, 2, 3, 4: 0.4 + 0.4 < 1, with the
        // third the sum passes 1, so t = 3 (by hand).
        let p = problem(&[vec![1.0], vec![2.0], vec![3.0], vec![4.0]], &[true; 4]);
        assert_eq!(p.soft_margin_of(&[1.0], &[0.4; 4]), 3.0);
        // Bound 0.5: the slope is 0 between the second and the third, the middle taken.
        assert_eq!(p.soft_margin_of(&[1.0], &[0.5; 4]), 2.5);
    }
}
