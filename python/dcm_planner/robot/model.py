"""The robot and its world: iCub (``iCubGazeboV2_5`` of ``icub-models``) loaded from one URDF
into MuJoCo (the plant) and into Pinocchio (the controller's model), the joint-name mapping
between the two, the effort limits, and the floor with a tread under every contact."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from typing import Dict, List

import icub_models
import mujoco
import numpy as np
import pinocchio as pin

ROBOT = "iCubGazeboV2_5"
FEET = {"left": "l", "right": "r"}
#: iCub's sole: the collision box of ``l_foot``/``r_foot`` in the URDF, length × width (m).
SOLE_LENGTH = 0.16
SOLE_WIDTH = 0.072
#: The tread under a contact reaches this far (m) beyond the sole on every side.
TREAD_MARGIN = 0.01

#: Effort limits (N·m) for the joints whose URDF limit is a 50 000 N·m placeholder. The torso
#: gets the leg actuators' 37 N·m (iCub's torso and legs share the same brushless motor and
#: harmonic-drive group); shoulders and elbows 12 N·m, forearm and wrists 2 N·m, the neck
#: 5 N·m — orders of magnitude of iCub's arm and head drives, far above what holding the arms
#: still needs, not a datasheet's figures.
PLACEHOLDER_LIMITS = {
    "torso_": 37.0,
    "neck_": 5.0,
    "shoulder_": 12.0,
    "elbow": 12.0,
    "wrist_": 2.0,
}
PLACEHOLDER_EFFORT = 1000.0


def urdf_path() -> str:
    return icub_models.get_model_file(ROBOT)


def _urdf_text_for_mujoco() -> str:
    path = urdf_path()
    share = os.path.dirname(os.path.dirname(os.path.dirname(path)))
    text = open(path).read().replace("package://iCub/", share + "/")
    text = re.sub(r"<gazebo.*?</gazebo>", "", text, flags=re.S)
    # Without fusestatic="false" MuJoCo fuses the root link into the world.
    compiler = (
        '<mujoco><compiler fusestatic="false" discardvisual="true" '
        'strippath="false" balanceinertia="true"/></mujoco>'
    )
    return text.replace("</robot>", compiler + "</robot>", 1)


def effort_limit(name: str, urdf_limit: float) -> float:
    if urdf_limit < PLACEHOLDER_EFFORT:
        return urdf_limit
    for prefix, limit in PLACEHOLDER_LIMITS.items():
        if prefix in name:
            return limit
    raise ValueError(f"no effort limit for joint {name}")


@dataclass
class Tread:
    centre: np.ndarray  # (3,) the box's centre
    half: np.ndarray  # (3,) half sizes
    yaw: float


def treads(plan_dict: dict, floor: float) -> List[Tread]:
    """A box under each contact above the floor, its top at the contact's height."""
    out = []
    for contacts in plan_dict["contacts"].values():
        for c in contacts:
            x, y, z = c["position"]
            if z <= floor + 1e-6:
                continue
            half = np.array(
                [SOLE_LENGTH / 2 + TREAD_MARGIN, SOLE_WIDTH / 2 + TREAD_MARGIN, (z - floor) / 2]
            )
            out.append(Tread(np.array([x, y, floor + half[2]]), half, c.get("yaw", 0.0)))
    return out


def floor_height(plan_dict: dict) -> float:
    return min(0.0, *(c["position"][2] for cs in plan_dict["contacts"].values() for c in cs))


class Robot:
    """iCub in MuJoCo (``mj``, ``data``) and in Pinocchio (``pin``, ``pdata``), with the maps
    between their coordinates. Pinocchio's free flyer: position, quaternion (x, y, z, w),
    velocity in the root frame; MuJoCo's free joint: position, quaternion (w, x, y, z), linear
    velocity in the world frame, angular in the root frame."""

    def __init__(self, plan_dict: dict, feet: Dict[str, str]):
        self.feet = feet  # plan foot name → "l" | "r"
        self.floor = floor_height(plan_dict)
        self._build_mujoco(plan_dict)
        self._build_pinocchio()
        self._map_joints()

    # --- MuJoCo: the plant -------------------------------------------------------------
    def _build_mujoco(self, plan_dict: dict) -> None:
        spec = mujoco.MjSpec.from_string(_urdf_text_for_mujoco())
        spec.option.timestep = 0.001
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        root = spec.body("root_link")
        root.add_freejoint(name="root")
        foot_bodies = {f"{s}_foot" for s in ("l", "r")}
        for geom in spec.geoms:
            # Feet's boxes touch the world (type 1), other links only to detect a fall
            # (type 2); the robot never collides with itself.
            is_sole = geom.parent.name in foot_bodies and geom.type == mujoco.mjtGeom.mjGEOM_BOX
            geom.contype = 1 if is_sole else 2
            geom.conaffinity = 0
            if is_sole:
                geom.friction = [1.0, 0.005, 0.0001]
        world = spec.worldbody
        world.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            pos=[0, 0, self.floor],
            contype=0,
            conaffinity=3,
            rgba=[0.8, 0.8, 0.8, 1],
        )
        for i, t in enumerate(treads(plan_dict, self.floor)):
            world.add_geom(
                name=f"tread{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=t.half,
                pos=t.centre,
                quat=[np.cos(t.yaw / 2), 0, 0, np.sin(t.yaw / 2)],
                contype=0,
                conaffinity=3,
                rgba=[0.55, 0.6, 0.7, 1],
            )
        world.add_light(pos=[0, -1, 3], dir=[0, 0.3, -1])
        for j in spec.joints:
            if j.type == mujoco.mjtJoint.mjJNT_HINGE:
                spec.add_actuator(
                    name=j.name,
                    target=j.name,
                    trntype=mujoco.mjtTrn.mjTRN_JOINT,
                    ctrllimited=True,
                    ctrlrange=[-1, 1],  # set from the limits below
                )
        self.spec = spec
        self.mj = spec.compile()
        self.data = mujoco.MjData(self.mj)
        self.foot_body_ids = {
            mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_BODY, f"{s}_{b}")
            for s in ("l", "r")
            for b in ("foot", "ankle_2")
        }
        self.sole_geom = {
            s: next(
                g
                for g in range(self.mj.ngeom)
                if self.mj.geom_bodyid[g]
                == mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot")
                and self.mj.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
            )
            for s in ("l", "r")
        }
        self.root_body = mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_BODY, "root_link")

    # --- Pinocchio: the controller's model ---------------------------------------------
    def _build_pinocchio(self) -> None:
        self.pin = pin.buildModelFromUrdf(urdf_path(), pin.JointModelFreeFlyer())
        self.pdata = self.pin.createData()
        # The sole frame of the plan: the bottom face's centre of the foot's collision box,
        # axes as the l_sole/r_sole frames (x forward, z up).
        mujoco.mj_kinematics(self.mj, self.data)
        self.sole_frame = {}
        for s in ("l", "r"):
            g = self.sole_geom[s]
            sole_body = mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_BODY, f"{s}_sole")
            R = self.data.xmat[sole_body].reshape(3, 3)
            half_z = self.mj.geom_size[g][2]
            bottom = self.data.geom_xpos[g] - half_z * R[:, 2]
            offset = R.T @ (bottom - self.data.xpos[sole_body])
            parent = self.pin.getFrameId(f"{s}_sole")
            frame = self.pin.frames[parent]
            placement = frame.placement * pin.SE3(np.eye(3), offset)
            fid = self.pin.addFrame(
                pin.Frame(f"{s}_sole_centre", frame.parentJoint, parent, placement, pin.FrameType.OP_FRAME)
            )
            self.sole_frame[s] = fid
        self.pdata = self.pin.createData()
        self.torso_frame = self.pin.getFrameId("chest")
        self.mass = pin.computeTotalMass(self.pin)

    def _map_joints(self) -> None:
        names = [self.pin.names[j] for j in range(2, self.pin.njoints)]
        self.joint_names = names
        self.mj_qadr = np.array([self.mj.joint(n).qposadr[0] for n in names])
        self.mj_vadr = np.array([self.mj.joint(n).dofadr[0] for n in names])
        self.pin_qadr = np.array([self.pin.joints[j].idx_q for j in range(2, self.pin.njoints)])
        self.pin_vadr = np.array([self.pin.joints[j].idx_v for j in range(2, self.pin.njoints)])
        self.actuator = np.array([self.mj.actuator(n).id for n in names])
        self.tau_max = np.array(
            [effort_limit(n, self.pin.effortLimit[self.pin.joints[j].idx_v]) for j, n in zip(range(2, self.pin.njoints), names)]
        )
        self.mj.actuator_ctrlrange[self.actuator] = np.stack([-self.tau_max, self.tau_max], 1)
        self.damping = self.mj.dof_damping[self.mj_vadr].copy()
        self.nj = len(names)

    # --- state conversions ---------------------------------------------------------------
    def pin_state(self):
        """(q, v) in Pinocchio's conventions from MuJoCo's state."""
        d = self.data
        q = np.empty(self.pin.nq)
        v = np.empty(self.pin.nv)
        q[:3] = d.qpos[:3]
        w, x, y, z = d.qpos[3:7]
        q[3:7] = [x, y, z, w]
        R = pin.Quaternion(w, x, y, z).toRotationMatrix()
        v[:3] = R.T @ d.qvel[:3]
        v[3:6] = d.qvel[3:6]
        q[self.pin_qadr] = d.qpos[self.mj_qadr]
        v[self.pin_vadr] = d.qvel[self.mj_vadr]
        return q, v

    def set_mujoco_state(self, q: np.ndarray) -> None:
        d = self.data
        d.qpos[:3] = q[:3]
        x, y, z, w = q[3:7]
        d.qpos[3:7] = [w, x, y, z]
        d.qpos[self.mj_qadr] = q[self.pin_qadr]
        d.qvel[:] = 0
        mujoco.mj_forward(self.mj, d)

    def apply_torques(self, tau: np.ndarray) -> None:
        """Joint torques in Pinocchio's joint order, clipped by MuJoCo to the effort limits."""
        self.data.ctrl[self.actuator] = tau


class Unreachable(ValueError):
    """The robot cannot take the plan's initial stance."""


def nominal_posture(robot: Robot) -> np.ndarray:
    """Joint angles of the posture task (Pinocchio's joint order): arms a little away from
    the body, elbows bent, everything else at zero; within the joints' limits."""
    q = np.zeros(robot.nj)
    for i, n in enumerate(robot.joint_names):
        if "shoulder_roll" in n:
            q[i] = 0.3
        elif "elbow" in n:
            q[i] = 0.6
        elif "shoulder_pitch" in n:
            q[i] = -0.3
    lo = robot.pin.lowerPositionLimit[robot.pin_qadr]
    hi = robot.pin.upperPositionLimit[robot.pin_qadr]
    return np.clip(q, lo, hi)


def yaw_rotation(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def stance(robot: Robot, soles: Dict[str, pin.SE3], com: np.ndarray, iterations: int = 200) -> np.ndarray:
    """Inverse kinematics of the initial stance: each sole's centre at its pose, the CoM at
    `com`, the chest upright facing the soles' mean yaw, the other joints at the nominal
    posture. Raises Unreachable when the residual stays above 1 mm (or 1 mrad)."""
    m, d = robot.pin, robot.pdata
    posture = nominal_posture(robot)
    q = pin.neutral(m)
    q[robot.pin_qadr] = posture
    for i, n in enumerate(robot.joint_names):  # knees bent, to start on the right side
        if n.endswith("knee"):
            q[robot.pin_qadr[i]] = -0.6
    yaw = np.mean([pin.rpy.matrixToRpy(p.rotation)[2] for p in soles.values()])
    # iCub's root frame has x backwards: turn it to face the soles' direction.
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0, 0, yaw + np.pi)).coeffs()
    q[:2] = com[:2]
    q[2] = com[2] + 0.1
    pin.framesForwardKinematics(m, d, q)
    chest_target = d.oMf[robot.torso_frame].rotation.copy()
    lo, hi = m.lowerPositionLimit, m.upperPositionLimit
    for _ in range(iterations):
        pin.computeJointJacobians(m, d, q)
        pin.framesForwardKinematics(m, d, q)
        rows, errs = [], []
        for s, target in soles.items():
            f = robot.sole_frame[s]
            err = pin.log6(d.oMf[f].actInv(target)).vector
            J = pin.getFrameJacobian(m, d, f, pin.LOCAL)
            rows.append(J)
            errs.append(err)
        c = pin.centerOfMass(m, d, q)
        rows.append(pin.jacobianCenterOfMass(m, d, q))
        errs.append(com - c)
        Rc = d.oMf[robot.torso_frame].rotation
        rows.append(pin.getFrameJacobian(m, d, robot.torso_frame, pin.LOCAL)[3:])
        errs.append(pin.log3(Rc.T @ chest_target))
        J = np.vstack(rows)
        e = np.concatenate(errs)
        if np.abs(e).max() < 1e-6:
            break
        dq = np.linalg.lstsq(J, e, rcond=1e-6)[0]
        dq *= min(1.0, 0.2 / np.abs(dq).max())
        q = pin.integrate(m, q, dq)
        q[7:] = np.clip(q[7:], lo[7:], hi[7:])
    if np.abs(e).max() > 1e-3:
        raise Unreachable(f"the inverse kinematics stays {np.abs(e).max():.4f} m (or rad) away")
    return q
