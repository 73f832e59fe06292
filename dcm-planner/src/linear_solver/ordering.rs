//! The elimination order: rows that cannot be pivots on their own (a zero or tiny diagonal,
//! as a KKT matrix's constraint rows have) are matched with a neighbour into a 2×2 block,
//! and the blocks are ordered by AMD on the compressed graph, so that a pair is always
//! eliminated together and an ordering can never put a zero pivot first.

use super::matrix::SymmetricMatrix;

/// An elimination order of blocks of one or two rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ordering {
    /// `perm[position] = row`.
    pub perm: Vec<usize>,
    /// `pair_start[position]`: the row at this position and the next form a 2×2 block.
    pub pair_start: Vec<bool>,
    /// `forced[row]`: the row was asked to have a partner when the order was made (it has
    /// one, or none was free).
    pub forced: Vec<bool>,
    /// `delayed[row]`: the row (with its partner) is eliminated after all others, because a
    /// pivot met it too small in its place.
    pub delayed: Vec<bool>,
}

impl Ordering {
    /// The heap bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        8 * self.perm.capacity()
            + self.pair_start.capacity()
            + self.forced.capacity()
            + self.delayed.capacity()
    }

    /// The same order with these rows' blocks moved after all others (in their order): a
    /// delay needs no new AMD ordering.
    pub fn delay(&self, rows: &[usize]) -> Ordering {
        let mut delayed = self.delayed.clone();
        for &r in rows {
            delayed[r] = true;
        }
        let n = self.perm.len();
        let mut blocks: Vec<(usize, usize)> = Vec::with_capacity(n);
        let mut p = 0;
        while p < n {
            let size = if self.pair_start[p] { 2 } else { 1 };
            if size == 2 && (delayed[self.perm[p]] || delayed[self.perm[p + 1]]) {
                delayed[self.perm[p]] = true;
                delayed[self.perm[p + 1]] = true;
            }
            blocks.push((p, size));
            p += size;
        }
        let (early, late): (Vec<_>, Vec<_>) = blocks
            .into_iter()
            .partition(|&(p, _)| !delayed[self.perm[p]]);
        let mut perm = Vec::with_capacity(n);
        let mut pair_start = Vec::with_capacity(n);
        for (p, size) in early.into_iter().chain(late) {
            perm.extend_from_slice(&self.perm[p..p + size]);
            pair_start.extend_from_slice(&self.pair_start[p..p + size]);
        }
        Ordering {
            perm,
            pair_start,
            forced: self.forced.clone(),
            delayed,
        }
    }

    /// `partner[row]` of the 2×2 blocks.
    pub fn partners(&self) -> Vec<Option<usize>> {
        let mut partner = vec![None; self.perm.len()];
        for p in (0..self.perm.len()).filter(|&p| self.pair_start[p]) {
            let (a, b) = (self.perm[p], self.perm[p + 1]);
            partner[a] = Some(b);
            partner[b] = Some(a);
        }
        partner
    }

    /// Whether `self` is a valid order for `n` rows (a permutation, pairs within range).
    pub fn is_valid(&self, n: usize) -> bool {
        if self.perm.len() != n
            || self.pair_start.len() != n
            || self.forced.len() != n
            || self.delayed.len() != n
        {
            return false;
        }
        let mut seen = vec![false; n];
        for &r in &self.perm {
            if r >= n || std::mem::replace(&mut seen[r], true) {
                return false;
            }
        }
        let mut i = 0;
        while i < n {
            if self.pair_start[i] {
                if i + 1 >= n || self.pair_start[i + 1] {
                    return false;
                }
                i += 2;
            } else {
                i += 1;
            }
        }
        true
    }
}

/// Matches every row in `need` with the free neighbour that makes the soundest block,
/// greedily, rows with the fewest neighbours first (a slack row has one: its constraint,
/// which a row with many choices must not take from it). Returns `partner[row]`.
///
/// A row `i` in need has a diagonal near zero, so its block with `j` is about
/// `[[0, b], [b, d]]` (`b = a_ij`, `d = a_jj`), whose eigenvalues are about `b` each when
/// `|d| ≤ |b|` and `d` and `−b²/d` when `|d| ≫ |b|`: the score `b² / max(|b|, |d|)` is `|b|`
/// for a sound block and the small eigenvalue for a lopsided one. Choosing by `|b|` alone
/// paired the row of an active inequality with its slack (`b = −1`, `d = z/s` up to 1e14),
/// a block whose small eigenvalue is below the round-off of the row's pivot: delayed, and the
/// factorization redone, at nearly every warm replan.
pub fn match_pairs(
    matrix: &SymmetricMatrix,
    need: &[bool],
    neighbours: &(Vec<usize>, Vec<(usize, f64)>),
) -> Vec<Option<usize>> {
    let n = matrix.n();
    let (ptr, adj) = neighbours;
    let mut partner: Vec<Option<usize>> = vec![None; n];
    let mut rows: Vec<usize> = (0..n).filter(|&i| need[i]).collect();
    rows.sort_by_key(|&i| (ptr[i + 1] - ptr[i], i));
    let diagonal = matrix.diagonal();
    let score = |&(j, v): &(usize, f64)| v * v / v.max(diagonal[j].abs());
    for i in rows {
        if partner[i].is_some() {
            continue;
        }
        let best = adj[ptr[i]..ptr[i + 1]]
            .iter()
            .filter(|(j, v)| *j != i && partner[*j].is_none() && *v > 0.0)
            .max_by(|a, b| score(a).total_cmp(&score(b)).then(b.0.cmp(&a.0)));
        if let Some(&(j, _)) = best {
            partner[i] = Some(j);
            partner[j] = Some(i);
        }
    }
    partner
}

/// Orders the rows: pairs from `partner` become one node of the compressed graph, which
/// AMD orders; each pair is then eliminated as one 2×2 block. Delayed rows (and their
/// partners) come last, in row order.
pub fn order(
    matrix: &SymmetricMatrix,
    partner: &[Option<usize>],
    forced: Vec<bool>,
    mut delayed: Vec<bool>,
) -> Ordering {
    let n = matrix.n();
    // Compressed nodes: a single row, or a pair represented by its smaller row.
    let mut node_of = vec![usize::MAX; n];
    let mut members: Vec<(usize, Option<usize>)> = Vec::with_capacity(n);
    for i in 0..n {
        match partner[i] {
            Some(j) if j < i => continue,
            p => {
                node_of[i] = members.len();
                if let Some(j) = p {
                    node_of[j] = members.len();
                }
                members.push((i, p));
            }
        }
    }
    // A pair is delayed as a whole.
    for &(a, b) in &members {
        if let Some(b) = b
            && (delayed[a] || delayed[b])
        {
            delayed[a] = true;
            delayed[b] = true;
        }
    }
    let nc = members.len();
    let (col_count, rows) = compressed_graph(matrix, &node_of, nc);
    let node_order: Vec<usize> =
        match amd::order::<usize>(nc, &col_count, &rows, &amd::Control::default()) {
            Ok((p, _, _)) if p.len() == nc => p,
            // AMD refuses only malformed input, which this construction never makes; the
            // natural order is still correct, just slower.
            _ => (0..nc).collect(),
        };
    let mut perm = Vec::with_capacity(n);
    let mut pair_start = Vec::with_capacity(n);
    let is_delayed = |node: usize| delayed[members[node].0];
    let (early, late): (Vec<usize>, Vec<usize>) =
        node_order.into_iter().partition(|&c| !is_delayed(c));
    let mut late = late;
    late.sort_unstable();
    for node in early.into_iter().chain(late) {
        let (a, b) = members[node];
        perm.push(a);
        pair_start.push(b.is_some());
        if let Some(b) = b {
            perm.push(b);
            pair_start.push(false);
        }
    }
    Ordering {
        perm,
        pair_start,
        forced,
        delayed,
    }
}

/// The graph of `matrix` with rows merged into the nodes `node_of` (`nc` of them), in CSC,
/// both triangles: each node's column holds the node itself (AMD ignores the diagonal, and
/// the `amd` crate's checks assume at least `nc` entries) and then its neighbours, once each
/// (the crate's checks count duplicates as entries), in ascending order. Built in linear
/// time: the neighbours are bucketed per node, then read back node by node, which lists
/// every node's neighbours in ascending order, a marker dropping repeats.
fn compressed_graph(
    matrix: &SymmetricMatrix,
    node_of: &[usize],
    nc: usize,
) -> (Vec<usize>, Vec<usize>) {
    let edges = || {
        matrix
            .entries()
            .iter()
            .map(|&(i, j, _)| (node_of[i], node_of[j]))
            .filter(|(a, b)| a != b)
    };
    // Neighbours per node, with repeats, in no particular order.
    let mut start = vec![0usize; nc + 1];
    for (a, b) in edges() {
        start[a + 1] += 1;
        start[b + 1] += 1;
    }
    for c in 0..nc {
        start[c + 1] += start[c];
    }
    let mut next = start[..nc].to_vec();
    let mut bucket = vec![0usize; start[nc]];
    for (a, b) in edges() {
        bucket[next[a]] = b;
        next[a] += 1;
        bucket[next[b]] = a;
        next[b] += 1;
    }
    // Read back by node c ascending, c is appended to each neighbour's column: every column
    // comes out ascending, and a repeat of c follows its first copy at once.
    let mut last = vec![usize::MAX; nc];
    let mut col_count = vec![0usize; nc + 1];
    for c in 0..nc {
        for &x in &bucket[start[c]..start[c + 1]] {
            if last[x] != c {
                last[x] = c;
                col_count[x + 1] += 1;
            }
        }
    }
    for c in 0..nc {
        col_count[c + 1] += col_count[c] + 1;
    }
    let mut rows = vec![0usize; col_count[nc]];
    for c in 0..nc {
        rows[col_count[c]] = c;
        next[c] = col_count[c] + 1;
    }
    last.fill(usize::MAX);
    for c in 0..nc {
        for &x in &bucket[start[c]..start[c + 1]] {
            if last[x] != c {
                last[x] = c;
                rows[next[x]] = c;
                next[x] += 1;
            }
        }
    }
    (col_count, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compressed graph against its definition: per node, itself, then the set of its
    /// neighbours in ascending order; on random patterns with repeated, merged and
    /// self-coupled (inside one node) entries.
    #[test]
    fn the_compressed_graph_is_each_node_then_its_sorted_distinct_neighbours() {
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = |bound: usize| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % bound as u64) as usize
        };
        for case in 0..200 {
            let n = 1 + next(40);
            let triplets: Vec<(usize, usize, f64)> = (0..next(4 * n + 1))
                .map(|_| (next(n), next(n), 1.0))
                .collect();
            let matrix = SymmetricMatrix::from_triplets(n, triplets.into_iter());
            // Rows merged pairwise at random into nodes.
            let mut node_of = vec![usize::MAX; n];
            let mut nc = 0;
            for i in 0..n {
                if node_of[i] == usize::MAX {
                    node_of[i] = nc;
                    let j = next(n);
                    if j > i && node_of[j] == usize::MAX && case % 3 != 0 {
                        node_of[j] = nc;
                    }
                    nc += 1;
                }
            }
            let mut expected = vec![std::collections::BTreeSet::new(); nc];
            for &(i, j, _) in matrix.entries() {
                let (a, b) = (node_of[i], node_of[j]);
                if a != b {
                    expected[a].insert(b);
                    expected[b].insert(a);
                }
            }
            let (col_count, rows) = compressed_graph(&matrix, &node_of, nc);
            assert_eq!(col_count.len(), nc + 1);
            for c in 0..nc {
                let column = &rows[col_count[c]..col_count[c + 1]];
                let want: Vec<usize> = std::iter::once(c)
                    .chain(expected[c].iter().copied())
                    .collect();
                assert_eq!(column, &want[..], "case {case}, node {c}");
            }
        }
    }
}
