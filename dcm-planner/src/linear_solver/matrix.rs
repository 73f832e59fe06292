//! A sparse symmetric matrix assembled from triplets as MA27 takes them: 0-based here,
//! entries in either triangle, duplicates (and an entry given in both triangles) summed.

/// A symmetric matrix: its diagonal and its strictly upper off-diagonal entries, unique.
#[derive(Debug, Clone, PartialEq)]
pub struct SymmetricMatrix {
    n: usize,
    diagonal: Vec<f64>,
    /// Off-diagonal entries `(i, j, value)` with `i < j`, unique, summed.
    entries: Vec<(usize, usize, f64)>,
}

/// Where each triplet of a pattern goes in its [`SymmetricMatrix`]: the assembly written
/// down once ([`SymmetricMatrix::assemble`]), so that the next values of the same pattern
/// (Ipopt's next KKT matrix) are scattered in place, summed in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembly {
    slots: Vec<Slot>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    /// Added to the diagonal entry (which starts at 0).
    Diagonal(usize),
    /// The first triplet of an off-diagonal entry: its value.
    First(usize),
    /// A later triplet of the same entry: added to it.
    Add(usize),
    /// Out of range: ignored.
    Ignored,
}

impl Assembly {
    /// The heap bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        std::mem::size_of::<Slot>() * self.slots.capacity()
    }
}

impl SymmetricMatrix {
    /// Assembles an `n × n` matrix from triplets `(row, column, value)`; the caller has
    /// checked that every index is below `n`.
    #[cfg(test)]
    pub fn from_triplets(n: usize, triplets: impl Iterator<Item = (usize, usize, f64)>) -> Self {
        let (pattern, values): (Vec<_>, Vec<_>) =
            triplets.map(|(r, c, v)| (Some((r, c)), v)).unzip();
        let (mut matrix, assembly) = Self::assemble(n, &pattern);
        matrix.fill(&assembly, &values);
        matrix
    }

    /// The matrix of a pattern (`None`: an entry to ignore) with all values zero, and where
    /// each triplet's value goes.
    pub fn assemble(n: usize, pattern: &[Option<(usize, usize)>]) -> (Self, Assembly) {
        let mut slots = vec![Slot::Ignored; pattern.len()];
        // Off-diagonal triplets by row (counting sort, stable), then equal columns within a
        // row merged with a marker: O(nz + n).
        let mut count = vec![0usize; n + 1];
        for &(r, c) in pattern.iter().flatten() {
            if r != c {
                count[r.min(c) + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut sorted = vec![(0usize, 0usize); count[n]];
        let mut next = count.clone();
        for (t, &(r, c)) in pattern
            .iter()
            .enumerate()
            .filter_map(|(t, p)| Some((t, p.as_ref()?)))
        {
            if r == c {
                debug_assert!(r < n);
                slots[t] = Slot::Diagonal(r);
            } else {
                let row = r.min(c);
                sorted[next[row]] = (t, r.max(c));
                next[row] += 1;
            }
        }
        let mut slot = vec![usize::MAX; n];
        let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(sorted.len());
        for r in 0..n {
            let row_start = entries.len();
            for &(t, c) in &sorted[count[r]..count[r + 1]] {
                if slot[c] != usize::MAX && slot[c] >= row_start {
                    slots[t] = Slot::Add(slot[c]);
                } else {
                    slot[c] = entries.len();
                    slots[t] = Slot::First(entries.len());
                    entries.push((r, c, 0.0));
                }
            }
        }
        let matrix = Self {
            n,
            diagonal: vec![0.0; n],
            entries,
        };
        (matrix, Assembly { slots })
    }

    /// The values of `assembly`'s pattern, one per triplet, summed into place (duplicates in
    /// the triplets' order), replacing the values held.
    pub fn fill(&mut self, assembly: &Assembly, values: &[f64]) {
        self.diagonal.fill(0.0);
        for (&slot, &v) in assembly.slots.iter().zip(values) {
            match slot {
                Slot::Diagonal(r) => self.diagonal[r] += v,
                Slot::First(e) => self.entries[e].2 = v,
                Slot::Add(e) => self.entries[e].2 += v,
                Slot::Ignored => {}
            }
        }
    }

    /// The heap bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        8 * self.diagonal.capacity() + 24 * self.entries.capacity()
    }

    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The diagonal.
    pub fn diagonal(&self) -> &[f64] {
        &self.diagonal
    }

    /// The off-diagonal entries `(i, j, a_ij)`, `i < j`, each once.
    pub fn entries(&self) -> &[(usize, usize, f64)] {
        &self.entries
    }

    /// The neighbours of every row, `(column, |a_ij|)`, both triangles (CSR).
    pub fn neighbours(&self) -> (Vec<usize>, Vec<(usize, f64)>) {
        let mut ptr = vec![0usize; self.n + 1];
        for &(i, j, _) in &self.entries {
            ptr[i + 1] += 1;
            ptr[j + 1] += 1;
        }
        for i in 0..self.n {
            ptr[i + 1] += ptr[i];
        }
        let mut next = ptr.clone();
        let mut adj = vec![(0usize, 0.0f64); 2 * self.entries.len()];
        for &(i, j, v) in &self.entries {
            adj[next[i]] = (j, v.abs());
            next[i] += 1;
            adj[next[j]] = (i, v.abs());
            next[j] += 1;
        }
        (ptr, adj)
    }

    /// `max(|a_ii|, max_j |a_ij|)` of every row: the scale a pivot is judged against.
    pub fn row_scales(&self) -> Vec<f64> {
        let mut scale: Vec<f64> = self.diagonal.iter().map(|d| d.abs()).collect();
        for &(i, j, v) in &self.entries {
            scale[i] = scale[i].max(v.abs());
            scale[j] = scale[j].max(v.abs());
        }
        scale
    }
}
