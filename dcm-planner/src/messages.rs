//! The words for a plan or a simulation that failed, shared by the command, the C API and
//! Python so that they say the same.

use crate::PlanError;

/// Why the plan `plan_name` has no trajectory, as `dcm-plan plan` says it.
pub fn plan_failure(plan_name: &str, e: &PlanError) -> String {
    match e {
        PlanError::Invalid(v) => format!("{plan_name}: field `{}`: {}", v.field, v.message),
        PlanError::Load(e) => e.to_string(),
        PlanError::NotSolved {
            status,
            iterations,
            diagnosis,
        } => format!(
            "{plan_name}: no feasible or optimal trajectory: Ipopt status {status} after {iterations} iterations{}",
            diagnosis
                .as_ref()
                .map(|d| format!("; {d}"))
                .unwrap_or_default()
        ),
        PlanError::TimeLimit { limit, iterations } => format!(
            "{plan_name}: ran out of time: no trajectory within the time limit of {} s (--time-limit); the solve stopped after {iterations} iterations",
            limit.as_secs_f64()
        ),
        other => format!("{plan_name}: {other}"),
    }
}

/// Why the simulation of `plan_name` did not start, as `dcm-plan simulate` says it.
pub fn simulation_failure(plan_name: &str, e: &PlanError) -> String {
    match e {
        PlanError::Invalid(_) | PlanError::Load(_) => plan_failure(plan_name, e),
        other => format!("{plan_name}: no first plan: {other}"),
    }
}

/// The command's exit code for a failed plan: 2 for an invalid plan, else 1.
pub fn exit_code(e: &PlanError) -> u8 {
    match e {
        PlanError::Invalid(_) | PlanError::Load(_) | PlanError::InvalidReplan(_) => 2,
        _ => 1,
    }
}
