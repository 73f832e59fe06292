//! The soles of two feet on the ground together kept apart (step adjustment): along `n`,
//! the axis that separates the two soles as written by the widest gap, the gap
//! `(p_b − p_a)·n − h_a(n) − h_b(−n)` is at least `min(gap_written, clearance)`. With the
//! contacts displaced by `d` (foot frame, turned by the yaw `R`), the gap is
//! `gap_written + n·R_b d_b − n·R_a d_a`: one linear row per pair, feasible at `d = 0`, free
//! along the other axis (a foot may land shorter or longer beside the other).

use super::linear_rows::{LinearRow, LinearRows, LinearRowsKind};

/// One row: `Σ c·x[var] ≥ lower` (`lower` in m).
pub type ClearanceRow = LinearRow;

/// The rows of one replan.
pub type SoleClearance = LinearRows<Clearance>;

/// [`SoleClearance`]'s kind.
#[derive(Debug, Clone, Copy)]
pub struct Clearance;

impl LinearRowsKind for Clearance {
    const NAME: &'static str = "sole clearance";
}
