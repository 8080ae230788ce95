//! Comparisons stored by the columns they touch. A comparison changes one setting, so its row
//! is non-zero only in that setting's block of basis functions: a home of 20 objects has 2,950
//! functions and rows of about 150 non-zero numbers, which stored and multiplied whole cost a
//! year's learn 20 times the memory and the time. Each row keeps the span from its first
//! non-zero column (rounded down to a multiple of [`LANES`]) to its last.
//!
//! A row's products are the numbers the whole row would give, bit for bit: the span starts on a
//! lane boundary, so each product lands in the running sum it would have landed in, and the
//! columns left out would each have added a zero (x + 0 = x).

/// The running sums of a dot product: four vector registers of four, so that four additions are
/// in flight at once (with one register the sum waited on each addition's latency; the solvers'
/// descents are mostly dot products of rows of hundreds of numbers).
const LANES: usize = 16;

/// Rows of `d` numbers each, every row held as its span.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpanRows {
    d: usize,
    /// The spans' numbers, row after row.
    values: Vec<f64>,
    /// Row k's numbers are `values[ends[k − 1] .. ends[k]]` (from 0 for the first).
    ends: Vec<usize>,
    /// The column of row k's first stored number.
    firsts: Vec<u32>,
}

/// One row: its span's numbers and where they start.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    first: usize,
    values: &'a [f64],
    d: usize,
}

impl SpanRows {
    /// No rows, each of `d` numbers.
    pub fn new(d: usize) -> Self {
        Self { d, ..Self::default() }
    }

    /// The rows stored one after another in `dense`, `d` numbers each (a trailing part shorter
    /// than a row is ignored: the caller checks the length).
    pub fn from_dense(d: usize, dense: &[f64]) -> Self {
        let mut rows = Self::new(d);
        if d > 0 {
            dense.chunks_exact(d).for_each(|row| rows.push(row));
        }
        rows
    }

    /// The number of numbers in a row.
    pub fn d(&self) -> usize {
        self.d
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The numbers stored, over every row (a row's span, not its `d`).
    pub fn stored(&self) -> usize {
        self.values.len()
    }

    /// Appends a row of `d` numbers, keeping its span.
    ///
    /// # Panics
    /// If `row` is not `d` long, or `d` does not fit 32 bits.
    pub fn push(&mut self, row: &[f64]) {
        self.push_within(row, 0..row.len());
    }

    /// [`Self::push`] of a row known to be zero outside `within` (only that part is read).
    pub fn push_within(&mut self, row: &[f64], within: std::ops::Range<usize>) {
        assert_eq!(row.len(), self.d, "a row of {} numbers among rows of {}", row.len(), self.d);
        debug_assert!(row[..within.start].iter().chain(&row[within.end..]).all(|v| *v == 0.0));
        let part = &row[within.clone()];
        let nonzero = |v: &f64| *v != 0.0;
        let (first, end) = match (part.iter().position(nonzero), part.iter().rposition(nonzero)) {
            (Some(first), Some(last)) => (lane_start(within.start + first, self.d), within.start + last + 1),
            _ => (0, 0),
        };
        self.append(first, &row[first..end]);
    }

    /// Appends a row of other rows of the same `d`.
    pub fn push_row(&mut self, row: Row<'_>) {
        debug_assert_eq!(row.d, self.d);
        self.append(row.first, row.values);
    }

    /// Appends the row whose span is `values` from column `first`.
    fn append(&mut self, first: usize, values: &[f64]) {
        self.values.extend_from_slice(values);
        self.ends.push(self.values.len());
        self.firsts.push(u32::try_from(first).expect("a row's columns fit 32 bits"));
    }

    /// Takes the last row off.
    pub fn pop(&mut self) {
        if self.ends.pop().is_some() {
            self.firsts.pop();
            self.values.truncate(self.ends.last().copied().unwrap_or(0));
        }
    }

    /// Row `k`.
    pub fn row(&self, k: usize) -> Row<'_> {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        Row { first: self.firsts[k] as usize, values: &self.values[start..self.ends[k]], d: self.d }
    }

    /// The first row holding a number that is not finite.
    pub fn first_not_finite(&self) -> Option<usize> {
        let at = self.values.iter().position(|v| !v.is_finite())?;
        Some(self.ends.partition_point(|&end| end <= at))
    }
}

/// Where a span starting at column `first` of `d` is stored from: the lane boundary at or before
/// it, or itself in the last part of a row that fills no whole set of lanes (summed in order).
fn lane_start(first: usize, d: usize) -> usize {
    let lanes_end = d - d % LANES;
    if first >= lanes_end { first } else { first - first % LANES }
}

impl<'a> Row<'a> {
    /// The column its span starts at.
    pub fn first(&self) -> usize {
        self.first
    }

    /// The span's numbers. Rows equal but for the sign of zeros have equal spans: a span runs
    /// from the lane boundary before the first non-zero to the last.
    pub fn span(&self) -> &'a [f64] {
        self.values
    }

    /// The bits that tell rows apart: where the span starts, its length and its numbers, −0 as
    /// +0 (equal for rows equal but for the sign of zeros, and for those alone).
    pub fn key(self) -> impl Iterator<Item = u64> + 'a {
        self.key_of(|v| v)
    }

    /// [`Self::key`] of the row each number of which is `f` of this row's (`f(0)` must be 0, so
    /// that the row keeps its span).
    pub fn key_of(self, f: impl Fn(f64) -> f64 + 'a) -> impl Iterator<Item = u64> + 'a {
        let header = [self.first as u64, self.values.len() as u64];
        header.into_iter().chain(self.values.iter().map(move |v| (f(*v) + 0.0).to_bits()))
    }

    /// The row's product with a whole row `other` of `d` numbers: the product of the whole row, bit for bit.
    pub fn dot(&self, other: &[f64]) -> f64 {
        debug_assert_eq!(other.len(), self.d);
        span_dot(self.first, self.values, other)
    }

    /// `target += scale · row`, over the span (elsewhere the row adds nothing).
    pub fn add_to(&self, scale: f64, target: &mut [f64]) {
        for (t, v) in target[self.first..self.first + self.values.len()].iter_mut().zip(self.values) {
            *t += scale * v;
        }
    }

    /// The squared length.
    pub fn norm_squared(&self) -> f64 {
        aligned_dot(self.values, self.values, in_lanes(self.first, self.values.len(), self.d))
    }

    /// Every one of its `d` numbers, zeros outside the span included.
    pub fn values(self) -> impl Iterator<Item = f64> + 'a {
        let end = self.first + self.values.len();
        (0..self.d).map(move |c| if (self.first..end).contains(&c) { self.values[c - self.first] } else { 0.0 })
    }

    /// Writes the whole row into `out` (`d` long).
    pub fn write_to(&self, out: &mut [f64]) {
        out.fill(0.0);
        out[self.first..self.first + self.values.len()].copy_from_slice(self.values);
    }

    /// The whole row.
    pub fn to_dense(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.d];
        self.write_to(&mut out);
        out
    }
}

/// a·b for rows of equal length.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    span_dot(0, a, b)
}

/// The product of a row that is `values` from column `first` (zero elsewhere; `first` a lane
/// boundary unless past the last whole set of lanes) with the whole row `other`: the columns of
/// whole sets of lanes into sixteen running sums, the rest in order.
fn span_dot(first: usize, values: &[f64], other: &[f64]) -> f64 {
    aligned_dot(values, &other[first..first + values.len()], in_lanes(first, values.len(), other.len()))
}

/// How many of a span's `len` numbers from column `first` of `d` fall in whole sets of lanes.
fn in_lanes(first: usize, len: usize, d: usize) -> usize {
    let lanes_end = (d - d % LANES).max(first);
    (lanes_end - first).min(len)
}

/// a·b of two spans of one length starting on one lane boundary: the first `in_lanes` numbers
/// into the running sums, the rest in order.
fn aligned_dot(a: &[f64], b: &[f64], in_lanes: usize) -> f64 {
    let (a, a_rest) = a.split_at(in_lanes);
    let (b, b_rest) = b.split_at(in_lanes);
    let whole = in_lanes - in_lanes % LANES;
    let mut sums = [0.0; LANES];
    for (x, y) in a[..whole].chunks_exact(LANES).zip(b[..whole].chunks_exact(LANES)) {
        for i in 0..LANES {
            sums[i] += x[i] * y[i];
        }
    }
    for (i, (x, y)) in a[whole..].iter().zip(&b[whole..]).enumerate() {
        sums[i] += x * y;
    }
    let rest: f64 = a_rest.iter().zip(b_rest).map(|(x, y)| x * y).sum();
    reduce(sums, rest)
}

/// The running sums added pairwise, then the rest.
fn reduce(mut sums: [f64; LANES], rest: f64) -> f64 {
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            sums[i] += sums[i + width];
        }
    }
    sums[0] + rest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The product of whole rows as it was written before rows had spans: the reference.
    fn whole_dot(a: &[f64], b: &[f64]) -> f64 {
        let mut sums = [0.0; LANES];
        let (a16, a_rest) = a.split_at(a.len() - a.len() % LANES);
        let (b16, b_rest) = b.split_at(a16.len());
        for (x, y) in a16.chunks_exact(LANES).zip(b16.chunks_exact(LANES)) {
            for i in 0..LANES {
                sums[i] += x[i] * y[i];
            }
        }
        let rest: f64 = a_rest.iter().zip(b_rest).map(|(x, y)| x * y).sum();
        reduce(sums, rest)
    }

    /// Numbers from a fixed sequence (SplitMix64) in [−1, 1).
    fn numbers(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut x = *state;
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn a_rows_span_gives_the_whole_rows_products_bit_for_bit() {
        let mut state = 1;
        // Widths with and without a part past the last whole set of lanes; spans anywhere,
        // inside one set of lanes, across them, in the last part, and empty.
        for d in [1, 5, 16, 17, 40, 64, 100, 2950] {
            for (first, len) in [(0, d), (0, 1), (d / 2, 1), (d / 3, d / 3 + 1), (d - 1, 1), (d / 5, d - d / 5)] {
                let mut row = vec![0.0; d];
                for v in &mut row[first..(first + len).min(d)] {
                    *v = numbers(&mut state) * 1e3;
                }
                let other: Vec<f64> = (0..d).map(|_| numbers(&mut state)).collect();
                let rows = SpanRows::from_dense(d, &row);
                let span = rows.row(0);
                assert_eq!(span.dot(&other).to_bits(), whole_dot(&row, &other).to_bits(), "d {d}, span at {first}");
                assert_eq!(span.norm_squared().to_bits(), whole_dot(&row, &row).to_bits(), "d {d}, span at {first}");
                assert_eq!(span.to_dense(), row);
                assert!(span.values().eq(row.iter().copied()));
                let (mut added, mut whole) = (other.clone(), other.clone());
                span.add_to(0.37, &mut added);
                whole.iter_mut().zip(&row).for_each(|(t, v)| *t += 0.37 * v);
                assert_eq!(added, whole);
                // The span holds every non-zero and starts on a lane boundary (or in the last part).
                assert!(rows.stored() <= len + LANES);
            }
        }
    }

    #[test]
    fn a_zero_row_stores_nothing_and_rows_keep_their_order() {
        let mut rows = SpanRows::new(20);
        rows.push(&[0.0; 20]);
        let mut second = [0.0; 20];
        second[18] = 2.0;
        rows.push(&second);
        rows.push_row(rows.clone().row(1));
        assert_eq!(rows.len(), 3);
        assert_eq!(rows.stored(), 2);
        assert_eq!(rows.row(0).to_dense(), vec![0.0; 20]);
        assert_eq!(rows.row(2).to_dense(), second.to_vec());
        assert_eq!(rows.row(2).dot(&[1.0; 20]), 2.0);
        second[3] = f64::NAN;
        rows.push(&second);
        assert_eq!(rows.first_not_finite(), Some(3));
    }
}
