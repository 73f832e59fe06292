//! Dense symmetric indefinite `LDLᵀ` with Bunch–Kaufman pivoting (1×1 and 2×2 pivots chosen
//! among all remaining rows), for the trailing block of rows that the sparse factorization
//! delayed: those rows met a pivot that was bad where the ordering put it, so among them the
//! pivots must be chosen by their values, not by a fixed pairing.
//!
//! Written here rather than taken from faer: the factor must be written into (and later read
//! from) the flat arrays Ipopt owns, `IW` and `A`, with no allocation of its own layout, and
//! must report an exact inertia and an honest "singular" judged against the magnitudes the
//! entries were summed from. The algorithm is LAPACK's `dsytf2` (Bunch and Kaufman, 1977).

/// Bunch–Kaufman's `α = (1 + √17)/8`, which bounds the growth of the entries.
const ALPHA: f64 = 0.640_388_203_202_208_4;

/// What a position of the dense factor is.
pub(crate) const ONE_BY_ONE: i32 = 0;
/// The first of a 2×2 pivot's two positions.
pub(crate) const PAIR_FIRST: i32 = 1;
/// The second of a 2×2 pivot's two positions.
pub(crate) const PAIR_SECOND: i32 = 2;

/// The dense factor `P S Pᵀ = L D Lᵀ` of an `m × m` block, in the caller's arrays.
pub(crate) struct DenseFactorMut<'a> {
    /// `perm[j]`: the block's row at pivot position `j`.
    pub perm: &'a mut [i32],
    /// [`ONE_BY_ONE`], [`PAIR_FIRST`] or [`PAIR_SECOND`] per position.
    pub kind: &'a mut [i32],
    /// `L` by columns, `m × m` (unit diagonal and upper part not read).
    pub l: &'a mut [f64],
    /// `D⁻¹` per pivot, `[a, b, c]` of `[[a, b], [b, c]]` at its first position.
    pub dinv: &'a mut [f64],
}

/// Why the block has no factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stopped {
    /// A column is zero up to round-off.
    Singular {
        /// Pivots found before it.
        rank: usize,
    },
    /// The solve's deadline passed ([`super::deadline`]).
    DeadlinePassed,
}

/// Multiply-adds of the updates between two looks at the solve's deadline: a few
/// milliseconds of work, against 25 ns for a look at the clock.
const OPERATIONS_PER_DEADLINE_CHECK: usize = 1 << 22;

/// The multiply-adds of factorizing an `m × m` block (`m³/3`, each update made once per
/// pair of rows and mirrored).
pub(crate) fn operations(m: usize) -> f64 {
    let m = m as f64;
    m * m * m / 3.0
}

/// Factorizes the symmetric `s` (`m × m`, by rows, both triangles; overwritten) into `out`.
/// `magnitude[i]` is what row `i`'s diagonal was summed from: a column whose largest entry
/// is below `zero_pivot` times it (updates here included) is zero up to round-off, and the
/// block singular. Returns the number of negative eigenvalues. The solve's deadline is
/// checked every [`OPERATIONS_PER_DEADLINE_CHECK`] operations.
pub(crate) fn factorize(
    m: usize,
    s: &mut [f64],
    magnitude: &mut [f64],
    zero_pivot: f64,
    out: &mut DenseFactorMut<'_>,
) -> Result<usize, Stopped> {
    let mut perm: Vec<usize> = (0..m).collect();
    let at = |i: usize, j: usize| i * m + j;
    let mut negative = 0;
    let mut k = 0;
    let mut since_check = 0usize;
    while k < m {
        // The update of pivot k costs about (m − k)²/2 multiply-adds.
        since_check += (m - k) * (m - k) / 2;
        if since_check >= OPERATIONS_PER_DEADLINE_CHECK {
            since_check = 0;
            if super::deadline::passed() {
                return Err(Stopped::DeadlinePassed);
            }
        }
        let absakk = s[at(k, k)].abs();
        let (imax, colmax) = (k + 1..m)
            .map(|i| (i, s[at(i, k)].abs()))
            .fold((k, 0.0), |best, c| if c.1 > best.1 { c } else { best });
        let noise = zero_pivot * magnitude[k].max(f64::MIN_POSITIVE);
        // Written so that a NaN is singular too.
        if absakk.max(colmax).is_nan() || absakk.max(colmax) <= noise {
            return Err(Stopped::Singular { rank: k });
        }
        // Which pivot, and which row to bring to position k (and k + 1 for a pair).
        let (size, kp) = if absakk >= ALPHA * colmax {
            (1, k)
        } else {
            let rowmax = (k..m)
                .filter(|&j| j != imax)
                .map(|j| s[at(imax, j)].abs())
                .fold(0.0, f64::max);
            if absakk * rowmax >= ALPHA * colmax * colmax {
                (1, k)
            } else if s[at(imax, imax)].abs() >= ALPHA * rowmax {
                (1, imax)
            } else {
                (2, imax)
            }
        };
        let target = k + size - 1;
        if kp != target {
            swap_symmetric(s, m, target, kp);
            perm.swap(target, kp);
            magnitude.swap(target, kp);
            // The rows of L's columns computed so far move with them.
            for column in out.l.chunks_exact_mut(m).take(k) {
                column.swap(target, kp);
            }
        }
        if size == 1 {
            let d = s[at(k, k)];
            if d.is_nan() || d.abs() <= noise {
                return Err(Stopped::Singular { rank: k });
            }
            negative += usize::from(d < 0.0);
            out.dinv[3 * k..3 * k + 3].copy_from_slice(&[1.0 / d, 0.0, 0.0]);
            out.kind[k] = ONE_BY_ONE;
            for i in k + 1..m {
                let lik = s[at(i, k)] / d;
                for j in k + 1..=i {
                    let update = lik * s[at(j, k)];
                    s[at(i, j)] -= update;
                    s[at(j, i)] = s[at(i, j)];
                }
                magnitude[i] += (lik * s[at(i, k)]).abs();
                out.l[at(k, i)] = lik;
            }
        } else {
            let (a, b, c) = (s[at(k, k)], s[at(k + 1, k)], s[at(k + 1, k + 1)]);
            let det = a * c - b * b;
            // Bunch–Kaufman's choice makes |det| > (1 − α²) b², with |b| the column's largest entry.
            if !det.is_finite() || det.abs() <= zero_pivot * b * b {
                return Err(Stopped::Singular { rank: k });
            }
            negative += if det < 0.0 {
                1
            } else if a < 0.0 {
                2
            } else {
                0
            };
            let inv = [c / det, -b / det, a / det];
            out.dinv[3 * k..3 * k + 3].copy_from_slice(&inv);
            out.dinv[3 * (k + 1)..3 * (k + 1) + 3].fill(0.0);
            out.kind[k] = PAIR_FIRST;
            out.kind[k + 1] = PAIR_SECOND;
            out.l[at(k, k + 1)] = 0.0;
            for i in k + 2..m {
                let (x, y) = (s[at(i, k)], s[at(i, k + 1)]);
                let l0 = x * inv[0] + y * inv[1];
                let l1 = x * inv[1] + y * inv[2];
                for j in k + 2..=i {
                    let update = l0 * s[at(j, k)] + l1 * s[at(j, k + 1)];
                    s[at(i, j)] -= update;
                    s[at(j, i)] = s[at(i, j)];
                }
                magnitude[i] += (l0 * x + l1 * y).abs();
                out.l[at(k, i)] = l0;
                out.l[at(k + 1, i)] = l1;
            }
        }
        k += size;
    }
    for (slot, &p) in out.perm.iter_mut().zip(&perm) {
        *slot = p as i32;
    }
    Ok(negative)
}

/// Swaps rows and columns `p` and `q` of the symmetric `m × m` matrix `s` (by rows).
fn swap_symmetric(s: &mut [f64], m: usize, p: usize, q: usize) {
    for j in 0..m {
        s.swap(p * m + j, q * m + j);
    }
    for i in 0..m {
        s.swap(i * m + p, i * m + q);
    }
}

/// The dense factor read back.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DenseFactor<'a> {
    pub perm: &'a [i32],
    pub kind: &'a [i32],
    pub l: &'a [f64],
    pub dinv: &'a [f64],
}

impl DenseFactor<'_> {
    /// Solves `S x = z` in place; `w` has `m` entries of work.
    pub(crate) fn solve(&self, z: &mut [f64], w: &mut [f64]) {
        let m = self.perm.len();
        for (wj, &p) in w.iter_mut().zip(self.perm) {
            *wj = z[p as usize];
        }
        // L is stored with column k at l[k*m ..], entries below the diagonal.
        for k in 0..m {
            let wk = w[k];
            let column = &self.l[k * m..(k + 1) * m];
            for i in k + 1..m {
                w[i] -= column[i] * wk;
            }
        }
        let mut k = 0;
        while k < m {
            let d = &self.dinv[3 * k..3 * k + 3];
            if self.kind[k] == PAIR_FIRST {
                let (a, b) = (w[k], w[k + 1]);
                w[k] = d[0] * a + d[1] * b;
                w[k + 1] = d[1] * a + d[2] * b;
                k += 2;
            } else {
                w[k] *= d[0];
                k += 1;
            }
        }
        for k in (0..m).rev() {
            let column = &self.l[k * m..(k + 1) * m];
            let acc: f64 = (k + 1..m).map(|i| column[i] * w[i]).sum();
            w[k] -= acc;
        }
        for (wj, &p) in w.iter().zip(self.perm) {
            z[p as usize] = *wj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(m: usize, dense: &[f64]) -> Result<(usize, Vec<f64>), Stopped> {
        let mut s = dense.to_vec();
        let mut magnitude: Vec<f64> = (0..m)
            .map(|i| (0..m).map(|j| dense[i * m + j].abs()).fold(0.0, f64::max))
            .collect();
        let (mut perm, mut kind) = (vec![0; m], vec![0; m]);
        let (mut l, mut dinv) = (vec![0.0; m * m], vec![0.0; 3 * m]);
        let mut out = DenseFactorMut {
            perm: &mut perm,
            kind: &mut kind,
            l: &mut l,
            dinv: &mut dinv,
        };
        let negative = factorize(m, &mut s, &mut magnitude, 1e-13, &mut out)?;
        let factor = DenseFactor {
            perm: &perm,
            kind: &kind,
            l: &l,
            dinv: &dinv,
        };
        let b: Vec<f64> = (0..m).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        factor.solve(&mut x, &mut vec![0.0; m]);
        let residual = (0..m)
            .map(|i| ((0..m).map(|j| dense[i * m + j] * x[j]).sum::<f64>() - b[i]).abs())
            .fold(0.0, f64::max);
        assert!(residual < 1e-12, "residual {residual}");
        Ok((negative, x))
    }

    #[test]
    fn a_zero_diagonal_needs_a_two_by_two_pivot() {
        // [[0, 1], [1, 0]]: eigenvalues ±1, every 1×1 pivot is zero.
        assert_eq!(run(2, &[0.0, 1.0, 1.0, 0.0]).unwrap().0, 1);
        // An all-zero diagonal with exact cancellation after the first pivot.
        let m = [0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0];
        assert_eq!(run(3, &m).unwrap().0, 2); // eigenvalues 2, −1, −1
    }

    #[test]
    fn the_deadline_stops_the_block_within_a_few_million_operations() {
        use super::super::deadline::{CHECKS_MADE, inject_after_checks};
        // 600 rows: 3.6e7 operations, a look at the deadline every 4.2e6.
        let m = 600;
        let mut x = 1u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..=i {
                let v = next();
                a[i * m + j] = v;
                a[j * m + i] = v;
            }
        }
        let factorize = |a: &[f64]| {
            let mut s = a.to_vec();
            let mut magnitude = vec![1.0; m];
            let (mut perm, mut kind) = (vec![0; m], vec![0; m]);
            let (mut l, mut dinv) = (vec![0.0; m * m], vec![0.0; 3 * m]);
            let mut out = DenseFactorMut {
                perm: &mut perm,
                kind: &mut kind,
                l: &mut l,
                dinv: &mut dinv,
            };
            factorize(m, &mut s, &mut magnitude, 1e-13, &mut out)
        };
        let counted = |checks: usize| {
            inject_after_checks(checks);
            let before = CHECKS_MADE.get();
            let (result, passed) = super::super::during_solve(None, || factorize(&a));
            (result, passed, CHECKS_MADE.get() - before)
        };
        let (result, passed, all) = counted(usize::MAX);
        assert!(result.is_ok() && !passed);
        assert!(all >= 4, "{all} checks");
        // Passed at the third look: stopped there, not at the end.
        let (result, passed, made) = counted(2);
        assert_eq!(result.unwrap_err(), Stopped::DeadlinePassed);
        assert!(passed);
        assert_eq!(made, 3);
    }

    #[test]
    fn singular_blocks_are_singular() {
        assert_eq!(
            run(2, &[1.0, 1.0, 1.0, 1.0]).unwrap_err(),
            Stopped::Singular { rank: 1 }
        );
        assert_eq!(
            run(2, &[0.0; 4]).unwrap_err(),
            Stopped::Singular { rank: 0 }
        );
    }
}
