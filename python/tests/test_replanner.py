"""Replanner: replans at any instant and at nodes, the window, errors."""

import numpy as np
import pytest

import dcm_planner as dp
from conftest import ROOT

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"


@pytest.mark.parametrize("integrator", ["euler", "exact"])
@pytest.mark.parametrize("t", [1.0, 1.55, 2.37])
def test_a_replan_from_the_planned_state_reproduces_the_plans_rest(integrator, t):
    r = dp.Replanner(dp.Plan.load(STAIRS), dp.Planner(integrator=integrator))
    planned = r.trajectory
    state = planned.sample(t)
    new = r.replan_at(t, state["com"], state["com_velocity"])
    assert r.trajectory is new
    assert new.t[0] == pytest.approx(t, abs=1e-12)
    np.testing.assert_allclose(new.com[0], state["com"], atol=1e-12)
    later = new.t[1:]
    np.testing.assert_allclose(new.dcm[1:], planned.sample(later)["dcm"], atol=1e-6)
    assert new.summary["integrator"] == integrator


def test_a_replan_at_a_node_and_after_a_push():
    r = dp.Replanner(dp.Plan.load(STAIRS))
    planned = r.trajectory
    k = 12
    new = r.replan(k, planned.dcm[k] + [0.01, 0, 0], planned.omega[k])
    assert new.t[0] == pytest.approx(planned.t[k])
    np.testing.assert_allclose(new.dcm[0], planned.dcm[k] + [0.01, 0, 0], atol=1e-12)
    assert r.first_node == k
    pushed = r.replan_at(1.55, new.sample(1.55)["com"], new.sample(1.55)["com_velocity"] + np.array([0.05, 0, 0]))
    assert pushed.summary["status"] == "Solve_Succeeded"


def test_a_window_ends_the_replan_and_the_tail_carries_on():
    r = dp.Replanner(dp.Plan.load(ROOT / "examples" / "plans" / "long_walk.yaml"), horizon=1.0)
    assert r.horizon == 1.0
    planned = r.trajectory
    state = planned.sample(2.0)
    new = r.replan_at(2.0, state["com"], state["com_velocity"])
    assert new.t[-1] == pytest.approx(3.0, abs=1e-9)
    end = planned.t[-1]
    np.testing.assert_allclose(r.sample(end)["dcm"], planned.sample(end)["dcm"], atol=1e-12)
    r.horizon = None
    assert r.horizon is None
    with pytest.raises(ValueError, match="horizon"):
        r.horizon = -1.0


def test_bad_replans_raise_and_keep_the_plan_in_force():
    r = dp.Replanner(dp.Plan.load(STAIRS))
    before = r.trajectory
    state = before.sample(1.0)
    for t, com, vel, omega in [
        (-1.0, state["com"], state["com_velocity"], None),
        (99.0, state["com"], state["com_velocity"], None),
        (float("nan"), state["com"], state["com_velocity"], None),
        (1.0, [np.nan, 0, 0], state["com_velocity"], None),
        (1.0, state["com"], state["com_velocity"], -4.0),
    ]:
        with pytest.raises(dp.InvalidReplan) as caught:
            r.replan_at(t, com, vel, omega)
        assert isinstance(caught.value, ValueError) and str(caught.value).startswith(str(STAIRS))
        assert r.trajectory is before
    with pytest.raises(ValueError, match="com"):
        r.replan_at(1.0, [0, 0], state["com_velocity"])
    with pytest.raises(TypeError, match="com_velocity"):
        r.replan_at(1.0, state["com"], "fast")
    with pytest.raises(dp.InvalidReplan):
        r.replan(10**6, state["dcm"], 4.3)
    with pytest.raises(ValueError, match="^k: expected an integer of at least 0, got -1"):
        r.replan(-1, state["dcm"], 4.3)


def test_replanner_settings_are_checked():
    plan = dp.Plan.load(STAIRS)
    with pytest.raises(ValueError, match="time_limit"):
        dp.Replanner(plan, time_limit=0.0)
    with pytest.raises(ValueError, match="max_iterations"):
        dp.Replanner(plan, max_iterations=0)
    with pytest.raises(ValueError, match="horizon"):
        dp.Replanner(plan, horizon=float("inf"))
    with pytest.raises(dp.NoSolution):
        dp.Replanner(dp.Plan.load(ROOT / "examples" / "plans" / "unstoppable_push.yaml"))


def test_an_iteration_cap_fails_a_replan_and_the_plan_stays():
    r = dp.Replanner(dp.Plan.load(STAIRS), max_iterations=1, check=False)
    before = r.trajectory
    state = before.sample(1.5)
    with pytest.raises(dp.NoSolution) as caught:
        r.replan_at(1.5, state["com"], state["com_velocity"] + np.array([0.3, 0.1, 0]))
    assert caught.value.status == "Maximum_Iterations_Exceeded"
    assert r.trajectory is before
