"""Side-by-side benchmark: dcm-plan with its native linear solver and with MUMPS, against
CasADi + IPOPT on the same NLPs, in one run.

For the paper's scenario and flat walks of N = 40 ... 1280 intervals it
  1. exports each plan's NLP data (examples/export_nlp.rs) and solves the same NLP with
     CasADi + its bundled IPOPT (casadi_dcm.py), timing the build and the solve;
  2. times our library with each linear solver (examples/bench_library.rs: validation,
     transcription, solve, check; and plans per second on one and on two threads);
  3. times the whole `dcm-plan plan` process, YAML to CSV, with each linear solver, and reads
     its peak RSS; reads the factorizations' count and time from Ipopt's own log;
  4. checks that all three reach the same optimum (objective within 1e-6 relative) before it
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


def cli_once(plan, out, solver):
    """Wall time and peak RSS (KiB) of one `dcm-plan plan` process."""
    started = time.perf_counter()
    pid = os.posix_spawn(
        os.path.join(RELEASE, "dcm-plan"),
        ["dcm-plan", "plan", plan, "-o", out, "--quiet", "--linear-solver", solver],
        os.environ,
    )
    _, status, usage = os.wait4(pid, 0)
    elapsed = time.perf_counter() - started
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"dcm-plan failed on {plan}")
    return elapsed, usage.ru_maxrss


def factorizations(plan, work, solver):
    """(count, median seconds of linear algebra per factorization) from Ipopt's log of one
    solve: the count from print level 6, the time from the timing statistics of a
    print-level-5 run. The time is `StdAugSystemSolverMultiSolve` (each factorization with
    its solves): Ipopt 3.11 does not time MUMPS's factorization apart from its solves."""
    log = os.path.join(work, "ipopt.log")
    out = os.path.join(work, "f.csv")
    base = [os.path.join(RELEASE, "dcm-plan"), "plan", plan, "-o", out, "-q", "--linear-solver", solver, "--ipopt-log", log]
    run(base + ["--print-level", "6"])
    with open(log) as fh:
        text = fh.read()
    count = text.count("Factorization successful") + text.count("Factorization failed")
    times = []
    for _ in range(3):
        run(base + ["--print-level", "5"])
        with open(log) as fh:
            for line in fh:
                if line.strip().startswith("StdAugSystemSolverMultiSolve."):
                    times.append(float(line.split("wall:")[1].split(")")[0]))
    return count, statistics.median(times) / max(count, 1)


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
        ours = {}
        for solver in ("native", "mumps"):
            lib = json.loads(run([os.path.join(RELEASE, "examples", "bench_library"), plan, str(args.repeats), solver]))
            rel = abs(lib["objective"] - casadi["objective"]) / max(abs(casadi["objective"]), 1e-12)
            if casadi["status"] != "Solve_Succeeded" or rel > 1e-6:
                raise SystemExit(
                    f"{name}: the optima differ (ours with {solver} {lib['objective']!r}, CasADi {casadi['objective']!r}, "
                    f"relative {rel:.2e}, CasADi status {casadi['status']}); no times reported"
                )
            out = os.path.join(work, "out.csv")
            cli = [cli_once(plan, out, solver) for _ in range(args.repeats)]
            count, per = factorizations(plan, work, solver)
            ours[solver] = dict(lib=lib, rel=rel, cli=statistics.median(t for t, _ in cli), rss=max(r for _, r in cli), factorizations=count, per_factorization=per)
        casadi_total = casadi["build_s"] + casadi["solve_s"]
        n, m = ours["native"], ours["mumps"]
        rows.append(
            dict(
                name=name,
                nodes=n["lib"]["nodes"],
                iters=(n["lib"]["iterations"], m["lib"]["iterations"], casadi["iterations"]),
                rel=max(n["rel"], m["rel"]),
                casadi_build=casadi["build_s"],
                casadi_solve=casadi["solve_s"],
                native=n,
                mumps=m,
                speedup_cli=casadi_total / n["cli"],
                speedup_lib=casadi_total / n["lib"]["plan_s"],
                casadi_version=casadi["ipopt"],
            )
        )
        print(f"done: {name}", file=sys.stderr)

    ms = lambda s: f"{s * 1e3:.1f}"
    print(f"Machine: {machine()}; {args.repeats} repeats, medians; CasADi {rows[0]['casadi_version']} (its bundled IPOPT).")
    print()
    print("| plan | nodes | iterations (native / MUMPS / CasADi) | objective rel. diff | CasADi build + solve ms | CasADi solve ms | our solve ms, native / MUMPS | native solve / CasADi solve | linear algebra µs per factorization, native / MUMPS (count) | our plan ms (library), native / MUMPS | our CLI ms (process), native / MUMPS | CLI speed-up vs CasADi build+solve | plans/s native, 1 → 2 threads | plans/s MUMPS, 1 → 2 threads | peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        n, m = r["native"], r["mumps"]
        print(
            f"| {r['name']} | {r['nodes']} | {r['iters'][0]} / {r['iters'][1]} / {r['iters'][2]} | {r['rel']:.1e} | "
            f"{ms(r['casadi_build'] + r['casadi_solve'])} | {ms(r['casadi_solve'])} | {ms(n['lib']['solve_s'])} / {ms(m['lib']['solve_s'])} | "
            f"{n['lib']['solve_s'] / r['casadi_solve']:.2f} | {n['per_factorization'] * 1e6:.0f} / {m['per_factorization'] * 1e6:.0f} ({n['factorizations']} / {m['factorizations']}) | "
            f"{ms(n['lib']['plan_s'])} / {ms(m['lib']['plan_s'])} | {ms(n['cli'])} / {ms(m['cli'])} | {r['speedup_cli']:.1f}× | "
            f"{n['lib']['plans_per_s_1']:.1f} → {n['lib']['plans_per_s_2']:.1f} ({n['lib']['plans_per_s_2'] / n['lib']['plans_per_s_1']:.2f}×) | "
            f"{m['lib']['plans_per_s_1']:.1f} → {m['lib']['plans_per_s_2']:.1f} ({m['lib']['plans_per_s_2'] / m['lib']['plans_per_s_1']:.2f}×) | {n['rss'] / 1024:.1f} |"
        )
    walks = [r for r in rows if r["name"].startswith("walk")]
    if len(walks) >= 2:
        print()
        print(
            f"Growth (native): the {walks[-1]['name']} plan costs {walks[-1]['native']['lib']['plan_s'] / walks[0]['native']['lib']['plan_s']:.1f}× the "
            f"{walks[0]['name']} one (library), {walks[-1]['native']['cli'] / walks[0]['native']['cli']:.1f}× (CLI process)."
        )


if __name__ == "__main__":
    main()
