"""Layer 1: trajectory optimisation. The project's :class:`~dcm_planner.Replanner` plans the
walk, then plans again once per interval, in its middle, from the robot's measured CoM and CoM velocity
(and the controller's ω) over a receding window; a failed replan keeps the plan in force.
It gives the layers below the plan in force's CoM, DCM, ω, ω̇ and eCMP at any instant, and
the swing feet."""

from __future__ import annotations

import math
import time
from typing import Dict, List, Optional

import numpy as np

from .. import Plan, PlanError, Replanner

#: The replans' receding window (s): a replan's cost does not grow with the plan's length.
HORIZON = 1.5
#: No replan in the last intervals (none less than this many intervals before the end): from a measured state a few millimetres off the plan,
#: the end at rest within two intervals can be infeasible (measured on the walks); the plan
#: in force is tracked to the end.
LAST_REPLAN = 3
#: A forward difference of the dense output over this step (s) gives the DCM's rate
#: (within an interval the Euler plan's DCM is linear in time).
RATE_STEP = 1e-4
#: Replans at this fraction of every interval, t_k + REPLAN_PHASE·δt. At a node the plan's
#: VRP and ω̇ step, and the robot follows the step a few tens of milliseconds late (MuJoCo's
#: soft contacts, the QP): its measured vertical CoM velocity there is 1.4 mm/s above the
#: plan's at every node, an offset that crosses zero 30 ms later (measured on the default
#: walk to 2 m without replanning). Replanned from the nodes, under the library's default DCM
#: tracking weight, the CoM climbed 4.5 cm over that walk until iCub fell. In the middle of the
#: interval the walk's CoM stays within 2 cm of the first plan (30 ms after the node: 3.7 cm,
#: and the generated stairs fall).
REPLAN_PHASE = 0.5


class Layer1:
    def __init__(self, plan: Plan, replan: bool = True, step_adjustment: bool = False):
        self.plan = plan
        self.replan_enabled = replan
        self.replanner = Replanner(
            plan, horizon=HORIZON, check=False, step_adjustment=step_adjustment
        )
        self.t0, self.t_end = plan.horizon
        self.dt = plan.sampling_time
        self.nodes = plan.nodes
        self.next_node = 1
        self.replans = 0
        self.replan_failures = 0
        self.replan_times: List[float] = []
        self._contacts: Optional[dict] = None

    def due(self, t: float) -> bool:
        """At t_k + REPLAN_PHASE·δt, k ≥ 1, leaving at least LAST_REPLAN intervals (N of them)."""
        last = math.floor(self.nodes - 1 - LAST_REPLAN - REPLAN_PHASE + 1e-9)
        if not self.replan_enabled or self.next_node > last:
            return False
        return t >= self.t0 + (self.next_node + REPLAN_PHASE) * self.dt - 1e-9

    def replan(self, t: float, com, com_velocity, omega: float) -> bool:
        """Replans at t from the measured state; whether a new plan took over."""
        self.next_node += 1
        while self.due(t):  # never two replans for one tick
            self.next_node += 1
        started = time.perf_counter()
        try:
            self.replanner.replan_at(t, np.asarray(com), np.asarray(com_velocity), omega)
            ok = True
            self.replans += 1
            self._contacts = None
        except PlanError as e:
            ok = False
            self.replan_failures += 1
            self.last_error = f"{t:.3f} s: {e}"
        self.replan_times.append(time.perf_counter() - started)
        return ok

    def sample(self, t: float) -> Dict[str, np.ndarray]:
        """The plan in force at t (held at its end after T): CoM, DCM, its rate, ω, ω̇, eCMP."""
        t = min(t, self.t_end)
        s = self.replanner.sample(np.array([t, t + RATE_STEP]))
        out = {k: np.asarray(s[k])[0] for k in ("com", "com_velocity", "dcm", "ecmp", "vrp", "omega", "omega_dot")}
        out["dcm_rate"] = (
            (np.asarray(s["dcm"])[1] - out["dcm"]) / RATE_STEP if t + RATE_STEP < self.t_end else np.zeros(3)
        )
        return out

    def contacts(self) -> dict:
        """The plan's contacts where and when the plan in force puts them (with step
        adjustment, a replan may move the footsteps not yet on the ground, and with step
        timing their times): the footholds, one per contact of the plan, each foot's in order."""
        if self._contacts is None:
            d = self.plan.to_dict()
            held = {foot: [h for h in self.replanner.footholds if h["foot"] == foot] for foot in d["contacts"]}
            for foot, cs in d["contacts"].items():
                for c, h in zip(cs, held[foot]):
                    c["position"] = [float(x) for x in h["position"]]
                    c["activation"] = float(h["activation"])
                    c["deactivation"] = float(h["deactivation"])
            self._contacts = d["contacts"]
        return self._contacts

    def feet(self, t: float) -> Dict[str, dict]:
        """Each foot's planned sole from the plan in force (the planner's swing feet): position,
        yaw, their rates and accelerations, contact. A foot in the air whose landing a replan
        moved carries on from where it is to the new landing."""
        return self.replanner.feet(min(t, self.t_end))
