"""Layer 2: the DCM instantaneous controller, the law and gain of the project's point-mass
simulation. With the plan in force's ω, ω̇, DCM ξ_ref and its rate ξ̇_ref at t, the measured DCM
ξ = x + v/ω is driven by ξ̇ = ξ̇_ref − K (ξ − ξ_ref) through the VRP r = ξ − ξ̇/(ω − ω̇/ω): the
commanded eCMP is r − (0, 0, g/λ) with λ = ω² − ω̇, and the CoM's desired acceleration is
ẍ = λ (x − r) (the plan's own model). λ is kept to 0 ≤ λ (x_z − e_z) ≤ 3 g (the feet push,
never pull, with at most three body weights). Keeping the eCMP inside the support is left to
the whole-body QP, whose contact forces cannot leave the soles."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The point-mass simulation's DCM gain (1/s).
DCM_GAIN = 12.0
FORCE_LIMIT = 3.0


@dataclass
class Command:
    dcm: np.ndarray  # measured
    ecmp: np.ndarray  # commanded
    lam: float
    com_acceleration: np.ndarray


def dcm_control(com, com_velocity, ref: dict, g: float) -> Command:
    omega, u = float(ref["omega"]), float(ref["omega_dot"])
    dcm = com + com_velocity / omega
    xi_rate = ref["dcm_rate"] - DCM_GAIN * (dcm - ref["dcm"])
    vrp = dcm - xi_rate / (omega - u / omega)
    lam = omega * omega - u
    ecmp = vrp - np.array([0.0, 0.0, g / lam])
    height = com[2] - ecmp[2]
    if height > 0:
        lam = min(max(lam, 0.0), FORCE_LIMIT * g / height)
    else:
        lam = 0.0
    accel = lam * (com - ecmp) - np.array([0.0, 0.0, g])
    return Command(dcm, ecmp, lam, accel)
