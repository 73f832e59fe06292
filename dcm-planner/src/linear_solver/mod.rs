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
//! next matrix, which is almost always alike. A pivot that is still zero once delayed means
//! the matrix is singular, and is reported so (MA27's `INFO(1) = 3`).

pub mod factor;
pub mod ma27;
mod matrix;
pub mod ordering;

pub use factor::{Factor, FactorError, FactorView};
pub use matrix::SymmetricMatrix;
pub use ordering::Ordering;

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
/// grew past `1/CNTL(1)` in more rows than this (or `n/1000`, if larger) is returned as it is
/// rather than redone with those rows delayed. It is exact in exact arithmetic; delaying
/// hundreds of rows to the end makes a dense trailing block (on the 1280-interval walk, 286
/// rows made the factor 5× larger and 20× slower, 300 of a 515 ms solve, for the same
/// iterations and optimum). Ipopt's iterative refinement judges the solves, and when they
/// are not accurate enough it raises `CNTL(1)`, and then the rows are delayed.
const MAX_GROWN_ACCEPTED_DELAYS: usize = 16;
/// Ipopt's `ma27_pivtol` default, the threshold of its first try at every matrix.
const FIRST_PIVOT_TOLERANCE: f64 = 1e-8;

/// An order with no pairs, from the pattern alone (what MA27's analysis can know).
pub fn pattern_ordering(matrix: &SymmetricMatrix) -> Ordering {
    let n = matrix.n();
    ordering::order(matrix, &vec![None; n], vec![false; n], vec![false; n])
}

/// Factorizes `matrix`, starting from `ordering` and pairing rows as the values demand;
/// `ordering` is left as the one the factor used, to start the next matrix from.
pub fn factorize(
    matrix: &SymmetricMatrix,
    ordering: &mut Ordering,
    pivot_tolerance: f64,
) -> Result<Factor, FactorError> {
    factorize_within(matrix, ordering, pivot_tolerance, (usize::MAX, usize::MAX))
}

/// [`factorize`] into at most `capacity = (integers, reals)`: a factor that would not fit is
/// not computed ([`FactorError::TooSmall`]).
pub fn factorize_within(
    matrix: &SymmetricMatrix,
    ordering: &mut Ordering,
    pivot_tolerance: f64,
    capacity: (usize, usize),
) -> Result<Factor, FactorError> {
    let n = matrix.n();
    let scales = matrix.row_scales();
    let small: Vec<usize> = (0..n)
        .filter(|&i| matrix.diagonal()[i].abs() <= SMALL_DIAGONAL * scales[i])
        .collect();
    if !ordering.is_valid(n) {
        *ordering = pattern_ordering(matrix);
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
        let partner = ordering::match_pairs(matrix, &forced, &matrix.neighbours());
        let delayed = if too_many_delays {
            vec![false; n]
        } else {
            ordering.delayed.clone()
        };
        *ordering = ordering::order(matrix, &partner, forced, delayed);
    }
    let mut kept: Option<(Factor, Ordering)> = None;
    for _ in 0..ATTEMPTS {
        let analysis = factor::Analysis::new(matrix, ordering);
        let (ints, reals) = analysis.factor_len();
        if ints > capacity.0 || reals > capacity.1 {
            return Err(FactorError::TooSmall { ints, reals });
        }
        let rows = match analysis.factorize(ordering, pivot_tolerance, &scales) {
            Ok(f) if f.grown.is_empty() => return Ok(f),
            Ok(f)
                if pivot_tolerance <= FIRST_PIVOT_TOLERANCE
                    && f.grown.len() > MAX_GROWN_ACCEPTED_DELAYS.max(n / 1000) =>
            {
                return Ok(f);
            }
            // Usable, with growth: kept in case delaying its rows does not do better.
            Ok(f) => {
                let rows = f.grown.clone();
                kept = Some((f, ordering.clone()));
                rows
            }
            Err(FactorError::Delay(rows)) => rows,
            Err(e) => return Err(e),
        };
        // A bad 1×1 pivot gets a partner if it has none yet; a bad pair is delayed.
        let partner = ordering.partners();
        let (unpaired, paired): (Vec<usize>, Vec<usize>) = rows
            .into_iter()
            .partition(|&i| partner[i].is_none() && !ordering.forced[i]);
        if unpaired.is_empty() {
            *ordering = ordering.delay(&paired);
        } else {
            let mut forced = ordering.forced.clone();
            for &i in &unpaired {
                forced[i] = true;
            }
            let partner = ordering::match_pairs(matrix, &forced, &matrix.neighbours());
            *ordering =
                ordering::order(matrix, &partner, forced, ordering.delayed.clone()).delay(&paired);
        }
    }
    match kept {
        Some((f, o)) => {
            *ordering = o;
            Ok(f)
        }
        None => Err(FactorError::Singular { rank: 0 }),
    }
}
