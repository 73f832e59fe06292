//! Our own sparse symmetric indefinite solver, plugged into Ipopt's MA27 slot. It knows
//! nothing of walking.
//!
//! - [`SymmetricMatrix`]: triplets as MA27 takes them, assembled.
//! - [`ordering`]: rows with a zero or tiny diagonal matched with a neighbour into 2×2 blocks,
//!   the blocks ordered by AMD (the `amd` crate) on the compressed graph.
//! - [`factor`]: the block `LDLᵀ`, its exact inertia, singularity, and solves.
//! - [`ma27`]: MA27's calling convention exactly, every bit of state in the arrays Ipopt
//!   owns, so that concurrent solves share nothing and need no lock.
//!
//! Why pairs: in a KKT matrix `[H + Σ, Jᵀ; J, −δI]` with `δ = 0`, a constraint row has a zero
//! diagonal. An ordering chosen from the pattern alone may eliminate it before any of its
//! variables, and the 1×1 pivot there is exactly zero although the matrix is not singular.
//! Eliminating the row together with its strongest variable as one 2×2 block cannot meet that
//! zero: the block `[[h, j], [j, 0]]` has determinant `−j² < 0` whatever comes before it.
//! A pivot that the values show to be bad in its place (round-off only, or one whose column
//! of `L` grows past `1/CNTL(1)`) gets a partner if it has none (a slack whose `Σ` has become
//! tiny, with its constraint), and is delayed otherwise: its block moves after all others,
//! and the factorization is repeated (at most a few times). Rows whose column of `L` merely
//! grew are delayed only when few, or once Ipopt has asked for a stricter threshold: at its
//! first one a factor with many such rows is returned as it is (see
//! `MAX_GROWN_ACCEPTED_DELAYS`). The pairing and the delays are kept in `IKEEP` for the
//! next matrix, which is almost always alike, and, for a caller that installs a
//! [`PatternMemory`], for the next solve of the same pattern. A pivot that is still zero
//! once delayed means the matrix is singular, and is reported so (MA27's `INFO(1) = 3`).

mod deadline;
mod dense;
pub mod factor;
pub mod ma27;
mod matrix;
mod memory;
pub mod ordering;
#[cfg(test)]
mod tests;

#[cfg(test)]
pub use factor::Factor;
pub use factor::{FactorError, FactorView, Grown};
pub use matrix::SymmetricMatrix;
pub(crate) use memory::installed as memory_installed;
pub use memory::{PatternMemory, with_memory};
pub use ordering::Ordering;
use std::mem::MaybeUninit;
use std::time::Instant;

/// Diagonals below this fraction of their row's largest entry get a partner before any
/// factorization: the constraint rows of a KKT matrix (zero or `−δ_c`).
const SMALL_DIAGONAL: f64 = 1e-8;
/// Factorizations tried per matrix, each pairing or delaying the rows the previous one
/// found wanting.
const ATTEMPTS: usize = 8;
/// Delays kept for the next matrix before they are forgotten (or `n/50`, if larger): each
/// delayed row adds a row of fill at the end.
const MAX_DELAYED: usize = 16;
/// At Ipopt's first threshold (`CNTL(1)` ≤ [`FIRST_PIVOT_TOLERANCE`]) a factor whose `L`
/// grew past `1/CNTL(1)` in more rows than this (or `n/1000`, if larger), but nowhere past
/// [`GROWTH_CAP`], is returned as it is rather than redone with those rows delayed. It is
/// exact in exact arithmetic; delaying hundreds of rows to the end makes a dense trailing
/// block (on the 1280-interval walk, 286 rows made the factor 5× larger and 20× slower, 300
/// of a 515 ms solve, for the same iterations and optimum). Ipopt's iterative refinement
/// judges the solves, and when they are not accurate enough it raises `CNTL(1)`, and then the
/// rows are delayed.
const MAX_GROWN_ACCEPTED_DELAYS: usize = 16;
/// No factor with an entry of `L` larger than this is ever returned: past it the round-off of
/// the elimination (`ε·|L|²` relative to the matrix) can reach the small eigenvalues of a
/// late-barrier KKT matrix and change the inertia read from `D`. Such rows are delayed, and
/// if the attempts run out the matrix goes to the dense block, whose pivots bound the growth.
const GROWTH_CAP: f64 = 1e10;
/// The largest dense block factorized, in multiply-adds (`m³/3`, [`dense::operations`]):
/// about a second here, a block of 1442 rows. Past it a factorization gives up
/// ([`FactorError::NoFactor`]), which Ipopt takes as a fatal error, rather than run for
/// many seconds (a KKT matrix of ours needs at most a few dozen delayed rows).
const DENSE_BLOCK_OPERATIONS: f64 = 1e9;
/// Ipopt's `ma27_pivtol` default, the threshold of its first try at every matrix.
const FIRST_PIVOT_TOLERANCE: f64 = 1e-8;

/// An order with no pairs, from the pattern alone (what MA27's analysis can know).
pub fn pattern_ordering(matrix: &SymmetricMatrix) -> Ordering {
    let n = matrix.n();
    ordering::order(matrix, &vec![None; n], vec![false; n], vec![false; n])
}

/// Factorizes `matrix` into arrays of its own (the tests' entry point; Ipopt's goes through
/// [`ma27`]), starting from `ordering` and pairing rows as the values demand;
/// `ordering` is left as the one the factor used, to start the next matrix from.
#[cfg(test)]
pub(crate) fn factorize(
    matrix: &SymmetricMatrix,
    ordering: &mut Ordering,
    pivot_tolerance: f64,
) -> Result<Factor, FactorError> {
    let mut storage = OwnedStorage::default();
    let grown = factorize_within(
        matrix,
        ordering,
        pivot_tolerance,
        &mut storage,
        &mut AnalysisCache::default(),
    )?;
    Ok(Factor {
        ints: storage.ints,
        reals: storage.reals,
        grown,
    })
}

/// Where a factorization writes its factor.
pub trait FactorStorage {
    /// Room for `ints` integers and `reals` reals, or `None` when there is not that much.
    fn room(&mut self, ints: usize, reals: usize) -> Option<(&mut [i32], &mut [f64])>;
}

/// Arrays sized to each factor.
#[cfg(test)]
#[derive(Debug, Default)]
pub struct OwnedStorage {
    /// The integers of the last factor.
    pub ints: Vec<i32>,
    /// Its reals.
    pub reals: Vec<f64>,
}

#[cfg(test)]
impl FactorStorage for OwnedStorage {
    fn room(&mut self, ints: usize, reals: usize) -> Option<(&mut [i32], &mut [f64])> {
        self.ints.resize(ints, 0);
        self.reals.resize(reals, 0.0);
        Some((&mut self.ints, &mut self.reals))
    }
}

/// Arrays of fixed length (Ipopt's `IW` and `A`), uninitialised as Ipopt allocates them: the
/// factor at their front, if it fits. The front is zeroed before it is lent out as slices (no
/// reference to uninitialised memory is ever made), and only as far as no earlier attempt
/// already did.
#[derive(Debug)]
pub(crate) struct FixedStorage<'a> {
    ints: &'a mut [MaybeUninit<i32>],
    reals: &'a mut [MaybeUninit<f64>],
    /// How many values at the front of each array are initialised.
    init: (usize, usize),
}

impl<'a> FixedStorage<'a> {
    /// Storage over `ints` and `reals`, of which the first `init.0` and `init.1` values are
    /// initialised.
    pub(crate) fn new(
        ints: &'a mut [MaybeUninit<i32>],
        reals: &'a mut [MaybeUninit<f64>],
        init: (usize, usize),
    ) -> Self {
        let init = (init.0.min(ints.len()), init.1.min(reals.len()));
        Self { ints, reals, init }
    }

    /// The lengths of the two arrays.
    pub(crate) fn capacity(&self) -> (usize, usize) {
        (self.ints.len(), self.reals.len())
    }

    /// The initialised fronts of the two arrays (where the last factor was written).
    pub(crate) fn initialised(&mut self) -> (&mut [i32], &mut [f64]) {
        let (i, r) = self.init;
        // SAFETY: the fronts up to `init` are initialised (by the caller of `new` or `room`).
        unsafe {
            (
                assume_init(&mut self.ints[..i]),
                assume_init(&mut self.reals[..r]),
            )
        }
    }
}

/// The slice as initialised values.
///
/// # Safety
/// Every value of `values` is initialised.
pub(crate) unsafe fn assume_init<T: Copy>(values: &mut [MaybeUninit<T>]) -> &mut [T] {
    // SAFETY: initialised (the caller's promise); `MaybeUninit<T>` has the layout of `T`.
    unsafe { &mut *(std::ptr::from_mut(values) as *mut [T]) }
}

impl FactorStorage for FixedStorage<'_> {
    fn room(&mut self, ints: usize, reals: usize) -> Option<(&mut [i32], &mut [f64])> {
        if ints > self.ints.len() || reals > self.reals.len() {
            return None;
        }
        if ints > self.init.0 {
            self.ints[self.init.0..ints].fill(MaybeUninit::new(0));
            self.init.0 = ints;
        }
        if reals > self.init.1 {
            self.reals[self.init.1..reals].fill(MaybeUninit::new(0.0));
            self.init.1 = reals;
        }
        // SAFETY: both fronts were initialised just above or before (`init`).
        unsafe {
            Some((
                assume_init(&mut self.ints[..ints]),
                assume_init(&mut self.reals[..reals]),
            ))
        }
    }
}

#[cfg(test)]
thread_local! {
    /// The numeric factorizations tried for each matrix factorized on this thread, in
    /// order: a test's count of failed attempts.
    pub(crate) static ATTEMPTS_MADE: std::cell::RefCell<Vec<usize>> =
        const { std::cell::RefCell::new(Vec::new()) };
    /// The orderings made (rows paired and AMD run) on this thread.
    pub(crate) static ORDERINGS_MADE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    /// The analyses made afresh (not taken from an [`AnalysisCache`]) on this thread.
    pub(crate) static ANALYSES_MADE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    /// The dense blocks factorized (factors with delayed rows) on this thread.
    pub(crate) static DENSE_BLOCKS_MADE: std::cell::Cell<usize> =
        const { std::cell::Cell::new(0) };
    /// The orderings an installed [`PatternMemory`] recalled on this thread.
    pub(crate) static ORDERINGS_RECALLED: std::cell::Cell<usize> =
        const { std::cell::Cell::new(0) };
}

/// Pairs the rows `forced` asks partners for and orders them afresh, keeping `delayed`. A
/// row that needed a partner and found none free (its neighbours all matched first) would
/// be a zero 1×1 pivot unless the fill of earlier pivots reached it, which the order does
/// not promise: it is delayed from the start, into the dense block that picks its pivots by
/// value, rather than found out by a failed factorization. (On the paper's stairs every
/// replan's first factorization failed so, on one such row: a wasted attempt and a second
/// ordering per replan.) Past [`MAX_DELAYED`] such rows they take their chances instead,
/// as a large dense block would cost more than a retry.
fn pair_and_order(matrix: &SymmetricMatrix, forced: Vec<bool>, mut delayed: Vec<bool>) -> Ordering {
    #[cfg(test)]
    ORDERINGS_MADE.with(|c| c.set(c.get() + 1));
    let partner = ordering::match_pairs(matrix, &forced, &matrix.neighbours());
    let lonely: Vec<usize> = (0..matrix.n())
        .filter(|&i| forced[i] && partner[i].is_none() && !delayed[i])
        .collect();
    if lonely.len() <= MAX_DELAYED {
        for i in lonely {
            delayed[i] = true;
        }
    }
    ordering::order(matrix, &partner, forced, delayed)
}

/// The last analysis made for one matrix pattern, and the ordering it was made under: the
/// symbolic work that the next matrix of the pattern (Ipopt's next iteration) needs again
/// when its ordering has not changed. The caller keeps it with the pattern it was made for.
#[derive(Debug, Default)]
pub struct AnalysisCache(Option<(Ordering, factor::Analysis)>);

impl AnalysisCache {
    /// `matrix` analysed under `ordering`: the kept analysis with `matrix`'s values when it
    /// was made under the same blocks, else a new one.
    fn analysis(&mut self, matrix: &SymmetricMatrix, ordering: &Ordering) -> factor::Analysis {
        match self.0.take() {
            Some((kept, mut analysis))
                if kept.perm == ordering.perm
                    && kept.pair_start == ordering.pair_start
                    && kept.delayed == ordering.delayed =>
            {
                analysis.fill(matrix);
                analysis
            }
            _ => {
                #[cfg(test)]
                ANALYSES_MADE.with(|c| c.set(c.get() + 1));
                factor::Analysis::new(matrix, ordering)
            }
        }
    }

    /// The heap bytes it holds.
    fn bytes(&self) -> usize {
        self.0.as_ref().map_or(0, |(ordering, analysis)| {
            ordering.bytes() + analysis.bytes()
        })
    }

    /// Keeps `analysis`, made under `ordering`.
    fn keep(&mut self, ordering: &Ordering, analysis: factor::Analysis) {
        match &mut self.0 {
            Some((kept, slot)) => {
                kept.clone_from(ordering);
                *slot = analysis;
            }
            None => self.0 = Some((ordering.clone(), analysis)),
        }
    }
}

/// [`factorize`] into `storage`: a factor that would not fit is not computed
/// ([`FactorError::TooSmall`], with the sizes it needs). Returns the rows whose column of `L`
/// grew past `1/pivot_tolerance` in the factor written (never past [`GROWTH_CAP`]).
/// `analyses` holds the last analysis of `matrix`'s pattern, if the caller kept one, and
/// receives the one this factorization used. The solve's deadline is checked before every
/// attempt and inside the dense block ([`FactorError::DeadlinePassed`]).
pub fn factorize_within(
    matrix: &SymmetricMatrix,
    ordering: &mut Ordering,
    pivot_tolerance: f64,
    storage: &mut impl FactorStorage,
    analyses: &mut AnalysisCache,
) -> Result<Grown, FactorError> {
    #[cfg(test)]
    ATTEMPTS_MADE.with(|a| a.borrow_mut().push(0));
    if deadline::passed() {
        return Err(FactorError::DeadlinePassed);
    }
    let n = matrix.n();
    let scales = matrix.row_scales();
    prepare_ordering(matrix, ordering, &scales);
    // A usable factor with growth under the cap, by its ordering: factorized again into
    // `storage` if no later attempt does better (the arrays are shared by the attempts; the
    // factorization is deterministic).
    let mut kept: Option<Ordering> = None;
    let mut factorize_under = |ordering: &Ordering| {
        factorize_once(
            matrix,
            ordering,
            pivot_tolerance,
            &scales,
            storage,
            analyses,
        )
    };
    for attempt in 0..ATTEMPTS {
        if attempt > 0 && deadline::passed() {
            return Err(FactorError::DeadlinePassed);
        }
        if dense_operations(ordering) > DENSE_BLOCK_OPERATIONS {
            break;
        }
        #[cfg(test)]
        ATTEMPTS_MADE.with(|a| *a.borrow_mut().last_mut().expect("counted") += 1);
        let rows = match factorize_under(ordering) {
            Ok(grown) if grown.rows.is_empty() => return Ok(grown),
            Ok(grown)
                if grown.largest <= GROWTH_CAP
                    && pivot_tolerance <= FIRST_PIVOT_TOLERANCE
                    && grown.rows.len() > MAX_GROWN_ACCEPTED_DELAYS.max(n / 1000) =>
            {
                return Ok(grown);
            }
            // Usable, with growth: kept in case delaying its rows does not do better.
            Ok(grown) => {
                if grown.largest <= GROWTH_CAP {
                    kept = Some(ordering.clone());
                }
                grown.rows
            }
            Err(FactorError::Delay(rows)) => rows,
            Err(e) => return Err(e),
        };
        *ordering = pair_or_delay(matrix, ordering, rows);
    }
    if deadline::passed() {
        return Err(FactorError::DeadlinePassed);
    }
    // Out of attempts: the factor with growth under the cap if there was one, else every row
    // in the dense block, whose pivots are chosen by their values (singular only if the
    // matrix is), if that is affordable.
    match kept {
        Some(o) => *ordering = o,
        None if dense::operations(n) <= DENSE_BLOCK_OPERATIONS => {
            *ordering = ordering.delay(&(0..n).collect::<Vec<_>>());
        }
        None => return Err(FactorError::NoFactor),
    }
    factorize_under(ordering)
}

/// The multiply-adds of `ordering`'s dense block (its delayed rows).
fn dense_operations(ordering: &Ordering) -> f64 {
    dense::operations(ordering.delayed.iter().filter(|d| **d).count())
}

/// Makes `ordering` one for `matrix`: from the pattern if it is none, with every row of a
/// small diagonal (`scales`: the rows' largest entries) paired, and its delays forgotten
/// once they have piled up.
fn prepare_ordering(matrix: &SymmetricMatrix, ordering: &mut Ordering, scales: &[f64]) {
    let n = matrix.n();
    let small: Vec<usize> = (0..n)
        .filter(|&i| matrix.diagonal()[i].abs() <= SMALL_DIAGONAL * scales[i])
        .collect();
    if !ordering.is_valid(n) {
        // No order yet: from the pattern, unless rows are about to be paired, which makes a
        // new order on the paired graph anyway.
        *ordering = if small.is_empty() {
            pattern_ordering(matrix)
        } else {
            Ordering {
                perm: (0..n).collect(),
                pair_start: vec![false; n],
                forced: vec![false; n],
                delayed: vec![false; n],
            }
        };
    }
    let wanting: Vec<usize> = small.into_iter().filter(|&i| !ordering.forced[i]).collect();
    let too_many_delays = ordering.delayed.iter().filter(|d| **d).count() > MAX_DELAYED.max(n / 50);
    if !wanting.is_empty() || too_many_delays {
        // New rows to pair: pair afresh, keeping the delays the values asked for before
        // (the next matrix is alike), unless they have piled up.
        let mut forced = ordering.forced.clone();
        for &i in &wanting {
            forced[i] = true;
        }
        let delayed = if too_many_delays {
            vec![false; n]
        } else {
            ordering.delayed.clone()
        };
        *ordering = pair_and_order(matrix, forced, delayed);
    }
}

/// The ordering for the next attempt after `rows` were found wanting: a bad 1×1 pivot gets a
/// partner if it has none yet; a bad pair is delayed.
fn pair_or_delay(matrix: &SymmetricMatrix, ordering: &Ordering, rows: Vec<usize>) -> Ordering {
    let partner = ordering.partners();
    let (unpaired, paired): (Vec<usize>, Vec<usize>) = rows
        .into_iter()
        .partition(|&i| partner[i].is_none() && !ordering.forced[i]);
    if unpaired.is_empty() {
        return ordering.delay(&paired);
    }
    let mut forced = ordering.forced.clone();
    for &i in &unpaired {
        forced[i] = true;
    }
    pair_and_order(matrix, forced, ordering.delayed.clone()).delay(&paired)
}

/// Runs one Ipopt solve (`solve`) with `deadline` on this thread, where the factorizations it
/// makes check it ([`factorize_within`]); returns `solve`'s result and whether the deadline
/// passed during a factorization (which then answered with a fatal error, ending the solve).
/// Afterwards the thread keeps nothing of the solve: the last pattern's assembly and analysis
/// (megabytes for a long plan, on every thread of a pool that ever solved) are dropped; a
/// [`PatternMemory`] installed around the solve keeps what it holds, for its caller.
pub(crate) fn during_solve<R>(deadline: Option<Instant>, solve: impl FnOnce() -> R) -> (R, bool) {
    /// Puts the thread back as it was, also when `solve` unwinds.
    struct End(Option<(Option<deadline::DeadlineState>, bool)>);
    impl Drop for End {
        fn drop(&mut self) {
            if let Some(before) = self.0.take() {
                deadline::restore(before);
            }
            memory::forget_last_pattern();
        }
    }
    let mut end = End(Some(deadline::install(deadline)));
    let result = solve();
    let passed = end.0.take().is_some_and(deadline::restore);
    drop(end);
    (result, passed)
}

/// One factorization of `matrix` under `ordering` into `storage` (nothing computed if it
/// would not fit), from the pattern's kept analysis when it was made under this ordering;
/// the analysis used is kept for the next one.
fn factorize_once(
    matrix: &SymmetricMatrix,
    ordering: &Ordering,
    pivot_tolerance: f64,
    scales: &[f64],
    storage: &mut impl FactorStorage,
    analyses: &mut AnalysisCache,
) -> Result<Grown, FactorError> {
    let analysis = analyses.analysis(matrix, ordering);
    let (ints, reals) = analysis.factor_len();
    let result = match storage.room(ints, reals) {
        Some((int_room, real_room)) => {
            analysis.factorize_into(ordering, pivot_tolerance, scales, int_room, real_room)
        }
        None => Err(FactorError::TooSmall { ints, reals }),
    };
    analyses.keep(ordering, analysis);
    result
}
