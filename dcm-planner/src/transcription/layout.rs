//! Where each variable lives in the NLP's vector.

/// Node-major layout, so that the KKT matrix is banded: for `k = 0..N−1` the block
/// `[ξ_k (3), ω_k, r_k (3), u_k]`, then `[ξ_N (3), ω_N]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VariableLayout {
    /// `N`, the number of intervals.
    pub intervals: usize,
}

impl VariableLayout {
    const STRIDE: usize = 8;

    /// Index of `ξ_k`'s x component (y and z follow), `k = 0..=N`.
    pub fn dcm(&self, k: usize) -> usize {
        debug_assert!(k <= self.intervals);
        Self::STRIDE * k
    }
    /// Index of `ω_k`, `k = 0..=N`.
    pub fn omega(&self, k: usize) -> usize {
        debug_assert!(k <= self.intervals);
        Self::STRIDE * k + 3
    }
    /// Index of `r_k`'s x component (y and z follow), `k = 0..N`.
    pub fn vrp(&self, k: usize) -> usize {
        debug_assert!(k < self.intervals);
        Self::STRIDE * k + 4
    }
    /// Index of `u_k = ω̇_k`, `k = 0..N`.
    pub fn omega_dot(&self, k: usize) -> usize {
        debug_assert!(k < self.intervals);
        Self::STRIDE * k + 7
    }
    /// Node `k`'s variable `slot` (`0..8`: `ξ` x, y, z, `ω`, `r` x, y, z, `u`; `0..4` at the
    /// last node): the accessors above by number.
    pub fn at(&self, k: usize, slot: usize) -> usize {
        debug_assert!(slot < Self::STRIDE && (k < self.intervals || slot < 4));
        Self::STRIDE * k + slot
    }
    /// The node and slot of variable `p` ([`VariableLayout::at`]'s inverse).
    pub fn node_and_slot(&self, p: usize) -> (usize, usize) {
        debug_assert!(p < self.len());
        (p / Self::STRIDE, p % Self::STRIDE)
    }
    /// Whether `slot` is of a node's state (`ξ`, `ω`, which the last node has too) rather
    /// than of its interval's inputs.
    pub fn is_state_slot(slot: usize) -> bool {
        slot < 4
    }
    /// Number of variables, `8N + 4`.
    pub fn len(&self) -> usize {
        Self::STRIDE * self.intervals + 4
    }
    /// Always false: there is at least the final node.
    pub fn is_empty(&self) -> bool {
        false
    }
}
