"""``python -m dcm_planner.robot PLAN.yaml [-o LOG.csv] [--summary S.json] [--plot P.png]
[--push T:VX,VY,VZ]... [--no-replan] [--step-adjustment] [--settle SECONDS] [--video V.mp4]``

Walks the plan with a simulated iCub. Exit codes: 0 upright at the end, 3 fell, 2 bad input
or a plan that does not fit iCub, 1 no first plan."""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
from typing import List, Optional

from .. import InvalidPlan, NoSolution, Plan


class BadInput(Exception):
    pass


def parse_push(text: str):
    try:
        t, v = text.split(":")
        parts = [float(x) for x in v.split(",")]
        if len(parts) != 3 or not all(math.isfinite(x) for x in [float(t), *parts]):
            raise ValueError
        return float(t), tuple(parts)
    except ValueError:
        raise BadInput(f"--push: `{text}` is not T:VX,VY,VZ (seconds, then m/s)") from None


def arguments(argv: Optional[List[str]]):
    p = argparse.ArgumentParser(
        prog="python -m dcm_planner.robot",
        description="Walk a footstep plan with a simulated iCub (MuJoCo) under the planner, "
        "a DCM controller and a whole-body QP.",
    )
    p.add_argument("plan", help="the footstep plan (YAML)")
    p.add_argument("-o", "--output", help="the log, one row per control tick (CSV)")
    p.add_argument("--summary", help="the summary (JSON)")
    p.add_argument("--plot", help="a plot of the walk (PNG)")
    p.add_argument("--push", action="append", default=[], metavar="T:VX,VY,VZ",
                   help="add (VX, VY, VZ) m/s to the root link's velocity at T s (repeatable)")
    p.add_argument("--no-replan", action="store_true", help="track the first plan to the end")
    p.add_argument("--step-adjustment", action="store_true",
                   help="replans may move the footsteps not yet on the ground")
    p.add_argument("--settle", type=float, default=2.0, metavar="SECONDS",
                   help="time simulated after the plan's end (default 2)")
    p.add_argument("--video", help="a video of the walk (MP4, MuJoCo's offscreen renderer)")
    return p.parse_args(argv)


def load(args):
    from .fit import check_fit

    if not (math.isfinite(args.settle) and args.settle >= 0):
        raise BadInput(f"--settle: {args.settle} is not a duration ≥ 0")
    pushes = [parse_push(p) for p in args.push]
    try:
        plan = Plan.load(args.plan)
    except InvalidPlan as e:
        raise BadInput(str(e)) from None
    t0, t_end = plan.horizon
    for t, _ in pushes:
        if not t0 <= t <= t_end + args.settle:
            raise BadInput(f"--push: {t} s is outside the simulation ({t0} to {t_end + args.settle} s)")
    check_fit(plan, args.plan)
    return plan, pushes


def write_log(path, log) -> None:
    tmp = path + ".part"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(log.columns)
        for row in log.rows:
            w.writerow([f"{x:.6g}" if isinstance(x, float) else x for x in row])
    os.replace(tmp, path)


def main(argv: Optional[List[str]] = None) -> int:
    args = arguments(argv)
    try:
        plan, pushes = load(args)
        from .simulation import Simulation

        sim = Simulation(plan, replan=not args.no_replan, step_adjustment=args.step_adjustment,
                         settle=args.settle, pushes=pushes)
        video = None
        if args.video:
            from .video import Video

            video = Video(sim.robot, args.video)
        result = sim.run(on_frame=video.frame if video else None)
        if video:
            video.close()
    except (BadInput, ValueError) as e:  # DoesNotFit, Unreachable: the plan does not fit iCub
        print(f"error: {e}", file=sys.stderr)
        return 2
    except NoSolution as e:
        print(f"error: no first plan: {e}", file=sys.stderr)
        return 1
    if args.output:
        write_log(args.output, result.log)
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(result.summary, f, indent=2)
            f.write("\n")
    if args.plot:
        from .plot import plot

        plot(result.log, args.plot, plan)
    s = result.summary
    state = f"fell at {s['fell_at_s']:.3f} s" if s["fell"] else "upright"
    print(
        f"{state}: DCM error ≤ {s['max_dcm_error']:.4f} m, CoM height error ≤ "
        f"{s['max_com_height_error']:.4f} m, CoP ≤ {s['max_cop_outside_sole'] * 1000:.2f} mm outside "
        f"its sole, torques ≤ {s['max_torque_ratio']:.2f} of their limits, {s['replans']} replans "
        f"({s['replan_failures']} failed), {s['sim_time_s']:.2f} s simulated in {s['wall_time_s']:.1f} s"
    )
    return 3 if result.fell else 0


if __name__ == "__main__":
    sys.exit(main())
