"""Layer 1: trajectory optimisation. The project's :class:`~dcm_planner.Replanner` plans the
walk, then plans again at every node time from the robot's measured CoM and CoM velocity
(and the controller's ω) over a receding window; a failed replan keeps the plan in force.
It gives the layers below the plan in force's CoM, DCM, ω, ω̇ and eCMP at any instant, and
the swing feet."""

from __future__ import annotations

import time
from typing import Dict, List, Optional

import numpy as np

from .. import Plan, PlanError, Replanner

#: The replans' receding window (s): a replan's cost does not grow with the plan's length.
HORIZON = 1.5
#: No replan in the last intervals: from a measured state a few millimetres off the plan,
#: the end at rest within two intervals can be infeasible (measured on the walks); the plan
#: in force is tracked to the end.
LAST_REPLAN = 3
#: A forward difference of the dense output over this step (s) gives the DCM's rate
#: (within an interval the Euler plan's DCM is linear in time).
RATE_STEP = 1e-4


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
        """At the node times t_k, 1 ≤ k ≤ N − LAST_REPLAN (N intervals)."""
        if not self.replan_enabled or self.next_node > self.nodes - 1 - LAST_REPLAN:
            return False
        return t >= self.t0 + self.next_node * self.dt - 1e-9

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
        """The plan's contacts where the plan in force puts them (with step adjustment, a
        replan may move the footsteps not yet on the ground)."""
        if self._contacts is None:
            d = self.plan.to_dict()
            moved = {(h["foot"], round(float(h["activation"]), 9)): h["position"]
                     for h in self.replanner.footholds}
            for foot, cs in d["contacts"].items():
                for c in cs:
                    c["position"] = [float(x) for x in moved.get((foot, round(float(c["activation"]), 9)), c["position"])]
            self._contacts = d["contacts"]
        return self._contacts

    def feet(self, t: float) -> Dict[str, dict]:
        """Each foot's planned sole: position, yaw, their rates and accelerations, contact."""
        return temporary_swing_feet({"contacts": self.contacts()}, min(t, self.t_end))


def _minimum_jerk(s: float):
    s = min(max(s, 0.0), 1.0)
    return (
        10 * s**3 - 15 * s**4 + 6 * s**5,
        30 * s**2 - 60 * s**3 + 30 * s**4,
        60 * s - 180 * s**2 + 120 * s**3,
    )


def temporary_swing_feet(plan_dict: dict, t: float, height: float = 0.03) -> Dict[str, dict]:
    """TEMPORARY, until the planner's own swing feet (``replanner.feet``) are merged: a
    minimum-jerk swing between a foot's contacts, lifted by a bump of `height` above the
    higher of the two."""
    out = {}
    for foot, contacts in plan_dict["contacts"].items():
        state = None
        for c in contacts:
            if c["activation"] - 1e-9 <= t < c["deactivation"] - 1e-9 or (
                t >= c["deactivation"] - 1e-9 and c is contacts[-1]
            ):
                state = _rest(c)
        if state is None:
            before = [c for c in contacts if c["deactivation"] <= t + 1e-9]
            after = [c for c in contacts if c["activation"] > t]
            if not before:
                state = _rest(after[0])
            else:
                state = _swing(before[-1], after[0], t, height)
        out[foot] = state
    return out


def _rest(c: dict) -> dict:
    z = np.zeros(3)
    return dict(position=np.array(c["position"], float), yaw=c.get("yaw", 0.0), velocity=z,
                yaw_rate=0.0, acceleration=z, yaw_acceleration=0.0, contact=True)


def _swing(a: dict, b: dict, t: float, height: float) -> dict:
    duration = b["activation"] - a["deactivation"]
    s = (t - a["deactivation"]) / duration
    p, dp, ddp = _minimum_jerk(s)
    pa, pb = np.array(a["position"], float), np.array(b["position"], float)
    ya, yb = a.get("yaw", 0.0), b.get("yaw", 0.0)
    bump = height + max(pa[2], pb[2]) - (pa[2] + pb[2]) / 2
    sc = min(max(s, 0.0), 1.0)
    z_bump = 16 * bump * sc**2 * (1 - sc) ** 2
    dz_bump = 16 * bump * (2 * sc * (1 - sc) ** 2 - 2 * sc**2 * (1 - sc))
    ddz_bump = 16 * bump * (2 * (1 - sc) ** 2 - 8 * sc * (1 - sc) + 2 * sc**2)
    pos = pa + (pb - pa) * p
    vel = (pb - pa) * dp / duration
    acc = (pb - pa) * ddp / duration**2
    pos[2] += z_bump
    vel[2] += dz_bump / duration
    acc[2] += ddz_bump / duration**2
    return dict(position=pos, yaw=ya + (yb - ya) * p, velocity=vel, yaw_rate=(yb - ya) * dp / duration,
                acceleration=acc, yaw_acceleration=(yb - ya) * ddp / duration**2, contact=False)
