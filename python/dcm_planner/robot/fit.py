"""Does the plan fit iCub? Its soles must fit in iCub's (the model's collision box,
0.16 × 0.072 m about the sole's centre), it must have a left and a right foot, and iCub must
be able to stand at its ``com_height`` (checked by the initial stance's inverse kinematics)."""

from __future__ import annotations

import math

import numpy as np

from .. import Plan
from .model import SOLE_LENGTH, SOLE_WIDTH

#: The CoM heights (m above the soles) iCub reaches standing with its feet flat side by side,
#: its chest upright and its knees bent by at least MIN_KNEE_BEND (measured with
#: model.stance: the ankles' pitch limit sets the lower end, straight knees the upper).
REACHABLE_COM_HEIGHT = (0.515, 0.555)
MIN_KNEE_BEND = 0.2


class DoesNotFit(ValueError):
    pass


def check_fit(plan: Plan, path: str) -> None:
    d = plan.to_dict()
    feet = sorted(d["contacts"])
    if len(feet) != 2 or not {f.lower()[0] for f in feet} == {"l", "r"}:
        raise DoesNotFit(
            f"{path}: contacts: iCub has two feet, `left` and `right` (the plan has {', '.join(feet)})"
        )
    for fp in plan.footprints():
        yaw = d["contacts"][fp["foot"]][fp["index"]].get("yaw", 0.0)
        c, s = math.cos(yaw), math.sin(yaw)
        centre = np.asarray(fp["position"], float)
        for corner in np.asarray(fp["corners"], float):
            dx, dy = corner[0] - centre[0], corner[1] - centre[1]
            x, y = c * dx + s * dy, -s * dx + c * dy
            if abs(x) > SOLE_LENGTH / 2 + 1e-9 or abs(y) > SOLE_WIDTH / 2 + 1e-9:
                raise DoesNotFit(
                    f"{path}: the sole of `{fp['foot']}` reaches ({x:.3f}, {y:.3f}) m from its "
                    f"centre: iCub's sole is {SOLE_LENGTH} × {SOLE_WIDTH} m "
                    f"(±{SOLE_LENGTH / 2}, ±{SOLE_WIDTH / 2} m about its centre)"
                )
    lo, hi = REACHABLE_COM_HEIGHT
    if not lo - 1e-9 <= plan.com_height <= hi + 1e-9:
        raise DoesNotFit(
            f"{path}: com_height: {plan.com_height} m is out of iCub's reach: standing with its "
            f"feet flat, its chest upright and its knees bent, iCub's CoM is {lo} to {hi} m above "
            "its soles"
        )
