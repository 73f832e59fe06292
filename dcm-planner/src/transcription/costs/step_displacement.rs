//! `weight · Σ_j ‖d_j‖²`: the price of moving a contact from where the plan put it (spec §12).

use super::{Residual, WeightedSquares};

/// The displacement cost of the variables `dx` at `first_variables` (each followed by `dy`).
pub fn step_displacement(first_variables: &[usize], weight: f64) -> WeightedSquares {
    WeightedSquares::new(
        "step displacement",
        first_variables.iter().flat_map(|&d| {
            [d, d + 1].map(|plus| Residual {
                plus,
                minus: None,
                offset: 0.0,
                weight,
            })
        }),
    )
}
