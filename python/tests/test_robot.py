"""python -m dcm_planner.robot: iCub walks a short plan upright under the three layers; plans
that do not fit iCub are refused."""

import json
import subprocess
import sys

import pytest

from conftest import ROOT, run

# The robot extra is part of the suite (python/test.sh installs it): without it, this fails.
import mujoco  # noqa: F401

WALK = ROOT / "examples" / "plans" / "icub_walk.yaml"

# Two steps of iCub's walk (the push bench's): the start, a weight shift, a step of each
# foot, the end at rest.
SHORT_WALK = (ROOT / "python" / "bench" / "icub_two_steps.yaml").read_text()

# The bundled stairs (examples/plans/icub_stairs.yaml) cut to their first step: each foot in
# turn onto a 5 cm tread 0.2 m ahead, the swing 5 cm above the tread at 40 % of the way.
STEP_UP = """
com_height: 0.55
sampling_time: 0.1
support_margin: 0.01
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
weights:
  dcm_tracking: [1.0, 1.0, 100.0]
swing: {height: 0.05, apex: 0.4}
contacts:
  left:
    - {position: [0, 0.075, 0], activation: 0, deactivation: 2.4}
    - {position: [0.2, 0.075, 0.05], activation: 3.2, deactivation: 4.4}
  right:
    - {position: [0, -0.075, 0], activation: 0, deactivation: 1.0}
    - {position: [0.2, -0.075, 0.05], activation: 1.8, deactivation: 4.4}
"""


def walked(plan, tmp_path):
    """iCub walks `plan` and stands 0.5 s after its end (exit 0): its summary and the rows
    of its log."""
    log, summary = tmp_path / "log.csv", tmp_path / "summary.json"
    done = robot(plan, "-o", log, "--summary", summary, "--settle", "0.5")
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(summary.read_text()), log.read_text().splitlines()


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
    s, rows = walked(plan, tmp_path)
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
    header = rows[0].split(",")
    assert header[:4] == ["t", "com_ref_x", "com_ref_y", "com_ref_z"]
    assert len(rows) - 1 == 4401
    last = dict(zip(header, rows[-1].split(",")))
    # Both feet where the plan put them, within 1 cm.
    assert abs(float(last["left_x"]) - 0.1) < 0.01 and abs(float(last["right_x"]) - 0.1) < 0.01


def within_targets(s, qp_failures=0):
    assert s["fell"] is False and s["fell_at_s"] is None
    assert s["max_dcm_error"] <= 0.03
    assert s["max_com_height_error"] <= 0.02
    assert s["max_cop_outside_sole"] <= 0.001
    assert 0.1 < s["max_torque_ratio"] <= 1.0
    assert s["replan_failures"] == 0 and s["qp_failures"] <= qp_failures


def test_icub_climbs_a_step_of_the_stairs(tmp_path):
    """The first step of the bundled stairs: iCub ends standing on the tread, its CoM risen
    with the plan's (measured: DCM error 5 mm, torques 0.94 of the limits, the stance knee's
    the largest; the same step onto a 0.25 m tread overloads that knee and iCub falls)."""
    plan = tmp_path / "step.yaml"
    plan.write_text(STEP_UP)
    s, rows = walked(plan, tmp_path)
    within_targets(s)
    assert s["replans"] >= 30
    header = rows[0].split(",")
    first = dict(zip(header, rows[1].split(",")))
    last = dict(zip(header, rows[-1].split(",")))
    # Both soles on the tread, the CoM 5 cm higher than at the start, as planned.
    for foot in ("left", "right"):
        assert abs(float(last[f"{foot}_x"]) - 0.2) < 0.01
        assert abs(float(last[f"{foot}_z"]) - 0.05) < 0.002
    rise = float(last["com_z"]) - float(first["com_z"])
    assert rise == pytest.approx(0.05, abs=0.005)


@pytest.mark.parametrize(
    "flags, end, qp_failures",
    [
        # The generator's default walk to 2 m (0.2 m steps, 0.6 s single support).
        (["--to", "2,0"], (2.0, 0.0), 0),
        # Three 5 cm steps, one foot per 0.2 m tread (each foot 0.4 m ahead and 10 cm up),
        # with the generator's stairs swing (5 cm at 40 %: with the flat-ground 3 cm at
        # half-way the last swing falls short of the top tread). Its torques at their
        # limits, a tick without a QP solution is met in some runs and not in others
        # (round-off of the solvers).
        (["--stairs", "3:0.05:0.2"], (0.8, 0.15), 3),
    ],
    ids=["walk-to-2m", "stairs-3x5cm"],
)
def test_icub_walks_the_generators_plans(tmp_path, flags, end, qp_failures):
    plan = tmp_path / "steps.yaml"
    made = run("steps", *flags, "-o", str(plan))
    assert made.returncode == 0, made.stderr
    s, rows = walked(plan, tmp_path)
    within_targets(s, qp_failures)
    last = dict(zip(rows[0].split(","), rows[-1].split(",")))
    for foot in ("left", "right"):
        assert abs(float(last[f"{foot}_x"]) - end[0]) < 0.01
        assert abs(float(last[f"{foot}_z"]) - end[1]) < 0.002


@pytest.mark.parametrize("replan", [True, False])
def test_replanning_recovers_a_push_the_first_plan_does_not(tmp_path, replan):
    """A forward push of 0.375 m/s at mid single support (1.3 s, the right foot in the air,
    between two replans): iCub recovers it replanning from its measured CoM, and falls
    tracking the first plan."""
    plan = tmp_path / "walk.yaml"
    plan.write_text(SHORT_WALK)
    summary = tmp_path / "summary.json"
    flags = [] if replan else ["--no-replan"]
    done = robot(plan, "--summary", summary, "--settle", "1", "--push", "1.3:0.375,0,0", *flags)
    s = json.loads(summary.read_text())
    assert s["max_dcm_error"] > 0.05  # the push took effect
    assert s["max_torque_ratio"] <= 1.0
    if replan:
        assert done.returncode == 0, done.stdout + done.stderr
        assert s["fell"] is False and s["replans"] >= 30
    else:
        assert done.returncode == 3, done.stdout + done.stderr
        assert s["fell"] is True and 1.3 < s["fell_at_s"] < 4.9 and s["replans"] == 0
        assert "fell at" in done.stdout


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


def test_stepping_sooner_recovers_a_push_step_adjustment_alone_does_not(tmp_path):
    """The two-step walk with step timing (`timing: [-0.2, 0.1]`), pushed forward by
    0.45 m/s at mid single support: iCub recovers by landing its swing foot sooner, every
    replan solved (step adjustment alone falls at 0.45 m/s: docs/robot.md). Replans between
    nodes after the one that moved the landing were infeasible before they took the plan in
    force's inputs by time; iCub then fell at 0.375 m/s."""
    plan = tmp_path / "timed.yaml"
    plan.write_text(
        SHORT_WALK
        + "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing: [-0.2, 0.1]}\n"
    )
    summary = tmp_path / "summary.json"
    done = robot(plan, "--summary", summary, "--settle", "1", "--push", "1.3:0.45,0,0",
                 "--step-adjustment")
    assert done.returncode == 0, done.stdout + done.stderr
    s = json.loads(summary.read_text())
    assert s["fell"] is False and s["replan_failures"] == 0
    right = [h for h in s["footholds"] if h["foot"] == "right"]
    assert right[1]["activation"] < 1.7 - 0.1  # landed sooner than written (1.7 s)
