//! What the factorizations keep between calls, all of it on the calling thread: the last
//! pattern's assembly and analysis, and a caller's [`PatternMemory`] of the patterns met
//! across solves, for a caller that solves problems of the same structure again and again:
//! a replanner over a receding window on a periodic gait meets each KKT pattern again one
//! gait period later (a 20-step walk at 0.05 s: 384 replans, 99 patterns, each back every 36
//! replans).
//!
//! MA27's analysis leaves `IKEEP` without an order, so the first factorization of every
//! solve pairs the rows and runs AMD afresh (a tenth of a windowed replan), and meets again
//! the pivots that the last solve of that pattern had to delay. With a memory installed on
//! the thread ([`with_memory`]), the analysis of a pattern met before hands the first
//! factorization the ordering that the last factorization of that pattern ended with.
//!
//! The memory also keeps, within a byte budget, each pattern's assembly (where each triplet
//! goes) and its last analysis, as the thread keeps them for its last pattern
//! ([`KeptPattern`]): the first factorization of a pattern met again then needs neither, when
//! its ordering has not changed. These are used only for the very same `N`, `IRN` and `ICN`,
//! compared whole, and are what the factorization would compute again from its arguments, bit
//! for bit: they change the work, never a result.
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

use super::AnalysisCache;
use super::matrix::{Assembly, SymmetricMatrix};
use super::ordering::Ordering;
use std::cell::RefCell;
use std::hash::{Hash, Hasher};

/// How many patterns a memory keeps (the least recently used is forgotten first): a gait
/// period of up to 64 replans, at about `12 n` bytes each for the orderings.
const CAPACITY: usize = 64;
/// The bytes of kept patterns ([`KeptPattern`]) a memory holds at most: the least recently
/// used patterns' are dropped past it (their orderings stay). A 2 s window at 0.05 s keeps
/// 0.29 MB per pattern, so a gait period of 36 patterns (10 MB) fits.
const KEPT_PATTERN_BUDGET: usize = 32 << 20;

/// A pattern as its last factorization left it: the triplets' places, the assembled matrix
/// (its values are the next call's to fill) and the last analysis with the ordering it was
/// made under.
#[derive(Debug)]
pub(super) struct KeptPattern {
    n: usize,
    irn: Vec<i32>,
    icn: Vec<i32>,
    pub(super) assembly: Assembly,
    pub(super) matrix: SymmetricMatrix,
    pub(super) analyses: AnalysisCache,
}

impl KeptPattern {
    /// A new pattern, assembled from its in-range triplets (`None`: an entry to ignore).
    pub(super) fn new(
        n: usize,
        irn: &[i32],
        icn: &[i32],
        triplets: &[Option<(usize, usize)>],
    ) -> Self {
        let (matrix, assembly) = SymmetricMatrix::assemble(n, triplets);
        Self {
            n,
            irn: irn.to_vec(),
            icn: icn.to_vec(),
            assembly,
            matrix,
            analyses: AnalysisCache::default(),
        }
    }

    fn is_of(&self, n: usize, irn: &[i32], icn: &[i32]) -> bool {
        self.n == n && self.irn == irn && self.icn == icn
    }

    /// The heap bytes it holds, about.
    fn bytes(&self) -> usize {
        4 * (self.irn.len() + self.icn.len())
            + self.assembly.bytes()
            + self.matrix.bytes()
            + self.analyses.bytes()
    }
}

thread_local! {
    /// The pattern last factorized on this thread when no memory is installed: Ipopt
    /// factorizes one pattern at every iteration of a solve, mostly under the ordering the
    /// last factorization ended with, so its assembly and analysis are the same work again.
    /// One pattern per thread, so solves on different threads share nothing.
    static LAST_PATTERN: RefCell<Option<KeptPattern>> = const { RefCell::new(None) };
}

/// The kept state of this pattern, if the thread's last pattern or the installed memory's
/// current pattern is this very one.
pub(super) fn take_pattern(n: usize, irn: &[i32], icn: &[i32]) -> Option<KeptPattern> {
    if let Some(kept) = LAST_PATTERN.with(|p| p.borrow_mut().take())
        && kept.is_of(n, irn, icn)
    {
        return Some(kept);
    }
    INSTALLED.with(|m| m.borrow_mut().as_mut()?.take_pattern(n, irn, icn))
}

/// Keeps `pattern` for the next factorization: in the installed memory, under its current
/// pattern, if there is one; else as the thread's last pattern.
pub(super) fn keep_pattern(pattern: KeptPattern) {
    let left = INSTALLED.with(|m| match m.borrow_mut().as_mut() {
        Some(memory) => memory.keep_pattern(pattern),
        None => Some(pattern),
    });
    if let Some(pattern) = left {
        LAST_PATTERN.with(|p| *p.borrow_mut() = Some(pattern));
    }
}

/// Drops the thread's last pattern (at the end of a solve: a thread in a pool would otherwise
/// hold a long plan's assembly and analysis, megabytes, until it solves again). An installed
/// memory keeps its own.
pub(super) fn forget_last_pattern() {
    LAST_PATTERN.with(|p| p.borrow_mut().take());
}

/// The heap bytes of the thread's last pattern (0: none kept).
#[cfg(test)]
pub(crate) fn last_pattern_bytes() -> usize {
    LAST_PATTERN.with(|p| p.borrow().as_ref().map_or(0, KeptPattern::bytes))
}

/// What was kept of each pattern (`N`, `IRN`, `ICN`) met: the ordering its last
/// factorization ended with and, within a byte budget, its [`KeptPattern`].
#[derive(Debug)]
pub struct PatternMemory {
    entries: Vec<Entry>,
    /// The bytes of kept patterns held at most.
    budget: usize,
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
    pattern: Option<KeptPattern>,
    used: u64,
}

/// A pattern's key: rustc's Fx hash (the same on every run; SipHash took 0.5 % of a
/// windowed walk here). A collision costs no exactness: a recalled ordering is only a hint
/// MA27AD checks, and a kept assembly is reused only after its whole pattern compares equal.
fn key(n: usize, irn: &[i32], icn: &[i32]) -> u64 {
    let mut h = rustc_hash::FxHasher::default();
    n.hash(&mut h);
    irn.hash(&mut h);
    icn.hash(&mut h);
    h.finish()
}

impl Default for PatternMemory {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            budget: KEPT_PATTERN_BUDGET,
            current: None,
            clock: 0,
            hits: 0,
            misses: 0,
        }
    }
}

impl PatternMemory {
    /// An empty memory.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty memory that holds at most `bytes` of kept patterns.
    #[cfg(test)]
    pub fn with_pattern_budget(bytes: usize) -> Self {
        Self {
            budget: bytes,
            ..Self::default()
        }
    }

    /// Analyses that found an ordering for their pattern, and analyses that did not.
    #[cfg(test)]
    pub fn hits_and_misses(&self) -> (usize, usize) {
        (self.hits, self.misses)
    }

    /// The heap bytes of the patterns it keeps.
    #[cfg(test)]
    pub fn kept_bytes(&self) -> usize {
        self.entries
            .iter()
            .filter_map(|e| e.pattern.as_ref().map(KeptPattern::bytes))
            .sum()
    }

    /// The ordering last remembered for this pattern, if any; the pattern becomes the one
    /// that [`PatternMemory::remember`] stores for.
    pub(super) fn recall(&mut self, n: usize, irn: &[i32], icn: &[i32]) -> Option<Ordering> {
        let key = key(n, irn, icn);
        self.clock += 1;
        let at = match self.entries.iter().position(|e| e.key == key) {
            Some(at) => at,
            None => {
                let entry = Entry {
                    key,
                    ordering: None,
                    pattern: None,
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
            Some(_) => {
                self.hits += 1;
                #[cfg(test)]
                super::ORDERINGS_RECALLED.with(|c| c.set(c.get() + 1));
            }
            None => self.misses += 1,
        }
        ordering
    }

    /// The current pattern's kept state, if it is of this very pattern.
    fn take_pattern(&mut self, n: usize, irn: &[i32], icn: &[i32]) -> Option<KeptPattern> {
        let entry = self.entries.get_mut(self.current?)?;
        entry.pattern.take_if(|p| p.is_of(n, irn, icn))
    }

    /// Keeps `pattern` with the current pattern's entry, dropping the least recently used
    /// entries' kept patterns past the budget; gives it back when there is no current entry.
    fn keep_pattern(&mut self, pattern: KeptPattern) -> Option<KeptPattern> {
        let Some(at) = self.current.filter(|&at| at < self.entries.len()) else {
            return Some(pattern);
        };
        self.entries[at].pattern = Some(pattern);
        let mut held: usize = self
            .entries
            .iter()
            .filter_map(|e| e.pattern.as_ref().map(KeptPattern::bytes))
            .sum();
        while held > self.budget {
            let oldest = (0..self.entries.len())
                .filter(|&i| i != at && self.entries[i].pattern.is_some())
                .min_by_key(|&i| self.entries[i].used);
            let Some(oldest) = oldest else { break };
            held -= self.entries[oldest].pattern.take().map_or(0, |p| p.bytes());
        }
        None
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
    static INSTALLED: RefCell<Option<PatternMemory>> = const { RefCell::new(None) };
}

/// Runs `solve` with `memory` installed on this thread: the MA27 entry points it calls start
/// from, and update, the orderings and patterns kept there. The memory is put back afterwards, also
/// when `solve` unwinds.
pub fn with_memory<R>(memory: &mut PatternMemory, solve: impl FnOnce() -> R) -> R {
    struct PutBack<'a>(&'a mut PatternMemory, Option<PatternMemory>);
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

/// [`PatternMemory::recall`] on the installed memory; `None` when there is none.
pub(crate) fn recall(n: usize, irn: &[i32], icn: &[i32]) -> Option<Ordering> {
    INSTALLED.with(|m| m.borrow_mut().as_mut()?.recall(n, irn, icn))
}

/// Whether a memory is installed on this thread (a caller solving again and again).
pub(crate) fn installed() -> bool {
    INSTALLED.with(|m| m.borrow().is_some())
}

/// [`PatternMemory::remember`] on the installed memory, if any.
pub(crate) fn remember(ordering: &Ordering) {
    INSTALLED.with(|m| {
        if let Some(memory) = m.borrow_mut().as_mut() {
            memory.remember(ordering);
        }
    });
}
