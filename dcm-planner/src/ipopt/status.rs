//! Ipopt's return codes as a Rust enum.

use ipopt_sys::ApplicationReturnStatus as C;

/// The code of [`Status::MaximumWallTimeExceeded`]: Ipopt 3.14's `Maximum_WallTime_Exceeded`
/// (3.11 never returns it).
const WALL_TIME_CODE: i32 = -5;

/// How an Ipopt solve ended: every `ApplicationReturnStatus` of Ipopt 3.11, and
/// [`Status::Unknown`] for a code this crate does not know.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Status {
    /// Converged to the requested tolerances.
    SolveSucceeded,
    /// Converged only to the "acceptable" tolerances.
    SolvedToAcceptableLevel,
    /// The constraints appear to be infeasible (locally).
    InfeasibleProblemDetected,
    /// The search direction became too small to make progress.
    SearchDirectionBecomesTooSmall,
    /// The iterates diverged.
    DivergingIterates,
    /// The caller stopped the solve from the iteration callback.
    UserRequestedStop,
    /// A feasible point was found (square problems).
    FeasiblePointFound,
    /// `max_iter` was reached.
    MaximumIterationsExceeded,
    /// The restoration phase failed.
    RestorationFailed,
    /// The linear solver failed on the step computation.
    ErrorInStepComputation,
    /// Ipopt's `max_cpu_time` was reached (never, through [`Options`](super::Options): that
    /// option is refused, since Ipopt counts the whole process's CPU time).
    MaximumCpuTimeExceeded,
    /// The solve's wall-clock limit passed ([`Solver::deadline`](super::Solver::deadline),
    /// [`OptionsBuilder::max_wall_time`](super::OptionsBuilder::max_wall_time)). Not a code of
    /// Ipopt 3.11, which has no wall-clock limit; named as Ipopt 3.14 names its own (−5).
    MaximumWallTimeExceeded,
    /// More equality constraints than variables.
    NotEnoughDegreesOfFreedom,
    /// The problem definition is invalid.
    InvalidProblemDefinition,
    /// An option is invalid.
    InvalidOption,
    /// A callback returned a value that is not a number, or failed at the start.
    InvalidNumberDetected,
    /// Ipopt threw an exception it could not recover from.
    UnrecoverableException,
    /// An exception from outside Ipopt was thrown.
    NonIpoptExceptionThrown,
    /// Ipopt ran out of memory.
    InsufficientMemory,
    /// An internal error in Ipopt.
    InternalError,
    /// A return code this crate does not know.
    Unknown(i32),
}

impl Status {
    /// Converts Ipopt's return code.
    pub fn from_code(code: i32) -> Self {
        match code {
            C::Solve_Succeeded => Self::SolveSucceeded,
            C::Solved_To_Acceptable_Level => Self::SolvedToAcceptableLevel,
            C::Infeasible_Problem_Detected => Self::InfeasibleProblemDetected,
            C::Search_Direction_Becomes_Too_Small => Self::SearchDirectionBecomesTooSmall,
            C::Diverging_Iterates => Self::DivergingIterates,
            C::User_Requested_Stop => Self::UserRequestedStop,
            C::Feasible_Point_Found => Self::FeasiblePointFound,
            C::Maximum_Iterations_Exceeded => Self::MaximumIterationsExceeded,
            C::Restoration_Failed => Self::RestorationFailed,
            C::Error_In_Step_Computation => Self::ErrorInStepComputation,
            C::Maximum_CpuTime_Exceeded => Self::MaximumCpuTimeExceeded,
            WALL_TIME_CODE => Self::MaximumWallTimeExceeded,
            C::Not_Enough_Degrees_Of_Freedom => Self::NotEnoughDegreesOfFreedom,
            C::Invalid_Problem_Definition => Self::InvalidProblemDefinition,
            C::Invalid_Option => Self::InvalidOption,
            C::Invalid_Number_Detected => Self::InvalidNumberDetected,
            C::Unrecoverable_Exception => Self::UnrecoverableException,
            C::NonIpopt_Exception_Thrown => Self::NonIpoptExceptionThrown,
            C::Insufficient_Memory => Self::InsufficientMemory,
            C::Internal_Error => Self::InternalError,
            other => Self::Unknown(other),
        }
    }

    /// Ipopt's return code (its `ApplicationReturnStatus`): the inverse of
    /// [`Status::from_code`].
    pub fn code(self) -> i32 {
        match self {
            Self::SolveSucceeded => C::Solve_Succeeded,
            Self::SolvedToAcceptableLevel => C::Solved_To_Acceptable_Level,
            Self::InfeasibleProblemDetected => C::Infeasible_Problem_Detected,
            Self::SearchDirectionBecomesTooSmall => C::Search_Direction_Becomes_Too_Small,
            Self::DivergingIterates => C::Diverging_Iterates,
            Self::UserRequestedStop => C::User_Requested_Stop,
            Self::FeasiblePointFound => C::Feasible_Point_Found,
            Self::MaximumIterationsExceeded => C::Maximum_Iterations_Exceeded,
            Self::RestorationFailed => C::Restoration_Failed,
            Self::ErrorInStepComputation => C::Error_In_Step_Computation,
            Self::MaximumCpuTimeExceeded => C::Maximum_CpuTime_Exceeded,
            Self::MaximumWallTimeExceeded => WALL_TIME_CODE,
            Self::NotEnoughDegreesOfFreedom => C::Not_Enough_Degrees_Of_Freedom,
            Self::InvalidProblemDefinition => C::Invalid_Problem_Definition,
            Self::InvalidOption => C::Invalid_Option,
            Self::InvalidNumberDetected => C::Invalid_Number_Detected,
            Self::UnrecoverableException => C::Unrecoverable_Exception,
            Self::NonIpoptExceptionThrown => C::NonIpopt_Exception_Thrown,
            Self::InsufficientMemory => C::Insufficient_Memory,
            Self::InternalError => C::Internal_Error,
            Self::Unknown(code) => code,
        }
    }

    /// Whether the solve reached an optimum (to the requested or the acceptable tolerances).
    pub fn is_optimal(self) -> bool {
        matches!(self, Self::SolveSucceeded | Self::SolvedToAcceptableLevel)
    }

    /// Whether the status is one a failing linear solver causes: no step could be computed,
    /// Ipopt failed inside, or (when every factorization fails, Ipopt falls back to its
    /// restoration phase, which then fails too) the restoration failed. Worth one retry with
    /// another solver.
    pub fn is_linear_solver_failure(self) -> bool {
        matches!(
            self,
            Self::ErrorInStepComputation
                | Self::RestorationFailed
                | Self::UnrecoverableException
                | Self::NonIpoptExceptionThrown
                | Self::InsufficientMemory
                | Self::InternalError
        )
    }

    /// Ipopt's own name of the status, as in its log (`Solve_Succeeded`, ...).
    pub fn ipopt_name(self) -> &'static str {
        match self {
            Self::SolveSucceeded => "Solve_Succeeded",
            Self::SolvedToAcceptableLevel => "Solved_To_Acceptable_Level",
            Self::InfeasibleProblemDetected => "Infeasible_Problem_Detected",
            Self::SearchDirectionBecomesTooSmall => "Search_Direction_Becomes_Too_Small",
            Self::DivergingIterates => "Diverging_Iterates",
            Self::UserRequestedStop => "User_Requested_Stop",
            Self::FeasiblePointFound => "Feasible_Point_Found",
            Self::MaximumIterationsExceeded => "Maximum_Iterations_Exceeded",
            Self::RestorationFailed => "Restoration_Failed",
            Self::ErrorInStepComputation => "Error_In_Step_Computation",
            Self::MaximumCpuTimeExceeded => "Maximum_CpuTime_Exceeded",
            Self::MaximumWallTimeExceeded => "Maximum_WallTime_Exceeded",
            Self::NotEnoughDegreesOfFreedom => "Not_Enough_Degrees_Of_Freedom",
            Self::InvalidProblemDefinition => "Invalid_Problem_Definition",
            Self::InvalidOption => "Invalid_Option",
            Self::InvalidNumberDetected => "Invalid_Number_Detected",
            Self::UnrecoverableException => "Unrecoverable_Exception",
            Self::NonIpoptExceptionThrown => "NonIpopt_Exception_Thrown",
            Self::InsufficientMemory => "Insufficient_Memory",
            Self::InternalError => "Internal_Error",
            Self::Unknown(_) => "Unknown",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unknown(code) => write!(f, "Unknown ({code})"),
            other => f.write_str(other.ipopt_name()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_maps_to_its_own_status_and_ipopt_name() {
        // Ipopt 3.11's IpReturnCodes_inc.h, written out by hand: a swapped arm in
        // `from_code` or `ipopt_name` fails here.
        let table = [
            (0, "Solve_Succeeded"),
            (1, "Solved_To_Acceptable_Level"),
            (2, "Infeasible_Problem_Detected"),
            (3, "Search_Direction_Becomes_Too_Small"),
            (4, "Diverging_Iterates"),
            (5, "User_Requested_Stop"),
            (6, "Feasible_Point_Found"),
            (-1, "Maximum_Iterations_Exceeded"),
            (-2, "Restoration_Failed"),
            (-3, "Error_In_Step_Computation"),
            (-4, "Maximum_CpuTime_Exceeded"),
            (-5, "Maximum_WallTime_Exceeded"),
            (-10, "Not_Enough_Degrees_Of_Freedom"),
            (-11, "Invalid_Problem_Definition"),
            (-12, "Invalid_Option"),
            (-13, "Invalid_Number_Detected"),
            (-100, "Unrecoverable_Exception"),
            (-101, "NonIpopt_Exception_Thrown"),
            (-102, "Insufficient_Memory"),
            (-199, "Internal_Error"),
        ];
        let mut seen = Vec::new();
        for (code, name) in table {
            let s = Status::from_code(code);
            assert_eq!(s.ipopt_name(), name, "code {code}");
            assert_eq!(s.to_string(), name);
            assert!(!seen.contains(&s), "code {code} shares its status");
            seen.push(s);
        }
        assert_eq!(Status::from_code(42), Status::Unknown(42));
        assert_eq!(Status::from_code(42).to_string(), "Unknown (42)");
        let optimal: Vec<i32> = table
            .iter()
            .map(|(c, _)| *c)
            .filter(|c| Status::from_code(*c).is_optimal())
            .collect();
        assert_eq!(optimal, [0, 1]);
    }
}
