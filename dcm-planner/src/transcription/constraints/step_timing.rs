//! The rules a replan's step timing keeps, all linear in the timing variables `τ` (and the
//! displacements `d`):
//! - **phases**: the duration of every phase the shifts change stays at least one sampling
//!   time (or what it was, if shorter), and the time left to the phase in progress's end at
//!   least a quarter of one (or the landing lock): the order of events is kept;
//! - **speed**: a contact landing `Δ + τ` after the replan moves at most `max_speed·(Δ + τ)`
//!   per axis of its foot frame from where the plan in force puts it,
//!   `max_speed·τ ∓ d ≥ ∓d₀ − max_speed·Δ`.

use super::linear_rows::{LinearRow, LinearRows, LinearRowsKind};

/// One row: `Σ c·x[var] ≥ lower` (`lower` in s, or m for a speed row).
pub type TimingRow = LinearRow;

/// The rows of one replan.
pub type StepTiming = LinearRows<Timing>;

/// [`StepTiming`]'s kind.
#[derive(Debug, Clone, Copy)]
pub struct Timing;

impl LinearRowsKind for Timing {
    const NAME: &'static str = "step timing";
}
