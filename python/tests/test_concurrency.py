"""The GIL is released during solves, replans and simulations; threads plan in parallel and
get the same answers as one thread. (How much faster is a benchmark, `python/bench/bench.py`,
not a timed test: the machine is shared.)"""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import dcm_planner as dp
from conftest import ROOT

LONG = ROOT / "examples" / "plans" / "long_walk.yaml"


def ticks_during(call):
    """Runs `call` while another Python thread ticks; the ticks that fell strictly inside the
    call. With the GIL held by the call, none can."""
    ticks, stop = [], threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    thread = threading.Thread(target=ticker, daemon=True)
    thread.start()
    time.sleep(0.01)
    try:
        start = time.perf_counter()
        call()
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    # Leave the switch interval (5 ms) at either end: the GIL may change hands there.
    return [t for t in ticks if start + 0.006 < t < end - 0.006], end - start


def test_plans_replans_and_simulations_release_the_gil():
    plan = dp.Plan.load(LONG)
    inside, took = ticks_during(lambda: [dp.plan(plan) for _ in range(3)])
    assert took > 0.05 and len(inside) >= 5, (took, len(inside))
    r = dp.Replanner(plan)

    def replans():
        for i in range(20):
            state = r.trajectory.sample(1.0 + 0.05 * i)
            r.replan_at(1.0 + 0.05 * i, state["com"], state["com_velocity"])

    inside, took = ticks_during(replans)
    assert len(inside) >= 2, (took, len(inside))
    stairs = dp.Plan.load(ROOT / "examples" / "plans" / "paper_stairs.yaml")
    inside, took = ticks_during(lambda: dp.simulate(stairs))
    assert len(inside) >= 5, (took, len(inside))
    trajectory = dp.plan(stairs)
    times = np.linspace(0, 4, 400_000)
    inside, took = ticks_during(lambda: trajectory.sample(times))
    assert len(inside) >= 2, (took, len(inside))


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
