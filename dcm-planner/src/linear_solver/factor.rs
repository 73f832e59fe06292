//! Block `LDLᵀ` of a symmetric indefinite matrix: `P A Pᵀ = L D Lᵀ` with `L` unit lower
//! triangular by blocks and `D` block diagonal with 1×1 and 2×2 blocks fixed by the
//! [`Ordering`] (the matched pairs). Up-looking, one block row at a time (the scheme of
//! Davis's LDL, with blocks of one or two rows).
//!
//! The factor lives in two flat arrays, integers and reals, in exactly the layout that the
//! MA27 entry points store in Ipopt's `IW` and `A`: a [`FactorView`] reads it back from either.
//!
//! Written here rather than taken from a crate: faer's sparse `LDLᵀ` does not pivot (it can
//! only replace a tiny pivot by a regularisation of a given sign, which changes the matrix
//! and hides a singular one from Ipopt), and its `LBLᵀ` pivots only inside the supernodes
//! its own analysis forms, so a zero pivot that the ordering puts at a supernode boundary is
//! neither paired nor delayed. Ipopt needs the exact inertia and an honest "singular".

use super::dense;
use super::matrix::SymmetricMatrix;
use super::ordering::Ordering;

/// Marks an integer array written by [`Analysis::factorize_into`].
pub(crate) const MAGIC: i32 = 0x4C44_4C32;
pub(crate) const HEADER: usize = 8;

/// A factor in its flat layout (see the module doc).
#[cfg(test)]
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// Header, block starts, permutation, column pointers, row blocks, value offsets.
    pub ints: Vec<i32>,
    /// `D⁻¹` blocks (three numbers each) and `L`'s values.
    pub reals: Vec<f64>,
    /// Rows (not yet delayed) whose pivot let a column of `L` grow past `1/tolerance`, and
    /// the largest `|L|` among them.
    pub grown: Grown,
}

/// The rows whose column of `L` grew past `1/tolerance` in a factor, and how far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Grown {
    /// The rows, sorted.
    pub rows: Vec<usize>,
    /// The largest `|L|` in their columns (infinite for a NaN; 0 when there are none).
    pub largest: f64,
}

/// Why a factorization gave no factor.
#[derive(Debug, Clone, PartialEq)]
pub enum FactorError {
    /// These rows met a pivot too small in its place (or one whose column grows too much);
    /// eliminated after all others they may not.
    Delay(Vec<usize>),
    /// The matrix is singular to working precision: a zero pivot with no partner to take.
    Singular {
        /// Pivots found before the zero one (a lower bound on the rank).
        rank: usize,
    },
    /// The factor's sizes exceed 32-bit indices.
    TooLarge,
    /// No usable factor: the sparse attempts ran out, and a dense factorization of the whole
    /// matrix would cost more than it is allowed (a failure of this solver, not a property of
    /// the matrix).
    NoFactor,
    /// The solve's deadline passed during the factorization ([`super::deadline`]).
    DeadlinePassed,
    /// The factor needs more room than it was given.
    TooSmall {
        /// Integers needed.
        ints: usize,
        /// Reals needed.
        reals: usize,
    },
}

/// The integer and real lengths of a factor: header, block starts, permutation, column
/// pointers, row blocks, value offsets, then the dense block's permutation and pivot kinds;
/// `D⁻¹` blocks and `L`'s values, then the dense block's `L` and `D⁻¹`.
fn layout_len(n: usize, ns: usize, nnzb: usize, nval: usize, m: usize) -> (usize, usize) {
    (
        HEADER + 3 * (ns + 1) + n + nnzb + 2 * m,
        3 * ns + nval + m * m + 3 * m,
    )
}

/// A pivot is zero when it is below this fraction of the terms it was summed from (its
/// original entries and the updates of the rows before it): what is left is round-off.
/// Judged against its own row and updates, not the matrix's norm, because an interior-point
/// KKT matrix near its solution is legitimately scaled over 18 orders of magnitude.
const ZERO_PIVOT: f64 = 1e-13;
/// The smallest threshold honoured, whatever `CNTL(1)` asks. Ipopt passes 1e-8 (growth of
/// `L` up to 1e8 accepted, as MA27 accepts it) and raises it towards 1e-4 when its iterative
/// refinement finds the solves inaccurate; a threshold of 1e-6 everywhere would cost the
/// 567-node walk 205 ms instead of 116 ms in extra delays.
const GROWTH_TOLERANCE_FLOOR: f64 = 1e-10;

/// The permuted matrix by blocks and the structure of its factor: what
/// [`Analysis::factorize_into`] fills in.
#[derive(Debug, Clone)]
pub(crate) struct Analysis {
    n: usize,
    ns: usize,
    /// The first block of the trailing delayed rows (`ns` if none), and its position: these
    /// rows are factorized as one dense block with pivots chosen by their values.
    first_dense: usize,
    dense_start: usize,
    block_start: Vec<usize>,
    /// Each block's size (1 or 2), read at every update of a factorization.
    block_size: Vec<usize>,
    block_of: Vec<usize>,
    /// `[a, b, c]` of each diagonal block `[[a, b], [b, c]]` of the permuted matrix.
    d0: Vec<[f64; 3]>,
    /// Each block column's entries above its diagonal block: `(row position, column in the
    /// block, value)`.
    col_ptr: Vec<usize>,
    column: Vec<(usize, usize, f64)>,
    parent: Vec<usize>,
    l_ptr: Vec<usize>,
    l_off: Vec<usize>,
    /// Where the matrix's values went: each diagonal entry's block and place in `d0`, each
    /// off-diagonal entry's place in `column` or the block it couples ([`Analysis::fill`]).
    diagonal_slot: Vec<(usize, usize)>,
    entry_slot: Vec<EntrySlot>,
}

/// Where an off-diagonal entry of the matrix goes in an [`Analysis`].
#[derive(Debug, Clone, Copy)]
enum EntrySlot {
    /// Inside a 2×2 block: its coupling `b`.
    Coupling(usize),
    /// Above a diagonal block: this place of `column`.
    Column(usize),
}

const NONE: usize = usize::MAX;

impl Analysis {
    /// Permutes `matrix` into `ordering`'s blocks and finds the factor's structure (the
    /// elimination tree of the block graph and each block column's row blocks and values).
    pub fn new(matrix: &SymmetricMatrix, ordering: &Ordering) -> Self {
        let n = matrix.n();
        let perm = &ordering.perm;
        let mut position = vec![0usize; n];
        for (p, &r) in perm.iter().enumerate() {
            position[r] = p;
        }
        // Blocks in elimination order.
        let mut block_start: Vec<usize> = Vec::with_capacity(n + 1);
        let mut block_of = vec![0usize; n];
        let mut p = 0;
        while p < n {
            block_start.push(p);
            let size = if ordering.pair_start[p] { 2 } else { 1 };
            let block = block_start.len() - 1;
            block_of[p..p + size].fill(block);
            p += size;
        }
        let ns = block_start.len();
        block_start.push(n);
        // The delayed rows are the last ones (pairs are delayed whole).
        let mut dense_start = n;
        while dense_start > 0 && ordering.delayed[perm[dense_start - 1]] {
            dense_start -= 1;
        }
        let first_dense = if dense_start < n {
            block_of[dense_start]
        } else {
            ns
        };
        debug_assert!(dense_start == n || block_start[first_dense] == dense_start);
        // Delayed rows come last (`Ordering::delay` and `ordering::order` put them there), so
        // every row before the dense block is eliminated sparsely.
        debug_assert!(perm[..dense_start].iter().all(|&r| !ordering.delayed[r]));
        let size = |s: usize| block_start[s + 1] - block_start[s];

        // The permuted matrix by block column: entries above the diagonal block go to the
        // column's list; entries inside a block (the diagonal and a pair's coupling) to `d0`.
        let diagonal_slot: Vec<(usize, usize)> = (0..n)
            .map(|r| {
                let (q, s) = (position[r], block_of[position[r]]);
                (s, if q == block_start[s] { 0 } else { 2 })
            })
            .collect();
        let mut col_ptr = vec![0usize; ns + 1];
        let mut entry_slot = Vec::with_capacity(matrix.entries().len());
        let mut arrows: Vec<(usize, usize, usize)> = Vec::with_capacity(matrix.entries().len());
        for &(i, j, _) in matrix.entries() {
            let (pi, pj) = (position[i], position[j]);
            let (lo, hi) = if block_of[pi] <= block_of[pj] {
                (pi, pj)
            } else {
                (pj, pi)
            };
            let (bl, bh) = (block_of[lo], block_of[hi]);
            if bl == bh {
                entry_slot.push(EntrySlot::Coupling(bl));
            } else {
                entry_slot.push(EntrySlot::Column(arrows.len()));
                arrows.push((bh, lo, hi - block_start[bh]));
                col_ptr[bh + 1] += 1;
            }
        }
        for s in 0..ns {
            col_ptr[s + 1] += col_ptr[s];
        }
        // Each block column's entries in the matrix's order.
        let mut next = col_ptr.clone();
        let mut placed = vec![0usize; arrows.len()];
        let mut column = vec![(0usize, 0usize, 0.0f64); arrows.len()];
        for (a, (k, row, c)) in arrows.into_iter().enumerate() {
            placed[a] = next[k];
            column[next[k]] = (row, c, 0.0);
            next[k] += 1;
        }
        for slot in &mut entry_slot {
            if let EntrySlot::Column(a) = slot {
                *a = placed[*a];
            }
        }

        // Symbolic: elimination tree of the block graph and each block column's row-block and
        // value counts.
        let mut parent = vec![NONE; ns];
        let mut flag = vec![NONE; ns];
        let mut count = vec![0usize; ns];
        let mut values = vec![0usize; ns];
        for k in 0..ns {
            flag[k] = k;
            for &(row, _, _) in &column[col_ptr[k]..col_ptr[k + 1]] {
                let mut s = block_of[row];
                while flag[s] != k {
                    if parent[s] == NONE {
                        parent[s] = k;
                    }
                    // The dense block's columns have no sparse entries.
                    if s < first_dense {
                        count[s] += 1;
                        values[s] += size(k) * size(s);
                    }
                    flag[s] = k;
                    s = parent[s];
                }
            }
        }
        let mut l_ptr = vec![0usize; ns + 1];
        let mut l_off = vec![0usize; ns + 1];
        for s in 0..ns {
            l_ptr[s + 1] = l_ptr[s] + count[s];
            l_off[s + 1] = l_off[s] + values[s];
        }
        let block_size = (0..ns).map(size).collect();
        let mut analysis = Self {
            n,
            ns,
            first_dense,
            dense_start,
            block_start,
            block_size,
            block_of,
            d0: vec![[0.0f64; 3]; ns],
            col_ptr,
            column,
            parent,
            l_ptr,
            l_off,
            diagonal_slot,
            entry_slot,
        };
        analysis.fill(matrix);
        analysis
    }

    /// The heap bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        let usizes = self.block_start.capacity()
            + self.block_size.capacity()
            + self.block_of.capacity()
            + self.col_ptr.capacity()
            + self.parent.capacity()
            + self.l_ptr.capacity()
            + self.l_off.capacity();
        8 * usizes
            + 24 * (self.d0.capacity() + self.column.capacity())
            + 16 * self.diagonal_slot.capacity()
            + std::mem::size_of::<EntrySlot>() * self.entry_slot.capacity()
    }

    /// Takes the values of `matrix`, whose pattern is the one this analysis was made for
    /// (the structure stays: the next matrix of a solve under the same ordering needs no new
    /// analysis). Each value lands where [`Analysis::new`] puts it, summed in the same order.
    pub fn fill(&mut self, matrix: &SymmetricMatrix) {
        debug_assert_eq!(matrix.entries().len(), self.entry_slot.len());
        self.d0.fill([0.0; 3]);
        for (&(s, at), &v) in self.diagonal_slot.iter().zip(matrix.diagonal()) {
            self.d0[s][at] += v;
        }
        for (&slot, &(_, _, v)) in self.entry_slot.iter().zip(matrix.entries()) {
            match slot {
                EntrySlot::Coupling(s) => self.d0[s][1] += v,
                EntrySlot::Column(at) => self.column[at].2 = v,
            }
        }
    }

    /// The lengths of the factor's integer and real arrays.
    pub fn factor_len(&self) -> (usize, usize) {
        layout_len(
            self.n,
            self.ns,
            self.l_ptr[self.ns],
            self.l_off[self.ns],
            self.n - self.dense_start,
        )
    }

    /// Factorizes into the front of `ints` and `reals` (at least [`Analysis::factor_len`]
    /// long, else [`FactorError::TooSmall`] before any numeric work): the factor is built in
    /// place, so Ipopt's `IW` and `A` receive it without a copy or a fresh allocation per
    /// matrix (fresh pages were 17 % of a paper's plan solve). Returns the rows whose column
    /// of `L` grew past the limit. `pivot_tolerance` bounds the growth of `L`'s entries by
    /// `1/pivot_tolerance` (MA27's `CNTL(1)`); `scales` are the matrix's
    /// [`SymmetricMatrix::row_scales`]. On an error the arrays hold nothing usable.
    pub fn factorize_into(
        &self,
        ordering: &Ordering,
        pivot_tolerance: f64,
        scales: &[f64],
        ints: &mut [i32],
        reals: &mut [f64],
    ) -> Result<Grown, FactorError> {
        let (n_ints, n_reals) = self.factor_len();
        if ints.len() < n_ints || reals.len() < n_reals {
            return Err(FactorError::TooSmall {
                ints: n_ints,
                reals: n_reals,
            });
        }
        if i32::try_from(n_ints.max(n_reals)).is_err() {
            return Err(FactorError::TooLarge);
        }
        // No factor until this one is complete: the header is written last, and a failed
        // attempt must not leave an earlier factor's header over half-overwritten arrays.
        ints[0] = 0;
        let Self {
            n,
            ns,
            first_dense,
            dense_start,
            block_start,
            block_size,
            block_of,
            d0,
            col_ptr,
            column,
            parent,
            l_ptr,
            l_off,
            ..
        } = self;
        let (n, ns, first_dense, dense_start) = (*n, *ns, *first_dense, *dense_start);
        let m = n - dense_start;
        let perm = &ordering.perm;
        let (nnzb, nval) = (l_ptr[ns], l_off[ns]);
        // The integer layout: header, block starts, permutation, column pointers, row
        // blocks, value offsets; the reals: D⁻¹ blocks, then L. Every entry of `l_rows`,
        // `l_val` and `dinv` is written before it is read (a column's row blocks as they are
        // found, each block whole), so nothing needs clearing.
        let rows_at = HEADER + (ns + 1) + n + (ns + 1);
        let dense_ints_at = rows_at + nnzb + (ns + 1);
        let (ints_front, dense_ints) = ints.split_at_mut(dense_ints_at);
        let l_rows = &mut ints_front[rows_at..rows_at + nnzb];
        let (sparse_reals, dense_reals) = reals.split_at_mut(3 * ns + nval);
        let (dinv, l_val) = sparse_reals.split_at_mut(3 * ns);
        let mut schur = Schur::new(m, dense_start);
        // Numeric, one block row at a time.
        let mut fill = vec![0usize; ns]; // row blocks appended to each column so far
        let mut y = vec![0.0f64; 2 * n];
        let mut reach = Reach::new(ns);
        let growth_limit = 1.0 / pivot_tolerance.clamp(GROWTH_TOLERANCE_FLOOR, 0.5);
        // Rows whose column of L grew past the limit: the factor is still exact in exact
        // arithmetic, so it is kept unless the caller wants another try with them delayed.
        let mut grown: Vec<usize> = Vec::new();
        // Rows whose pivot was zero in its place.
        let mut bad: Vec<usize> = Vec::new();
        let mut negative = 0usize;
        let mut sweep = Sweep {
            block_start,
            bsize: block_size,
            l_ptr,
            l_off,
            perm,
            growth_limit,
            y: &mut y,
            l_rows,
            l_val,
            fill: &mut fill,
            grown: &mut grown,
            largest_growth: 0.0,
        };
        for k in 0..ns {
            let bk = block_size[k];
            let mut d = d0[k];
            // What each entry of the pivot block was summed from, in magnitude, and at least
            // its rows' largest original entry (round-off can also cancel inside the solve
            // that gives the updates, out of sight of these sums).
            let mut magnitude = d0[k].map(f64::abs);
            let pk = block_start[k];
            magnitude[0] = magnitude[0].max(scales[perm[pk]]);
            if bk == 2 {
                magnitude[2] = magnitude[2].max(scales[perm[pk + 1]]);
            }
            let entries = &column[col_ptr[k]..col_ptr[k + 1]];
            for &s in reach.scatter(k, entries, block_of, parent, sweep.y) {
                let bs = block_size[s];
                let ps = block_start[s];
                if s >= first_dense {
                    schur.take_row_block(sweep.y, (ps, bs), (pk, bk));
                    continue;
                }
                let block = Block {
                    s,
                    k,
                    dinv: *array::<3, _>(dinv, 3 * s),
                };
                let pivot = (&mut d, &mut magnitude);
                match (bs, bk) {
                    (1, 1) => sweep.eliminate::<1, 1>(block, pivot),
                    (1, _) => sweep.eliminate::<1, 2>(block, pivot),
                    (_, 1) => sweep.eliminate::<2, 1>(block, pivot),
                    _ => sweep.eliminate::<2, 2>(block, pivot),
                }
            }
            if k >= first_dense {
                // The dense block's diagonal block, pivoted later with the rest of it.
                schur.set_diagonal_block(pk, bk, d, magnitude);
                continue;
            }
            match invert_pivot(bk, d, magnitude) {
                Ok((inverse, negatives)) => {
                    dinv[3 * k..3 * k + 3].copy_from_slice(&inverse);
                    negative += negatives;
                }
                // A delayed row never gets here (it is in the dense block), so a bad pivot
                // is delayed, not singular. The factorization goes on with a stand-in pivot
                // to find every bad pivot in one pass; this factor is discarded.
                Err(stand_in) => {
                    dinv[3 * k..3 * k + 3].copy_from_slice(&stand_in);
                    bad.extend_from_slice(&perm[pk..pk + bk]);
                }
            }
        }

        let largest = sweep.largest_growth;
        if !bad.is_empty() {
            return Err(FactorError::Delay(bad));
        }
        if m > 0 {
            #[cfg(test)]
            super::DENSE_BLOCKS_MADE.with(|c| c.set(c.get() + 1));
            let (perm_d, kind_d) = dense_ints[..2 * m].split_at_mut(m);
            let (l_d, dinv_d) = dense_reals[..m * m + 3 * m].split_at_mut(m * m);
            let mut out = dense::DenseFactorMut {
                perm: perm_d,
                kind: kind_d,
                l: l_d,
                dinv: dinv_d,
            };
            let Schur {
                mut values,
                mut magnitude,
                ..
            } = schur;
            negative += dense::factorize(m, &mut values, &mut magnitude, ZERO_PIVOT, &mut out)
                .map_err(|e| match e {
                    dense::Stopped::Singular { rank } => FactorError::Singular {
                        rank: dense_start + rank,
                    },
                    dense::Stopped::DeadlinePassed => FactorError::DeadlinePassed,
                })?;
        }
        self.write_layout(ints_front, perm, negative);
        grown.sort_unstable();
        grown.dedup();
        Ok(Grown {
            rows: grown,
            largest,
        })
    }

    /// The integer layout's header (written last: it makes the factor valid), block starts,
    /// permutation, column pointers and value offsets, around the row blocks written in
    /// place. Sizes were checked against `i32` before.
    fn write_layout(&self, ints_front: &mut [i32], perm: &[usize], negative: usize) {
        let (n, ns) = (self.n, self.ns);
        let (nnzb, nval) = (self.l_ptr[ns], self.l_off[ns]);
        let mut at = HEADER;
        for part in [&self.block_start[..], perm, &self.l_ptr[..]] {
            for (slot, &v) in ints_front[at..at + part.len()].iter_mut().zip(part) {
                *slot = v as i32;
            }
            at += part.len();
        }
        at += nnzb; // the row blocks, written in place
        for (slot, &v) in ints_front[at..at + ns + 1].iter_mut().zip(&self.l_off) {
            *slot = v as i32;
        }
        let header = [
            MAGIC,
            n as i32,
            ns as i32,
            nnzb as i32,
            nval as i32,
            negative as i32,
            (n - self.dense_start) as i32,
            self.first_dense as i32,
        ];
        ints_front[..HEADER].copy_from_slice(&header);
    }
}

/// A pivot block's `D⁻¹` (three numbers) and its negative eigenvalues, or, when the pivot is
/// zero to round-off in its place (`magnitude`: what its entries were summed from), a
/// stand-in `D⁻¹` to go on with.
#[inline(always)]
fn invert_pivot(
    bk: usize,
    d: [f64; 3],
    magnitude: [f64; 3],
) -> Result<([f64; 3], usize), [f64; 3]> {
    if bk == 1 {
        let pivot = d[0];
        if pivot.is_nan() || pivot.abs() <= ZERO_PIVOT * magnitude[0].max(f64::MIN_POSITIVE) {
            return Err([1.0 / magnitude[0].max(1.0), 0.0, 0.0]);
        }
        return Ok(([1.0 / pivot, 0.0, 0.0], usize::from(pivot < 0.0)));
    }
    let (a, b, c) = (d[0], d[1], d[2]);
    let det = a * c - b * b;
    if !smaller_eigenvalue_is_above_round_off(a, b, c, magnitude) {
        let stand_in = 1.0 / magnitude[0].max(magnitude[2]).max(1.0);
        return Err([stand_in, 0.0, stand_in]);
    }
    let negatives = if det < 0.0 {
        1
    } else if a < 0.0 {
        2
    } else {
        0
    };
    Ok(([c / det, -b / det, a / det], negatives))
}

/// The row pattern of each block row: the blocks whose columns update it, found by walking
/// the elimination tree up from each entry (Davis's LDL), in topological order.
struct Reach {
    flag: Vec<usize>,
    pattern: Vec<usize>,
    stack: Vec<usize>,
}

impl Reach {
    fn new(ns: usize) -> Self {
        Self {
            flag: vec![NONE; ns],
            pattern: vec![0; ns],
            stack: vec![0; ns],
        }
    }

    /// Scatters block row `k`'s entries above its diagonal block (`(row position, column in
    /// the block, value)`) into `y` and returns the blocks of its row pattern, each before
    /// the ones it updates.
    #[inline(always)]
    fn scatter(
        &mut self,
        k: usize,
        entries: &[(usize, usize, f64)],
        block_of: &[usize],
        parent: &[usize],
        y: &mut [f64],
    ) -> &[usize] {
        let ns = self.pattern.len();
        let (flag, pattern, stack) = (
            &mut self.flag[..],
            &mut self.pattern[..],
            &mut self.stack[..],
        );
        let mut top = ns;
        flag[k] = k;
        for &(row, c, v) in entries {
            y[2 * row + c] += v;
            let mut s = block_of[row];
            let mut len = 0;
            while flag[s] != k {
                stack[len] = s;
                len += 1;
                flag[s] = k;
                s = parent[s];
            }
            while len > 0 {
                len -= 1;
                top -= 1;
                pattern[top] = stack[len];
            }
        }
        &pattern[top..ns]
    }
}

/// The Schur complement of the trailing dense block, by rows (`m × m`, its rows from
/// position `start`), and what its diagonal was summed from.
struct Schur {
    m: usize,
    start: usize,
    values: Vec<f64>,
    magnitude: Vec<f64>,
}

impl Schur {
    fn new(m: usize, start: usize) -> Self {
        Self {
            m,
            start,
            values: vec![0.0; m * m],
            magnitude: vec![0.0; m],
        }
    }

    /// A dense row block (at position `ps`, `bs` rows) of block row `k` (at `pk`, `bk`
    /// rows): what is left of `Y[s]` is the Schur complement's entry (every update to it
    /// came from sparse columns, which precede it); taken out of `y`, which is cleared.
    fn take_row_block(
        &mut self,
        y: &mut [f64],
        (ps, bs): (usize, usize),
        (pk, bk): (usize, usize),
    ) {
        let (m, start) = (self.m, self.start);
        for m_ in 0..bs {
            for c in 0..bk {
                let v = std::mem::take(&mut y[2 * (ps + m_) + c]);
                let (i, j) = (ps + m_ - start, pk + c - start);
                self.values[i * m + j] = v;
                self.values[j * m + i] = v;
            }
            y[2 * (ps + m_) + 1] = 0.0;
        }
    }

    /// The dense block's diagonal block at position `pk` (`bk` rows), pivoted later with the
    /// rest of it.
    fn set_diagonal_block(&mut self, pk: usize, bk: usize, d: [f64; 3], magnitude: [f64; 3]) {
        let (m, i) = (self.m, pk - self.start);
        self.values[i * m + i] = d[0];
        self.magnitude[i] = magnitude[0];
        if bk == 2 {
            self.values[(i + 1) * m + i + 1] = d[2];
            self.values[i * m + i + 1] = d[1];
            self.values[(i + 1) * m + i] = d[1];
            self.magnitude[i + 1] = magnitude[2];
        }
    }
}

/// What one block row's elimination reads and writes while it takes the update of each
/// column in its pattern ([`Sweep::eliminate`]): the structure, the scattered row `y`, and
/// the columns of `L` being filled.
struct Sweep<'a> {
    block_start: &'a [usize],
    bsize: &'a [usize],
    l_ptr: &'a [usize],
    l_off: &'a [usize],
    perm: &'a [usize],
    growth_limit: f64,
    y: &'a mut [f64],
    l_rows: &'a mut [i32],
    l_val: &'a mut [f64],
    /// Row blocks appended to each column so far.
    fill: &'a mut [usize],
    /// Rows whose column of `L` grew past the limit.
    grown: &'a mut Vec<usize>,
    /// The largest `|L|` of those rows' columns.
    largest_growth: f64,
}

/// Block row `k` taking the update of block column `s`, whose `D⁻¹` block is `dinv`.
#[derive(Clone, Copy)]
struct Block {
    s: usize,
    k: usize,
    dinv: [f64; 3],
}

/// `N` entries of `v` from `at`, as an array (one bounds check).
#[inline(always)]
fn array<const N: usize, T>(v: &[T], at: usize) -> &[T; N] {
    v[at..at + N].try_into().expect("a slice of N entries")
}

/// `N` entries of `v` from `at`, as a mutable array (one bounds check).
#[inline(always)]
fn array_mut<const N: usize, T>(v: &mut [T], at: usize) -> &mut [T; N] {
    (&mut v[at..at + N])
        .try_into()
        .expect("a slice of N entries")
}

impl Sweep<'_> {
    /// Row block `k` of column `s` (`BS` × `BK`, sizes of blocks `s` and `k`): takes `Y[s]`
    /// out of the scattered row, updates the row blocks of `Y` that column `s` reaches,
    /// stores `L_ks = Y[s]ᵀ D_s⁻¹` and subtracts `L_ks Y[s]` from the pivot block `d`
    /// (adding its size to `magnitude`). Written once for the four block sizes, which the
    /// compiler unrolls (the loops run over constants): the sums are the same, in the same
    /// order, as in a loop over the sizes at run time.
    #[inline(always)]
    fn eliminate<const BS: usize, const BK: usize>(
        &mut self,
        Block { s, k, dinv: di }: Block,
        (d, magnitude): (&mut [f64; 3], &mut [f64; 3]),
    ) {
        let Self {
            block_start,
            bsize,
            l_ptr,
            l_off,
            perm,
            growth_limit,
            ref mut y,
            ref mut l_rows,
            ref mut l_val,
            ref mut fill,
            ref mut grown,
            ref mut largest_growth,
        } = *self;
        let ps = block_start[s];
        // ys = Y[s] (BS × BK), then cleared.
        let mut ys = [[0.0f64; 2]; 2];
        let y_s = &mut y[2 * ps..2 * ps + 2 * BS];
        for (m, row) in ys.iter_mut().enumerate().take(BS) {
            for (c, v) in row.iter_mut().enumerate() {
                // Both columns are cleared; the second is zero for a 1×1 block k.
                let taken = std::mem::take(&mut y_s[2 * m + c]);
                if c < BK {
                    *v = taken;
                }
            }
        }
        // Y[t] -= L_ts · ys for the row blocks t of column s found so far: the hot loop of
        // a factorization, written out for the sizes of blocks s and k. In the 2×2 form a
        // 1×1 block's missing entries are zeros (ys is zero-padded, so `l₁ y₁ⱼ` is +0 for a
        // 1×1 s), and for a 1×1 k the second column of Y stays +0 and is never read; the
        // sums keep that form's order, so the factor is the 2×2 form's to the bit.
        let [[y00, y01], [y10, y11]] = ys;
        let mut off = l_off[s];
        let rows = &l_rows[l_ptr[s]..l_ptr[s] + fill[s]];
        // Each row block's slices taken once, as arrays: the updates index them without
        // further checks. A 1×1 block t has one row of Y (two columns) and of L_ts.
        match (BS, BK) {
            (1, 1) => {
                for &t in rows {
                    let (bt, at) = (bsize[t as usize], 2 * block_start[t as usize]);
                    if bt == 2 {
                        let [y0, _, y2] = array_mut::<3, _>(y, at);
                        let [l0, l1] = *array::<2, _>(l_val, off);
                        *y0 -= l0 * y00 + 0.0;
                        *y2 -= l1 * y00 + 0.0;
                    } else {
                        y[at] -= l_val[off] * y00 + 0.0;
                    }
                    off += bt;
                }
            }
            (1, _) => {
                for &t in rows {
                    let (bt, at) = (bsize[t as usize], 2 * block_start[t as usize]);
                    if bt == 2 {
                        let [y0, y1, y2, y3] = array_mut::<4, _>(y, at);
                        let [l0, l1] = *array::<2, _>(l_val, off);
                        *y0 -= l0 * y00 + 0.0;
                        *y1 -= l0 * y01 + 0.0;
                        *y2 -= l1 * y00 + 0.0;
                        *y3 -= l1 * y01 + 0.0;
                    } else {
                        let [y0, y1] = array_mut::<2, _>(y, at);
                        let l0 = l_val[off];
                        *y0 -= l0 * y00 + 0.0;
                        *y1 -= l0 * y01 + 0.0;
                    }
                    off += bt;
                }
            }
            (_, 1) => {
                for &t in rows {
                    let (bt, at) = (bsize[t as usize], 2 * block_start[t as usize]);
                    if bt == 2 {
                        let [y0, _, y2] = array_mut::<3, _>(y, at);
                        let [l0, l1, l2, l3] = *array::<4, _>(l_val, off);
                        *y0 -= l0 * y00 + l1 * y10;
                        *y2 -= l2 * y00 + l3 * y10;
                    } else {
                        let [l0, l1] = *array::<2, _>(l_val, off);
                        y[at] -= l0 * y00 + l1 * y10;
                    }
                    off += 2 * bt;
                }
            }
            _ => {
                for &t in rows {
                    let (bt, at) = (bsize[t as usize], 2 * block_start[t as usize]);
                    if bt == 2 {
                        let [y0, y1, y2, y3] = array_mut::<4, _>(y, at);
                        let [l0, l1, l2, l3] = *array::<4, _>(l_val, off);
                        *y0 -= l0 * y00 + l1 * y10;
                        *y1 -= l0 * y01 + l1 * y11;
                        *y2 -= l2 * y00 + l3 * y10;
                        *y3 -= l2 * y01 + l3 * y11;
                    } else {
                        let [y0, y1] = array_mut::<2, _>(y, at);
                        let [l0, l1] = *array::<2, _>(l_val, off);
                        *y0 -= l0 * y00 + l1 * y10;
                        *y1 -= l0 * y01 + l1 * y11;
                    }
                    off += 2 * bt;
                }
            }
        }
        // L_ks = ysᵀ D_s⁻¹ (BK × BS), and D_k -= L_ks · ys.
        let dm = [[di[0], di[1]], [di[1], di[2]]];
        let mut lks = [[0.0f64; 2]; 2];
        for c in 0..BK {
            for m in 0..BS {
                let mut acc = 0.0;
                for q in 0..BS {
                    acc += ys[q][c] * dm[q][m];
                }
                lks[c][m] = acc;
            }
        }
        // (Only sparse columns get here: no delayed row's.)
        if lks[..BK].iter().any(|row| {
            row[..BS]
                .iter()
                .any(|v| v.is_nan() || v.abs() > growth_limit)
        }) {
            grown.extend_from_slice(&perm[ps..ps + BS]);
            for v in lks[..BK].iter().flat_map(|row| &row[..BS]) {
                let size = if v.is_nan() { f64::INFINITY } else { v.abs() };
                *largest_growth = largest_growth.max(size);
            }
        }
        let mut upd = [[0.0f64; 2]; 2];
        for (c, row) in upd.iter_mut().enumerate().take(BK) {
            for (c2, v) in row.iter_mut().enumerate().take(BK) {
                for m in 0..BS {
                    *v += lks[c][m] * ys[m][c2];
                }
            }
        }
        d[0] -= upd[0][0];
        magnitude[0] += upd[0][0].abs();
        if BK == 2 {
            d[1] -= upd[0][1];
            d[2] -= upd[1][1];
            magnitude[1] += upd[0][1].abs();
            magnitude[2] += upd[1][1].abs();
        }
        let slot = l_ptr[s] + fill[s];
        l_rows[slot] = k as i32;
        let l_ks = &mut l_val[off..off + BK * BS];
        for c in 0..BK {
            for m in 0..BS {
                l_ks[c * BS + m] = lks[c][m];
            }
        }
        fill[s] += 1;
    }
}

/// Whether the smaller eigenvalue `λ₂` of `[[a, b], [b, c]]` stands above the round-off in
/// its entries (each at most `ZERO_PIVOT` times its `magnitude`). That round-off moves `λ₂`
/// by about `vᵀ δD v` for its unit eigenvector `v`, which is what it is compared with: a
/// block `[[1e9, 1], [1, −1e−9]]` (a KKT pair near an active bound) is sound, while
/// `[[9, 1e−16], [1e−16, 1e−32]]` left by cancellation is zero.
fn smaller_eigenvalue_is_above_round_off(a: f64, b: f64, c: f64, magnitude: [f64; 3]) -> bool {
    let det = a * c - b * b;
    let half_trace = 0.5 * (a + c);
    let radius = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let larger = if half_trace >= 0.0 {
        half_trace + radius
    } else {
        half_trace - radius
    };
    if !(det.is_finite() && larger.is_finite()) || larger == 0.0 {
        return false;
    }
    let smaller = det / larger;
    // Eigenvector of `smaller`: the better conditioned of (b, λ − a) and (λ − c, b).
    let (p, q) = ((b, smaller - a), (smaller - c, b));
    let (x, y) = if p.0 * p.0 + p.1 * p.1 >= q.0 * q.0 + q.1 * q.1 {
        p
    } else {
        q
    };
    let norm = (x * x + y * y).sqrt();
    let (x, y) = if norm > 0.0 {
        (x / norm, y / norm)
    } else {
        (1.0, 0.0)
    };
    let noise = magnitude[0] * x * x + 2.0 * magnitude[1] * (x * y).abs() + magnitude[2] * y * y;
    smaller.abs() > ZERO_PIVOT * noise.max(f64::MIN_POSITIVE)
}

/// A factor read from its flat arrays (owned by a [`Factor`] or by Ipopt).
#[derive(Debug, Clone, Copy)]
pub struct FactorView<'a> {
    n: usize,
    ns: usize,
    negative: usize,
    block_start: &'a [i32],
    perm: &'a [i32],
    l_ptr: &'a [i32],
    l_rows: &'a [i32],
    l_off: &'a [i32],
    dinv: &'a [f64],
    l_val: &'a [f64],
    /// The trailing dense block: its first block and position, and its factor.
    first_dense: usize,
    dense_start: usize,
    dense: dense::DenseFactor<'a>,
}

impl<'a> FactorView<'a> {
    /// Reads the layout; `None` if the arrays do not hold a factor of this solver.
    pub fn parse(ints: &'a [i32], reals: &'a [f64]) -> Option<Self> {
        if ints.len() < HEADER || ints[0] != MAGIC {
            return None;
        }
        let get = |i: usize| usize::try_from(ints[i]).ok();
        let (n, ns, nnzb, nval, negative) = (get(1)?, get(2)?, get(3)?, get(4)?, get(5)?);
        let (m, first_dense) = (get(6)?, get(7)?);
        let dense_start = n.checked_sub(m)?;
        let mut at = HEADER;
        let mut take = |len: usize| -> Option<&'a [i32]> {
            let s = ints.get(at..at.checked_add(len)?)?;
            at += len;
            Some(s)
        };
        let block_start = take(ns + 1)?;
        let perm = take(n)?;
        let l_ptr = take(ns + 1)?;
        let l_rows = take(nnzb)?;
        let l_off = take(ns + 1)?;
        let dense_perm = take(m)?;
        let dense_kind = take(m)?;
        let dinv = reals.get(..3 * ns)?;
        let l_val = reals.get(3 * ns..3 * ns + nval)?;
        let dense_at = 3 * ns + nval;
        let dense = dense::DenseFactor {
            perm: dense_perm,
            kind: dense_kind,
            l: reals.get(dense_at..dense_at.checked_add(m.checked_mul(m)?)?)?,
            dinv: reals.get(dense_at + m * m..dense_at + m * m + 3 * m)?,
        };
        let dense_ok = first_dense <= ns
            && usize::try_from(*block_start.get(first_dense)?).ok()? == dense_start
            && dense
                .perm
                .iter()
                .all(|&p| usize::try_from(p).is_ok_and(|p| p < m));
        if !dense_ok {
            return None;
        }
        Some(Self {
            n,
            ns,
            negative,
            block_start,
            perm,
            l_ptr,
            l_rows,
            l_off,
            dinv,
            l_val,
            first_dense,
            dense_start,
            dense,
        })
    }

    /// The lengths of the integer and real arrays of the factor whose header (its first
    /// [`HEADER`] integers) is `header`, or `None` if it is not one.
    pub(crate) fn lengths(header: &[i32]) -> Option<(usize, usize)> {
        if header.len() < HEADER || header[0] != MAGIC {
            return None;
        }
        let get = |i: usize| usize::try_from(header[i]).ok();
        let (n, ns, nnzb, nval, m) = (get(1)?, get(2)?, get(3)?, get(4)?, get(6)?);
        // Sizes are below i32::MAX each (checked when the factor was written), so the sums
        // cannot overflow a 64-bit usize; a corrupt header is refused by its size.
        let big = i32::MAX as usize;
        if n > big || ns > big || nnzb > big || nval > big || m > n {
            return None;
        }
        Some(layout_len(n, ns, nnzb, nval, m))
    }

    /// The order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Negative eigenvalues of the matrix (Sylvester: those of `D`).
    pub fn negative_eigenvalues(&self) -> usize {
        self.negative
    }

    /// The work a solve needs: `n` entries, and the dense block's rows again.
    pub fn work_len(&self) -> usize {
        2 * self.n - self.dense_start
    }

    /// Solves `A x = rhs` in place; `work` has at least `n` entries, and no allocation is
    /// made when it has [`FactorView::work_len`].
    pub fn solve(&self, rhs: &mut [f64], work: &mut [f64]) {
        let u = |v: i32| v as usize;
        let n = self.n;
        let (z, dense_work) = work.split_at_mut(n);
        for (zp, &r) in z.iter_mut().zip(self.perm) {
            *zp = rhs[u(r)];
        }
        let size = |s: usize| u(self.block_start[s + 1]) - u(self.block_start[s]);
        // Forward: z_t -= L_ts z_s. Written out per block size (the hot loop of a solve);
        // each sum is formed as `0 + l₀z₀ + l₁z₁`, term by term, as a loop over the block
        // would, so the results are those of the plain loop to the bit.
        for s in 0..self.ns {
            let ps = u(self.block_start[s]);
            let rows = &self.l_rows[u(self.l_ptr[s])..u(self.l_ptr[s + 1])];
            let mut off = u(self.l_off[s]);
            // A row block's start and end read at once, its entries of z and L as arrays.
            if size(s) == 1 {
                let z0 = z[ps];
                for &t in rows {
                    let [pt, end] = *array::<2, _>(self.block_start, u(t));
                    if end - pt == 2 {
                        let [zt0, zt1] = array_mut::<2, _>(z, u(pt));
                        let [l0, l1] = *array::<2, _>(self.l_val, off);
                        *zt0 -= 0.0 + l0 * z0;
                        *zt1 -= 0.0 + l1 * z0;
                        off += 2;
                    } else {
                        z[u(pt)] -= 0.0 + self.l_val[off] * z0;
                        off += 1;
                    }
                }
            } else {
                let (z0, z1) = (z[ps], z[ps + 1]);
                for &t in rows {
                    let [pt, end] = *array::<2, _>(self.block_start, u(t));
                    if end - pt == 2 {
                        let [zt0, zt1] = array_mut::<2, _>(z, u(pt));
                        let [l0, l1, l2, l3] = *array::<4, _>(self.l_val, off);
                        *zt0 -= 0.0 + l0 * z0 + l1 * z1;
                        *zt1 -= 0.0 + l2 * z0 + l3 * z1;
                        off += 4;
                    } else {
                        let [l0, l1] = *array::<2, _>(self.l_val, off);
                        z[u(pt)] -= 0.0 + l0 * z0 + l1 * z1;
                        off += 2;
                    }
                }
            }
        }
        // Diagonal: z_s = D_s⁻¹ z_s, then the dense block solved whole.
        for s in 0..self.first_dense {
            let ps = u(self.block_start[s]);
            let d = &self.dinv[3 * s..3 * s + 3];
            if size(s) == 1 {
                z[ps] *= d[0];
            } else {
                let (a, b) = (z[ps], z[ps + 1]);
                z[ps] = d[0] * a + d[1] * b;
                z[ps + 1] = d[1] * a + d[2] * b;
            }
        }
        let m = n - self.dense_start;
        if m > 0 {
            let z = &mut z[self.dense_start..];
            match dense_work.get_mut(..m) {
                Some(w) => self.dense.solve(z, w),
                None => self.dense.solve(z, &mut vec![0.0; m]),
            }
        }
        // Backward: z_s -= Σ_t L_tsᵀ z_t, per block size as above (same sums, same order).
        for s in (0..self.ns).rev() {
            let ps = u(self.block_start[s]);
            let rows = &self.l_rows[u(self.l_ptr[s])..u(self.l_ptr[s + 1])];
            let mut off = u(self.l_off[s]);
            if size(s) == 1 {
                let mut acc = 0.0f64;
                for &t in rows {
                    let [pt, end] = *array::<2, _>(self.block_start, u(t));
                    if end - pt == 2 {
                        let [zt0, zt1] = *array::<2, _>(z, u(pt));
                        let [l0, l1] = *array::<2, _>(self.l_val, off);
                        acc += l0 * zt0;
                        acc += l1 * zt1;
                        off += 2;
                    } else {
                        acc += self.l_val[off] * z[u(pt)];
                        off += 1;
                    }
                }
                z[ps] -= acc;
            } else {
                let (mut acc0, mut acc1) = (0.0f64, 0.0f64);
                for &t in rows {
                    let [pt, end] = *array::<2, _>(self.block_start, u(t));
                    if end - pt == 2 {
                        let [zt0, zt1] = *array::<2, _>(z, u(pt));
                        let [l0, l1, l2, l3] = *array::<4, _>(self.l_val, off);
                        acc0 += l0 * zt0;
                        acc1 += l1 * zt0;
                        acc0 += l2 * zt1;
                        acc1 += l3 * zt1;
                        off += 4;
                    } else {
                        let [l0, l1] = *array::<2, _>(self.l_val, off);
                        let zt = z[u(pt)];
                        acc0 += l0 * zt;
                        acc1 += l1 * zt;
                        off += 2;
                    }
                }
                z[ps] -= acc0;
                z[ps + 1] -= acc1;
            }
        }
        for (zp, &r) in z.iter().zip(self.perm) {
            rhs[u(r)] = *zp;
        }
    }
}

#[cfg(test)]
impl Factor {
    /// This factor's view.
    pub fn view(&self) -> FactorView<'_> {
        FactorView::parse(&self.ints, &self.reals).expect("a factor parses")
    }
}
