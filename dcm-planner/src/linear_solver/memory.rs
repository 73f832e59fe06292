//! Orderings remembered across solves, for a caller that solves problems of the same
//! structure again and again: a replanner over a receding window on a periodic gait meets
//! each KKT pattern again one gait period later (a 20-step walk at 0.05 s: 384 replans, 99
//! patterns, each back every 36 replans).
//!
//! MA27's analysis leaves `IKEEP` without an order, so the first factorization of every
//! solve pairs the rows and runs AMD afresh (a tenth of a windowed replan), and meets again
//! the pivots that the last solve of that pattern had to delay. With a memory installed on
//! the thread ([`with_memory`]), the analysis of a pattern met before hands the first
//! factorization the ordering that the last factorization of that pattern ended with.
//!
//! An ordering is only ever a hint: the factorization judges every pivot by its values and
//! pairs, delays or re-orders as they demand (as it does with any `IKEEP` it is given), so a
//! remembered ordering changes how much work a factorization does, never whether its factor
//! is right. That is also why patterns are told apart by a 64-bit hash and not compared
//! whole: two patterns that collide cost time, not correctness. A remembered ordering does
//! change the round-off of a solve, so the memory is the caller's: solves without one
//! (every plan) depend on nothing but their problem, and a caller's solves on nothing but
//! the sequence of its own calls. The memory sits on the solving thread for the duration of
//! the call (Ipopt runs its linear solver on the thread that called the solve), so threads
//! share nothing and take no lock.

use super::ordering::Ordering;
use std::cell::RefCell;
use std::hash::{Hash, Hasher};

/// How many patterns a memory keeps (the least recently used is forgotten first): a gait
/// period of up to 64 replans, at about `12 n` bytes each.
const CAPACITY: usize = 64;

/// Orderings by the pattern (`N`, `IRN`, `ICN`) they were made for.
#[derive(Debug, Default)]
pub struct OrderingMemory {
    entries: Vec<Entry>,
    /// The entry of the pattern under factorization (the last analysed).
    current: Option<usize>,
    /// Uses so far, to find the least recently used entry.
    clock: u64,
    /// Analyses that found their pattern's ordering, and analyses that did not.
    hits: usize,
    misses: usize,
}

#[derive(Debug)]
struct Entry {
    key: u64,
    ordering: Option<Ordering>,
    used: u64,
}

/// A pattern's key: std's SipHash with its fixed keys (the same on every run).
fn key(n: usize, irn: &[i32], icn: &[i32]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    n.hash(&mut h);
    irn.hash(&mut h);
    icn.hash(&mut h);
    h.finish()
}

impl OrderingMemory {
    /// An empty memory.
    pub fn new() -> Self {
        Self::default()
    }

    /// Analyses that found an ordering for their pattern, and analyses that did not.
    #[cfg(test)]
    pub fn hits_and_misses(&self) -> (usize, usize) {
        (self.hits, self.misses)
    }

    /// The ordering last remembered for this pattern, if any; the pattern becomes the one
    /// that [`OrderingMemory::remember`] stores for.
    pub(super) fn recall(&mut self, n: usize, irn: &[i32], icn: &[i32]) -> Option<Ordering> {
        let key = key(n, irn, icn);
        self.clock += 1;
        let at = match self.entries.iter().position(|e| e.key == key) {
            Some(at) => at,
            None => {
                let entry = Entry {
                    key,
                    ordering: None,
                    used: 0,
                };
                if self.entries.len() < CAPACITY {
                    self.entries.push(entry);
                    self.entries.len() - 1
                } else {
                    let oldest = (0..self.entries.len())
                        .min_by_key(|&i| self.entries[i].used)
                        .expect("a full memory has entries");
                    self.entries[oldest] = entry;
                    oldest
                }
            }
        };
        self.entries[at].used = self.clock;
        self.current = Some(at);
        let ordering = self.entries[at].ordering.clone();
        match ordering {
            Some(_) => self.hits += 1,
            None => self.misses += 1,
        }
        ordering
    }

    /// Stores the ordering that a factorization of the current pattern ended with.
    pub(super) fn remember(&mut self, ordering: &Ordering) {
        if let Some(entry) = self.current.and_then(|at| self.entries.get_mut(at)) {
            match &mut entry.ordering {
                Some(kept) => kept.clone_from(ordering),
                None => entry.ordering = Some(ordering.clone()),
            }
        }
    }
}

thread_local! {
    /// The memory of the solve running on this thread, if its caller gave one.
    static INSTALLED: RefCell<Option<OrderingMemory>> = const { RefCell::new(None) };
}

/// Runs `solve` with `memory` installed on this thread: the MA27 entry points it calls start
/// from, and update, the orderings remembered there. The memory is put back afterwards, also
/// when `solve` unwinds.
pub fn with_memory<R>(memory: &mut OrderingMemory, solve: impl FnOnce() -> R) -> R {
    struct PutBack<'a>(&'a mut OrderingMemory, Option<OrderingMemory>);
    impl Drop for PutBack<'_> {
        fn drop(&mut self) {
            if let Some(used) = INSTALLED.with(|m| m.replace(self.1.take())) {
                *self.0 = used;
            }
        }
    }
    // An outer memory (never, for our callers: a solve does not solve) is restored after.
    let outer = INSTALLED.with(|m| m.replace(Some(std::mem::take(memory))));
    let _put_back = PutBack(memory, outer);
    solve()
}

/// [`OrderingMemory::recall`] on the installed memory; `None` when there is none.
pub(crate) fn recall(n: usize, irn: &[i32], icn: &[i32]) -> Option<Ordering> {
    INSTALLED.with(|m| m.borrow_mut().as_mut()?.recall(n, irn, icn))
}

/// [`OrderingMemory::remember`] on the installed memory, if any.
pub(crate) fn remember(ordering: &Ordering) {
    INSTALLED.with(|m| {
        if let Some(memory) = m.borrow_mut().as_mut() {
            memory.remember(ordering);
        }
    });
}
