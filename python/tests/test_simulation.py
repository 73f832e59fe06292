"""simulate and Simulation: the command's CSV and summary, pushes, falls, errors."""

import csv
import io
import json
import pickle

import numpy as np
import pytest

import dcm_planner as dp
from conftest import ROOT, run

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"
# Measured wall times, not results.
TIMES = {"replan_time_median_s", "replan_time_max_s", "cold_solve_time_s", "wall_time_s"}


def command_simulation(tmp_path, plan, *flags):
    out, summary = tmp_path / "sim.csv", tmp_path / "sim.json"
    done = run("simulate", str(plan), "-o", str(out), "--summary", str(summary), "-q", *flags)
    return done, out.read_text(), json.loads(summary.read_text())


def test_a_simulation_is_the_commands_csv_and_summary(tmp_path):
    # A generous replan time limit, so that no replan depends on the machine's speed.
    done, text, summary = command_simulation(tmp_path, STAIRS, "--push", "1.5:0.2,0,0", "--replan-time-limit", "5")
    assert done.returncode == 0, done.stderr
    sim = dp.simulate(dp.Plan.load(STAIRS), pushes=[(1.5, (0.2, 0, 0))], replan_time_limit=5.0)
    assert not sim.fell and sim.fell_at is None
    mine = sim.summary
    assert mine.keys() == summary.keys()
    for key, value in summary.items():
        if key not in TIMES:
            assert mine[key] == (pytest.approx(value, rel=1e-12) if isinstance(value, float) else value), key
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    assert len(sim) == len(body)
    for i, name in enumerate(header):
        column = [r[i] for r in body]
        if name == "contacts":
            assert sim[name] == column
        elif name == "replan":
            np.testing.assert_array_equal(sim[name], np.array(column) == "1")
        else:
            np.testing.assert_allclose(sim[name], np.array(column, float), rtol=0, atol=1e-12, err_msg=name)
    out = tmp_path / "mine.csv"
    sim.to_csv(out)
    assert out.read_text() == text


def test_grouped_columns_and_single_ones_agree():
    sim = dp.simulate(dp.Plan.load(STAIRS), control_rate=200.0, settle=0.5)
    assert sim.com.shape == (len(sim), 3) and not sim.com.flags.writeable
    np.testing.assert_array_equal(sim["com_y"], sim.com[:, 1])
    np.testing.assert_array_equal(sim["com_vel_z"], sim.com_velocity[:, 2])
    np.testing.assert_array_equal(sim["lambda"], sim.lambda_)
    assert sim.replan.dtype == bool and sim.replan.sum() == sim.summary["replans"]
    with pytest.raises(KeyError):
        sim["torque"]
    np.testing.assert_array_equal(sim.com_x, sim.com[:, 0])
    np.testing.assert_array_equal(getattr(sim, "lambda"), sim.lambda_)
    with pytest.raises(AttributeError):
        sim.torque


def test_a_fall_is_reported_not_raised(tmp_path):
    done, _, summary = command_simulation(tmp_path, STAIRS, "--push", "1.5:1.5,0,0")
    assert done.returncode == 3
    sim = dp.simulate(dp.Plan.load(STAIRS), pushes=[(1.5, (1.5, 0.0, 0.0))])
    assert sim.fell and sim.fell_at == pytest.approx(summary["fell_at_s"])
    assert sim.t[-1] == pytest.approx(sim.fell_at)
    back = pickle.loads(pickle.dumps(sim))
    assert back.fell and back.pushes == [(1.5, (1.5, 0.0, 0.0))] and back.summary == sim.summary
    np.testing.assert_array_equal(back.com, sim.com)


def test_bad_settings_raise_value_errors_naming_them():
    plan = dp.Plan.load(STAIRS)
    for kwargs, name in [({"control_rate": 5.0}, "control_rate"), ({"control_rate": float("nan")}, "control_rate"),
                         ({"settle": -1.0}, "settle"), ({"pushes": [(99.0, (1, 0, 0))]}, "pushes"),
                         ({"pushes": [(1.0, (float("inf"), 0, 0))]}, "pushes"),
                         ({"replan_time_limit": 0.0}, "replan_time_limit"),
                         ({"replan_horizon": -2.0}, "replan_horizon"), ({"integrator": "rk4"}, "integrator")]:
        with pytest.raises(ValueError, match=name):
            dp.simulate(plan, **kwargs)
    with pytest.raises(TypeError, match=r"pushes\[0\]"):
        dp.simulate(plan, pushes=[1.0])
    with pytest.raises(ValueError, match="velocity"):
        dp.simulate(plan, pushes=[(1.0, (1.0, 0.0))])
    with pytest.raises(dp.NoSolution, match="no first plan"):
        dp.simulate(dp.Plan.load(ROOT / "examples" / "plans" / "unstoppable_push.yaml"))


def test_the_replan_flags_reach_the_loop():
    plan = dp.Plan.load(ROOT / "examples" / "plans" / "flat_walk.yaml")
    sim = dp.simulate(plan, replan_every=0.05, replan_horizon=1.5, control_rate=200.0, settle=0.5,
                      replan_max_iterations=50, check_replans=True)
    assert not sim.fell
    # Every 0.05 s rather than every 0.1 s node: about twice the replans of the default.
    default = dp.simulate(plan, control_rate=200.0, settle=0.5)
    assert sim.summary["replans"] + sim.summary["replan_failures"] > 1.5 * default.summary["replans"]
    tracked = dp.simulate(plan, replan=False, control_rate=200.0, settle=0.5)
    assert tracked.summary["replans"] == 0


PUSH_RECOVERY = ROOT / "examples" / "plans" / "push_recovery.yaml"


def test_step_adjustment_is_the_commands_and_recovers_what_fixed_footsteps_cannot(tmp_path):
    flags = ("--push", "2.8:0.75,0,0", "--replan-horizon", "2", "--replan-time-limit", "5")
    done, text, summary = command_simulation(tmp_path, PUSH_RECOVERY, *flags, "--step-adjustment")
    assert done.returncode == 0, done.stderr
    plan = dp.Plan.load(PUSH_RECOVERY)
    kwargs = dict(pushes=[(2.8, (0.75, 0, 0))], replan_horizon=2.0, replan_time_limit=5.0)
    sim = dp.simulate(plan, step_adjustment=True, **kwargs)
    assert not sim.fell
    out = tmp_path / "mine.csv"
    sim.to_csv(str(out))
    assert out.read_text() == text
    footholds = sim.summary["footholds"]
    assert footholds == summary["footholds"]
    written = plan.to_dict()["contacts"]
    right = [f for f in footholds if f["foot"] == "right"]
    # The right foot landing at 3.1 s stepped forward; those on the ground at the start did not move.
    assert right[2]["activation"] == 3.1
    assert right[2]["position"][0] > written["right"][2]["position"][0] + 0.05
    assert right[0]["position"] == written["right"][0]["position"]
    assert dp.simulate(plan, step_adjustment=False, **kwargs).fell


def test_a_replanner_with_step_adjustment_says_where_the_feet_go():
    plan = dp.Plan.load(PUSH_RECOVERY)
    r = dp.Replanner(plan, horizon=2.0, step_adjustment=True)
    assert r.step_adjustment
    before = [f["position"] for f in r.footholds]
    assert before == [c["position"] for foot in ("left", "right") for c in plan.to_dict()["contacts"][foot]]
    times = [(f["activation"], f["deactivation"]) for f in r.footholds]
    assert times == [(c["activation"], c["deactivation"]) for foot in ("left", "right") for c in plan.to_dict()["contacts"][foot]]
    s = r.sample(2.8)
    r.replan_at(2.8, s["com"], s["com_velocity"] + np.array([0.75, 0.0, 0.0]))
    after = {(f["foot"], f["activation"]): f["position"] for f in r.footholds}
    assert after[("right", 3.1)][0] > 0.45 + 0.03
    r.step_adjustment = False
    assert not r.step_adjustment
