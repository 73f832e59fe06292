"""Side-by-side benchmark: dcm-plan against CasADi + IPOPT on the same NLPs, in one run.

For the paper's scenario and flat walks of N = 40 ... 1280 intervals it
  1. exports each plan's NLP data (examples/export_nlp.rs) and solves the same NLP with
     CasADi + its bundled IPOPT (casadi_dcm.py), timing the build and the solve;
  2. times our library (examples/bench_library.rs: validation, transcription, solve, check);
  3. times the whole `dcm-plan plan` process, YAML to CSV, and reads its peak RSS;
  4. checks that both reach the same optimum (objective within 1e-6 relative) before it
     reports any time, and prints a Markdown table of medians.

Usage: python3 bench/run.py [--repeats R] [--sizes 40,80,...]  (bench/run.sh sets it up)
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RELEASE = os.path.join(ROOT, "target", "release")


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def cli_once(plan, out):
    """Wall time and peak RSS (KiB) of one `dcm-plan plan` process."""
    started = time.perf_counter()
    pid = os.posix_spawn(
        os.path.join(RELEASE, "dcm-plan"),
        ["dcm-plan", "plan", plan, "-o", out, "--quiet"],
        os.environ,
    )
    _, status, usage = os.wait4(pid, 0)
    elapsed = time.perf_counter() - started
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"dcm-plan failed on {plan}")
    return elapsed, usage.ru_maxrss


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--sizes", default="40,80,160,320,640,1280")
    parser.add_argument("--python", default=sys.executable, help="the Python that has casadi")
    args = parser.parse_args()

    work = tempfile.mkdtemp(prefix="dcm-bench-")
    plans = [("paper stairs", os.path.join(ROOT, "examples", "plans", "paper_stairs.yaml"))]
    for n in [int(s) for s in args.sizes.split(",")]:
        path = os.path.join(work, f"walk_{n}.yaml")
        with open(path, "w") as fh:
            fh.write(run([os.path.join(RELEASE, "examples", "write_yaml"), f"walk_{n}"]))
        plans.append((f"walk N={n}", path))

    rows = []
    for name, plan in plans:
        nlp = os.path.join(work, os.path.basename(plan) + ".json")
        with open(nlp, "w") as fh:
            fh.write(run([os.path.join(RELEASE, "examples", "export_nlp"), plan]))
        casadi = json.loads(run([args.python, os.path.join(ROOT, "bench", "casadi_dcm.py"), nlp, str(args.repeats)]))
        ours = json.loads(run([os.path.join(RELEASE, "examples", "bench_library"), plan, str(args.repeats)]))
        rel = abs(ours["objective"] - casadi["objective"]) / max(abs(casadi["objective"]), 1e-12)
        if casadi["status"] != "Solve_Succeeded" or rel > 1e-6:
            raise SystemExit(
                f"{name}: the optima differ (ours {ours['objective']!r}, CasADi {casadi['objective']!r}, "
                f"relative {rel:.2e}, CasADi status {casadi['status']}); no times reported"
            )
        out = os.path.join(work, "out.csv")
        cli = [cli_once(plan, out) for _ in range(args.repeats)]
        cli_s = statistics.median(t for t, _ in cli)
        rss = max(r for _, r in cli)
        casadi_total = casadi["build_s"] + casadi["solve_s"]
        rows.append(
            dict(
                name=name,
                nodes=ours["nodes"],
                iters=(ours["iterations"], casadi["iterations"]),
                rel=rel,
                casadi_build=casadi["build_s"],
                casadi_solve=casadi["solve_s"],
                ours_plan=ours["plan_s"],
                ours_solve=ours["solve_s"],
                ours_cb=ours["callbacks_s"] + ours["setup_s"],
                cli=cli_s,
                rss=rss,
                speedup_cli=casadi_total / cli_s,
                speedup_lib=casadi_total / ours["plan_s"],
                casadi_version=casadi["ipopt"],
            )
        )
        print(f"done: {name}", file=sys.stderr)

    ms = lambda s: f"{s * 1e3:.1f}"
    print(f"Machine: {machine()}; {args.repeats} repeats, medians; CasADi {rows[0]['casadi_version']} (its bundled IPOPT).")
    print()
    print("| plan | nodes | iterations (ours / CasADi) | objective rel. diff | CasADi build ms | CasADi solve ms | our plan ms (library) | our callbacks + setup | our CLI ms (process) | CLI speed-up vs CasADi build+solve | library speed-up | our peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['name']} | {r['nodes']} | {r['iters'][0]} / {r['iters'][1]} | {r['rel']:.1e} | {ms(r['casadi_build'])} | "
            f"{ms(r['casadi_solve'])} | {ms(r['ours_plan'])} | {100 * r['ours_cb'] / r['ours_plan']:.1f} % | {ms(r['cli'])} | "
            f"{r['speedup_cli']:.1f}× | {r['speedup_lib']:.1f}× | {r['rss'] / 1024:.1f} |"
        )
    walks = [r for r in rows if r["name"].startswith("walk")]
    if len(walks) >= 2:
        print()
        print(
            f"Growth: the {walks[-1]['name']} plan costs {walks[-1]['ours_plan'] / walks[0]['ours_plan']:.1f}× the "
            f"{walks[0]['name']} one (library), {walks[-1]['cli'] / walks[0]['cli']:.1f}× (CLI process)."
        )


if __name__ == "__main__":
    main()
