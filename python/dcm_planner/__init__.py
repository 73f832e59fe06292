"""Non-linear DCM trajectory optimisation with a variable centre-of-mass height.

Plan the divergent component of motion, the pendulum frequency, the VRP, eCMP and CoM of a
humanoid walk from its footsteps (the iCub paper's planner, solved natively with Ipopt)::

    import dcm_planner as dp
    plan = dp.Plan.load("examples/plans/paper_stairs.yaml")
    trajectory = dp.plan(plan)
    trajectory.dcm            # (N+1, 3) read-only numpy array
    trajectory.sample(0.25)   # the state between nodes

See the README's Python section for the whole API.
"""

import os
from typing import Union

from ._native import (
    Plan,
    Planner,
    ReplanInfo,
    Replanner,
    Simulation,
    Trajectory,
    __version__,
    footsteps,
    ipopt_version,
    simulate,
)
from .errors import InvalidPlan, InvalidReplan, NoSolution, PlanError, TimeLimitExceeded
from .plotting import plot
from .status import Status

__all__ = [
    "Plan",
    "Planner",
    "Trajectory",
    "Replanner",
    "ReplanInfo",
    "Simulation",
    "Status",
    "plan",
    "footsteps",
    "simulate",
    "plot",
    "ipopt_version",
    "PlanError",
    "InvalidPlan",
    "InvalidReplan",
    "NoSolution",
    "TimeLimitExceeded",
    "__version__",
]


def plan(plan: Union[Plan, str, "os.PathLike[str]", dict], **settings) -> Trajectory:
    """Plans ``plan`` (a :class:`Plan`, a path to a plan file or a dict of the YAML schema) in
    one call: ``Planner(**settings).plan(plan)`` (``integrator``, ``linear_solver``,
    ``time_limit``, ``tolerance``, ``max_iterations``, ``ipopt_log``)."""
    return Planner(**settings).plan(plan)
