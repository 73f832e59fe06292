"""Python's `Replanner.last` and `Status` give the same figures as the C API's
`dcm_replanner_last` (`DcmReplanInfo`) for the same replans of the same plan: the C library
(`libdcm_planner.so`, next to the `dcm-plan` command cargo built) loaded with ctypes."""

import ctypes
import math
from pathlib import Path

import pytest

import dcm_planner as dp
from conftest import ROOT, command

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"
# dcm_planner.h's codes, and what each replan outcome returns.
CODES = {"took_over": 0, "not_solved": 1, "refused": 2, "time_limit": 3, "verification": 4, "internal": 5}
NO_IPOPT_STATUS = -1000


class ReplanInfo(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("ipopt_status", ctypes.c_int),
                ("iterations", ctypes.c_int64), ("warm", ctypes.c_int), ("seconds", ctypes.c_double)]


@pytest.fixture(scope="module")
def c():
    path = Path(command()).parent / "libdcm_planner.so"
    if not path.exists():
        pytest.fail(f"no C library at {path}: build it with `cargo build -p dcm-planner-c`")
    lib = ctypes.CDLL(str(path))
    p = ctypes.c_void_p
    lib.dcm_plan_load.argtypes = [ctypes.c_char_p, ctypes.POINTER(p)]
    lib.dcm_replanner_new.argtypes = [p, p, ctypes.POINTER(p)]
    lib.dcm_replanner_replan_at.argtypes = [p, ctypes.c_double, ctypes.POINTER(ctypes.c_double),
                                            ctypes.POINTER(ctypes.c_double), ctypes.c_double]
    lib.dcm_replanner_last.argtypes = [p, ctypes.POINTER(ReplanInfo)]
    lib.dcm_replanner_free.argtypes = [p]
    lib.dcm_plan_free.argtypes = [p]
    return lib


def c_replans(c, calls):
    """The `DcmReplanInfo` after each `(t, com, com_velocity, omega)` replan on one C
    replanner of the stairs."""
    plan, r = ctypes.c_void_p(), ctypes.c_void_p()
    assert c.dcm_plan_load(str(STAIRS).encode(), ctypes.byref(plan)) == 0
    assert c.dcm_replanner_new(plan, None, ctypes.byref(r)) == 0
    infos = []
    try:
        for t, com, vel, omega in calls:
            v3 = ctypes.c_double * 3
            code = c.dcm_replanner_replan_at(r, t, v3(*com), v3(*vel), math.nan if omega is None else omega)
            info = ReplanInfo()
            assert c.dcm_replanner_last(r, ctypes.byref(info)) == 0
            assert info.code == code
            infos.append(info)
    finally:
        c.dcm_replanner_free(r)
        c.dcm_plan_free(plan)
    return infos


def test_replan_figures_are_the_same_in_python_and_c(c):
    r = dp.Replanner(STAIRS)
    planned = r.trajectory
    s1, s2, s3 = planned.sample(1.55), planned.sample(2.05), planned.sample(2.55)
    calls = [
        (1.55, s1["com"], s1["com_velocity"], None),  # warm, takes over
        (float("nan"), s1["com"], s1["com_velocity"], None),  # refused
        (2.05, s2["com"], s2["com_velocity"] + [0.3, 0.0, 0.0], None),  # pushed: cold
        (2.55, s3["com"], s3["com_velocity"], 0.5),  # a measured ω far off: no optimum
        (1.0, s1["com"], s1["com_velocity"], None),  # before the plan in force: refused
    ]
    python = []
    for t, com, vel, omega in calls:
        try:
            r.replan_at(t, com, vel, omega)
        except dp.PlanError:
            pass
        python.append(r.last)
    outcomes = [p.outcome for p in python]
    # The cases cover a warm and a cold replan, a refusal and a failure.
    assert outcomes[:3] == ["took_over", "refused", "took_over"], outcomes
    assert outcomes[4] == "refused" and outcomes[3] != "took_over", outcomes
    assert [p.warm for p in python][::2] == [True, False, False], python
    for p, info in zip(python, c_replans(c, calls)):
        assert CODES[p.outcome] == info.code, (p, info.code)
        assert (p.status.code if p.status is not None else NO_IPOPT_STATUS) == info.ipopt_status, p
        if p.status is not None:
            assert dp.Status(p.status) is p.status and p.status.code == info.ipopt_status
        assert (p.iterations if p.iterations is not None else -1) == info.iterations, (p, info.iterations)
        assert p.warm == bool(info.warm), p
        assert p.seconds > 0 and info.seconds > 0
