"""Plans a batch of footstep variants with Dask's distributed scheduler and writes a table of
which are feasible and what they cost.

The variants walk six steps up (or down) a staircase: every step length (`--lengths`) times
every step height (`--heights`) (25 × 40 = 1000 plans by default); the table says which
are feasible, which plausible for a robot (the command's plausibility warnings: a friction
coefficient above 1, …) and what they cost. Each plan is built here as
the YAML schema's dict, sent to a worker as a pickled ``dcm_planner.Plan``, and planned there
(without the GIL, so a worker's threads plan in parallel).

    python dask_batch.py                          # a LocalCluster on this machine
    python dask_batch.py --scheduler tcp://head:8786 --out table.csv   # a real cluster
    python dask_batch.py --lengths 0.1:0.4:4 --heights -0.1:0.1:5 --serial

On a real cluster, start ``dask scheduler`` on one machine and ``dask worker tcp://head:8786``
on every other, each with ``pip install ./python`` (and Ipopt) done; then pass the scheduler's
address. The same code runs either way: only the ``Client`` changes.
"""

import argparse
import csv
import sys
import time
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import dcm_planner as dp

FIELDS = ["length", "height", "feasible", "plausible", "status", "objective", "iterations",
          "friction_ratio_max", "solve_time_s", "message"]


def grid(spec: str) -> List[float]:
    """`START:STOP:COUNT` as COUNT evenly spaced values."""
    start, stop, count = spec.split(":")
    n = int(count)
    a, b = float(start), float(stop)
    return [a + (b - a) * i / (n - 1) for i in range(n)] if n > 1 else [a]


def staircase(length: float, height: float, steps: int = 6) -> Dict:
    """A plan (the YAML schema as a dict): `steps` steps of `length` forward and `height` up,
    0.6 s single supports, 0.2 s double supports, both feet together at the end."""
    single, double = 0.6, 0.2
    contacts: Dict[str, List[Dict]] = {"left": [], "right": []}
    contacts["left"].append({"position": [0.0, 0.07, 0.0], "activation": 0.0})
    contacts["right"].append({"position": [0.0, -0.07, 0.0], "activation": 0.0})
    t = 1.0
    for i in range(steps + 1):
        foot = "right" if i % 2 == 0 else "left"
        y = -0.07 if foot == "right" else 0.07
        last = contacts[foot][-1]
        last["deactivation"] = t
        x = min(i + 1, steps) * length
        z = min(i + 1, steps) * height
        contacts[foot].append({"position": [x, y, z], "activation": t + single})
        t += single + double
    end = t + 1.0
    for foot in contacts.values():
        foot[-1]["deactivation"] = end
    return {
        "com_height": 0.53,
        "sampling_time": 0.1,
        "foot": {"length": 0.2, "width": 0.08},
        "contacts": contacts,
    }


def solve(item: Tuple[float, float, dp.Plan]) -> Dict:
    """Plans one variant (on a worker): a row of the table."""
    length, height, plan = item
    row = {"length": length, "height": height}
    try:
        s = dp.plan(plan).summary
        row.update(feasible=True, plausible=not s["implausible"], status=s["status"],
                   objective=s["objective"], iterations=s["iterations"],
                   friction_ratio_max=s["friction_ratio_max"], solve_time_s=s["solve_time_s"],
                   message="; ".join(s["implausible"]))
    except dp.NoSolution as e:
        row.update(feasible=False, plausible=False, status=e.status or "", objective=None,
                   iterations=None, friction_ratio_max=None, solve_time_s=None, message=str(e))
    return row


def variants(lengths: Sequence[float], heights: Sequence[float]) -> List[Tuple[float, float, dp.Plan]]:
    """Every (length, height) with its plan; an invalid plan is no variant (it says why)."""
    out = []
    for length in lengths:
        for height in heights:
            try:
                out.append((length, height, dp.Plan.from_dict(staircase(length, height))))
            except dp.InvalidPlan as e:
                print(f"skipped length {length}, height {height}: {e}", file=sys.stderr)
    return out


def run_batch(items: Iterable[Tuple[float, float, dp.Plan]], client=None) -> List[Dict]:
    """The table's rows, in the items' order: on `client`'s workers, or here without one."""
    items = list(items)
    if client is None:
        return [solve(item) for item in items]
    futures = client.map(solve, items, pure=False)
    return client.gather(futures)


def write_table(rows: List[Dict], path: Optional[str]) -> None:
    out = open(path, "w", newline="") if path else sys.stdout
    try:
        w = csv.DictWriter(out, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    finally:
        if path:
            out.close()


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scheduler", help="a Dask scheduler's address (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    p.add_argument("--threads", type=int, default=1, help="threads per LocalCluster worker")
    p.add_argument("--lengths", default="0.05:0.8:25", help="step lengths START:STOP:COUNT, m")
    p.add_argument("--heights", default="-0.3:0.3:40", help="step heights START:STOP:COUNT, m")
    p.add_argument("--serial", action="store_true", help="plan here in a loop, without Dask")
    p.add_argument("--out", help="the table (CSV); default: standard output")
    args = p.parse_args(argv)
    items = variants(grid(args.lengths), grid(args.heights))
    started = time.perf_counter()
    if args.serial:
        rows = run_batch(items)
    else:
        from dask.distributed import Client, LocalCluster

        if args.scheduler:
            with Client(args.scheduler) as client:
                rows = run_batch(items, client)
        else:
            with LocalCluster(n_workers=args.workers, threads_per_worker=args.threads,
                              processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
                rows = run_batch(items, client)
    took = time.perf_counter() - started
    write_table(rows, args.out)
    feasible = sum(r["feasible"] for r in rows)
    plausible = sum(r["plausible"] for r in rows)
    print(f"{len(rows)} plans, {feasible} feasible, {plausible} plausible, in {took:.1f} s ({len(rows) / took:.1f} plans/s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
