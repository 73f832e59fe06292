//! What the latest replan did, whether its plan took over or not: what a controller logs and
//! decides on (keep the plan in force, or do something else) without parsing error messages.

use crate::ipopt::Status;
use crate::{PlanError, Replan};
use std::time::Duration;

/// How a replan ended.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplanOutcome {
    /// Solved and checked: the new plan is in force.
    TookOver,
    /// Ipopt ended without an optimum; the plan in force stays.
    NotSolved,
    /// The replan's wall-time limit passed; the plan in force stays.
    TimeLimit,
    /// Ipopt claimed an optimum that the independent check rejected; the plan in force stays.
    Verification,
    /// The replan was refused before any solve (a time, state or setting it cannot start
    /// from); the plan in force stays.
    Refused,
    /// The solver layer failed (an option, an internal error); the plan in force stays.
    Internal,
}

impl ReplanOutcome {
    /// A short name: `took_over`, `not_solved`, `time_limit`, `verification`, `refused`,
    /// `internal`.
    pub fn name(self) -> &'static str {
        match self {
            Self::TookOver => "took_over",
            Self::NotSolved => "not_solved",
            Self::TimeLimit => "time_limit",
            Self::Verification => "verification",
            Self::Refused => "refused",
            Self::Internal => "internal",
        }
    }
}

/// The figures of the latest replan ([`crate::Replanner::last`]).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanInfo {
    /// How it ended.
    pub outcome: ReplanOutcome,
    /// Ipopt's status, when Ipopt ran to an end it reports (a solved replan, one without an
    /// optimum, or [`Status::MaximumWallTimeExceeded`] past the deadline); `None` otherwise.
    pub status: Option<Status>,
    /// Ipopt's iterations, when known (not for a refused replan or a rejected solution).
    pub iterations: Option<usize>,
    /// Whether it started from the plan in force's solution (else cold).
    pub warm: bool,
    /// The whole replan call.
    pub time: Duration,
}

impl ReplanInfo {
    /// The figures of `result`, a replan that started warm or not and took `time`.
    pub(crate) fn of(result: &Result<Replan, PlanError>, warm: bool, time: Duration) -> Self {
        let (outcome, status, iterations) = match result {
            Ok(r) => (
                ReplanOutcome::TookOver,
                Some(r.trajectory.report.status),
                Some(r.iterations),
            ),
            Err(PlanError::NotSolved {
                status, iterations, ..
            }) => (ReplanOutcome::NotSolved, Some(*status), Some(*iterations)),
            Err(PlanError::TimeLimit { iterations, .. }) => (
                ReplanOutcome::TimeLimit,
                Some(Status::MaximumWallTimeExceeded),
                Some(*iterations),
            ),
            Err(PlanError::Verification(_)) => (ReplanOutcome::Verification, None, None),
            Err(PlanError::InvalidReplan(_) | PlanError::Invalid(_)) => {
                (ReplanOutcome::Refused, None, None)
            }
            Err(_) => (ReplanOutcome::Internal, None, None),
        };
        Self {
            outcome,
            status,
            iterations,
            warm: warm && result.as_ref().map_or(true, |r| r.warm),
            time: result.as_ref().map_or(time, |r| r.time),
        }
    }
}
