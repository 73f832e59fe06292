//! The native sparse `LDLᵀ` alone: residuals and inertia against dense eigenvalues on random
//! KKT matrices, singular matrices reported singular, zero pivots that only the ordering
//! causes, and MA27's calling convention through the entry points Ipopt calls. In the crate,
//! since the solver's internals are not public.

use crate::linear_solver::{self, FactorError, Ordering, SymmetricMatrix, ma27};
use nalgebra::DMatrix;

/// A small deterministic generator (xorshift64*), so every run sees the same matrices.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// `[H + Σ, Jᵀ; J, −δI]` as triplets: `H` sparse and indefinite, `J` with `nc` rows, each
/// entry in a random triangle and some split into duplicates.
fn kkt(rng: &mut Rng, nv: usize, nc: usize, delta: f64) -> (usize, Vec<(usize, usize, f64)>) {
    let n = nv + nc;
    let mut logical: Vec<(usize, usize, f64)> = Vec::new();
    for i in 0..nv {
        logical.push((i, i, rng.range(-1.0, 3.0)));
        for _ in 0..2 {
            let j = rng.below(nv);
            if j != i {
                logical.push((i, j, rng.range(-1.0, 1.0)));
            }
        }
    }
    for c in 0..nc {
        let row = nv + c;
        for _ in 0..3 {
            logical.push((row, rng.below(nv), rng.range(-2.0, 2.0)));
        }
        logical.push((row, row, -delta));
    }
    let mut triplets = Vec::new();
    for (i, j, v) in logical {
        let (r, c) = if rng.uniform() < 0.5 { (i, j) } else { (j, i) };
        if rng.uniform() < 0.2 {
            let part = rng.range(-1.0, 1.0);
            triplets.push((r, c, part));
            triplets.push((c, r, v - part));
        } else {
            triplets.push((r, c, v));
        }
    }
    (n, triplets)
}

fn dense(n: usize, triplets: &[(usize, usize, f64)]) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(n, n);
    for &(r, c, v) in triplets {
        a[(r, c)] += v;
        if r != c {
            a[(c, r)] += v;
        }
    }
    a
}

/// Normwise relative residual `‖Ax − b‖∞ / (‖A‖∞‖x‖∞ + ‖b‖∞)`.
fn residual(a: &DMatrix<f64>, x: &[f64], b: &[f64]) -> f64 {
    let xv = nalgebra::DVector::from_column_slice(x);
    let r = a * &xv - nalgebra::DVector::from_column_slice(b);
    let norm_a = (0..a.nrows())
        .map(|i| a.row(i).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    r.amax() / (norm_a * xv.amax() + b.iter().fold(0.0f64, |m, v| m.max(v.abs())))
}

fn negatives(a: &DMatrix<f64>) -> (usize, f64) {
    let eig = a.clone().symmetric_eigen().eigenvalues;
    let smallest = eig.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    (eig.iter().filter(|v| **v < 0.0).count(), smallest)
}

#[test]
fn random_kkt_matrices_solve_with_the_dense_inertia() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut checked, mut near_singular) = (0, 0);
    for (nv, nc) in [
        (3, 1),
        (6, 2),
        (10, 4),
        (20, 9),
        (40, 17),
        (80, 30),
        (150, 70),
    ] {
        for delta in [0.0, 1e-8, 1e-3] {
            for _ in 0..4 {
                let (n, triplets) = kkt(&mut rng, nv, nc, delta);
                let a = dense(n, &triplets);
                let (neg, smallest) = negatives(&a);
                let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
                // Only a matrix singular to working precision may fail; the others must give
                // their inertia and a small residual at Ipopt's first threshold and at the
                // one its first `IncreaseQuality` gives.
                if smallest < 1e-9 * a.amax() {
                    near_singular += 1;
                    continue;
                }
                let mut ordering = linear_solver::pattern_ordering(&matrix);
                for tolerance in [1e-8, 1e-6] {
                    let mut order = linear_solver::pattern_ordering(&matrix);
                    let factor = linear_solver::factorize(&matrix, &mut order, tolerance)
                        .unwrap_or_else(|e| {
                            panic!("{nv}+{nc}, δ {delta}, {tolerance}: {e:?}, |λ| ≥ {smallest}")
                        });
                    assert_eq!(
                        factor.view().negative_eigenvalues(),
                        neg,
                        "{nv}+{nc}, δ {delta}, {tolerance}"
                    );
                    let b: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                    let mut x = b.clone();
                    factor.view().solve(&mut x, &mut vec![0.0; n]);
                    let res = residual(&a, &x, &b);
                    let bound = if tolerance == 1e-8 { 1e-8 } else { 1e-10 };
                    assert!(
                        res <= bound,
                        "{nv}+{nc}, δ {delta}, {tolerance}: residual {res:e}"
                    );
                    ordering = order;
                }
                if delta == 0.0 {
                    assert!(
                        ordering.pair_start.iter().any(|p| *p),
                        "zero diagonals were paired"
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 80, "{checked} matrices checked");
    assert!(
        near_singular <= checked / 10,
        "{near_singular} near-singular"
    );
}

/// A random symmetric integer matrix of order `n`, entries in `-2..=2`; with `kkt`, its last
/// `n/3` rows have a zero diagonal block (a KKT matrix's constraint rows, `δ = 0`).
fn integer_matrix(rng: &mut Rng, n: usize, kkt: bool) -> Vec<(usize, usize, f64)> {
    let constraints = if kkt { n / 3 } else { 0 };
    let mut triplets = Vec::new();
    for i in 0..n {
        for j in 0..=i {
            let zero_block = i >= n - constraints && j >= n - constraints;
            let v = rng.below(5) as f64 - 2.0;
            if v != 0.0 && !zero_block && rng.below(3) > 0 {
                triplets.push((i, j, v));
            }
        }
    }
    triplets
}

#[test]
fn nonsingular_integer_matrices_are_never_called_singular() {
    // Exact cancellation everywhere: integer entries make zero pivots exactly zero, in any
    // order, in the sparse part and among the delayed rows alike. det ≠ 0 is exact here
    // (|det| ≥ 1 for a nonsingular integer matrix).
    let mut rng = Rng(0xD1CE);
    let mut checked = 0;
    for n in 2..=9 {
        for kkt in [false, true] {
            for _ in 0..800 {
                let triplets = integer_matrix(&mut rng, n, kkt);
                let a = dense(n, &triplets);
                if a.determinant().abs() < 0.5 {
                    continue;
                }
                let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
                for tolerance in [1e-8, 1e-6, 1e-2, 0.5] {
                    let mut ordering = linear_solver::pattern_ordering(&matrix);
                    let factor = linear_solver::factorize(&matrix, &mut ordering, tolerance)
                        .unwrap_or_else(|e| panic!("{e:?} at {tolerance} for {a}"));
                    assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0, "{a}");
                    let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
                    let mut x = b.clone();
                    factor.view().solve(&mut x, &mut vec![0.0; n]);
                    let res = residual(&a, &x, &b);
                    assert!(res <= 1e-9, "residual {res:e} at {tolerance} for {a}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 8000, "{checked} matrices");
}

#[test]
fn a_six_by_six_integer_matrix_once_called_singular_is_solved() {
    // Found by the test above: the solver before pivoting among its delayed rows called
    // this one singular at Ipopt's threshold (392 of 10137 such matrices, at some threshold).
    let triplets = [
        (1, 1, 2.0),
        (2, 1, 2.0),
        (3, 0, 2.0),
        (3, 3, 2.0),
        (4, 1, 2.0),
        (4, 3, -1.0),
        (5, 0, -1.0),
        (5, 3, -1.0),
    ];
    let a = dense(6, &triplets);
    assert!(
        a.determinant().abs() > 0.5,
        "nonsingular: det {}",
        a.determinant()
    );
    let matrix = SymmetricMatrix::from_triplets(6, triplets.iter().copied());
    for tolerance in [1e-8, 1e-6, 1e-4, 0.5] {
        let mut ordering = linear_solver::pattern_ordering(&matrix);
        let factor = linear_solver::factorize(&matrix, &mut ordering, tolerance).unwrap();
        assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0);
        let b = [1.0, -2.0, 3.0, -4.0, 5.0, -6.0];
        let mut x = b;
        factor.view().solve(&mut x, &mut [0.0; 6]);
        assert!(residual(&a, &x, &b) < 1e-13, "{x:?}");
    }
}

#[test]
fn singular_matrices_are_reported_singular() {
    let mut rng = Rng(7);
    for (nv, nc) in [(6, 2), (20, 8), (60, 25)] {
        let (n, mut triplets) = kkt(&mut rng, nv, nc, 0.0);
        // The last constraint repeats the first one: J loses rank.
        let last = n - 1;
        triplets.retain(|&(r, c, _)| !(r == last || c == last) || (r == last && c == last));
        let first: Vec<_> = triplets
            .iter()
            .filter(|&&(r, c, _)| (r == nv) != (c == nv) && r.min(c) < nv)
            .map(|&(r, c, v)| (if r == nv { c } else { r }, v))
            .collect();
        for (j, v) in first {
            triplets.push((last, j, v));
        }
        let a = dense(n, &triplets);
        assert!(negatives(&a).1 < 1e-10, "the test matrix is singular");
        let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
        let mut ordering = linear_solver::pattern_ordering(&matrix);
        let got = linear_solver::factorize(&matrix, &mut ordering, 1e-8);
        assert!(
            matches!(got, Err(FactorError::Singular { .. })),
            "{nv}+{nc}: {:?}",
            got.map(|f| f.view().negative_eigenvalues())
        );
    }
    // A zero row and column.
    let matrix =
        SymmetricMatrix::from_triplets(3, [(0, 0, 1.0), (2, 2, 1.0), (0, 2, 0.5)].into_iter());
    let mut ordering = linear_solver::pattern_ordering(&matrix);
    assert!(matches!(
        linear_solver::factorize(&matrix, &mut ordering, 1e-8),
        Err(FactorError::Singular { .. })
    ));
}

#[test]
fn a_zero_pivot_that_only_the_order_causes_is_paired_not_reported() {
    // [[1, 1, 0], [1, 1, 1], [0, 1, 1]] is nonsingular (det −1), but in the natural order the
    // second pivot is 1 − 1·1 = 0 exactly.
    let triplets = [
        (0, 0, 1.0),
        (1, 0, 1.0),
        (1, 1, 1.0),
        (2, 1, 1.0),
        (2, 2, 1.0),
    ];
    let matrix = SymmetricMatrix::from_triplets(3, triplets.iter().copied());
    let mut ordering = Ordering {
        perm: vec![0, 1, 2],
        pair_start: vec![false; 3],
        forced: vec![false; 3],
        delayed: vec![false; 3],
    };
    let factor = linear_solver::factorize(&matrix, &mut ordering, 1e-8).expect("nonsingular");
    assert!(ordering.delayed[1], "the row was delayed");
    let a = dense(3, &triplets);
    assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0);
    let b = [1.0, 2.0, 3.0];
    let mut x = b;
    factor.view().solve(&mut x, &mut [0.0; 3]);
    assert!(residual(&a, &x, &b) < 1e-15, "{x:?}");
    // A constraint row ordered before its variables: [[0, 2], [2, 5]], row 0 first.
    let matrix = SymmetricMatrix::from_triplets(2, [(0, 1, 2.0), (1, 1, 5.0)].into_iter());
    let mut ordering = Ordering {
        perm: vec![0, 1],
        pair_start: vec![false; 2],
        forced: vec![false; 2],
        delayed: vec![false; 2],
    };
    let factor = linear_solver::factorize(&matrix, &mut ordering, 1e-8).unwrap();
    let mut x = [1.0, 0.0];
    factor.view().solve(&mut x, &mut [0.0; 2]);
    // x = A⁻¹ e₀ = [−5/4, 1/2].
    assert!(
        (x[0] + 1.25).abs() < 1e-15 && (x[1] - 0.5).abs() < 1e-15,
        "{x:?}"
    );
    assert_eq!(factor.view().negative_eigenvalues(), 1);
}

/// Runs the three MA27 calls as Ipopt's `Ma27TSolverInterface` does, with 1-based indices.
struct Ma27Run {
    info_ad: [i32; 20],
    info_bd: [i32; 20],
    solution: Vec<f64>,
}

/// What Ipopt's uninitialised arrays may hold.
const GARBAGE_INT: i32 = 0x4C44_4C32; // the factor's own MAGIC, the worst garbage there is

fn ma27_run(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    values: &[f64],
    rhs: &[f64],
    liw_factor: f64,
    la_factor: f64,
) -> Ma27Run {
    ma27_run_inner(n, irn, icn, values, rhs, (liw_factor, la_factor), None)
}

/// [`ma27_run`] with Ipopt's default room and `ikeep` written into `IKEEP` after the
/// analysis (as a caller with an order of its own would).
fn ma27_run_from(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    values: &[f64],
    rhs: &[f64],
    ikeep: &[i32],
) -> Ma27Run {
    ma27_run_inner(n, irn, icn, values, rhs, (5.0, 5.0), Some(ikeep))
}

fn ma27_run_inner(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    values: &[f64],
    rhs: &[f64],
    (liw_factor, la_factor): (f64, f64),
    order: Option<&[i32]>,
) -> Ma27Run {
    let mut nz = irn.len() as i32;
    let (mut irn, mut icn) = (irn.to_vec(), icn.to_vec());
    let mut icntl = [0i32; 30];
    let mut cntl = [0.0f64; 5];
    let mut n_ = n;
    // SAFETY: the arrays have MA27's documented lengths.
    unsafe { ma27::ma27id(icntl.as_mut_ptr(), cntl.as_mut_ptr()) };
    cntl[0] = 1e-8;
    // Every array the entry points write comes filled with garbage, as Ipopt's `new` leaves
    // them: nothing may depend on what they held.
    let mut liw = 2 * (2 * nz + 3 * n + 1);
    let mut iw = vec![GARBAGE_INT; liw as usize];
    let mut ikeep = vec![GARBAGE_INT; 3 * n as usize];
    let mut iw1 = vec![GARBAGE_INT; 2 * n as usize];
    let (mut nsteps, mut iflag, mut ops) = (0, 0, 0.0);
    let mut info_ad = [GARBAGE_INT; 20];
    // SAFETY: as Ipopt calls it, lengths as MA27AD documents.
    unsafe {
        ma27::ma27ad(
            &mut n_,
            &mut nz,
            irn.as_mut_ptr(),
            icn.as_mut_ptr(),
            iw.as_mut_ptr(),
            &mut liw,
            ikeep.as_mut_ptr(),
            iw1.as_mut_ptr(),
            &mut nsteps,
            &mut iflag,
            icntl.as_mut_ptr(),
            cntl.as_mut_ptr(),
            info_ad.as_mut_ptr(),
            &mut ops,
        )
    };
    if let Some(order) = order {
        ikeep.copy_from_slice(order);
    }
    let mut info_bd = [GARBAGE_INT; 20];
    let mut liw = ((info_ad[5] as f64) * liw_factor) as i32;
    let mut la = (nz).max(((info_ad[4] as f64) * la_factor) as i32);
    let mut maxfrt = 0;
    let mut a;
    loop {
        iw = vec![GARBAGE_INT; liw.max(1) as usize];
        a = vec![f64::NAN; la as usize];
        a[..values.len()].copy_from_slice(values);
        // SAFETY: as above, lengths LA and LIW.
        unsafe {
            ma27::ma27bd(
                &mut n_,
                &mut nz,
                irn.as_mut_ptr(),
                icn.as_mut_ptr(),
                a.as_mut_ptr(),
                &mut la,
                iw.as_mut_ptr(),
                &mut liw,
                ikeep.as_mut_ptr(),
                &mut nsteps,
                &mut maxfrt,
                iw1.as_mut_ptr(),
                icntl.as_mut_ptr(),
                cntl.as_mut_ptr(),
                info_bd.as_mut_ptr(),
            )
        };
        match info_bd[0] {
            // Ipopt's answer: more memory, and again.
            -3 => liw = 2 * info_bd[1],
            -4 => la = 2 * info_bd[1],
            _ => break,
        }
    }
    let mut solution = rhs.to_vec();
    if info_bd[0] == 0 {
        let mut w = vec![f64::NAN; maxfrt as usize];
        let mut iw1 = vec![0i32; nsteps as usize];
        // SAFETY: as MA27CD documents: W of MAXFRT, IW1 of NSTEPS, RHS of N.
        unsafe {
            ma27::ma27cd(
                &mut n_,
                a.as_mut_ptr(),
                &mut la,
                iw.as_mut_ptr(),
                &mut liw,
                w.as_mut_ptr(),
                &mut maxfrt,
                solution.as_mut_ptr(),
                iw1.as_mut_ptr(),
                &mut nsteps,
                icntl.as_mut_ptr(),
                cntl.as_mut_ptr(),
            )
        };
    }
    Ma27Run {
        info_ad,
        info_bd,
        solution,
    }
}

#[test]
fn the_ma27_calling_convention_holds() {
    let mut rng = Rng(42);
    let (n, triplets) = kkt(&mut rng, 30, 12, 0.0);
    let a = dense(n, &triplets);
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    let values: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    // Generous memory, then too little of each: -3/-4 answered, and the same solution.
    let roomy = ma27_run(n as i32, &irn, &icn, &values, &b, 5.0, 5.0);
    assert_eq!((roomy.info_ad[0], roomy.info_bd[0]), (0, 0));
    assert_eq!(roomy.info_bd[14] as usize, negatives(&a).0);
    assert!(residual(&a, &roomy.solution, &b) <= 1e-12);
    for (liw_factor, la_factor) in [(0.01, 5.0), (5.0, 0.01), (0.01, 0.01)] {
        let tight = ma27_run(n as i32, &irn, &icn, &values, &b, liw_factor, la_factor);
        assert_eq!(tight.info_bd[0], 0);
        assert_eq!(
            tight.solution, roomy.solution,
            "bit for bit after more memory"
        );
    }
    // An index out of range is flagged by the analysis and ignored.
    let (mut irn2, mut icn2, mut values2) = (irn.clone(), icn.clone(), values.clone());
    irn2.push(n as i32 + 5);
    icn2.push(1);
    values2.push(1e3);
    let flagged = ma27_run(n as i32, &irn2, &icn2, &values2, &b, 5.0, 5.0);
    assert_eq!((flagged.info_ad[0], flagged.info_ad[1]), (1, 1));
    assert_eq!(flagged.solution, roomy.solution);
    // A singular matrix: INFO(1) = 3.
    let singular = ma27_run(
        2,
        &[1, 2, 1],
        &[1, 2, 2],
        &[1.0, 1.0, 1.0],
        &[1.0, 1.0],
        5.0,
        5.0,
    );
    assert_eq!(singular.info_bd[0], 3);
    // N < 1 and NZ < 0 are MA27's -1 and -2.
    assert_eq!(ma27_run(0, &[], &[], &[], &[], 5.0, 5.0).info_ad[0], -1);
}

/// `blocks` copies of `[[1, 1, 0], [1, 1 + ε, 1], [0, 1, 1]]` on the diagonal: in the
/// natural order each middle pivot is about `ε`, so the entry of `L` below it is `1/ε`.
fn growing_blocks_by(blocks: usize, epsilon: f64) -> Vec<(usize, usize, f64)> {
    (0..blocks)
        .flat_map(|b| {
            let o = 3 * b;
            [
                (o, o, 1.0),
                (o + 1, o, 1.0),
                (o + 1, o + 1, 1.0 + epsilon),
                (o + 2, o + 1, 1.0),
                (o + 2, o + 2, 1.0),
            ]
        })
        .collect()
}

/// [`growing_blocks_by`] with `ε = 1e-10`: `L` grows to 1e10, under the cap.
fn growing_blocks(blocks: usize) -> Vec<(usize, usize, f64)> {
    growing_blocks_by(blocks, 1e-10)
}

/// The natural order of `n` rows, nothing paired or delayed.
fn natural(n: usize) -> Ordering {
    Ordering {
        perm: (0..n).collect(),
        pair_start: vec![false; n],
        forced: vec![false; n],
        delayed: vec![false; n],
    }
}

#[test]
fn many_grown_rows_are_kept_at_the_first_threshold_and_delayed_when_ipopt_asks_for_more() {
    for (blocks, tolerance, delays) in [
        // 40 grown rows at Ipopt's first threshold: the factor as it is, nothing delayed.
        (40, 1e-8, false),
        // The same matrix once Ipopt has raised the threshold: the rows are delayed.
        (40, 1e-6, true),
        // Few grown rows: delayed even at the first threshold (cheap, and more accurate).
        (4, 1e-8, true),
    ] {
        let triplets = growing_blocks(blocks);
        let n = 3 * blocks;
        let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
        let mut ordering = natural(n);
        let factor = linear_solver::factorize(&matrix, &mut ordering, tolerance).unwrap();
        let delayed = ordering.delayed.iter().filter(|d| **d).count();
        assert_eq!(
            delayed > 0,
            delays,
            "{blocks} blocks at {tolerance:e}: {delayed} delayed"
        );
        assert_eq!(
            factor.grown.rows.is_empty(),
            delays,
            "{blocks} blocks at {tolerance:e}"
        );
        // Exact inertia either way; the kept factor loses digits to its growth (1e10 here),
        // which Ipopt's iterative refinement recovers or answers by raising the threshold.
        let a = dense(n, &triplets);
        assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0);
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        factor.view().solve(&mut x, &mut vec![0.0; n]);
        let r = residual(&a, &x, &b);
        let bound = if delays { 1e-14 } else { 1e-9 };
        assert!(
            r < bound,
            "{blocks} blocks at {tolerance:e}: residual {r:e}"
        );
    }
}

/// `run`'s result and how much it added to one of this thread's counters.
fn counted<R>(
    counter: &'static std::thread::LocalKey<std::cell::Cell<usize>>,
    run: impl FnOnce() -> R,
) -> (R, usize) {
    let before = counter.with(|c| c.get());
    let result = run();
    (result, counter.with(|c| c.get()) - before)
}

/// Orderings made by `run` on this thread.
fn orderings_made<R>(run: impl FnOnce() -> R) -> (R, usize) {
    counted(&linear_solver::ORDERINGS_MADE, run)
}

#[test]
fn a_memory_hands_a_pattern_met_before_its_last_ordering_and_any_hint_still_solves() {
    use linear_solver::{PatternMemory, with_memory};
    let mut rng = Rng(7);
    let (n, triplets) = kkt(&mut rng, 40, 15, 0.0);
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    let values: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    let b: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
    let run = |values: &[f64]| ma27_run(n as i32, &irn, &icn, values, &b, 5.0, 5.0);
    let (plain, made) = orderings_made(|| run(&values));
    assert_eq!(plain.info_bd[0], 0);
    assert!(made >= 1, "without a memory the first factorization orders");

    // A pattern met for the first time: a miss, and the very same work and solution.
    let mut memory = PatternMemory::new();
    let (first, made_first) = orderings_made(|| with_memory(&mut memory, || run(&values)));
    assert_eq!(memory.hits_and_misses(), (0, 1));
    assert_eq!(
        (first.solution.clone(), made_first),
        (plain.solution.clone(), made)
    );

    // The same pattern with other values (as the next solve of a replanner's window has):
    // a hit, no new ordering, and a right solution.
    let other: Vec<f64> = triplets
        .iter()
        .map(|&(i, j, v)| if i == j && i < 40 { v + 0.5 } else { v * 1.1 })
        .collect();
    let other_triplets: Vec<_> = triplets
        .iter()
        .zip(&other)
        .map(|(&(i, j, _), &v)| (i, j, v))
        .collect();
    let (second, made_second) = orderings_made(|| with_memory(&mut memory, || run(&other)));
    assert_eq!(memory.hits_and_misses(), (1, 1));
    assert_eq!(second.info_bd[0], 0);
    assert_eq!(
        made_second, 0,
        "the remembered ordering is used, not remade"
    );
    assert!(residual(&dense(n, &other_triplets), &second.solution, &b) <= 1e-12);
    // Out of the memory's reach, the thread's solves are plain again.
    let (again, made_again) = orderings_made(|| run(&values));
    assert_eq!((again.solution, made_again), (plain.solution.clone(), made));

    // Any hint is only a hint: a memory holding a random order whose pairs are no
    // neighbours, for this very pattern, still gives a right factor with the true inertia.
    let a = dense(n, &triplets);
    for seed in 0..20 {
        let mut rng = Rng(1000 + seed);
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.below(i + 1));
        }
        let mut pair_start = vec![false; n];
        let mut p = 0;
        while p + 1 < n {
            if rng.uniform() < 0.4 {
                pair_start[p] = true;
                p += 2;
            } else {
                p += 1;
            }
        }
        let forced: Vec<bool> = (0..n).map(|_| rng.uniform() < 0.5).collect();
        let delayed: Vec<bool> = (0..n).map(|_| rng.uniform() < 0.1).collect();
        let hint = Ordering {
            perm,
            pair_start,
            forced,
            delayed,
        };
        assert!(hint.is_valid(n));
        let mut memory = PatternMemory::new();
        memory.recall(n, &irn, &icn);
        memory.remember(&hint);
        let hinted = with_memory(&mut memory, || run(&values));
        assert_eq!(memory.hits_and_misses(), (1, 1));
        assert_eq!(hinted.info_bd[0], 0, "seed {seed}");
        assert_eq!(hinted.info_bd[14] as usize, negatives(&a).0, "seed {seed}");
        assert!(residual(&a, &hinted.solution, &b) <= 1e-10, "seed {seed}");
    }
}

/// [`ma27_run`] (Ipopt's default room) on a thread of its own, where nothing is kept from an
/// earlier call.
fn ma27_run_alone(n: i32, irn: &[i32], icn: &[i32], values: &[f64], rhs: &[f64]) -> Ma27Run {
    std::thread::scope(|s| {
        s.spawn(|| ma27_run(n, irn, icn, values, rhs, 5.0, 5.0))
            .join()
            .expect("no panic")
    })
}

/// Analyses made afresh by `run` on this thread.
fn analyses_made<R>(run: impl FnOnce() -> R) -> (R, usize) {
    counted(&linear_solver::ANALYSES_MADE, run)
}

#[test]
fn the_kept_assembly_and_analysis_of_a_pattern_change_no_bit_and_serve_only_that_pattern() {
    let mut rng = Rng(11);
    let (n, triplets) = kkt(&mut rng, 50, 20, 1e-8);
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    let first: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    // Twice the values: the analysis of each call pairs and orders by magnitudes alike, so
    // the same ordering comes out (as at Ipopt's next iteration, which keeps `IKEEP`).
    let second: Vec<f64> = first.iter().map(|v| 2.0 * v).collect();
    let b: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64).sqrt()).collect();
    let run = |irn: &[i32], icn: &[i32], values: &[f64]| {
        ma27_run(n as i32, irn, icn, values, &b, 5.0, 5.0)
    };

    let _ = run(&irn, &icn, &first);
    // The same pattern again, other values: the assembly and the analysis are reused, and
    // the solution is the fresh thread's to the bit.
    let (again, made) = analyses_made(|| run(&irn, &icn, &second));
    assert_eq!(
        made, 0,
        "the kept analysis serves the same pattern and ordering"
    );
    let alone = ma27_run_alone(n as i32, &irn, &icn, &second, &b);
    assert_eq!(again.info_bd, alone.info_bd);
    assert_eq!(again.solution, alone.solution, "bit for bit");

    // Same N and NZ, one entry moved to another place: a new pattern, analysed afresh,
    // and again the fresh thread's solution.
    let (mut irn2, mut icn2) = (irn.clone(), icn.clone());
    let last = irn2.len() - 1;
    (irn2[last], icn2[last]) = (1, n as i32);
    let (moved, made) = analyses_made(|| run(&irn2, &icn2, &second));
    assert!(made >= 1, "a changed pattern is analysed afresh");
    let alone = ma27_run_alone(n as i32, &irn2, &icn2, &second, &b);
    assert_eq!(moved.solution, alone.solution, "bit for bit");
    // The same triplets in another order are another pattern too (the values come by
    // position).
    let (mut irn3, mut icn3, mut values3) = (irn.clone(), icn.clone(), second.clone());
    irn3.swap(0, 1);
    icn3.swap(0, 1);
    values3.swap(0, 1);
    let (swapped, made) = analyses_made(|| run(&irn3, &icn3, &values3));
    assert!(made >= 1);
    let a = dense(
        n,
        &triplets
            .iter()
            .zip(&second)
            .map(|(&(i, j, _), &v)| (i, j, v))
            .collect::<Vec<_>>(),
    );
    assert!(residual(&a, &swapped.solution, &b) <= 1e-10);
}

#[test]
fn a_constraint_row_pairs_with_the_neighbour_that_makes_a_sound_block() {
    // Variables x0, x1, the slack s of an inequality and its row c:
    // [[2, 0.2, 0, 0.5], [0.2, 3, 0, 0.3], [0, 0, σ, −1], [0.5, 0.3, −1, 0]].
    // The slack's coupling is the row's largest entry, but once the inequality is active
    // (σ = z/s huge) the block [[σ, −1], [−1, 0]] has eigenvalues σ and −1/σ: its small one is
    // below the round-off of what the row's pivot is summed from, and such a pair was
    // delayed and the factorization redone at every warm replan. The row pairs with the
    // variable then, and with the slack while σ is small.
    for (sigma, partner) in [(1e10, 0), (1e-6, 2)] {
        let triplets = [
            (0, 0, 2.0),
            (1, 0, 0.2),
            (1, 1, 3.0),
            (2, 2, sigma),
            (3, 0, 0.5),
            (3, 1, 0.3),
            (3, 2, -1.0),
        ];
        let matrix = SymmetricMatrix::from_triplets(4, triplets.iter().copied());
        let need = [false, false, sigma < 1.0, true];
        let partners = linear_solver::ordering::match_pairs(&matrix, &need, &matrix.neighbours());
        assert_eq!(partners[3], Some(partner), "σ = {sigma:e}");
        let mut ordering = Ordering {
            perm: Vec::new(),
            pair_start: Vec::new(),
            forced: Vec::new(),
            delayed: Vec::new(),
        };
        linear_solver::ATTEMPTS_MADE.with(|a| a.borrow_mut().clear());
        let factor = linear_solver::factorize(&matrix, &mut ordering, 1e-8).expect("nonsingular");
        assert_eq!(
            linear_solver::ATTEMPTS_MADE.with(|a| a.borrow().clone()),
            vec![1],
            "σ = {sigma:e}: one attempt"
        );
        let a = dense(4, &triplets);
        assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0);
        let b = [1.0, -2.0, 0.5, 3.0];
        let mut x = b;
        factor.view().solve(&mut x, &mut [0.0; 4]);
        assert!(residual(&a, &x, &b) < 1e-14, "σ = {sigma:e}: {x:?}");
    }
}

#[test]
fn a_memory_keeps_each_patterns_assembly_and_analysis_within_its_budget() {
    use linear_solver::{PatternMemory, with_memory};
    let mut rng = Rng(13);
    let (n, triplets) = kkt(&mut rng, 50, 20, 1e-8);
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    // Another pattern: the last entry moved.
    let (mut irn2, mut icn2) = (irn.clone(), icn.clone());
    let last = irn2.len() - 1;
    (irn2[last], icn2[last]) = (1, n as i32);
    let first: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    let second: Vec<f64> = first.iter().map(|v| 2.0 * v).collect();
    let b: Vec<f64> = (0..n).map(|i| 1.0 - (i as f64).sin()).collect();
    let run = |irn: &[i32], icn: &[i32], values: &[f64]| {
        ma27_run(n as i32, irn, icn, values, &b, 5.0, 5.0)
    };
    let alone = ma27_run_alone(n as i32, &irn, &icn, &second, &b);
    // Pattern 1, pattern 2, then pattern 1 again: with a memory, the first pattern's
    // assembly and analysis wait in it while the second is solved (a thread keeps only its
    // last pattern), and its next factorization needs no new analysis, bit for bit the fresh
    // thread's solution.
    for (budget, kept) in [(None, true), (Some(0), false)] {
        let mut memory = budget.map_or_else(PatternMemory::new, PatternMemory::with_pattern_budget);
        let (_, made) = analyses_made(|| with_memory(&mut memory, || run(&irn, &icn, &first)));
        assert!(made >= 1);
        let (_, made) = analyses_made(|| with_memory(&mut memory, || run(&irn2, &icn2, &first)));
        assert!(made >= 1);
        let (again, made) = analyses_made(|| with_memory(&mut memory, || run(&irn, &icn, &second)));
        assert_eq!(memory.hits_and_misses(), (1, 2));
        assert_eq!(
            made == 0,
            kept,
            "budget {budget:?}: kept only within the budget"
        );
        assert_eq!(again.info_bd, alone.info_bd);
        assert_eq!(
            again.solution, alone.solution,
            "budget {budget:?}: bit for bit"
        );
    }
}

#[test]
fn a_factor_grown_past_the_cap_is_never_returned_as_it_is() {
    // L grows to 1e12 in 40 rows: past the cap even at Ipopt's first threshold, where 40
    // rows grown to 1e10 are kept as they are (above). Delayed, and exact.
    for tolerance in [1e-8, 1e-6] {
        let triplets = growing_blocks_by(40, 1e-12);
        let n = triplets.len() / 5 * 3;
        let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
        let mut ordering = natural(n);
        let factor = linear_solver::factorize(&matrix, &mut ordering, tolerance).unwrap();
        assert!(
            ordering.delayed.iter().filter(|d| **d).count() >= 40,
            "{tolerance:e}"
        );
        assert!(
            factor.grown.largest <= super::GROWTH_CAP,
            "{:e}",
            factor.grown.largest
        );
        let a = dense(n, &triplets);
        assert_eq!(factor.view().negative_eigenvalues(), negatives(&a).0);
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        factor.view().solve(&mut x, &mut vec![0.0; n]);
        let r = residual(&a, &x, &b);
        assert!(r < 1e-14, "{tolerance:e}: residual {r:e}");
    }
}

/// Runs `run` as a solve with a deadline that passes at the check after `checks` checks;
/// returns its result, whether the deadline passed, and the checks made.
fn with_counted_deadline<R>(checks: usize, run: impl FnOnce() -> R) -> (R, bool, usize) {
    use super::deadline::CHECKS_MADE;
    super::deadline::inject_after_checks(checks);
    let before = CHECKS_MADE.get();
    let (result, passed) = super::during_solve(None, run);
    (result, passed, CHECKS_MADE.get() - before)
}

#[test]
fn the_deadline_stops_a_factorization_before_an_attempt() {
    use super::ATTEMPTS_MADE;
    // Four grown rows at the first threshold: paired, then delayed, so a few attempts.
    let triplets = growing_blocks(4);
    let matrix = SymmetricMatrix::from_triplets(12, triplets.iter().copied());
    let factorize = || linear_solver::factorize(&matrix, &mut natural(12), 1e-8);
    ATTEMPTS_MADE.with(|a| a.borrow_mut().clear());
    let (result, passed, _) = with_counted_deadline(usize::MAX, factorize);
    assert!(result.is_ok() && !passed);
    let all = ATTEMPTS_MADE.with(|a| a.take())[0];
    assert!(all >= 2, "{all} attempts");
    // Passed at the start: no attempt; after the first: no second one, and so on.
    for checks in 0..all {
        let (result, passed, made) = with_counted_deadline(checks, factorize);
        assert_eq!(result.unwrap_err(), FactorError::DeadlinePassed);
        assert!(passed);
        assert_eq!(made, checks + 1);
        assert_eq!(ATTEMPTS_MADE.with(|a| a.take()), [checks]);
    }
    // Through MA27BD: a fatal code of its own, which Ipopt does not take for "singular".
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    let values: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    let (run, passed, _) = with_counted_deadline(0, || {
        ma27_run(12, &irn, &icn, &values, &[1.0; 12], 5.0, 5.0)
    });
    assert!(passed);
    assert_eq!(run.info_bd[0], ma27::DEADLINE_PASSED);
    assert!(
        run.solution.iter().all(|v| *v == 1.0),
        "no solve without a factor"
    );
}

#[test]
fn no_affordable_factor_is_a_fatal_error_not_singular() {
    // 1500 rows grow past the cap: delaying them all would make a dense block of 1500 rows
    // (1.1e9 operations), and the whole matrix (4500 rows) as one dense block costs more
    // still. Nothing is singular here; the solver has no factor to give.
    let triplets = growing_blocks_by(1500, 1e-12);
    let n = 4500;
    let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
    let result = linear_solver::factorize(&matrix, &mut natural(n), 1e-8);
    assert_eq!(result.unwrap_err(), FactorError::NoFactor);
    // A fifth of it is factorized (400 rows delayed, a small dense block).
    let small = growing_blocks_by(400, 1e-12);
    let matrix = SymmetricMatrix::from_triplets(1200, small.iter().copied());
    let factor = linear_solver::factorize(&matrix, &mut natural(1200), 1e-8).unwrap();
    assert_eq!(factor.view().negative_eigenvalues(), 400);
    // Through MA27BD, given the natural order in IKEEP: INFO(1) is the fatal NO_FACTOR, not
    // the "singular" 3 that would have Ipopt regularise the matrix over and over.
    let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
    let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
    let values: Vec<f64> = triplets.iter().map(|t| t.2).collect();
    let natural_ikeep: Vec<i32> = (0..n as i32).chain(vec![0; 2 * n]).collect();
    let run = ma27_run_from(n as i32, &irn, &icn, &values, &vec![1.0; n], &natural_ikeep);
    assert_eq!(run.info_bd[0], ma27::NO_FACTOR);
}

/// The inertia of symmetric `a` from the eigenvalues of `S A S`, `S` the diagonal of
/// `1/√(largest |a_ij| of row i)` (Sylvester: the same inertia), where a KKT matrix scaled
/// over 24 orders of magnitude has its eigenvalues within a few of 1: negatives, and the
/// smallest `|λ|` of the scaled matrix (how conclusive the count is).
fn scaled_negatives(a: &DMatrix<f64>) -> (usize, f64) {
    let n = a.nrows();
    let s: Vec<f64> = (0..n)
        .map(|i| 1.0 / a.row(i).amax().max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let scaled = DMatrix::from_fn(n, n, |i, j| s[i] * a[(i, j)] * s[j]);
    negatives(&scaled)
}

#[test]
fn the_stairs_late_barrier_kkt_matrices_get_their_eigenvalues_inertia() {
    let (planned, captured) = ma27::capture_matrices(|| {
        crate::Planner::default().plan(&crate::scenarios::paper_stairs())
    });
    planned.expect("the stairs plan");
    // The last third of Ipopt's factorizations: near the optimum, the barrier's Σ = z/s spans
    // from tiny (inactive bounds) to huge (active ones).
    let late = &captured[captured.len() * 2 / 3..];
    assert!(late.len() >= 5, "{} factorizations", captured.len());
    let (mut smallest_sigma, mut largest_sigma) = (f64::INFINITY, 0.0f64);
    let mut checked = 0;
    for (k, c) in late.iter().enumerate() {
        let triplets: Vec<(usize, usize, f64)> = (c.irn.iter().zip(&c.icn).zip(&c.values))
            .map(|((&r, &col), &v)| (r as usize - 1, col as usize - 1, v))
            .collect();
        let n = c.n;
        let a = dense(n, &triplets);
        for i in 0..n {
            let d = a[(i, i)].abs();
            if d > 0.0 {
                smallest_sigma = smallest_sigma.min(d);
                largest_sigma = largest_sigma.max(d);
            }
        }
        let (reference, conclusive) = scaled_negatives(&a);
        assert!(
            conclusive > 1e-12,
            "matrix {k}: scaled |λ| ≥ {conclusive:e}"
        );
        // What Ipopt was told.
        assert_eq!(c.info.0, 0, "matrix {k}");
        assert_eq!(c.info.1 as usize, reference, "matrix {k}: Ipopt's inertia");
        // Again from the pattern's order and the natural one, at the threshold Ipopt used
        // and at stricter ones: the same inertia, and solves that leave a small residual.
        let matrix = SymmetricMatrix::from_triplets(n, triplets.iter().copied());
        for start in [linear_solver::pattern_ordering(&matrix), natural(n)] {
            for tolerance in [c.pivot_tolerance, 1e-6, 1e-4] {
                let mut ordering = start.clone();
                let factor = linear_solver::factorize(&matrix, &mut ordering, tolerance)
                    .unwrap_or_else(|e| panic!("matrix {k} at {tolerance:e}: {e:?}"));
                assert_eq!(
                    factor.view().negative_eigenvalues(),
                    reference,
                    "matrix {k} at {tolerance:e}"
                );
                assert!(factor.grown.largest <= super::GROWTH_CAP);
                let b: Vec<f64> = (0..n).map(|i| ((i * 7 + k) as f64).sin()).collect();
                let mut x = b.clone();
                factor.view().solve(&mut x, &mut vec![0.0; n]);
                let r = residual(&a, &x, &b);
                eprintln!(
                    "matrix {k} n {n} tol {tolerance:e} growth {:e} residual {r:e}",
                    factor.grown.largest
                );
                assert!(r <= 1e-10, "matrix {k} at {tolerance:e}: residual {r:e}");
            }
        }
        checked += 1;
    }
    eprintln!("sigma {smallest_sigma:e} .. {largest_sigma:e}, {checked} checked");
    assert!(
        smallest_sigma <= 1e-8 && largest_sigma >= 1e12,
        "{smallest_sigma:e} .. {largest_sigma:e}"
    );
}

#[test]
fn a_solve_leaves_no_pattern_on_its_thread_unless_a_memory_keeps_it() {
    use crate::ipopt::{IterationStats, LinearSolver, Options, Solver};
    use linear_solver::{PatternMemory, memory::last_pattern_bytes, with_memory};
    let nlp = || {
        crate::Planner::default()
            .transcribe(&crate::scenarios::paper_stairs())
            .expect("a valid plan")
            .nlp
    };
    let options = Options::builder()
        .linear_solver(LinearSolver::Native)
        .build()
        .unwrap();
    // During the solve the thread keeps the stairs' pattern (its assembly and analysis, for
    // the next iteration); once the solve has ended, nothing.
    let mut during = 0;
    let mut observe = |_: &IterationStats| {
        during = during.max(last_pattern_bytes());
        true
    };
    Solver::new(&options)
        .on_iteration(&mut observe)
        .solve(&mut nlp())
        .expect("solved");
    assert!(during > 100_000, "{during} bytes kept during the solve");
    assert_eq!(last_pattern_bytes(), 0, "kept after the solve");
    // Around an installed memory, the memory keeps it (for its caller's next solve), the
    // thread nothing.
    let mut memory = PatternMemory::new();
    with_memory(&mut memory, || Solver::new(&options).solve(&mut nlp())).expect("solved");
    assert!(
        memory.kept_bytes() > 100_000,
        "{} bytes",
        memory.kept_bytes()
    );
    assert_eq!(last_pattern_bytes(), 0);
    // Also when the solve fails.
    crate::linear_solver::ma27::fail_next_factorizations(3);
    let _ = Solver::new(&options).solve(&mut nlp());
    crate::linear_solver::ma27::fail_next_factorizations(0);
    assert_eq!(last_pattern_bytes(), 0);
}

#[test]
fn a_deadline_passing_inside_a_factorization_ends_the_plan_there_with_its_time_limit() {
    use super::ATTEMPTS_MADE;
    use super::deadline::{CHECKS_MADE, inject_after_checks};
    use crate::{PlanError, Planner, scenarios};
    let plan = scenarios::paper_stairs();
    // The plan's own solve takes the counted deadline (no wall-clock limit is set).
    let counted_plan = |checks: usize| {
        inject_after_checks(checks);
        let before = CHECKS_MADE.get();
        let planned = Planner::default().plan(&plan);
        (planned, CHECKS_MADE.get() - before)
    };
    // The whole plan, never passing: the checks its factorizations make.
    ATTEMPTS_MADE.with(|a| a.borrow_mut().clear());
    let (planned, all) = counted_plan(usize::MAX);
    planned.expect("planned");
    let factorizations = ATTEMPTS_MADE.with(|a| a.take()).len();
    assert!(
        all >= 10 && factorizations >= 10,
        "{all} checks, {factorizations} factorizations"
    );
    // Passing at the middle check: the factorization under way stops there, Ipopt stops at
    // its fatal answer (no second factorization is tried), the plan reports its time limit
    // and does not start again with MUMPS.
    let (planned, made) = counted_plan(all / 2);
    assert_eq!(made, all / 2 + 1, "checks until the deadline passed");
    assert!(
        matches!(planned, Err(PlanError::TimeLimit { .. })),
        "{planned:?}"
    );
    let attempts = ATTEMPTS_MADE.with(|a| a.take());
    assert!(
        attempts.len() < factorizations,
        "{} of {factorizations}",
        attempts.len()
    );
    // The factorization under way when it passed and the one Ipopt still asks for after a
    // fatal answer: both answered without an attempt (no check either: `made` above).
    let refused = attempts.iter().rev().take_while(|&&a| a == 0).count();
    assert!(
        (1..=2).contains(&refused),
        "{refused} factorizations refused: {attempts:?}"
    );
}

#[test]
fn big_problems_pair_delay_use_dense_blocks_and_recall_orderings_alike_on_eight_threads() {
    use crate::{Planner, scenarios};
    // Real KKT matrices of the stairs (981 rows, constraint rows with zero diagonals that
    // need partners), a matrix whose growth delays 120 rows into a dense block, and the
    // stairs' matrices again around a pattern memory that recalls their orderings.
    let (planned, captured) =
        ma27::capture_matrices(|| Planner::default().plan(&scenarios::paper_stairs()));
    planned.expect("planned");
    let picked: Vec<&ma27::Captured> = [0, captured.len() / 2, captured.len() - 1]
        .iter()
        .map(|&k| &captured[k])
        .collect();
    let grown = growing_blocks_by(40, 1e-12);
    let to_ma27 = |t: &[(usize, usize, f64)]| -> (Vec<i32>, Vec<i32>, Vec<f64>) {
        (
            t.iter().map(|t| t.0 as i32 + 1).collect(),
            t.iter().map(|t| t.1 as i32 + 1).collect(),
            t.iter().map(|t| t.2).collect(),
        )
    };
    let (g_irn, g_icn, g_values) = to_ma27(&grown);
    #[derive(Debug, PartialEq)]
    struct Work {
        solutions: Vec<(i32, i32, Vec<f64>)>,
        paired: usize,
        dense_blocks: usize,
        recalled: usize,
        again: Vec<(i32, i32, Vec<f64>)>,
    }
    let work = || {
        let mut solutions = Vec::new();
        let mut paired = 0;
        let (_, dense_blocks) = counted(&linear_solver::DENSE_BLOCKS_MADE, || {
            for c in &picked {
                let b: Vec<f64> = (0..c.n).map(|i| (i as f64).cos()).collect();
                let run = ma27_run(c.n as i32, &c.irn, &c.icn, &c.values, &b, 5.0, 5.0);
                solutions.push((run.info_bd[0], run.info_bd[14], run.solution));
                let triplets = (c.irn.iter().zip(&c.icn).zip(&c.values))
                    .map(|((&r, &col), &v)| (r as usize - 1, col as usize - 1, v));
                let matrix = SymmetricMatrix::from_triplets(c.n, triplets);
                let mut ordering = linear_solver::pattern_ordering(&matrix);
                linear_solver::factorize(&matrix, &mut ordering, c.pivot_tolerance).unwrap();
                paired += ordering.partners().iter().flatten().count();
            }
            let run = ma27_run(120, &g_irn, &g_icn, &g_values, &[1.0; 120], 5.0, 5.0);
            solutions.push((run.info_bd[0], run.info_bd[14], run.solution));
        });
        // The same matrices again around a pattern memory (a replanner's): the first misses,
        // the others (the same pattern) recall its ordering, and the answers do not change.
        let mut memory = linear_solver::PatternMemory::new();
        let (again, recalled) = counted(&linear_solver::ORDERINGS_RECALLED, || {
            picked
                .iter()
                .map(|c| {
                    let b: Vec<f64> = (0..c.n).map(|i| (i as f64).cos()).collect();
                    let run = linear_solver::with_memory(&mut memory, || {
                        ma27_run(c.n as i32, &c.irn, &c.icn, &c.values, &b, 5.0, 5.0)
                    });
                    (run.info_bd[0], run.info_bd[14], run.solution)
                })
                .collect::<Vec<_>>()
        });
        for (with, without) in again.iter().zip(&solutions) {
            assert_eq!((with.0, with.1), (without.0, without.1));
            let gap = with
                .2
                .iter()
                .zip(&without.2)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let size = without.2.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(gap <= 1e-8 * size, "{gap:e} of {size:e}");
        }
        Work {
            solutions,
            paired,
            dense_blocks,
            recalled,
            again,
        }
    };
    let reference = std::thread::scope(|s| s.spawn(work).join().expect("no panic"));
    assert!(reference.paired > 0, "no pairs");
    assert!(reference.dense_blocks >= 1, "no dense block");
    assert!(
        reference.recalled >= 2,
        "{} orderings recalled",
        reference.recalled
    );
    assert!(
        reference.solutions.iter().all(|s| s.0 == 0),
        "{:?}",
        reference.solutions.iter().map(|s| s.0).collect::<Vec<_>>()
    );
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..8).map(|_| s.spawn(|| [work(), work()])).collect();
        for (i, h) in handles.into_iter().enumerate() {
            for (round, w) in h.join().expect("no panic").into_iter().enumerate() {
                assert!(w == reference, "thread {i} round {round}");
            }
        }
    });
}

#[test]
fn a_matrix_with_a_nan_or_an_infinity_gets_no_factor() {
    // One entry of a sound KKT matrix made NaN or infinite, on the diagonal of a variable, of
    // a constraint row, and off it: no factor and no solve, whatever the ordering meets
    // first (the inertia of such a matrix means nothing, and a factor of it would hand
    // Ipopt a step of NaNs as if it were one).
    let mut rng = Rng(23);
    let (n, triplets) = kkt(&mut rng, 30, 10, 0.0);
    let sound = {
        let irn: Vec<i32> = triplets.iter().map(|t| t.0 as i32 + 1).collect();
        let icn: Vec<i32> = triplets.iter().map(|t| t.1 as i32 + 1).collect();
        let values: Vec<f64> = triplets.iter().map(|t| t.2).collect();
        ma27_run(n as i32, &irn, &icn, &values, &vec![1.0; n], 5.0, 5.0)
    };
    assert_eq!(sound.info_bd[0], 0, "the sound matrix has a factor");
    let variable_diagonal = triplets
        .iter()
        .position(|t| t.0 == t.1 && t.0 < 30)
        .unwrap();
    let constraint = triplets.iter().position(|t| t.0 >= 30 && t.1 < 30).unwrap();
    let off_diagonal = triplets
        .iter()
        .position(|t| t.0 != t.1 && t.0 < 30)
        .unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for at in [
            variable_diagonal,
            constraint,
            off_diagonal,
            triplets.len() - 1,
        ] {
            let mut t = triplets.clone();
            t[at].2 = bad;
            let irn: Vec<i32> = t.iter().map(|t| t.0 as i32 + 1).collect();
            let icn: Vec<i32> = t.iter().map(|t| t.1 as i32 + 1).collect();
            let values: Vec<f64> = t.iter().map(|t| t.2).collect();
            let run = ma27_run(n as i32, &irn, &icn, &values, &vec![1.0; n], 5.0, 5.0);
            assert_eq!(run.info_bd[0], 3, "{bad} at {:?}: INFO(1)", t[at]);
            assert!(
                run.solution.iter().all(|v| *v == 1.0),
                "{bad} at {:?}: solved",
                t[at]
            );
        }
    }
}
