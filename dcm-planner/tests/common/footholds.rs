//! Where footholds landed against where a plan wrote them.

use dcm_planner::Foothold;
use dcm_planner::plan::Plan;

/// How far the footholds are from where `plan` wrote them, m (largest coordinate).
pub fn moved_from_written(plan: &Plan, footholds: &[Foothold]) -> f64 {
    footholds
        .iter()
        .zip(plan.contacts())
        .flat_map(|(f, (_, c))| (0..3).map(move |i| (f.position[i] - c.position[i]).abs()))
        .fold(0.0, f64::max)
}
