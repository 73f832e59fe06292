"""The GIL is released during solves, replans and simulations; threads plan in parallel and
get the same answers as one thread. (How much faster is a benchmark, `python/bench/bench.py`,
not a timed test: the machine is shared.)"""

import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import dcm_planner as dp
from conftest import ROOT

LONG = ROOT / "examples" / "plans" / "long_walk.yaml"


def ticks_during(call):
    """Runs `call` while another Python thread counts; how many counts fell inside the call.
    The switch interval is made so long that a call holding the GIL is never interrupted:
    then the counter cannot move at all (0, whatever the machine's load), and it moves only
    when the call releases the GIL. No clock is read."""
    count, stop, started = [0], threading.Event(), threading.Event()

    def counter():
        started.set()
        while not stop.is_set():
            count[0] += 1
            time.sleep(0)  # gives the GIL back at once, so that the call resumes

    interval = sys.getswitchinterval()
    thread = threading.Thread(target=counter, daemon=True)
    sys.setswitchinterval(1000.0)
    try:
        thread.start()
        started.wait()
        before = count[0]
        call()
        inside = count[0] - before
    finally:
        stop.set()
        sys.setswitchinterval(interval)
        thread.join()
    return inside


def test_the_gil_probe_sees_a_call_that_holds_the_gil():
    # The control: pure Python holds the GIL for its whole run.
    assert ticks_during(lambda: sum(i * i for i in range(300_000))) == 0


def test_plans_replans_and_simulations_release_the_gil():
    plan = dp.Plan.load(LONG)
    assert ticks_during(lambda: [dp.plan(plan) for _ in range(3)]) >= 1
    r = dp.Replanner(plan)

    def replans():
        for i in range(20):
            state = r.trajectory.sample(1.0 + 0.05 * i)
            r.replan_at(1.0 + 0.05 * i, state["com"], state["com_velocity"])

    assert ticks_during(replans) >= 1
    stairs = dp.Plan.load(ROOT / "examples" / "plans" / "paper_stairs.yaml")
    assert ticks_during(lambda: dp.simulate(stairs)) >= 1
    trajectory = dp.plan(stairs)
    times = np.linspace(0, 4, 400_000)
    assert ticks_during(lambda: trajectory.sample(times)) >= 1


def test_threads_sharing_one_planner_get_the_serial_answers():
    planner = dp.Planner()
    plans = [dp.Plan.load(p) for p in sorted((ROOT / "examples" / "plans").glob("*.yaml")) if p.stem != "unstoppable_push"]
    serial = [planner.plan(p) for p in plans]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(planner.plan, plans * 3))
    for i, t in enumerate(parallel):
        s = serial[i % len(plans)]
        np.testing.assert_array_equal(t.dcm, s.dcm)
        np.testing.assert_array_equal(t.omega, s.omega)
        assert t.summary["objective"] == s.summary["objective"]


def test_one_replanner_used_from_two_threads_is_refused_not_raced():
    r = dp.Replanner(dp.Plan.load(LONG))
    planned = r.trajectory
    times = iter(np.arange(1.0, 20.0, 0.05))
    lock = threading.Lock()
    refused, replanned, other = [], [], []

    def replan():
        for _ in range(30):
            with lock:
                t = float(next(times))
            state = planned.sample(t)
            try:
                replanned.append(r.replan_at(t, state["com"], state["com_velocity"]).t[0])
            except RuntimeError as e:  # "Already borrowed": pyo3 refuses the second user
                refused.append(e)
            except dp.InvalidReplan:  # the other thread got a later time in first
                pass
            except Exception as e:  # noqa: BLE001
                other.append(e)

    threads = [threading.Thread(target=replan) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not other and replanned
    assert r.trajectory.t[0] == max(replanned)


def test_a_second_user_during_a_replan_is_refused_with_an_error():
    """The test above passes whether or not a refusal happened; this one asserts that one
    does: while one thread replans (the GIL released), the replanner refuses another user
    with a RuntimeError instead of racing. Retried until the other thread was seen mid-replan
    (the outcome does not depend on timing: a replanner that never refuses fails)."""
    r = dp.Replanner(dp.Plan.load(LONG))
    planned = r.trajectory
    refused, done, other = [], [], []
    for attempt in range(200):
        t = 1.0 + 0.05 * attempt
        state = planned.sample(t)

        def replan():
            try:
                done.append(r.replan_at(t, state["com"], state["com_velocity"]))
            except Exception as e:  # noqa: BLE001
                other.append(e)

        worker = threading.Thread(target=replan)
        worker.start()
        while worker.is_alive() and not refused:
            try:
                r.first_node
            except RuntimeError as e:
                refused.append(e)
        worker.join()
        if refused:
            break
    assert not other, other
    assert refused, "no second user was ever refused during a replan"
    assert "borrow" in str(refused[0]).lower(), refused[0]
    assert done and r.trajectory.t[0] == done[-1].t[0]
