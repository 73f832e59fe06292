"""What a controller author holds: plans given as paths or dicts, the planner's Ipopt
settings, statuses as an enum, and the figures of the latest replan."""

import pickle

import pytest

import dcm_planner as dp
from conftest import ROOT

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"


def test_a_plan_may_be_given_as_a_path_a_string_or_a_dict():
    from_plan = dp.plan(dp.Plan.load(STAIRS))
    for given in (STAIRS, str(STAIRS), dp.Plan.load(STAIRS).to_dict()):
        assert (dp.plan(given).dcm == from_plan.dcm).all()
    assert dp.Replanner(str(STAIRS)).trajectory.dcm.shape == from_plan.dcm.shape
    assert dp.simulate(STAIRS, control_rate=200.0, settle=0.5).fell is False
    with pytest.raises(TypeError, match="plan: expected a Plan, a path to a plan file or a dict, got int"):
        dp.plan(3)
    with pytest.raises(dp.InvalidPlan, match="no/such.yaml"):
        dp.plan("no/such.yaml")
    with pytest.raises(dp.InvalidPlan):
        dp.plan({"com_height": 0.5})


def test_the_planner_takes_ipopts_tolerance_iteration_cap_and_log(tmp_path):
    default = dp.Planner()
    assert (default.tolerance, default.max_iterations, default.ipopt_log) == (1e-8, 100, None)
    capped = dp.Planner(max_iterations=2)
    with pytest.raises(dp.NoSolution) as failed:
        capped.plan(STAIRS)
    assert failed.value.status is dp.Status.Maximum_Iterations_Exceeded
    assert "after 2 iterations" in str(failed.value)
    loose = dp.plan(STAIRS, tolerance=1e-3)
    tight = dp.plan(STAIRS)
    assert loose.summary["iterations"] < tight.summary["iterations"]
    log = tmp_path / "ipopt.log"
    dp.plan(STAIRS, ipopt_log=log)
    text = log.read_text()
    assert "EXIT: Optimal Solution Found." in text and "iter    objective" in text
    for bad, name in [({"tolerance": 0.0}, "tolerance"), ({"tolerance": float("nan")}, "tolerance"),
                      ({"max_iterations": 0}, "max_iterations"), ({"max_iterations": 2**40}, "max_iterations")]:
        with pytest.raises(ValueError, match=f"^{name}: "):
            dp.Planner(**bad)


def test_statuses_are_an_enum_equal_to_their_names():
    assert dp.Status.Solve_Succeeded == "Solve_Succeeded"
    assert str(dp.Status.Infeasible_Problem_Detected) == "Infeasible_Problem_Detected"
    assert dp.Status.Solve_Succeeded.code == 0 and dp.Status.Maximum_Iterations_Exceeded.code == -1
    assert dp.Status.Solved_To_Acceptable_Level.optimal and not dp.Status.Restoration_Failed.optimal
    summary = dp.plan(STAIRS).summary
    assert dp.Status(summary["status"]) is dp.Status.Solve_Succeeded
    with pytest.raises(dp.NoSolution) as failed:
        dp.plan(ROOT / "examples" / "plans" / "unstoppable_push.yaml")
    assert isinstance(failed.value.status, dp.Status)
    again = pickle.loads(pickle.dumps(failed.value))
    assert again.status is failed.value.status


def test_the_latest_replan_reports_how_it_ended():
    r = dp.Replanner(STAIRS)
    assert r.last is None
    s = r.trajectory.sample(1.55)
    new = r.replan_at(1.55, s["com"], s["com_velocity"])
    last = r.last
    assert last.outcome == "took_over"
    assert last.status is dp.Status.Solve_Succeeded
    assert last.iterations == new.summary["iterations"]
    assert last.warm is True and last.seconds > 0
    assert "took_over" in repr(last)

    with pytest.raises(dp.InvalidReplan):
        r.replan_at(float("nan"), s["com"], s["com_velocity"])
    refused = r.last
    assert (refused.outcome, refused.status, refused.iterations) == ("refused", None, None)
    assert r.trajectory is new, "a refused replan leaves the plan in force"

    capped = dp.Replanner(STAIRS, max_iterations=1)
    s = capped.trajectory.sample(1.55)
    with pytest.raises(dp.NoSolution):
        capped.replan_at(1.55, s["com"], s["com_velocity"] + [0.05, 0.0, 0.0])
    assert capped.last.outcome == "not_solved"
    assert capped.last.status is dp.Status.Maximum_Iterations_Exceeded
    assert capped.last.iterations == 1
