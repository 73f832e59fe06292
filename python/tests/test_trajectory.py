"""Planner and Trajectory: the command's numbers, summary and CSV; sampling; errors."""

import csv
import io
import pickle

import numpy as np
import pytest

import dcm_planner as dp
from conftest import PLANS, ROOT, run, run_plan

GROUPS = {"dcm": "dcm", "dcm_ref": "dcm_ref", "vrp": "vrp", "ecmp": "ecmp", "com": "com", "com_vel": "com_velocity"}
# Summary entries that are measured times, not results.
TIMES = {"solve_time_s", "setup_time_s", "callback_time_s", "total_time_s"}


def columns(text: str):
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    return {name: [r[i] for r in body] for i, name in enumerate(header)}


def assert_same_as_csv(trajectory, text: str) -> None:
    c = columns(text)
    n = len(trajectory)
    assert len(c["t"]) == n
    np.testing.assert_allclose(trajectory.t, np.array(c["t"], float), rtol=0, atol=1e-12)
    for prefix, name in GROUPS.items():
        expected = np.array([[float(v) for v in c[f"{prefix}_{a}"]] for a in "xyz"]).T
        np.testing.assert_allclose(getattr(trajectory, name), expected, rtol=0, atol=1e-12, err_msg=name)
    for name in ["omega", "omega_dot"]:
        np.testing.assert_allclose(getattr(trajectory, name), np.array(c[name], float), rtol=0, atol=1e-12)
    assert trajectory.contacts == c["contacts"]


def test_every_bundled_plan_gives_the_commands_csv_and_summary(feasible_plan, tmp_path):
    text, summary = run_plan(feasible_plan, tmp_path)
    trajectory = dp.plan(dp.Plan.load(feasible_plan))
    assert_same_as_csv(trajectory, text)
    mine = trajectory.summary
    assert mine.keys() == summary.keys()
    for key, value in summary.items():
        if key in TIMES:
            assert isinstance(mine[key], float) and mine[key] >= 0
        elif isinstance(value, float):
            assert mine[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
        else:
            assert mine[key] == value, key
    # to_csv writes the command's CSV.
    out = tmp_path / "mine.csv"
    trajectory.to_csv(out)
    assert_same_as_csv(trajectory, out.read_text())
    assert out.read_text().splitlines()[0] == text.splitlines()[0]


def test_the_planners_settings_are_the_commands_flags(tmp_path):
    path = ROOT / "examples" / "plans" / "paper_stairs.yaml"
    text, summary = run_plan(path, tmp_path, "--integrator", "exact", "--linear-solver", "mumps")
    trajectory = dp.Planner(integrator="exact", linear_solver="mumps").plan(dp.Plan.load(path))
    assert_same_as_csv(trajectory, text)
    assert trajectory.summary["integrator"] == "exact" == summary["integrator"]
    assert trajectory.summary["linear_solver"] == "mumps"
    assert dp.plan(dp.Plan.load(path), integrator="exact").summary["objective"] == pytest.approx(summary["objective"], rel=1e-9)


def test_bad_settings_raise_value_errors_naming_them():
    for kwargs, name in [({"integrator": "rk4"}, "integrator"), ({"linear_solver": "ma57"}, "linear_solver"),
                         ({"time_limit": 0}, "time_limit"), ({"time_limit": float("nan")}, "time_limit"),
                         ({"time_limit": -1}, "time_limit")]:
        with pytest.raises(ValueError, match=name):
            dp.Planner(**kwargs)
    with pytest.raises(TypeError):
        dp.Planner(tol=1e-3)


def test_an_infeasible_plan_raises_no_solution_with_the_commands_message_and_status():
    path = ROOT / "examples" / "plans" / "unstoppable_push.yaml"
    with pytest.raises(dp.NoSolution) as caught:
        dp.plan(dp.Plan.load(path))
    e = caught.value
    done = run("plan", str(path))
    assert done.returncode == 1
    assert f"dcm-plan: {e}" in done.stderr
    assert e.status and e.status in str(e)
    assert not isinstance(e, dp.TimeLimitExceeded)
    back = pickle.loads(pickle.dumps(e))
    assert (str(back), back.status) == (str(e), e.status)


def test_a_time_limit_raises_time_limit_exceeded():
    plan = dp.Plan.load(ROOT / "examples" / "plans" / "long_walk.yaml")
    with pytest.raises(dp.TimeLimitExceeded) as caught:
        dp.plan(plan, time_limit=1e-6)
    assert isinstance(caught.value, dp.NoSolution)
    assert "time limit" in str(caught.value) and caught.value.status == "Maximum_WallTime_Exceeded"


def test_arrays_are_read_only_float64_of_the_spec_shapes():
    t = dp.plan(dp.Plan.load(ROOT / "examples" / "plans" / "paper_stairs.yaml"))
    n = len(t)
    for name in ["dcm", "dcm_ref", "vrp", "ecmp", "com", "com_velocity"]:
        a = getattr(t, name)
        assert a.shape == (n, 3) and a.dtype == np.float64
        with pytest.raises(ValueError):
            a[0, 0] = 1.0
    for name in ["t", "omega", "omega_dot"]:
        a = getattr(t, name)
        assert a.shape == (n,) and a.dtype == np.float64 and not a.flags.writeable
    assert t.dcm is t.dcm  # made once


def test_every_csv_column_is_there_by_its_name():
    path = ROOT / "examples" / "plans" / "paper_stairs.yaml"
    t = dp.plan(dp.Plan.load(path))
    header = "t,dcm_x,dcm_y,dcm_z,dcm_ref_x,dcm_ref_y,dcm_ref_z,omega,omega_dot,vrp_x,vrp_y,vrp_z,ecmp_x,ecmp_y,ecmp_z,com_x,com_y,com_z,com_vel_x,com_vel_y,com_vel_z,contacts"
    for name in header.split(","):
        assert getattr(t, name) is not None and t[name] is not None, name
    np.testing.assert_array_equal(t.com_vel_y, t.com_velocity[:, 1])
    np.testing.assert_array_equal(t["dcm_ref_z"], t.dcm_ref[:, 2])
    with pytest.raises(KeyError):
        t["t_x"]
    with pytest.raises(AttributeError):
        t.colour


def test_sample_gives_the_nodes_at_nodes_and_the_same_numbers_one_by_one_or_at_once():
    t = dp.plan(dp.Plan.load(ROOT / "examples" / "plans" / "paper_stairs.yaml"))
    at_nodes = t.sample(t.t)
    for name in ["dcm", "com", "com_velocity", "omega", "vrp", "ecmp"]:
        np.testing.assert_allclose(at_nodes[name][:-1], getattr(t, name)[:-1], rtol=0, atol=1e-12, err_msg=name)
    times = np.linspace(-0.5, 4.5, 101)
    many = t.sample(times)
    assert many["dcm"].shape == (101, 3) and many["omega"].shape == (101,) and len(many["contacts"]) == 101
    for j in [0, 17, 50, 100]:
        one = t.sample(float(times[j]))
        assert isinstance(one["omega"], float) and one["dcm"].shape == (3,)
        for name in ["dcm", "dcm_ref", "vrp", "ecmp", "com", "com_velocity", "omega", "omega_dot"]:
            np.testing.assert_array_equal(one[name], many[name][j], err_msg=name)
        assert one["contacts"] == many["contacts"][j]
    # Before t0 and after T the end nodes; a list works as an array; NaN is no time at all.
    np.testing.assert_array_equal(t.sample(-1.0)["dcm"], t.dcm[0])
    np.testing.assert_array_equal(t.sample([10.0])["dcm"][0], t.dcm[-1])
    with pytest.raises(ValueError, match="NaN is not a time"):
        t.sample(float("nan"))
    assert t.sample(np.float32(0.25))["t"] == pytest.approx(0.25)
    # Strided times (not contiguous) are the same times.
    np.testing.assert_array_equal(t.sample(times[::3])["com"], t.sample(times[::3].copy())["com"])
    inside = times[(times >= 0) & (times <= 4)][::3]  # outside, the end nodes (their own t)
    np.testing.assert_array_equal(t.sample(inside)["t"], inside)
    with pytest.raises(ValueError):
        t.sample(np.zeros((2, 2)))
    with pytest.raises(TypeError):
        t.sample("soon")


def test_sampling_matches_the_commands_rate_csv(tmp_path):
    path = ROOT / "examples" / "plans" / "paper_stairs.yaml"
    text, _ = run_plan(path, tmp_path, "--rate", "50")
    c = columns(text)
    t = dp.plan(dp.Plan.load(path))
    s = t.sample(np.array(c["t"], float))
    for prefix, name in GROUPS.items():
        expected = np.array([[float(v) for v in c[f"{prefix}_{a}"]] for a in "xyz"]).T
        np.testing.assert_allclose(s[name], expected, rtol=0, atol=1e-12, err_msg=name)


def test_a_trajectory_pickles_whole(tmp_path):
    t = dp.plan(dp.Plan.load(ROOT / "examples" / "plans" / "turning_walk.yaml"))
    back = pickle.loads(pickle.dumps(t))
    for name in ["t", "dcm", "dcm_ref", "vrp", "ecmp", "com", "com_velocity", "omega", "omega_dot"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(t, name))
    assert back.summary == t.summary and back.contacts == t.contacts and back.plan == t.plan
    times = np.linspace(0, 6, 77)
    np.testing.assert_array_equal(back.sample(times)["com"], t.sample(times)["com"])
    with pytest.raises(ValueError, match="pickled"):
        type(t)._from_state(b"\x01garbage")


def test_to_csv_replaces_whole_files_and_refuses_missing_folders(tmp_path):
    t = dp.plan(dp.Plan.load(ROOT / "examples" / "plans" / "standing_still.yaml"))
    out = tmp_path / "out.csv"
    out.write_text("old")
    t.to_csv(out)
    assert out.read_text().startswith("t,dcm_x")
    with pytest.raises(OSError, match="missing"):
        t.to_csv(tmp_path / "missing" / "out.csv")
    with pytest.raises(OSError):
        t.to_csv(tmp_path)
