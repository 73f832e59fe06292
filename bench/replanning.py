"""Replanning benchmark: the README's table of `dcm-plan simulate` runs and the real-time
targets, optionally side by side with another build of the command.

Runs, each `--repeats` times (interleaved with the baseline's runs when one is given, so both
see the same machine):
  - the paper's stairs, a replan at every node (the summary's median replan against its cold
    solve: target 0.06x);
  - the paper's stairs with `--replan-every 0.02`;
  - flat walks of 10 and 100 steps at `sampling_time: 0.05` with `--replan-horizon 2` (the
    100-step process against real time: target 30x; its median replan against the 10-step
    walk's: target 1.5x).
Each run's wall time is the whole process's (spawn to exit); the replan numbers are the
summary's. A run that falls or fails a replan is reported as such, never averaged in
silently. Prints a Markdown table of each case's range over the repeats (min-max), then the
targets from the medians.

Usage: python3 bench/replanning.py [--repeats R] [--baseline PATH/TO/dcm-plan]
(`cargo build --release --bin dcm-plan` first; the walks are written with the write_yaml
example.)
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMMAND = os.path.join(ROOT, "target", "release", "dcm-plan")
STAIRS = os.path.join(ROOT, "examples", "plans", "paper_stairs.yaml")


def write_walk(steps, directory):
    """A flat walk of `steps` steps at 0.05 s (the write_yaml example), as a file."""
    path = os.path.join(directory, f"steps_{steps}.yaml")
    yaml = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "--locked", "-p", "dcm-planner",
         "--example", "write_yaml", "--", f"steps_{steps}"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    with open(path, "w") as f:
        f.write(yaml)
    return path


def simulate_once(command, plan, flags, directory):
    """The whole process's wall time and its summary."""
    csv = os.path.join(directory, "run.csv")
    summary = os.path.join(directory, "run.json")
    argv = [command, "simulate", plan, "-o", csv, "--summary", summary, "--quiet", *flags]
    started = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True)
    wall = time.perf_counter() - started
    if done.returncode not in (0, 3):
        raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr}")
    with open(summary) as f:
        return wall, json.load(f)


def span(values, scale=1.0, digits=2):
    low, high = min(values) * scale, max(values) * scale
    if f"{low:.{digits}f}" == f"{high:.{digits}f}":
        return f"{low:.{digits}f}"
    return f"{low:.{digits}f}–{high:.{digits}f}"


def row(name, label, runs):
    walls = [w for w, _ in runs]
    s = [d for _, d in runs]
    sim = s[0]["sim_time_s"]
    replans = {d["replans"] for d in s}
    failed = sorted({d["replan_failures"] for d in s})
    fell = [d for d in s if d["fell"]]
    return (
        f"| {name} | {label} | {'/'.join(map(str, sorted(replans)))} "
        f"({'/'.join(map(str, failed))}){' FELL' if fell else ''} "
        f"| {span([d['replan_time_median_s'] for d in s], 1e3)} ms "
        f"| {span([d['cold_solve_time_s'] for d in s], 1e3, 1)} ms "
        f"| {span([d['replan_time_median_s'] / d['cold_solve_time_s'] for d in s])} "
        f"| {span(walls)} s for {sim:.1f} s "
        f"| {span([sim / w for w in walls], 1.0, 1)}× "
        f"| {span([d['max_dcm_error'] for d in s], 1e3, 1)} mm |"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--command", default=COMMAND, help="the build to measure")
    parser.add_argument("--baseline", help="another build of dcm-plan, run beside it")
    args = parser.parse_args()
    builds = [("this build", args.command)]
    if args.baseline:
        builds.append(("baseline", args.baseline))
    for _, command in builds:
        if not os.access(command, os.X_OK):
            raise SystemExit(f"{command}: no such executable (cargo build --release first)")

    with tempfile.TemporaryDirectory() as work:
        cases = [
            ("paper's stairs, at nodes", STAIRS, []),
            ("paper's stairs, `--replan-every 0.02`", STAIRS, ["--replan-every", "0.02"]),
            ("10 steps, `--replan-horizon 2`", write_walk(10, work), ["--replan-horizon", "2"]),
            ("100 steps, `--replan-horizon 2`", write_walk(100, work), ["--replan-horizon", "2"]),
        ]
        results = {}
        for name, plan, flags in cases:
            for _ in range(args.repeats):
                for label, command in builds:
                    runs = results.setdefault((name, label), [])
                    runs.append(simulate_once(command, plan, flags, work))
            print(f"measured {name}", file=sys.stderr)

    print("| run | build | replans (failed) | median replan | cold solve | replan / cold "
          "| process | real time | max DCM error |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, _, _ in cases:
        for label, _ in builds:
            print(row(name, label, results[(name, label)]))

    def median(name, label, key):
        return statistics.median(d[key] for _, d in results[(name, label)])

    print()
    for label, _ in builds:
        stairs = results[(cases[0][0], label)]
        walk10, walk100 = cases[2][0], cases[3][0]
        ratio = statistics.median(
            d["replan_time_median_s"] / d["cold_solve_time_s"] for _, d in stairs
        )
        real_time = statistics.median(
            d["sim_time_s"] / w for w, d in results[(walk100, label)]
        )
        growth = median(walk100, label, "replan_time_median_s") / median(
            walk10, label, "replan_time_median_s"
        )
        failures = sum(d["replan_failures"] for _, d in results[(walk100, label)])
        print(f"- {label}: stairs replan / cold solve {ratio:.3f} (target ≤ 0.06); "
              f"100-step walk {real_time:.1f}× real time (target ≥ 30), "
              f"{failures} failed replans; its median replan {growth:.2f}× the "
              f"10-step walk's (target ≤ 1.5)")


if __name__ == "__main__":
    main()
