"""Swing feet: trajectory.feet(t) and replanner.feet(t) are the command's `--feet` numbers,
continuous, at rest on the ground, and carry on from where a foot is when a replan moves its
landing."""

import csv
import io

import numpy as np

import dcm_planner as dp
from conftest import PLANS, run

QUADRUPED = next(p for p in PLANS if p.stem == "quadruped_trot")
STAIRS = next(p for p in PLANS if p.stem == "paper_stairs")
SUFFIXES = ["x", "y", "z", "yaw", "vx", "vy", "vz", "yaw_rate", "ax", "ay", "az", "contact"]


def command_feet(plan, tmp_path, *extra):
    out = tmp_path / "feet.csv"
    done = run("plan", str(plan), "--feet", str(out), "-q", *extra)
    assert done.returncode == 0, done.stderr
    rows = list(csv.reader(io.StringIO(out.read_text())))
    header, body = rows[0], np.array(rows[1:], float)
    return {name: body[:, i] for i, name in enumerate(header)}


def test_the_feet_are_the_commands_at_its_rate(tmp_path):
    for plan in [QUADRUPED, STAIRS]:
        cells = command_feet(plan, tmp_path, "--rate", "1000")
        trajectory = dp.plan(dp.Plan.load(plan))
        feet = trajectory.feet(cells["t"])
        names = list(feet)
        assert len(names) == (4 if plan == QUADRUPED else 2)
        assert len(cells) == 1 + 12 * len(names)
        for name, f in feet.items():
            got = np.column_stack(
                [f["position"], f["yaw"], f["velocity"], f["yaw_rate"], f["acceleration"], f["contact"]]
            )
            want = np.column_stack([cells[f"{name}_{s}"] for s in SUFFIXES])
            np.testing.assert_array_equal(got, want, err_msg=f"{plan.stem} {name}")
            assert f["position"].shape == (len(cells["t"]), 3)
            assert f["contact"].dtype == bool
            # Velocities are the differences of the positions (2 ms central differences).
            dt = np.diff(cells["t"][::2])
            fd = (f["position"][2::2] - f["position"][:-2:2])[: len(dt)] / dt[:, None]
            np.testing.assert_allclose(fd, f["velocity"][1:-1:2][: len(dt)], atol=1e-3)
            # At rest on the ground.
            grounded = f["contact"]
            assert grounded.any() and (~grounded).any()
            assert not f["velocity"][grounded].any()
            assert not f["acceleration"][grounded].any()


def test_one_time_gives_floats_and_small_arrays():
    trajectory = dp.plan(dp.Plan.load(QUADRUPED))
    many = trajectory.feet(np.array([0.0, 1.234]))
    one = trajectory.feet(1.234)
    assert list(one) == list(many)
    for name, f in one.items():
        assert isinstance(f["yaw"], float) and isinstance(f["contact"], bool)
        assert f["position"].shape == (3,)
        np.testing.assert_array_equal(f["position"], many[name]["position"][1])
        assert f["contact"] == many[name]["contact"][1]


def test_a_replanners_feet_carry_on_when_a_landing_moves_in_the_air():
    plan = dp.Plan.load(next(p for p in PLANS if p.stem == "push_recovery"))
    replanner = dp.Replanner(plan, horizon=2.0, step_adjustment=True)
    before = replanner.feet(2.8)
    np.testing.assert_array_equal(
        before["right"]["position"], replanner.trajectory.feet(2.8)["right"]["position"]
    )
    assert not before["right"]["contact"], "the right foot swings at 2.8 s"
    s = replanner.sample(2.8)
    pushed = s["com_velocity"] + np.array([0.75, 0.0, 0.0])
    replanner.replan_at(2.8, s["com"], pushed)
    after = replanner.feet(2.8)
    for key in ["position", "velocity", "acceleration"]:
        np.testing.assert_allclose(after["right"][key], before["right"][key], atol=1e-12, err_msg=key)
    landing = next(f for f in replanner.footholds if f["foot"] == "right" and abs(f["activation"] - 3.1) < 1e-9)
    assert landing["position"][0] > 0.45 + 0.03
    np.testing.assert_array_equal(replanner.feet(3.2)["right"]["position"], landing["position"])
