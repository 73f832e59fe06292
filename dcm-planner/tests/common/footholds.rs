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

/// `plan` with every event at or after `on` (before the plan's end) moved by `tau`, as step
/// timing moves the events after a landing it moved: written here, apart from the library's
/// own shifts, for the checks of them.
pub fn moved_from(plan: &Plan, on: f64, tau: f64) -> Plan {
    let end = plan.grid().unwrap().end;
    let by = |t: f64| {
        if t >= on - 1e-9 && t < end - 1e-9 {
            tau
        } else {
            0.0
        }
    };
    let shifts: Vec<[f64; 2]> = plan
        .contacts()
        .map(|(_, c)| [by(c.activation), by(c.deactivation)])
        .collect();
    plan.retimed(&shifts)
}

/// The bundled quadruped trot (diagonal pairs landing together) with step timing `timing`.
pub fn trot(timing: [f64; 2]) -> Plan {
    let mut plan = dcm_planner::plan_file::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/plans/quadruped_trot.yaml"
        )
        .as_ref(),
        100_000,
    )
    .unwrap();
    plan.step_adjustment = Some(dcm_planner::plan::StepAdjustment {
        timing,
        ..Default::default()
    });
    plan
}
