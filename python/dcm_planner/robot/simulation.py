"""The control loop: MuJoCo steps the robot by 1 ms; at every step (1 kHz) the three layers
run on the measured state and the QP's joint torques are applied (MuJoCo clips them to the
effort limits). Pushes are velocity changes of the root link (its free joint's linear
velocity, in the world frame), applied at the first tick at or after their time, before the
controller acts. The run stops at a fall: the root link below half its initial height above
the floor, or a body other than the feet touching the world."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import mujoco
import numpy as np
import pinocchio as pin

from .. import Plan
from .dcm_control import dcm_control
from .model import SOLE_LENGTH, SOLE_WIDTH, Robot, Unreachable, stance, yaw_rotation
from .planner import Layer1
from .wbc import FootTarget, WholeBodyController

#: A foot's force bound ramps to zero over this long (s) before lift-off, and up from zero
#: over TOUCHDOWN_RAMP after touchdown: a contact dropped under load makes the QP infeasible.
LIFTOFF_RAMP = 0.08
TOUCHDOWN_RAMP = 0.04
#: ... and is dropped from the QP once its bound is below this fraction of the full one.
LIFTOFF_LOAD = 0.05
#: A landing foot becomes a contact once MuJoCo presses it with this normal force (N); until
#: then it aims this far (m) below the contact.
TOUCH_FORCE = 5.0
LANDING_DEPTH = 0.005
#: A foot whose measured normal force is below this (N) has no CoP to check.
COP_MIN_FORCE = 5.0
STEP = 0.001
OMEGA_FROM_HEIGHT = False
#: Standing still before the clock starts (s), the CoM held by a PD (1/s², 1/s).
PRE_ROLL = 0.5
PRE_ROLL_KP = 100.0
PRE_ROLL_KD = 20.0

Push = Tuple[float, Tuple[float, float, float]]


@dataclass
class Log:
    columns: List[str]
    rows: List[list] = field(default_factory=list)


@dataclass
class Result:
    summary: dict
    log: Log
    fell: bool


def _foot_names(plan_dict: dict) -> Dict[str, str]:
    """Plan foot name → iCub's side ("l"/"r"): `left`/`right` (or names starting with l/r)."""
    sides = {}
    for name in plan_dict["contacts"]:
        low = name.lower()
        side = "l" if low.startswith("l") else "r" if low.startswith("r") else None
        if side is None or side in sides.values():
            raise ValueError(f"foot `{name}`: iCub has a left and a right foot")
        sides[name] = side
    return sides


def _liftoff_load(contacts: list, t: float) -> float:
    """The force bound's fraction for a foot on the ground at t, ramped down before lift-off."""
    for c in contacts[:-1]:
        if c["activation"] - 1e-9 <= t < c["deactivation"] - 1e-9:
            return float(np.clip((c["deactivation"] - t) / LIFTOFF_RAMP, 0.0, 1.0))
    return 1.0


class Simulation:
    def __init__(self, plan: Plan, replan: bool = True, step_adjustment: bool = False,
                 settle: float = 2.0, pushes: Sequence[Push] = ()):
        self.plan = plan
        self.plan_dict = plan.to_dict()
        self.sides = _foot_names(self.plan_dict)
        self.g = float(self.plan_dict.get("gravity", 9.81))
        self.settle = settle
        self.pushes = sorted(pushes)
        self.robot = Robot(self.plan_dict, self.sides)
        self.layer1 = Layer1(plan, replan=replan, step_adjustment=step_adjustment)
        self.wbc = WholeBodyController(self.robot)
        self.airborne: set = set()
        self.touchdown: Dict[str, float] = {}
        self._start()

    def _start(self) -> None:
        r = self.robot
        feet = self.layer1.feet(self.layer1.t0)
        soles = {self.sides[f]: pin.SE3(yaw_rotation(s["yaw"]), s["position"]) for f, s in feet.items()}
        com = self.layer1.sample(self.layer1.t0)["com"]
        try:
            q = stance(r, soles, com)
        except Unreachable as e:
            raise Unreachable(
                f"iCub cannot take the plan's initial stance (its soles at the first contacts, "
                f"its CoM at {np.round(com, 3).tolist()} m, its chest upright): {e}"
            ) from None
        r.set_mujoco_state(q)
        # The posture task holds the initial stance's joint angles (knees bent).
        self.wbc.posture = q[r.pin_qadr].copy()
        self._stand_still(com)
        self.root_start = r.data.qpos[2] - r.floor

    def _omega(self, com, vcom, ref) -> float:
        """The ω a replan starts from: the one whose pendulum has the measured DCM's height
        above the planned eCMP, ω² = g / (ξ_z − e_z) (the plan's ω when the robot is where
        the plan is). Starting from the plan's ω with the CoM a few millimetres off its
        height would make the new plan's DCM rise or sink at once, and every replan again."""
        omega = float(ref["omega"])
        if not OMEGA_FROM_HEIGHT:
            return omega
        xi_z = com[2] + vcom[2] / omega
        height = xi_z - float(ref["ecmp"][2])
        return float(np.sqrt(self.g / height)) if height > 0.1 else omega

    def _stand_still(self, com) -> None:
        """Before the clock starts, the robot stands PRE_ROLL s on the first contacts with its
        CoM held at the plan's initial CoM (a PD), so that the walk starts at rest: placed at
        the touching height, MuJoCo's soft contacts first give way by a few millimetres."""
        feet = self.layer1.feet(self.layer1.t0)
        targets = {self.sides[f]: self._target(s, 1.0) for f, s in feet.items()}
        for _ in range(int(round(PRE_ROLL / STEP))):
            q, v, c, vc = self.measured_com()
            accel = PRE_ROLL_KP * (com - c) - PRE_ROLL_KD * vc
            self.robot.apply_torques(self.wbc.torques(q, v, accel, com[2] - c[2], targets, STEP))
            mujoco.mj_step(self.robot.mj, self.robot.data)
        self.robot.data.time = 0.0
        self.wbc.com_height_integral = 0.0

    @staticmethod
    def _target(s: dict, load: float) -> FootTarget:
        return FootTarget(
            contact=bool(s["contact"]), load=load, position=np.asarray(s["position"], float),
            yaw=float(s["yaw"]), velocity=np.asarray(s["velocity"], float),
            yaw_rate=float(s["yaw_rate"]), acceleration=np.asarray(s["acceleration"], float),
            yaw_acceleration=float(s["yaw_acceleration"]))

    def measured_com(self):
        r = self.robot
        q, v = r.pin_state()
        pin.centerOfMass(r.pin, r.pdata, q, v)
        return q, v, r.pdata.com[0].copy(), r.pdata.vcom[0].copy()

    def run(self, on_frame=None) -> Result:
        r, l1 = self.robot, self.layer1
        end = l1.t_end + self.settle
        steps = int(round((end - l1.t0) / STEP))
        feet_names = list(self.sides)
        cols = ["t"]
        for k in ("com_ref", "com", "dcm_ref", "dcm", "ecmp_ref", "cop"):
            cols += [f"{k}_{a}" for a in "xyz"]
        for f in feet_names:
            cols += [f"{f}_ref_{a}" for a in ("x", "y", "z", "yaw")]
            cols += [f"{f}_{a}" for a in ("x", "y", "z", "yaw")]
        cols += ["contacts", "torque_ratio", "replan"]
        log = Log(cols)
        stats = dict(dcm=0.0, height=0.0, cop=0.0, torque=0.0)
        pushes = list(self.pushes)
        fell_at = None
        started = time.perf_counter()
        t = l1.t0
        for i in range(steps + 1):
            t = l1.t0 + i * STEP
            while pushes and pushes[0][0] <= t + 1e-9:
                r.data.qvel[:3] += np.asarray(pushes.pop(0)[1], float)
            q, v, com, vcom = self.measured_com()
            ref = l1.sample(t)
            replanned = 0
            if l1.due(t):
                replanned = int(l1.replan(t, com, vcom, self._omega(com, vcom, ref)))
                ref = l1.sample(t)
            cmd = dcm_control(com, vcom, ref, self.g)
            planned_feet = l1.feet(t)
            cop, outside, soles, normal = self._measured_contacts()
            targets = self._foot_targets(planned_feet, t, normal)
            tau = self.wbc.torques(q, v, cmd.com_acceleration, ref["com"][2] - com[2], targets, STEP)
            # The QP keeps them within the limits up to its tolerance (1e-9 relative); applied
            # (and logged) clipped to them, as MuJoCo's motors would.
            tau = np.clip(tau, -r.tau_max, r.tau_max)
            ratio = float(np.max(np.abs(tau) / r.tau_max))
            r.apply_torques(tau)
            row = [t, *ref["com"], *com, *ref["dcm"], *cmd.dcm, *ref["ecmp"], *cop]
            for f in feet_names:
                s = planned_feet[f]
                row += [*s["position"], s["yaw"], *soles[self.sides[f]]]
            contacts = "+".join(f for f in feet_names if planned_feet[f]["contact"])
            row += [contacts, ratio, replanned]
            log.rows.append(row)
            stats["dcm"] = max(stats["dcm"], float(np.linalg.norm(cmd.dcm - ref["dcm"])))
            stats["height"] = max(stats["height"], abs(float(com[2] - ref["com"][2])))
            stats["cop"] = max(stats["cop"], outside)
            stats["torque"] = max(stats["torque"], ratio)
            if on_frame is not None:
                on_frame(t)
            if self._fell():
                fell_at = t
                break
            mujoco.mj_step(r.mj, r.data)
        wall = time.perf_counter() - started
        summary = {
            "fell": fell_at is not None,
            "fell_at_s": fell_at,
            "max_dcm_error": stats["dcm"],
            "max_com_height_error": stats["height"],
            "max_cop_outside_sole": stats["cop"],
            "max_torque_ratio": stats["torque"],
            "replans": l1.replans,
            "replan_failures": l1.replan_failures,
            "sim_time_s": t - l1.t0,
            "wall_time_s": wall,
            "qp_failures": self.wbc.failures,
            # Where and when the plan in force put each contact (moved only by step
            # adjustment and step timing).
            "footholds": [
                {
                    "foot": f,
                    "activation": c["activation"],
                    "deactivation": c["deactivation"],
                    "position": list(c["position"]),
                }
                for f, cs in l1.contacts().items() for c in cs
            ],
        }
        return Result(summary, log, fell_at is not None)

    def _foot_targets(self, planned_feet: dict, t: float, normal: dict) -> Dict[str, FootTarget]:
        """The QP's feet. A foot the plan puts on the ground becomes a contact when MuJoCo
        feels it there (its normal force above TOUCH_FORCE); until then it keeps landing, its
        target LANDING_DEPTH below the contact. Its force bound ramps up from that instant,
        and down to zero before the plan lifts it."""
        targets = {}
        for f, s in planned_feet.items():
            side = self.sides[f]
            if not s["contact"]:
                self.airborne.add(side)
                targets[side] = self._target(s, 0.0)
                continue
            if side in self.airborne:
                if normal[side] > TOUCH_FORCE:
                    self.airborne.discard(side)
                    self.touchdown[side] = t
                else:
                    landing = dict(s, contact=False, position=np.asarray(s["position"], float) - [0, 0, LANDING_DEPTH])
                    targets[side] = self._target(landing, 0.0)
                    continue
            up = (t - self.touchdown[side]) / TOUCHDOWN_RAMP if side in self.touchdown else 1.0
            down = _liftoff_load(self.plan_dict["contacts"][f], t)
            if down < LIFTOFF_LOAD:
                # Nearly unloaded: the contact is dropped, the foot held where it is planned.
                targets[side] = self._target(dict(s, contact=False), 0.0)
                continue
            targets[side] = self._target(s, float(np.clip(min(up, down), 0.0, 1.0)))
        return targets

    def _measured_contacts(self):
        """The measured CoP (the normal forces' centre over every sole contact), the largest
        distance of a loaded foot's own CoP outside its sole, and each sole's measured pose
        (x, y, z, yaw of its centre)."""
        r = self.robot
        d = r.data
        force = np.zeros(6)
        per_foot = {s: [np.zeros(3), 0.0] for s in ("l", "r")}
        total = [np.zeros(3), 0.0]
        geom_side = {g: s for s, g in r.sole_geom.items()}
        for k in range(d.ncon):
            c = d.contact[k]
            side = geom_side.get(c.geom1, geom_side.get(c.geom2))
            if side is None:
                continue
            mujoco.mj_contactForce(r.mj, d, k, force)
            fn = force[0]
            per_foot[side][0] += fn * c.pos
            per_foot[side][1] += fn
            total[0] += fn * c.pos
            total[1] += fn
        cop = total[0] / total[1] if total[1] > 1e-9 else np.full(3, np.nan)
        outside = 0.0
        soles = {}
        for s, g in r.sole_geom.items():
            R = d.geom_xmat[g].reshape(3, 3)
            centre = d.geom_xpos[g] - r.mj.geom_size[g][2] * R[:, 2]
            soles[s] = [*centre, float(np.arctan2(R[1, 0], R[0, 0]))]
            sum_p, fn = per_foot[s]
            if fn > COP_MIN_FORCE:
                local = R.T @ (sum_p / fn - centre)
                dx = max(abs(local[0]) - SOLE_LENGTH / 2, 0.0)
                dy = max(abs(local[1]) - SOLE_WIDTH / 2, 0.0)
                outside = max(outside, float(np.hypot(dx, dy)))
        return cop, outside, soles, {s: per_foot[s][1] for s in per_foot}

    def _fell(self) -> bool:
        r = self.robot
        d = r.data
        if not np.all(np.isfinite(d.qpos)):
            return True
        if d.qpos[2] - r.floor < 0.5 * self.root_start:
            return True
        for k in range(d.ncon):
            c = d.contact[k]
            for g in (c.geom1, c.geom2):
                b = r.mj.geom_bodyid[g]
                if b != 0 and b not in r.foot_body_ids:
                    return True
        return False
