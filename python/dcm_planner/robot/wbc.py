"""Layer 3: the whole-body inverse-dynamics QP.

Unknowns: the base and joint accelerations ``a`` (nv) and a 3-D force at each of the four
bottom corners of every sole on the ground (world frame). Constraints: the floating base's
rows of the equations of motion, ``M_b a + h_b = Σ J_cᵀ f`` (so the torques the joints must give,
``τ = M_j a + h_j + D q̇_j − Σ J_c,jᵀ f``, are a linear function of the unknowns); each sole on
the ground does not accelerate (with a damping of its velocity); a friction pyramid at each
corner; each corner's normal force between a minimum and a maximum (so the centre of pressure
is inside the sole, with a margin); the torques within the effort limits. Costs (weighted
least squares): the CoM's acceleration from the DCM controller, the swing feet (position and
yaw of the planner), the chest upright, a posture. Solved with proxsuite's dense QP."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np
import pinocchio as pin
import proxsuite

from .model import SOLE_LENGTH, SOLE_WIDTH, Robot, nominal_posture, yaw_rotation

LWA = pin.LOCAL_WORLD_ALIGNED


@dataclass
class Gains:
    """Task gains and weights of the QP."""

    friction: float = 0.6  # the pyramid's coefficient (MuJoCo's floor: 1.0)
    min_corner_force: float = 2.0  # N, every corner of a loaded sole
    contact_damping: float = 50.0  # 1/s, a sole on the ground decelerates its drift
    com_weight: float = 10000.0
    com_height_kp: float = 0.0  # 1/s², extra pull of the CoM's height
    com_height_ki: float = 0.0  # 1/s³, the integral of the CoM height error
    swing_kp: float = 400.0
    swing_kd: float = 40.0
    swing_weight: float = 10.0
    chest_kp: float = 100.0
    chest_kd: float = 20.0
    chest_weight: float = 1.0
    posture_kp: float = 50.0
    posture_kd: float = 14.0
    posture_weight: float = 0.01
    angular_momentum_kd: float = 5.0
    angular_momentum_weight: float = 0.1
    regularization: float = 1e-6
    force_regularization: float = 1e-6


@dataclass
class FootTarget:
    """A sole on the ground (`load` ∈ [0, 1]: the fraction of its full force bound, ramped
    before lift-off and after touchdown) or in the air (its desired motion)."""

    contact: bool
    load: float = 1.0
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw: float = 0.0
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw_rate: float = 0.0
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw_acceleration: float = 0.0


#: The four bottom corners of a sole, in its centre's frame.
CORNERS = np.array(
    [[sx * SOLE_LENGTH / 2, sy * SOLE_WIDTH / 2, 0.0] for sx in (1, -1) for sy in (1, -1)]
)


class WholeBodyController:
    def __init__(self, robot: Robot, gains: Optional[Gains] = None):
        self.robot = robot
        self.gains = gains or Gains()
        self.posture = nominal_posture(robot)
        self.chest_rotation: Optional[np.ndarray] = None
        self.com_height_integral = 0.0
        self.last_forces: Dict[str, np.ndarray] = {}
        self._qp = None
        self._dims = None
        self.failures = 0
        self.last_torques = np.zeros(robot.nj)
        self._lower = np.tril_indices(robot.pin.nv, -1)
        self._friction: Dict[int, np.ndarray] = {}

    def _kinematics(self, q, v):
        m, d = self.robot.pin, self.robot.pdata
        pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        pin.crba(m, d, q)
        M = d.M.copy()
        M[self._lower] = M.T[self._lower]  # crba fills the upper triangle
        h = pin.nonLinearEffects(m, d, q, v)
        pin.centerOfMass(m, d, q, v, np.zeros(m.nv))
        Jcom = pin.jacobianCenterOfMass(m, d, q, False)
        return M, h, Jcom

    def _frame(self, f):
        m, d = self.robot.pin, self.robot.pdata
        J = pin.getFrameJacobian(m, d, f, LWA)
        drift = pin.getFrameClassicalAcceleration(m, d, f, LWA).vector
        vel = pin.getFrameVelocity(m, d, f, LWA).vector
        return d.oMf[f], J, drift, vel

    def torques(
        self, q, v, com_acceleration, com_height_error, feet: Dict[str, FootTarget], dt: float
    ):
        """The joint torques (Pinocchio's joint order) and the planned corner forces."""
        r, g = self.robot, self.gains
        m, d = r.pin, r.pdata
        nv = m.nv
        M, h, Jcom = self._kinematics(q, v)
        if self.chest_rotation is None:
            self.chest_rotation = d.oMf[r.torso_frame].rotation.copy()
        stance = [s for s, t in feet.items() if t.contact]
        nf = 12 * len(stance)
        n = nv + nf
        H = np.zeros((n, n))
        c = np.zeros(n)

        def cost(A, b, w, cols=slice(0, nv)):
            H[cols, cols] += w * A.T @ A
            c[cols] -= w * A.T @ b

        # CoM: the DCM controller's acceleration, its height with an integral term.
        self.com_height_integral += com_height_error * dt
        a_com = np.array(com_acceleration, dtype=float)
        a_com[2] += g.com_height_kp * com_height_error + g.com_height_ki * self.com_height_integral
        cost(Jcom, a_com - d.acom[0], g.com_weight)
        # Chest upright (its initial orientation), turning with the feet's mean yaw.
        yaw = np.mean([t.yaw for t in feet.values()])
        R_des = yaw_rotation(yaw) @ self.chest_rotation
        oMc, Jc, drift_c, vel_c = self._frame(r.torso_frame)
        err = oMc.rotation @ pin.log3(oMc.rotation.T @ R_des)
        cost(Jc[3:], g.chest_kp * err - g.chest_kd * vel_c[3:] - drift_c[3:], g.chest_weight)
        # Posture of the joints.
        qj = q[r.pin_qadr]
        vj = v[r.pin_vadr]
        H[r.pin_vadr, r.pin_vadr] += g.posture_weight
        c[r.pin_vadr] -= g.posture_weight * (g.posture_kp * (self.posture - qj) - g.posture_kd * vj)
        # Swing feet.
        for s, t in feet.items():
            if t.contact:
                continue
            oMf, J, drift, vel = self._frame(r.sole_frame[s])
            R_des = yaw_rotation(t.yaw)
            e_lin = t.position - oMf.translation
            e_ang = oMf.rotation @ pin.log3(oMf.rotation.T @ R_des)
            w_des = np.array([0.0, 0.0, t.yaw_rate])
            a_lin = t.acceleration + g.swing_kp * e_lin + g.swing_kd * (t.velocity - vel[:3])
            a_ang = (
                np.array([0.0, 0.0, t.yaw_acceleration])
                + g.swing_kp * e_ang
                + g.swing_kd * (w_des - vel[3:])
            )
            cost(J, np.concatenate([a_lin, a_ang]) - drift, g.swing_weight)
        H[:nv, :nv] += g.regularization * np.eye(nv)
        H[nv:, nv:] += g.force_regularization * np.eye(nf)

        # Equalities: base dynamics, soles on the ground still.
        Jforce = np.zeros((nf, nv))  # rows: corner force components; Σ Jforceᵀ f
        eq_rows, eq_rhs = [], []
        for i, s in enumerate(stance):
            oMf, J, drift, vel = self._frame(r.sole_frame[s])
            for k, corner in enumerate(CORNERS):
                p = oMf.rotation @ corner
                Jp = J[:3] - pin.skew(p) @ J[3:]
                Jforce[12 * i + 3 * k : 12 * i + 3 * k + 3] = Jp
            row = np.zeros((6, n))
            row[:, :nv] = J
            eq_rows.append(row)
            eq_rhs.append(-drift - g.contact_damping * vel)
        dyn = np.zeros((6, n))
        dyn[:, :nv] = M[:6]
        dyn[:, nv:] = -Jforce[:, :6].T
        Aeq = np.vstack([dyn] + eq_rows)
        beq = np.concatenate([-h[:6]] + eq_rhs)

        # Inequalities: torques, friction; box: the normal forces.
        damping = r.damping * vj
        tau_rows = np.zeros((r.nj, n))
        tau_rows[:, :nv] = M[r.pin_vadr]
        tau_rows[:, nv:] = -Jforce[:, r.pin_vadr].T
        tau_offset = h[r.pin_vadr] + damping
        fr = self._friction_rows(len(stance), n)
        C = np.vstack([tau_rows, fr])
        lower = np.concatenate([-r.tau_max - tau_offset, np.full(len(fr), -1e20)])
        upper = np.concatenate([r.tau_max - tau_offset, np.zeros(len(fr))])
        box_l = np.full(n, -1e20)
        box_u = np.full(n, 1e20)
        weight = r.mass * 9.81
        for i, s in enumerate(stance):
            load = feet[s].load
            fmax = max(load * 2.0 * weight, 0.0)  # per corner: two body weights at full load
            fmin = g.min_corner_force if load >= 1.0 else 0.0
            for k in range(4):
                zc = nv + 12 * i + 3 * k + 2
                box_l[zc] = fmin
                box_u[zc] = fmax
        x = self._solve(H, c, Aeq, beq, C, lower, upper, box_l, box_u)
        if x is None:
            # No solution this tick (counted): the previous torques are held.
            self.failures += 1
            self.failed_at = getattr(self, "failed_at", []) + [len(stance)]
            return self.last_torques
        a, f = x[:nv], x[nv:]
        self.com_residual = Jcom @ a + d.acom[0] - a_com
        tau = M[r.pin_vadr] @ a + tau_offset - Jforce[:, r.pin_vadr].T @ f
        self.last_forces = {s: f[12 * i : 12 * i + 12].reshape(4, 3) for i, s in enumerate(stance)}
        self.last_torques = tau
        return tau

    def _friction_rows(self, feet: int, n: int) -> np.ndarray:
        """The friction pyramid's rows, |f_x|, |f_y| ≤ μ/√2 f_z at every corner."""
        if feet not in self._friction:
            nv = self.robot.pin.nv
            mu = self.gains.friction / np.sqrt(2.0)
            fr = np.zeros((16 * feet, n))
            for j in range(4 * feet):
                col = nv + 3 * j
                for a, (axis, sign) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
                    fr[4 * j + a, col + axis] = sign
                    fr[4 * j + a, col + 2] = -mu
            self._friction[feet] = fr
        return self._friction[feet]

    def _solve(self, H, c, Aeq, beq, C, lower, upper, box_l, box_u):
        dims = (H.shape[0], Aeq.shape[0], C.shape[0])
        args = (H, c, Aeq, beq, C, lower, upper, box_l, box_u)
        warm = self._qp is not None and self._dims == dims
        if warm:
            self._qp.update(*args)
            self._qp.solve()
            if self._qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
                return self._qp.results.x
        # A new contact set, or a warm start that did not converge (measured at lift-offs on
        # the stairs: the same problem then solves from scratch in a few iterations): a new
        # problem, warm-started from then on.
        self._qp = proxsuite.proxqp.dense.QP(*dims, True)
        self._qp.settings.eps_abs = 1e-6
        self._qp.settings.verbose = False
        self._qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        self._qp.init(*args)
        self._dims = dims
        self._qp.solve()
        if self._qp.results.info.status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
            self._qp = None  # start the next tick afresh
            return None
        return self._qp.results.x
