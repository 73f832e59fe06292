//! The deadline of the solve running on this thread, as the factorizations see it.
//!
//! Ipopt looks at the clock only between iterations and the solver's callbacks at derivative
//! evaluations, while one factorization may retry a few times and end in a dense block of a
//! thousand rows (about a second). So the solve's deadline is put on its thread for the
//! duration of the solve ([`super::during_solve`]; Ipopt runs the linear solver on the thread
//! that called it), and the factorization checks it before every attempt and every few million
//! operations of a dense block. Once it has passed it stays passed for the rest of the solve:
//! every factorization answers at once with a fatal error, which ends Ipopt's solve, and the
//! caller learns that the deadline, not the solver, ended it.

use std::cell::Cell;
use std::time::Instant;

#[derive(Debug, Clone, Copy)]
enum Deadline {
    /// Wall time.
    At(Instant),
    /// The crate's own tests' clock: the deadline passes at the check after this many more.
    #[cfg(test)]
    AfterChecks(usize),
}

thread_local! {
    static DEADLINE: Cell<Option<Deadline>> = const { Cell::new(None) };
    static PASSED: Cell<bool> = const { Cell::new(false) };
    /// A counted deadline for the next solve on this thread (tests only).
    #[cfg(test)]
    static INJECTED: Cell<Option<usize>> = const { Cell::new(None) };
    /// The checks made on this thread (tests only).
    #[cfg(test)]
    pub(crate) static CHECKS_MADE: Cell<usize> = const { Cell::new(0) };
}

/// Whether the deadline has passed: read from the clock until it has, and from then on
/// `true` until the solve ends. Without a deadline, `false`.
pub(crate) fn passed() -> bool {
    if PASSED.get() {
        return true;
    }
    #[cfg(test)]
    CHECKS_MADE.set(CHECKS_MADE.get() + 1);
    let now = match DEADLINE.get() {
        None => false,
        Some(Deadline::At(at)) => Instant::now() >= at,
        #[cfg(test)]
        Some(Deadline::AfterChecks(0)) => true,
        #[cfg(test)]
        Some(Deadline::AfterChecks(left)) => {
            DEADLINE.set(Some(Deadline::AfterChecks(left - 1)));
            false
        }
    };
    PASSED.set(now);
    now
}

/// Puts `deadline` on this thread (none: the solve has no deadline); returns what was there,
/// for [`restore`].
pub(super) fn install(deadline: Option<Instant>) -> (Option<DeadlineState>, bool) {
    #[cfg(test)]
    let installed = match INJECTED.take() {
        Some(checks) => Some(Deadline::AfterChecks(checks)),
        None => deadline.map(Deadline::At),
    };
    #[cfg(not(test))]
    let installed = deadline.map(Deadline::At);
    (
        DEADLINE.replace(installed).map(DeadlineState),
        PASSED.replace(false),
    )
}

/// Whether the deadline passed during the solve, and the thread's state put back as it was.
pub(super) fn restore((deadline, passed): (Option<DeadlineState>, bool)) -> bool {
    DEADLINE.set(deadline.map(|d| d.0));
    PASSED.replace(passed)
}

/// A deadline as [`install`] found it.
#[derive(Debug, Clone, Copy)]
pub(super) struct DeadlineState(Deadline);

/// The next solve on this thread gets a counted deadline, whatever its own: it passes at the
/// check after `checks` checks (the tests' injected clock; wall time never decides a test).
#[cfg(test)]
pub(crate) fn inject_after_checks(checks: usize) {
    INJECTED.set(Some(checks));
}
