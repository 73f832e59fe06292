"""Ipopt's statuses as an enum: how a solve ended."""

import enum
from typing import Optional, Union

__all__ = ["Status"]

# Ipopt 3.11's ApplicationReturnStatus codes (IpReturnCodes_inc.h), and 3.14's wall-time one.
_CODES = {
    "Solve_Succeeded": 0,
    "Solved_To_Acceptable_Level": 1,
    "Infeasible_Problem_Detected": 2,
    "Search_Direction_Becomes_Too_Small": 3,
    "Diverging_Iterates": 4,
    "User_Requested_Stop": 5,
    "Feasible_Point_Found": 6,
    "Maximum_Iterations_Exceeded": -1,
    "Restoration_Failed": -2,
    "Error_In_Step_Computation": -3,
    "Maximum_CpuTime_Exceeded": -4,
    "Maximum_WallTime_Exceeded": -5,
    "Not_Enough_Degrees_Of_Freedom": -10,
    "Invalid_Problem_Definition": -11,
    "Invalid_Option": -12,
    "Invalid_Number_Detected": -13,
    "Unrecoverable_Exception": -100,
    "NonIpopt_Exception_Thrown": -101,
    "Insufficient_Memory": -102,
    "Internal_Error": -199,
}


class Status(str, enum.Enum):
    """How Ipopt ended a solve, by Ipopt's own names.

    A member is equal to its name, the string ``summary["status"]`` holds
    (``Status.Solve_Succeeded == "Solve_Succeeded"``), so code comparing names keeps working;
    ``code`` is Ipopt's number and ``optimal`` whether the solve reached an optimum."""

    Solve_Succeeded = "Solve_Succeeded"
    Solved_To_Acceptable_Level = "Solved_To_Acceptable_Level"
    Infeasible_Problem_Detected = "Infeasible_Problem_Detected"
    Search_Direction_Becomes_Too_Small = "Search_Direction_Becomes_Too_Small"
    Diverging_Iterates = "Diverging_Iterates"
    User_Requested_Stop = "User_Requested_Stop"
    Feasible_Point_Found = "Feasible_Point_Found"
    Maximum_Iterations_Exceeded = "Maximum_Iterations_Exceeded"
    Restoration_Failed = "Restoration_Failed"
    Error_In_Step_Computation = "Error_In_Step_Computation"
    Maximum_CpuTime_Exceeded = "Maximum_CpuTime_Exceeded"
    #: A wall-clock time limit passed (the planner's own limit; Ipopt 3.14's name and code).
    Maximum_WallTime_Exceeded = "Maximum_WallTime_Exceeded"
    Not_Enough_Degrees_Of_Freedom = "Not_Enough_Degrees_Of_Freedom"
    Invalid_Problem_Definition = "Invalid_Problem_Definition"
    Invalid_Option = "Invalid_Option"
    Invalid_Number_Detected = "Invalid_Number_Detected"
    Unrecoverable_Exception = "Unrecoverable_Exception"
    NonIpopt_Exception_Thrown = "NonIpopt_Exception_Thrown"
    Insufficient_Memory = "Insufficient_Memory"
    Internal_Error = "Internal_Error"

    def __str__(self) -> str:
        return self.value

    @property
    def code(self) -> int:
        """Ipopt's return code (``0`` for ``Solve_Succeeded``, negative for failures)."""
        return _CODES[self.value]

    @property
    def optimal(self) -> bool:
        """Whether the solve reached an optimum (requested or acceptable tolerances)."""
        return self in (Status.Solve_Succeeded, Status.Solved_To_Acceptable_Level)


def status_of(name: Optional[str]) -> Union["Status", str, None]:
    """The member named ``name``; a name this package does not know stays a string."""
    if name is None:
        return None
    try:
        return Status(name)
    except ValueError:
        return name
