"""What Python costs over the Rust library, and plans per second on 1 and 2 threads.

    python python/bench/bench.py [--seconds 3]

Per call, the overhead is the call's wall time in Python minus the library's own time for it
(the summary's `total_time_s`: the whole Rust `plan` call, or the whole replan), measured on
the same call, so that machine noise cancels; medians over many calls. Threads share one
`Planner` (the native linear solver has no lock) and plan the paper's stairs as fast as they
can for `--seconds` each, one after the other in the same run.
"""

import argparse
import statistics
import threading
import time
from pathlib import Path

import dcm_planner as dp

ROOT = Path(__file__).resolve().parents[2]
STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"


def overhead_of_plan(plan, planner, calls):
    walls, inner = [], []
    for _ in range(calls):
        start = time.perf_counter()
        t = planner.plan(plan)
        walls.append(time.perf_counter() - start)
        inner.append(t.summary["total_time_s"])
    return walls, inner


def overhead_of_replan(plan, rounds):
    walls, inner = [], []
    for _ in range(rounds):
        r = dp.Replanner(plan, check=False)
        planned = r.trajectory
        for k in range(3, len(planned) - 4):
            t = float(planned.t[k]) + 0.5 * plan.sampling_time
            state = planned.sample(t)
            start = time.perf_counter()
            new = r.replan_at(t, state["com"], state["com_velocity"])
            walls.append(time.perf_counter() - start)
            inner.append(new.summary["total_time_s"])
    return walls, inner


def throughput(plan, planner, threads, seconds):
    counts = [0] * threads
    stop = time.perf_counter() + seconds

    def work(i):
        while time.perf_counter() < stop:
            planner.plan(plan)
            counts[i] += 1

    pool = [threading.Thread(target=work, args=(i,)) for i in range(threads)]
    start = time.perf_counter()
    for th in pool:
        th.start()
    for th in pool:
        th.join()
    return sum(counts) / (time.perf_counter() - start)


def report(name, walls, inner):
    wall, lib = statistics.median(walls), statistics.median(inner)
    extra = statistics.median(w - i for w, i in zip(walls, inner))
    print(f"{name}: median {wall * 1e3:.3f} ms in Python, {lib * 1e3:.3f} ms in the library: "
          f"+{extra * 1e6:.1f} µs ({100 * extra / lib:.2f} %) over {len(walls)} calls")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--seconds", type=float, default=3.0)
    args = p.parse_args()
    plan, planner = dp.Plan.load(STAIRS), dp.Planner()
    planner.plan(plan)  # warm the caches
    report("plan (paper stairs, 41 nodes)", *overhead_of_plan(plan, planner, 100))
    report("warm replan_at (paper stairs)", *overhead_of_replan(plan, 3))
    one = throughput(plan, planner, 1, args.seconds)
    two = throughput(plan, planner, 2, args.seconds)
    print(f"plans per second: 1 thread {one:.1f}, 2 threads {two:.1f} ({two / one:.2f}×)")


if __name__ == "__main__":
    main()
