"""The exceptions of ``dcm_planner``: every failure of a plan, a replan or a simulation is a
:class:`PlanError`; their ``str()`` is the ``dcm-plan`` command's message."""

from typing import Optional

from .status import status_of

__all__ = ["PlanError", "InvalidPlan", "InvalidReplan", "NoSolution", "TimeLimitExceeded"]


class PlanError(Exception):
    """A plan, replan or simulation failed."""

    def __init__(self, message: str, *details: object) -> None:
        super().__init__(message, *details)

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class InvalidPlan(PlanError, ValueError):
    """The plan is invalid (or could not be read): nothing was solved.

    ``field`` is the field's path in the YAML schema (``contacts.left[1].activation``) and
    ``line`` its 1-based line in the file or text, each ``None`` when not known (a plan from
    a dict has no lines)."""

    def __init__(self, message: str, field: Optional[str] = None, line: Optional[int] = None) -> None:
        super().__init__(message, field, line)
        self.field = field
        self.line = line


class InvalidReplan(PlanError, ValueError):
    """A replan was asked for at a time or from a state it cannot start from (outside the
    plan, not finite, ``omega <= 0``): nothing was solved, the plan in force stays."""


class NoSolution(PlanError):
    """Ipopt found no feasible or optimal trajectory; ``status`` is Ipopt's status, a
    :class:`Status` (equal to its name, ``"Infeasible_Problem_Detected"``, …), or ``None``
    when the solve failed otherwise (the independent check rejected the solution)."""

    def __init__(self, message: str, status: Optional[str] = None) -> None:
        super().__init__(message, status)
        self.status = status_of(status)


class TimeLimitExceeded(NoSolution):
    """The solve ran out of its time limit (``status`` is ``"Maximum_WallTime_Exceeded"``: the
    limit is wall-clock time)."""
