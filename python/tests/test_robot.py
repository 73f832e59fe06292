"""python -m dcm_planner.robot: iCub walks a short plan upright under the three layers; plans
that do not fit iCub are refused."""

import json
import subprocess
import sys

import pytest

from conftest import ROOT

# The robot extra is part of the suite (python/test.sh installs it): without it, this fails.
import mujoco  # noqa: F401

WALK = ROOT / "examples" / "plans" / "icub_walk.yaml"

# Two steps of iCub's walk: the start, a weight shift, a step of each foot, the end at rest.
SHORT_WALK = """
com_height: 0.53
sampling_time: 0.1
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
contacts:
  left:
    - {position: [0, 0.075, 0], activation: 0, deactivation: 2.2}
    - {position: [0.1, 0.075, 0], activation: 2.9, deactivation: 3.9}
  right:
    - {position: [0, -0.075, 0], activation: 0, deactivation: 1.0}
    - {position: [0.1, -0.075, 0], activation: 1.7, deactivation: 3.9}
"""


def robot(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "dcm_planner.robot", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def test_icub_walks_two_steps_upright(tmp_path):
    plan = tmp_path / "walk.yaml"
    plan.write_text(SHORT_WALK)
    log, summary = tmp_path / "log.csv", tmp_path / "summary.json"
    done = robot(plan, "-o", log, "--summary", summary, "--settle", "0.5")
    assert done.returncode == 0, done.stdout + done.stderr
    s = json.loads(summary.read_text())
    assert set(s) == {
        "fell", "fell_at_s", "max_dcm_error", "max_com_height_error", "max_cop_outside_sole",
        "max_torque_ratio", "replans", "replan_failures", "sim_time_s", "wall_time_s",
        "qp_failures", "footholds",
    }
    assert s["fell"] is False and s["fell_at_s"] is None
    assert s["sim_time_s"] == pytest.approx(4.4, abs=2e-3)
    assert s["max_dcm_error"] <= 0.03
    assert s["max_com_height_error"] <= 0.02
    assert s["max_cop_outside_sole"] <= 0.001
    assert 0.1 < s["max_torque_ratio"] <= 1.0
    assert s["replans"] >= 30 and s["replan_failures"] == 0 and s["qp_failures"] == 0
    assert [(h["foot"], h["position"]) for h in s["footholds"]] == [
        ("left", [0, 0.075, 0]), ("left", [0.1, 0.075, 0]),
        ("right", [0, -0.075, 0]), ("right", [0.1, -0.075, 0]),
    ]
    rows = log.read_text().splitlines()
    header = rows[0].split(",")
    assert header[:4] == ["t", "com_ref_x", "com_ref_y", "com_ref_z"]
    assert len(rows) - 1 == 4401
    last = dict(zip(header, rows[-1].split(",")))
    # Both feet where the plan put them, within 1 cm.
    assert abs(float(last["left_x"]) - 0.1) < 0.01 and abs(float(last["right_x"]) - 0.1) < 0.01


# One 5 cm step up, one foot after the other onto the tread (as icub_stairs.yaml, shortened).
ONE_STEP_UP = """
com_height: 0.55
sampling_time: 0.1
support_margin: 0.01
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
weights:
  dcm_tracking: [1.0, 1.0, 100.0]
contacts:
  left:
    - {position: [0, 0.075, 0], activation: 0, deactivation: 2.4}
    - {position: [0.25, 0.075, 0.05], activation: 3.2, deactivation: 4.4}
  right:
    - {position: [0, -0.075, 0], activation: 0, deactivation: 1.0}
    - {position: [0.25, -0.075, 0.05], activation: 1.8, deactivation: 4.4}
"""


def test_icub_climbs_a_step_upright(tmp_path):
    plan = tmp_path / "step.yaml"
    plan.write_text(ONE_STEP_UP)
    log, summary = tmp_path / "log.csv", tmp_path / "summary.json"
    done = robot(plan, "-o", log, "--summary", summary, "--settle", "0.5")
    assert done.returncode == 0, done.stdout + done.stderr
    s = json.loads(summary.read_text())
    assert s["fell"] is False
    assert s["max_dcm_error"] <= 0.03 and s["max_com_height_error"] <= 0.02
    assert s["max_cop_outside_sole"] <= 0.001 and s["max_torque_ratio"] <= 1.0
    rows = log.read_text().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(",")))
    # Both soles measured on the tread (5 cm up), where the plan put them; the CoM 5 cm higher.
    for foot in ("left", "right"):
        assert abs(float(last[f"{foot}_z"]) - 0.05) < 0.003, last
        assert abs(float(last[f"{foot}_x"]) - 0.25) < 0.01, last
    first = dict(zip(header, rows[1].split(",")))
    assert float(last["com_z"]) - float(first["com_z"]) == pytest.approx(0.05, abs=0.01)


def test_a_sole_larger_than_icubs_is_refused(tmp_path):
    plan = tmp_path / "big.yaml"
    plan.write_text(SHORT_WALK.replace("0.08, 0.036], [-0.08", "0.1, 0.036], [-0.08"))
    done = robot(plan)
    assert done.returncode == 2, done.stderr
    assert "iCub's sole is 0.16 × 0.072 m" in done.stderr


def test_a_com_height_out_of_reach_is_refused(tmp_path):
    plan = tmp_path / "low.yaml"
    plan.write_text(SHORT_WALK.replace("com_height: 0.53", "com_height: 0.45"))
    done = robot(plan)
    assert done.returncode == 2, done.stderr
    assert "com_height" in done.stderr and "0.515 to 0.555 m" in done.stderr


def test_a_malformed_push_names_the_flag(tmp_path):
    done = robot(WALK, "--push", "1.0:0.1,0")
    assert done.returncode == 2
    assert "--push" in done.stderr
