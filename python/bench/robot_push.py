"""The largest forward push iCub recovers from, without replanning, with it, and with step
adjustment (docs/robot.md's table).

    python python/bench/robot_push.py [PLAN.yaml] [--at SECONDS] [--settle SECONDS] [--step M/S]

The push adds a forward velocity to iCub's root link at `--at` (default: mid single support
of the first step of icub_two_steps.yaml, 1.3 s, the right foot in the air, between two
replans); each mode's largest recovered push is found by
bisection between a push it recovers (0) and one it does not, to `--step` m/s. A run
recovers when iCub walks to the plan's end and stands `--settle` s after it (exit 0).
"""

import argparse
import subprocess
import sys
import tempfile
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
WALK = Path(__file__).resolve().parent / "icub_two_steps.yaml"
MODES = {
    "without replanning": ["--no-replan"],
    "replanning": [],
    "replanning with step adjustment": ["--step-adjustment"],
}


def recovers(plan, at, vx, settle, flags):
    with tempfile.TemporaryDirectory() as tmp:
        summary = Path(tmp) / "s.json"
        done = subprocess.run(
            [sys.executable, "-m", "dcm_planner.robot", str(plan), "--push", f"{at}:{vx},0,0",
             "--settle", str(settle), "--summary", str(summary), *flags],
            capture_output=True, text=True,
        )
        if done.returncode not in (0, 3):
            raise SystemExit(done.stderr)
        s = json.loads(summary.read_text())
        print(f"    {vx:.3f} m/s: {'upright' if done.returncode == 0 else 'fell at %.2f s' % s['fell_at_s']}"
              f" (DCM error {s['max_dcm_error']:.3f} m, torques {s['max_torque_ratio']:.2f}, "
              f"{s['replan_failures']} failed replans)", flush=True)
        return done.returncode == 0


def largest(plan, at, settle, flags, step, high):
    lo, hi = 0.0, high
    while recovers(plan, at, hi, settle, flags):
        lo, hi = hi, 2 * hi
    while hi - lo > step:
        mid = (lo + hi) / 2
        if recovers(plan, at, mid, settle, flags):
            lo = mid
        else:
            hi = mid
    return lo, hi


def main():
    p = argparse.ArgumentParser()
    p.add_argument("plan", nargs="?", default=str(WALK))
    p.add_argument("--at", type=float, default=1.3)
    p.add_argument("--settle", type=float, default=1.0)
    p.add_argument("--step", type=float, default=0.05)
    p.add_argument("--start", type=float, default=0.3, help="the first push tried (m/s)")
    p.add_argument("--modes", nargs="*", default=list(MODES))
    args = p.parse_args()
    rows = []
    for mode in args.modes:
        print(f"{mode}:", flush=True)
        lo, hi = largest(args.plan, args.at, args.settle, MODES[mode], args.step, args.start)
        rows.append((mode, lo, hi))
    print(f"\nforward push at {args.at} s | largest recovered (m/s) | smallest not recovered (m/s)")
    for mode, lo, hi in rows:
        print(f"{mode} | {lo:.3f} | {hi:.3f}")


if __name__ == "__main__":
    main()
