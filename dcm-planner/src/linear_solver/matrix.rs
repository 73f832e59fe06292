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

impl SymmetricMatrix {
    /// Assembles an `n × n` matrix from triplets `(row, column, value)`; the caller has
    /// checked that every index is below `n`.
    pub fn from_triplets(n: usize, triplets: impl Iterator<Item = (usize, usize, f64)>) -> Self {
        let mut diagonal = vec![0.0; n];
        // Sized once from the iterator's bound: growing by doubling copied the triplets
        // several times over and touched fresh pages at every step.
        let (low, high) = triplets.size_hint();
        let mut upper: Vec<(usize, usize, f64)> = Vec::with_capacity(high.unwrap_or(low));
        for (r, c, v) in triplets {
            debug_assert!(r < n && c < n);
            match r.cmp(&c) {
                std::cmp::Ordering::Equal => diagonal[r] += v,
                std::cmp::Ordering::Less => upper.push((r, c, v)),
                std::cmp::Ordering::Greater => upper.push((c, r, v)),
            }
        }
        // Counting sort by row, then merge equal columns within a row with a marker: O(nz + n).
        let mut count = vec![0usize; n + 1];
        for &(r, _, _) in &upper {
            count[r + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut sorted = vec![(0usize, 0usize, 0.0f64); upper.len()];
        let mut next = count.clone();
        for e in upper {
            sorted[next[e.0]] = e;
            next[e.0] += 1;
        }
        let mut slot = vec![usize::MAX; n];
        let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(sorted.len());
        for r in 0..n {
            let row_start = entries.len();
            for &(_, c, v) in &sorted[count[r]..count[r + 1]] {
                if slot[c] != usize::MAX && slot[c] >= row_start {
                    entries[slot[c]].2 += v;
                } else {
                    slot[c] = entries.len();
                    entries.push((r, c, v));
                }
            }
        }
        Self {
            n,
            diagonal,
            entries,
        }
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
