//! The entries of a symmetric matrix's lower triangle, each once: what every Hessian pattern
//! here is built from (a set's own, a cost term's, the NLP's union of them).

use rustc_hash::FxHashMap;

/// Entries `(i, j)`, `i ≥ j`, numbered in the order they are first met.
///
/// Keyed with rustc's Fx hash, not std's SipHash: the keys are indices of our own making, so
/// the flooding SipHash guards against cannot happen, and SipHash was a tenth of a windowed
/// simulation (every replan builds its NLP's Hessian patterns).
#[derive(Debug, Clone, Default)]
pub(crate) struct LowerTriangle {
    entries: Vec<(usize, usize)>,
    index: FxHashMap<(usize, usize), usize>,
}

impl LowerTriangle {
    /// An empty triangle with room for `entries` entries.
    pub fn with_capacity(entries: usize) -> Self {
        Self {
            entries: Vec::with_capacity(entries),
            index: FxHashMap::with_capacity_and_hasher(entries, Default::default()),
        }
    }

    /// The number of the entry at `(a, b)` or `(b, a)`, added if new.
    pub fn slot(&mut self, a: usize, b: usize) -> usize {
        let key = (a.max(b), a.min(b));
        let entries = &mut self.entries;
        *self.index.entry(key).or_insert_with(|| {
            entries.push(key);
            entries.len() - 1
        })
    }

    /// The entries, in their numbers' order.
    pub fn into_entries(self) -> Vec<(usize, usize)> {
        self.entries
    }
}

/// A constant symmetric matrix summed entry by entry into its lower triangle.
#[derive(Debug, Clone, Default)]
pub(crate) struct ConstantHessian {
    pattern: LowerTriangle,
    values: Vec<f64>,
}

impl ConstantHessian {
    /// An empty matrix with room for `entries` entries (grown entry by entry, its index was
    /// rehashed several times per cost term, for every NLP a replan builds).
    pub fn with_capacity(entries: usize) -> Self {
        Self {
            pattern: LowerTriangle::with_capacity(entries),
            values: Vec::with_capacity(entries),
        }
    }

    /// Adds `v` at `(a, b)` (the same entry as `(b, a)`).
    pub fn add(&mut self, a: usize, b: usize, v: f64) {
        let at = self.pattern.slot(a, b);
        if at == self.values.len() {
            self.values.push(0.0);
        }
        self.values[at] += v;
    }

    /// The entries and their values.
    pub fn into_parts(self) -> (Vec<(usize, usize)>, Vec<f64>) {
        (self.pattern.into_entries(), self.values)
    }
}
