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
    for i in rows {
        if partner[i].is_some() {
            continue;
        }
        let diagonal = matrix.diagonal();
        let score = |&(j, v): &(usize, f64)| v * v / v.max(diagonal[j].abs());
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
    // The compressed graph in CSC, both triangles, with the diagonal (AMD ignores it, and
    // the `amd` crate's checks assume at least n entries); AMD removes duplicates itself.
    let mut col_count = vec![0usize; nc + 1];
    // Unique edges (the `amd` crate's own checks count duplicates as entries).
    let mut edges: Vec<(usize, usize)> = matrix
        .entries()
        .iter()
        .map(|&(i, j, _)| (node_of[i].min(node_of[j]), node_of[i].max(node_of[j])))
        .filter(|(a, b)| a != b)
        .collect();
    edges.sort_unstable();
    edges.dedup();
    for &(a, b) in &edges {
        col_count[a + 1] += 1;
        col_count[b + 1] += 1;
    }
    for c in 0..nc {
        col_count[c + 1] += col_count[c] + 1;
    }
    let mut next = col_count.clone();
    let mut rows = vec![0usize; 2 * edges.len() + nc];
    for c in 0..nc {
        rows[next[c]] = c;
        next[c] += 1;
    }
    for &(a, b) in &edges {
        rows[next[a]] = b;
        next[a] += 1;
        rows[next[b]] = a;
        next[b] += 1;
    }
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
