//! The working rows' Gram matrix, kept in buffers that grow and shrink in place: the rows
//! themselves packed side by side, their products, and the last join's block of products. A year's learn joins
//! and drops thousands of rows over forty rounds; fresh matrices each round (and rows that
//! each grew on their own) had the kernel zeroing pages for a third of its time.

use std::cell::RefCell;
use std::ops::Index;

use nalgebra::{DMatrix, DMatrixView};

use super::super::problem::Problem;

/// `self[a][b]` = d_a·d_b over the working rows, in the order they joined.
pub(super) struct Gram {
    /// Rows held.
    n: usize,
    /// Entries from one row of products to the next (≥ n).
    stride: usize,
    /// Row a's products at `products[a * stride..a * stride + n]`.
    products: Vec<f64>,
    /// The rows' comparisons, row a at `rows[a * d..(a + 1) * d]`.
    rows: Vec<f64>,
    d: usize,
    /// The last join's products, kept for the next.
    buffer: Vec<f64>,
}

/// A dropped matrix's buffers, which the next one on the thread starts from.
struct Spare {
    stride: usize,
    products: Vec<f64>,
    rows: Vec<f64>,
    buffer: Vec<f64>,
}

thread_local! {
    /// The largest buffers a Gram matrix on this thread left. A learn solves several programs
    /// one after another on each thread; each would otherwise grow its matrix again from
    /// nothing, a copy of the whole at each growth (and, before the allocator kept freed memory,
    /// pages zeroed anew by the kernel: a year's learn spent more time there than in the solver). Every entry read is written first (rows and
    /// columns beyond `n` are never read), so what a buffer held before does not matter.
    static SPARE: RefCell<Option<Spare>> = const { RefCell::new(None) };
}

impl Gram {
    pub(super) fn new(d: usize) -> Self {
        let Spare { stride, products, mut rows, buffer } = SPARE.with_borrow_mut(Option::take).unwrap_or(Spare {
            stride: 0,
            products: Vec::new(),
            rows: Vec::new(),
            buffer: Vec::new(),
        });
        rows.clear();
        Self { n: 0, stride, products, rows, d, buffer }
    }

    /// Rows of `problem` join, their products with every row held found by one blocked matrix
    /// product (row by row, each new row would stream all the held rows through the cache).
    pub(super) fn join(&mut self, problem: &Problem, joining: &[usize]) {
        // A few hundred at a time: the start's support joins at once, thousands of rows whose
        // block and products, copied whole, were fresh pages as large as the matrix itself.
        const AT_ONCE: usize = 256;
        self.make_room(self.n + joining.len());
        joining.chunks(AT_ONCE).for_each(|block| self.join_block(problem, block));
    }

    /// Room for `n` rows of products, grown by half at least (so that rows joining one round at
    /// a time copy the matrix a few times, not every round).
    fn make_room(&mut self, n: usize) {
        if n > self.stride {
            let (before, stride) = (self.n, n.max(self.stride + self.stride / 2));
            let mut products = vec![0.0; stride * stride];
            for a in 0..before {
                products[a * stride..a * stride + before].copy_from_slice(&self.products[a * self.stride..][..before]);
            }
            (self.products, self.stride) = (products, stride);
        }
    }

    fn join_block(&mut self, problem: &Problem, joining: &[usize]) {
        let (d, before, joined) = (self.d, self.n, joining.len());
        for &r in joining {
            let at = self.rows.len();
            self.rows.resize(at + d, 0.0);
            problem.row(r).write_to(&mut self.rows[at..]);
        }
        let n = before + joined;
        // The new rows' block (joined × d) times every row held read as columns (`rows` is d × n
        // column-major): column a of the product is row a against each new row. Only plain
        // column-major operands: nalgebra 0.35's path for small sizes (gemv, then axcpy) walks a
        // strided view's slice by its length and ran past its end here.
        let all = DMatrixView::from_slice(&self.rows, d, n);
        let new = DMatrix::from_fn(joined, d, |b, c| self.rows[(before + b) * d + c]);
        let mut buffer = std::mem::take(&mut self.buffer);
        buffer.clear();
        buffer.resize(joined * n, 0.0);
        let mut products = DMatrix::from_vec(joined, n, buffer);
        products.gemm(1.0, &new, &all, 0.0);
        let stride = self.stride;
        for (a, column) in products.column_iter().enumerate() {
            self.products[a * stride + before..][..joined].copy_from_slice(column.as_slice());
        }
        // The new rows' products with the rows held before them, by symmetry, in tiles (a
        // column read whole would touch a cache line per entry).
        const TILE: usize = 64;
        for b0 in (before..n).step_by(TILE) {
            for a0 in (0..before).step_by(TILE) {
                for b in b0..(b0 + TILE).min(n) {
                    for a in a0..(a0 + TILE).min(before) {
                        self.products[b * stride + a] = self.products[a * stride + b];
                    }
                }
            }
        }
        self.buffer = products.data.into();
        self.n = n;
    }

    /// Keeps the rows whose `keep` is true, in order.
    pub(super) fn retain(&mut self, keep: &[bool]) {
        let (d, stride) = (self.d, self.stride);
        let kept: Vec<usize> = (0..self.n).filter(|&a| keep[a]).collect();
        for (to, &from) in kept.iter().enumerate() {
            self.rows.copy_within(from * d..(from + 1) * d, to * d);
            for (column, &b) in kept.iter().enumerate() {
                self.products[to * stride + column] = self.products[from * stride + b];
            }
        }
        self.n = kept.len();
        self.rows.truncate(self.n * d);
    }
}

impl Drop for Gram {
    fn drop(&mut self) {
        let products = std::mem::take(&mut self.products);
        let (rows, buffer) = (std::mem::take(&mut self.rows), std::mem::take(&mut self.buffer));
        SPARE.with_borrow_mut(|spare| {
            if spare.as_ref().is_none_or(|s| s.products.len() <= products.len()) {
                *spare = Some(Spare { stride: self.stride, products, rows, buffer });
            }
        });
    }
}

impl Index<usize> for Gram {
    type Output = [f64];

    fn index(&self, a: usize) -> &[f64] {
        debug_assert!(a < self.n, "row {a} of {}", self.n);
        &self.products[a * self.stride..a * self.stride + self.n]
    }
}
