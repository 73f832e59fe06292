"""Arguments a user can get wrong: each refused with an error naming it, never read as
something else (NaN, a bool, a string, a complex number's real part)."""

import os
import stat
import warnings

import numpy as np
import pytest

import dcm_planner as dp
from conftest import ROOT

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"
STILL = ROOT / "examples" / "plans" / "standing_still.yaml"


@pytest.fixture(scope="module")
def trajectory():
    return dp.plan(dp.Plan.load(STILL))


@pytest.mark.parametrize("t", [float("nan"), np.float64("nan"), np.array([0.1, np.nan])])
def test_sampling_at_nan_raises(trajectory, t):
    with pytest.raises(ValueError, match="^t: NaN is not a time"):
        trajectory.sample(t)


@pytest.mark.parametrize("t", [None, "1.0", True, np.True_, 1j, np.array([0.1, 0.2j]),
                               np.array(["0.1"]), [None, 0.1]])
def test_sampling_at_what_is_no_time_raises_type_error(trajectory, t):
    with pytest.raises(TypeError, match="^t: expected a float or a 1-D array of times"):
        trajectory.sample(t)


def test_times_that_are_numbers_still_sample(trajectory):
    at = trajectory.sample(0.5)["dcm"]
    for t in [np.float32(0.5), np.array(0.5), np.array([0.5]), [0.5]]:
        got = trajectory.sample(t)["dcm"]
        np.testing.assert_allclose(np.reshape(got, (-1, 3))[0], at, rtol=0, atol=1e-6)
    trajectory.sample(1)
    trajectory.sample(np.int64(1))


def test_a_complex_or_boolean_state_is_refused_not_cut_to_its_real_part():
    r = dp.Replanner(dp.Plan.load(STAIRS))
    state = r.trajectory.sample(1.0)
    before = r.trajectory
    com = state["com"]
    for bad in [com + 0.1j, [complex(c) for c in com], [True, False, True], "abc", None]:
        with pytest.raises(TypeError, match="^com: expected 3 real numbers"):
            r.replan_at(1.0, bad, state["com_velocity"])
        assert r.trajectory is before


@pytest.mark.parametrize("make, name", [
    (lambda: dp.Replanner(dp.Plan.load(STAIRS), max_iterations=-1), "max_iterations"),
    (lambda: dp.simulate(dp.Plan.load(STILL), replan_max_iterations=-3), "replan_max_iterations"),
])
def test_a_negative_count_names_its_argument(make, name):
    with pytest.raises(ValueError, match=f"^{name}: expected an integer of at least 1, got -"):
        make()


@pytest.mark.parametrize("limit", [1e300, 9.3e18, float("inf"), float("nan"), -1.0, 1e9 * 1.5,
                                   np.finfo(float).max])
def test_a_time_limit_out_of_range_states_the_bound(limit):
    for make in [lambda: dp.Planner(time_limit=limit),
                 lambda: dp.Replanner(dp.Plan.load(STILL), time_limit=limit)]:
        with pytest.raises(ValueError, match=r"^time_limit: .*more than 0 s and at most 1e9 s"):
            make()
    dp.Planner(time_limit=1e9)


def test_a_push_message_shows_numbers_not_a_rust_value():
    with pytest.raises(ValueError) as caught:
        dp.simulate(dp.Plan.load(STILL), pushes=[(float("nan"), (0.3, 0.0, 0.0))])
    message = str(caught.value)
    assert "pushes" in message and "NaN" in message, message
    assert "Push {" not in message and "velocity: [[" not in message, message


def test_to_csv_writes_through_a_symbolic_link_and_into_a_device(trajectory, tmp_path):
    target, link = tmp_path / "target.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    link.symlink_to(target)
    trajectory.to_csv(link)
    assert link.is_symlink(), "the link was replaced by a file"
    assert target.read_text().startswith("t,dcm_x")
    trajectory.to_csv("/dev/null")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    if os.path.exists("/dev/full"):
        with pytest.raises(OSError, match="/dev/full"):
            trajectory.to_csv("/dev/full")
        assert stat.S_ISCHR(os.lstat("/dev/full").st_mode), "/dev/full was replaced"


def test_unit_warnings_reach_pythons_warnings():
    text = STILL.read_text().replace("com_height: 0.53", "com_height: 5", 1)
    assert "com_height: 5" in text
    with pytest.warns(UserWarning, match=r"^<string>: `com_height` is 5 m: heights are in metres"):
        dp.Plan.from_yaml(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dp.Plan.load(STILL)  # a plausible plan warns about nothing
    with pytest.raises(UserWarning, match="com_height"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # -W error makes the warning an error
            dp.Plan.from_yaml(text)


def test_a_corrupted_pickle_fails_to_load_never_panics_later(trajectory):
    import pickle

    good = pickle.dumps(trajectory)
    state = trajectory.__reduce__()[1][0]
    start = good.index(state)
    loaded = refused = 0
    # Every byte of the state in turn set to 0xff (and to 0): the result either loads and
    # samples like a trajectory, or fails to load with a ValueError; never pyo3's
    # PanicException (a BaseException), then or later.
    for i in range(0, len(state), max(1, len(state) // 1500)):
        for byte in (0xFF, 0x00):
            bad = bytearray(good)
            bad[start + i] = byte
            try:
                back = pickle.loads(bytes(bad))
            except ValueError as e:
                assert str(e).startswith("not a pickled dcm_planner object"), e
                refused += 1
                continue
            except Exception:  # pickle's own errors on the framing
                refused += 1
                continue
            loaded += 1
            back.sample(np.linspace(-1.0, 5.0, 13))
            back.sample(0.3)
            _ = (back.dcm, back.contacts, len(back))
    assert refused > 0 and loaded > 0, (refused, loaded)


@pytest.mark.parametrize("make", [
    lambda v: dp.Planner(integrator=v),
    lambda v: dp.plan(dp.Plan.load(STILL), integrator=v),
    lambda v: dp.simulate(dp.Plan.load(STILL), integrator=v),
])
@pytest.mark.parametrize("bad, error, shown", [
    (3, TypeError, "3 (int)"), (3.0, TypeError, "3.0 (float)"), (True, TypeError, "True (bool)"),
    ("rk4", ValueError, '"rk4"'),
])
def test_an_unknown_integrator_names_the_argument_and_the_accepted_names(make, bad, error, shown):
    with pytest.raises(error) as e:
        make(bad)
    assert str(e.value) == f'integrator: expected "euler", "exact" or None, got {shown}'


@pytest.mark.parametrize("make", [
    lambda v: dp.Planner(linear_solver=v),
    lambda v: dp.simulate(dp.Plan.load(STILL), linear_solver=v),
])
@pytest.mark.parametrize("bad, error, shown", [
    (1, TypeError, "1 (int)"), (None, TypeError, "None (NoneType)"), ("ma27", ValueError, '"ma27"'),
])
def test_an_unknown_linear_solver_names_the_argument_and_the_accepted_names(make, bad, error, shown):
    with pytest.raises(error) as e:
        make(bad)
    assert str(e.value) == f'linear_solver: expected "native" or "mumps", got {shown}'


@pytest.mark.parametrize("bad, shown", [(3, "3"), (0.5, "0.5"), ("rk4", "rk4"), (True, "true")])
def test_a_plan_dicts_unknown_integrator_names_the_field_and_the_accepted_names(bad, shown):
    d = dp.Plan.load(STILL).to_dict()
    d["integrator"] = bad
    with pytest.raises(dp.InvalidPlan) as e:
        dp.Plan.from_dict(d)
    assert e.value.field == "integrator"
    assert str(e.value).endswith(f"field `integrator`: expected `euler` or `exact`, got `{shown}`")
