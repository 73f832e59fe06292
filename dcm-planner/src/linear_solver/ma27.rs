//! The four MA27 entry points through which Ipopt uses the native solver, and the options that
//! select them. They are given to each Ipopt problem that uses the native solver
//! ([`ENTRY_POINTS`], `linear_solver custom`: application.cpp's `NativeSolver` calls them as
//! Ipopt's own MA27 interface calls MA27); Ipopt's process-wide MA27 slot is never touched, so
//! any other Ipopt user in the process asking for MA27 gets what it would get without us.
//!
//! The calling convention is MA27's (HSL): Fortran 1-based indices, entries in either
//! triangle, duplicates summed, an index out of range ignored and flagged (`INFO(1) = 1`
//! in the analysis). All state lives in the arrays the caller owns, as Ipopt's
//! `Ma27TSolverInterface` keeps them:
//!
//! - `MA27AD` (analysis) checks the pattern, leaves `IKEEP` (`3n` integers: the permutation,
//!   where 2×2 blocks start, which rows were matched or delayed) without an order for the
//!   first factorization to make (or with the one an installed
//!   [`PatternMemory`](super::PatternMemory) remembers for the pattern), and estimates the
//!   factor's sizes into `INFO(5)`/`INFO(6)`. Ipopt then reallocates `IW`, so nothing else
//!   survives.
//! - `MA27BD` (factorization) reads `IKEEP` and the values at the start of `A`, factorizes
//!   (ordering and pairing rows as the values demand, written back to `IKEEP`), and stores the
//!   factor in `IW` and `A`: `INFO(1) = −3`/`−4` with the size needed in `INFO(2)` when they
//!   are too small, `3` for a singular matrix, the negative eigenvalues in `INFO(15)`; a
//!   fatal code when no factor could be made ([`NO_FACTOR`]) or the solve's deadline passed
//!   ([`DEADLINE_PASSED`]).
//! - `MA27CD` (solve) reads only `A` and `IW`, and uses `W` (`MAXFRT` reals: `n`, and the
//!   dense block's rows again) as its work.
//!
//! Nothing is static: what is kept between calls (the last pattern's assembly and analysis,
//! and a caller's [`PatternMemory`](super::PatternMemory)) sits on the calling thread, so
//! solves on many threads share nothing. A panic never crosses into C: it is caught at each
//! entry and reported as an error flag (`INFO(1) = −99`) or a NaN solution, which Ipopt
//! treats as a failed step.

use super::FactorError;
use super::factor::FactorView;
use super::memory::KeptPattern;
use super::ordering::Ordering;
use ipopt_sys as sys;
use std::mem::MaybeUninit;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `INFO(1)` for a failure inside this solver (a caught panic, sizes beyond 32-bit).
pub(crate) const INTERNAL_ERROR: i32 = -99;
/// `INFO(1)` when this solver found no usable factor of a matrix that need not be singular
/// (the dense block it would take costs too much). Ipopt treats every `INFO(1)` but 0, 3,
/// −3, −4 and −5 as a fatal error and stops (`Error_In_Step_Computation`), where a "singular"
/// (3) would have it regularise the matrix over and over.
pub(crate) const NO_FACTOR: i32 = -98;
/// `INFO(1)` once the solve's deadline has passed: fatal too, so Ipopt stops within the
/// factorization under way, and the solve reports its time limit.
pub(crate) const DEADLINE_PASSED: i32 = -97;
const LEN_ICNTL: usize = 30;
const LEN_CNTL: usize = 5;
const LEN_INFO: usize = 20;

/// The Ipopt option that makes a problem call these entry points: `linear_solver custom`
/// (application.cpp gives the problem's algorithm the native solver as its custom one).
pub(crate) const IPOPT_LINEAR_SOLVER: &str = "custom";

/// Ipopt's iterative refinement after every solve with our factor only when the residual asks
/// for it (`residual_ratio_max`, 1e-10), not once at least (`min_refinement_steps` 1, the
/// default, there for MA27's less accurate solves): our solves' residuals stay below 1e-10
/// (the tests' bound), so the mandatory step was a second solve per search direction.
pub(crate) const IPOPT_INT_OPTIONS: [(&str, i32); 1] = [("min_refinement_steps", 0)];

/// The room Ipopt gives `IW` and `A` beyond what the analysis asks for (its defaults are 5,
/// which for our exact sizes only costs memory: 81 MiB instead of 45 at 1280 intervals).
pub(crate) const IPOPT_INIT_FACTORS: [(&str, f64); 2] =
    [("ma27_liw_init_factor", 2.0), ("ma27_la_init_factor", 2.0)];

#[cfg(test)]
thread_local! {
    static FAIL_NEXT: std::cell::Cell<(usize, i32)> = const { std::cell::Cell::new((0, 0)) };
}

/// Fault injection for the crate's own tests (it does not exist in a build for users): the
/// next `count` factorizations on this thread report an internal error (`INFO(1) = −99`), as
/// a broken solver would. Ipopt runs its linear solver on the thread that called the solve.
#[cfg(test)]
pub(crate) fn fail_next_factorizations(count: usize) {
    fail_next_factorizations_with(count, INTERNAL_ERROR);
}

/// [`fail_next_factorizations`] with the answer `INFO(1) = code`.
#[cfg(test)]
pub(crate) fn fail_next_factorizations_with(count: usize, code: i32) {
    FAIL_NEXT.with(|f| f.set((count, code)));
}

/// A matrix MA27BD was given and what it answered, as the crate's own tests capture them
/// ([`capture_matrices`]).
#[cfg(test)]
#[derive(Debug, Clone)]
pub(crate) struct Captured {
    pub n: usize,
    /// The pattern, 1-based as Ipopt gives it.
    pub irn: Vec<i32>,
    pub icn: Vec<i32>,
    pub values: Vec<f64>,
    /// `CNTL(1)`.
    pub pivot_tolerance: f64,
    /// `INFO(1)` and `INFO(15)` of the answer.
    pub info: (i32, i32),
}

#[cfg(test)]
thread_local! {
    static CAPTURED: std::cell::RefCell<Option<Vec<Captured>>> =
        const { std::cell::RefCell::new(None) };
}

/// Runs `run` and returns, with its result, every matrix MA27BD was given on this thread
/// meanwhile (the tests' way to the real KKT matrices of a solve).
#[cfg(test)]
pub(crate) fn capture_matrices<R>(run: impl FnOnce() -> R) -> (R, Vec<Captured>) {
    let outer = CAPTURED.with(|c| c.replace(Some(Vec::new())));
    let result = run();
    let captured = CAPTURED.with(|c| c.replace(outer)).unwrap_or_default();
    (result, captured)
}

/// The entry points, as each Ipopt problem with the native solver is given them.
pub(crate) static ENTRY_POINTS: crate::ipopt::NativeEntryPoints = crate::ipopt::NativeEntryPoints {
    ma27id: Some(ma27id),
    ma27ad: Some(ma27ad),
    ma27bd: Some(ma27bd),
    ma27cd: Some(ma27cd),
};

/// The pattern `(row, column)` of `IRN`/`ICN`, 0-based, and how many entries are out of range.
fn pattern(n: usize, irn: &[i32], icn: &[i32]) -> (Vec<Option<(usize, usize)>>, usize) {
    let mut bad = 0;
    let entries = irn
        .iter()
        .zip(icn)
        .map(|(&r, &c)| {
            let ok = |v: i32| (1..=n as i64).contains(&i64::from(v));
            if ok(r) && ok(c) {
                Some((r as usize - 1, c as usize - 1))
            } else {
                bad += 1;
                None
            }
        })
        .collect();
    (entries, bad)
}

fn read_ordering(ikeep: &[i32], n: usize) -> Ordering {
    Ordering {
        perm: ikeep[..n].iter().map(|&v| v.max(0) as usize).collect(),
        pair_start: ikeep[n..2 * n].iter().map(|&v| v == 1).collect(),
        forced: ikeep[2 * n..3 * n].iter().map(|&v| v & 1 == 1).collect(),
        delayed: ikeep[2 * n..3 * n].iter().map(|&v| v & 2 == 2).collect(),
    }
}

fn write_ordering(o: &Ordering, ikeep: &mut [i32]) {
    let n = o.perm.len();
    for (k, &p) in ikeep[..n].iter_mut().zip(&o.perm) {
        *k = p as i32;
    }
    for (k, &b) in ikeep[n..2 * n].iter_mut().zip(&o.pair_start) {
        *k = i32::from(b);
    }
    for (k, (&f, &d)) in ikeep[2 * n..3 * n]
        .iter_mut()
        .zip(o.forced.iter().zip(&o.delayed))
    {
        *k = i32::from(f) | (i32::from(d) << 1);
    }
}

/// MA27AD's work on safe slices (`IKEEP`, without an order, is zeroed by the caller): size estimates in
/// `INFO(5)`/`INFO(6)`.
///
/// The order is left to the first factorization: a KKT matrix's constraint rows have a zero
/// diagonal, so the first values always ask for pairs and a new order on the paired graph,
/// and an order from the pattern alone would be made only to be replaced (an AMD run per
/// solve, ~4 % of a warm replan). The sizes are estimates for Ipopt to allocate from (it
/// multiplies them by its `ma27_*_init_factor`s, 5 by default; the factors of our KKT
/// matrices take 3–4 nonzeros per entry): a factor that needs more gets −3/−4 with its exact
/// size before any numeric work, and Ipopt calls again with more memory.
fn analyse(n: i32, irn: &[i32], icn: &[i32], info: &mut [i32]) {
    let n = n as usize;
    let (entries, bad) = pattern(n, irn, icn);
    let nnz = entries.iter().flatten().count();
    let (ints, reals) = (nnz + 4 * n + 8, 2 * nnz + 3 * n);
    match (i32::try_from(reals), i32::try_from(ints)) {
        (Ok(r), Ok(i)) => {
            info[4] = r;
            info[5] = i;
            if bad > 0 {
                info[0] = 1;
                info[1] = bad.min(i32::MAX as usize) as i32;
            }
        }
        _ => info[0] = INTERNAL_ERROR,
    }
}

/// MA27BD's work on safe slices: `a` holds the values in its first `nz` entries and is
/// uninitialised beyond them, `iw` is uninitialised but for its first entry (0: no factor).
#[allow(clippy::too_many_arguments)]
fn factorize(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    a: &mut [MaybeUninit<f64>],
    iw: &mut [MaybeUninit<i32>],
    ikeep: &mut [i32],
    pivot_tolerance: f64,
    info: &mut [i32],
) -> Option<i32> {
    let n = n as usize;
    let nz = irn.len();
    // SAFETY: the first NZ entries of A are the matrix's values (MA27BD's contract).
    let values = unsafe { super::assume_init(&mut a[..nz]) };
    // The pattern as the last factorization of it left it (this thread's last one, or the
    // installed memory's), else assembled afresh; out-of-range entries, flagged by the
    // analysis, are ignored, as MA27 does.
    let mut last = super::memory::take_pattern(n, irn, icn)
        .unwrap_or_else(|| KeptPattern::new(n, irn, icn, &pattern(n, irn, icn).0));
    last.matrix.fill(&last.assembly, values);
    let mut ordering = read_ordering(ikeep, n);
    // The factor is written straight into IW and A (the matrix's values were copied out
    // above; Ipopt gives them again after a −3/−4, into fresh arrays).
    let mut storage = super::FixedStorage::new(iw, a, (1, nz));
    let result = super::factorize_within(
        &last.matrix,
        &mut ordering,
        pivot_tolerance,
        &mut storage,
        &mut last.analyses,
    );
    super::memory::keep_pattern(last);
    write_ordering(&ordering, ikeep);
    if result.is_ok() {
        super::memory::remember(&ordering);
    }
    let (liw, la) = (storage.capacity().0, storage.capacity().1);
    let (iw, a) = storage.initialised();
    match result {
        Ok(_) => match super::FactorView::parse(iw, a) {
            Some(factor) => {
                info[14] = i32::try_from(factor.negative_eigenvalues()).unwrap_or(i32::MAX);
                // MAXFRT: the work MA27CD is given (W), enough for the dense block too.
                return Some(i32::try_from(factor.work_len()).unwrap_or(i32::MAX));
            }
            None => info[0] = INTERNAL_ERROR,
        },
        // Checked before any numeric work: Ipopt gives more memory and calls again.
        Err(FactorError::TooSmall { ints, .. }) if ints > liw => {
            info[0] = -3;
            info[1] = i32::try_from(ints).unwrap_or(i32::MAX);
        }
        Err(FactorError::TooSmall { reals, .. }) => {
            debug_assert!(reals > la);
            info[0] = -4;
            info[1] = i32::try_from(reals).unwrap_or(i32::MAX);
        }
        Err(FactorError::Singular { rank }) => {
            info[0] = 3;
            info[1] = i32::try_from(rank).unwrap_or(i32::MAX);
        }
        Err(FactorError::NoFactor) => info[0] = NO_FACTOR,
        Err(FactorError::DeadlinePassed) => info[0] = DEADLINE_PASSED,
        Err(FactorError::Delay(_) | FactorError::TooLarge) => info[0] = INTERNAL_ERROR,
    }
    None
}

/// Reads `len` values behind a pointer Ipopt passed, or none for a zero or negative length.
///
/// # Safety
/// `ptr` must point to at least `len` initialised values for the call's duration.
unsafe fn ints<'s>(ptr: *const i32, len: i32) -> &'s [i32] {
    match usize::try_from(len) {
        // SAFETY: guaranteed by the caller.
        Ok(len) if len > 0 && !ptr.is_null() => unsafe { std::slice::from_raw_parts(ptr, len) },
        _ => &[],
    }
}

/// Mutable [`ints`].
///
/// # Safety
/// `ptr` must point to at least `len` initialised, writable values, aliased by nothing, for
/// the call.
unsafe fn ints_mut<'s>(ptr: *mut i32, len: i32) -> &'s mut [i32] {
    match usize::try_from(len) {
        // SAFETY: guaranteed by the caller.
        Ok(len) if len > 0 && !ptr.is_null() => unsafe { std::slice::from_raw_parts_mut(ptr, len) },
        _ => &mut [],
    }
}

/// Writable values that may be uninitialised (Ipopt allocates MA27's arrays with `new` and
/// never clears them), as `MaybeUninit`: nothing reads them before writing.
///
/// # Safety
/// `ptr` must point to at least `len` writable values, aliased by nothing, for the call.
unsafe fn uninit_mut<'s, T>(ptr: *mut T, len: i32) -> &'s mut [MaybeUninit<T>] {
    match usize::try_from(len) {
        // SAFETY: guaranteed by the caller; `MaybeUninit<T>` has the layout of `T` and
        // makes no claim that the values are initialised.
        Ok(len) if len > 0 && !ptr.is_null() => unsafe {
            std::slice::from_raw_parts_mut(ptr.cast::<MaybeUninit<T>>(), len)
        },
        _ => &mut [],
    }
}

/// Writable values, zeroed first (an output array that may be uninitialised: `INFO`, `W`,
/// `ICNTL`, `CNTL`).
///
/// # Safety
/// As [`uninit_mut`].
unsafe fn zeroed_mut<'s, T: Copy + Default>(ptr: *mut T, len: i32) -> &'s mut [T] {
    // SAFETY: guaranteed by the caller.
    let values = unsafe { uninit_mut(ptr, len) };
    values.fill(MaybeUninit::new(T::default()));
    // SAFETY: every value was just initialised.
    unsafe { super::assume_init(values) }
}

/// MA27ID: default controls (`CNTL(1) = 0.1`, the threshold; Ipopt sets its own).
///
/// # Safety
/// `icntl` and `cntl` point to MA27's 30 integers and 5 reals.
pub(crate) unsafe extern "C" fn ma27id(icntl: *mut sys::ipfint, cntl: *mut f64) {
    // SAFETY: MA27's documented array lengths, which Ipopt's interface allocates.
    let (icntl, cntl) = unsafe {
        (
            zeroed_mut(icntl, LEN_ICNTL as i32),
            zeroed_mut(cntl, LEN_CNTL as i32),
        )
    };
    if let [out, diag, ..] = icntl {
        (*out, *diag) = (6, 6);
    }
    if let [u, frac, ..] = cntl {
        (*u, *frac) = (0.1, 1.0);
    }
}

/// MA27AD: analysis of the pattern `IRN`/`ICN` (1-based, `NZ` entries).
///
/// # Safety
/// The pointers follow MA27AD's contract: `IRN`, `ICN` of `NZ` entries, `IKEEP` of `3N`,
/// `INFO` of 20, scalars valid.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27ad(
    n: *mut sys::ipfint,
    nz: *mut sys::ipfint,
    irn: *const sys::ipfint,
    icn: *const sys::ipfint,
    _iw: *mut sys::ipfint,
    _liw: *mut sys::ipfint,
    ikeep: *mut sys::ipfint,
    _iw1: *mut sys::ipfint,
    nsteps: *mut sys::ipfint,
    _iflag: *mut sys::ipfint,
    _icntl: *mut sys::ipfint,
    _cntl: *mut f64,
    info: *mut sys::ipfint,
    ops: *mut f64,
) {
    // SAFETY: INFO has 20 entries, N and NZ are valid scalars (MA27AD's contract).
    let (info, n, nz) = unsafe { (zeroed_mut(info, LEN_INFO as i32), *n, *nz) };
    if n < 1 {
        info[0] = -1;
        return;
    }
    if nz < 0 {
        info[0] = -2;
        return;
    }
    let Some(len3) = n.checked_mul(3) else {
        info[0] = -1;
        return;
    };
    // SAFETY: IRN and ICN hold NZ entries and IKEEP 3N (written, not read), distinct arrays.
    let (irn, icn) = unsafe { (ints(irn, nz), ints(icn, nz)) };
    // No order: IKEEP zeroed, and the permutation all zeros is not one (for n > 1), so MA27BD
    // makes its own; unless the caller's memory has one for this pattern (a hint: MA27BD
    // checks it against the values as it checks any order).
    // SAFETY: IKEEP holds 3N writable values (MA27AD's contract), apart from IRN and ICN;
    // zeroed here, then written only through this slice.
    let ikeep = unsafe { zeroed_mut(ikeep, len3) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        analyse(n, irn, icn, info);
        if let Some(ordering) = super::memory::recall(n as usize, irn, icn)
            && ordering.is_valid(n as usize)
        {
            write_ordering(&ordering, ikeep);
        }
    }));
    if outcome.is_err() {
        info[0] = INTERNAL_ERROR;
    }
    // SAFETY: valid scalars.
    unsafe {
        *nsteps = 1;
        *ops = 0.0;
    }
}

/// MA27BD: factorization of the values at the start of `A` (pattern `IRN`/`ICN`).
///
/// # Safety
/// MA27BD's contract: `IRN`, `ICN` of `NZ`, `A` of `LA ≥ NZ`, `IW` of `LIW`, `IKEEP` of `3N`
/// as MA27AD left it (or any values: they are checked), `CNTL` of 5, `INFO` of 20.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27bd(
    n: *mut sys::ipfint,
    nz: *mut sys::ipfint,
    irn: *const sys::ipfint,
    icn: *const sys::ipfint,
    a: *mut f64,
    la: *mut sys::ipfint,
    iw: *mut sys::ipfint,
    liw: *mut sys::ipfint,
    ikeep: *mut sys::ipfint,
    _nsteps: *mut sys::ipfint,
    maxfrt: *mut sys::ipfint,
    _iw1: *mut sys::ipfint,
    _icntl: *mut sys::ipfint,
    cntl: *mut f64,
    info: *mut sys::ipfint,
) {
    // SAFETY: INFO has 20 entries, CNTL 5, the scalars are valid (MA27BD's contract).
    let scalars = unsafe { (*n, *nz, *la, *liw, *cntl) };
    let (n, nz, la, liw, u) = scalars;
    // SAFETY: as above.
    let info = unsafe { zeroed_mut(info, LEN_INFO as i32) };
    if liw > 0 && !iw.is_null() {
        // No factor until one is complete: MA27CD reads this first entry to know.
        // SAFETY: IW has LIW ≥ 1 writable entries.
        unsafe { iw.write(0) };
    }
    if n < 1 {
        info[0] = -1;
        return;
    }
    if nz < 0 || la < nz {
        info[0] = -2;
        return;
    }
    let Some(len3) = n.checked_mul(3) else {
        info[0] = -1;
        return;
    };
    // SAFETY: the arrays have the lengths of MA27BD's contract and do not overlap; A and IW
    // are taken as uninitialised (but A's first NZ values, which `factorize` reads), IKEEP
    // as MA27AD (or an earlier MA27BD) wrote it.
    let (irn, icn, a, iw, ikeep) = unsafe {
        (
            ints(irn, nz),
            ints(icn, nz),
            uninit_mut(a, la),
            uninit_mut(iw, liw),
            ints_mut(ikeep, len3),
        )
    };
    #[cfg(test)]
    let captured = CAPTURED.with(|c| {
        c.borrow().is_some().then(|| Captured {
            n: n as usize,
            irn: irn.to_vec(),
            icn: icn.to_vec(),
            // SAFETY: A's first NZ values are the matrix's (MA27BD's contract).
            values: unsafe { super::assume_init(&mut a[..nz as usize]) }.to_vec(),
            pivot_tolerance: u,
            info: (0, 0),
        })
    });
    #[cfg(test)]
    let (failing, code) = FAIL_NEXT.get();
    #[cfg(test)]
    FAIL_NEXT.set((failing.saturating_sub(1), code));
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        #[cfg(test)]
        if failing > 0 {
            info[0] = code;
            return None;
        }
        factorize(n, irn, icn, a, iw, ikeep, u, info)
    }));
    match outcome {
        // SAFETY: a valid scalar.
        Ok(Some(front)) => unsafe { *maxfrt = front },
        Ok(None) => {}
        Err(_) => info[0] = INTERNAL_ERROR,
    }
    #[cfg(test)]
    if let Some(mut captured) = captured {
        captured.info = (info[0], info[14]);
        CAPTURED.with(|c| c.borrow_mut().as_mut().map(|all| all.push(captured)));
    }
}

/// MA27CD: solves with the factor in `A` and `IW`, `RHS` (`N` values) in place.
///
/// # Safety
/// MA27CD's contract: `A` of `LA`, `IW` of `LIW` as MA27BD left them, `W` of `MAXFRT`,
/// `RHS` of `N`.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27cd(
    n: *mut sys::ipfint,
    a: *mut f64,
    la: *mut sys::ipfint,
    iw: *mut sys::ipfint,
    liw: *mut sys::ipfint,
    w: *mut f64,
    maxfrt: *mut sys::ipfint,
    rhs: *mut f64,
    _iw1: *mut sys::ipfint,
    _nsteps: *mut sys::ipfint,
    _icntl: *mut sys::ipfint,
    _cntl: *mut f64,
) {
    // SAFETY: valid scalars; RHS holds N initialised values; W (MAXFRT) is work, zeroed.
    let (n, la, liw, rhs, w) = unsafe {
        let (n, la, liw, maxfrt) = (*n, *la, *liw, *maxfrt);
        (n, la, liw, reals_mut(rhs, n), zeroed_mut(w, maxfrt))
    };
    // Only the front of IW and A that MA27BD wrote is initialised: its header says how long.
    // SAFETY: IW and A as MA27BD left them (MA27CD's contract), of lengths LIW and LA.
    let factor = unsafe { written_factor(iw, liw, a, la) };
    let outcome = catch_unwind(AssertUnwindSafe(|| match factor {
        Some((iw, a)) => match FactorView::parse(iw, a) {
            Some(view) if view.n() == rhs.len() && n > 0 => {
                if w.len() >= view.work_len() {
                    view.solve(rhs, w);
                } else {
                    view.solve(rhs, &mut vec![0.0; view.work_len()]);
                }
                true
            }
            _ => false,
        },
        None => false,
    }));
    if !matches!(outcome, Ok(true)) {
        // No factor to solve with: a NaN solution makes Ipopt reject the step.
        rhs.fill(f64::NAN);
    }
}

/// Mutable reals, as [`ints_mut`].
///
/// # Safety
/// As [`ints_mut`].
unsafe fn reals_mut<'s>(ptr: *mut f64, len: i32) -> &'s mut [f64] {
    match usize::try_from(len) {
        // SAFETY: guaranteed by the caller.
        Ok(len) if len > 0 && !ptr.is_null() => unsafe { std::slice::from_raw_parts_mut(ptr, len) },
        _ => &mut [],
    }
}

/// The fronts of `IW` and `A` that hold MA27BD's factor, or `None` when `IW` holds none.
/// MA27BD writes `IW(1)` first (0 until a factor is complete), and the rest of the header
/// with the factor; nothing beyond the header's lengths is read.
///
/// # Safety
/// `iw` and `a` point to `liw` and `la` values as MA27BD left them, aliased by nothing.
unsafe fn written_factor<'s>(
    iw: *const i32,
    liw: i32,
    a: *const f64,
    la: i32,
) -> Option<(&'s [i32], &'s [f64])> {
    let (liw, la) = (usize::try_from(liw).ok()?, usize::try_from(la).ok()?);
    if iw.is_null() || a.is_null() || liw < super::factor::HEADER {
        return None;
    }
    // SAFETY: IW(1) was written by MA27BD; the rest of the header only with a factor, marked
    // by MAGIC in IW(1).
    let header = unsafe {
        if iw.read() != super::factor::MAGIC {
            return None;
        }
        std::slice::from_raw_parts(iw, super::factor::HEADER)
    };
    let (ints, reals) = FactorView::lengths(header)?;
    if ints > liw || reals > la {
        return None;
    }
    // SAFETY: MA27BD initialised these fronts when it wrote the header.
    unsafe {
        Some((
            std::slice::from_raw_parts(iw, ints),
            std::slice::from_raw_parts(a, reals),
        ))
    }
}
