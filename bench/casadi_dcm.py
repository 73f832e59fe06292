"""The planner's NLP (the README's "What it solves") written with CasADi + IPOPT, as the paper did.

Reads the JSON that `examples/export_nlp.rs` writes for a plan (grid, initial state, the DCM
reference at the nodes, the support rows of each node, the weights and the initial guess),
builds the same multiple-shooting problem symbolically, in the same variable layout and
constraint order, and solves it with CasADi's bundled IPOPT using the options `dcm-plan`
uses. Prints one JSON line: objective, iterations, build and solve time.
"""

import json
import sys
import time

import casadi as ca


def build(p):
    n = p["intervals"]
    dt = p["dt"]
    g = p["gravity"]
    w = p["weights"]
    x = ca.SX.sym("x", 8 * n + 4)

    def dcm(k):
        return x[8 * k : 8 * k + 3]

    def omega(k):
        return x[8 * k + 3]

    def vrp(k):
        return x[8 * k + 4 : 8 * k + 7]

    def u(k):
        return x[8 * k + 7]

    rows, lbg, ubg = [], [], []

    def add(expr, lo, hi):
        rows.append(expr)
        lbg.append(lo)
        ubg.append(hi)

    inf = float("inf")
    # Initial conditions.
    for i in range(3):
        add(dcm(0)[i], p["dcm_init"][i], p["dcm_init"][i])
    add(omega(0), p["omega_init"], p["omega_init"])
    add(u(0), 0.0, 0.0)
    gain0 = omega(0) - u(0) / omega(0)
    for i in range(3):
        v = p["dcm_velocity_init"][i]
        add(gain0 * (dcm(0)[i] - vrp(0)[i]), v, v)
    # Dynamics defects.
    for k in range(n):
        wk, uk = omega(k), u(k)
        if p["integrator"] == "euler":
            phi = 1 + dt * (wk - uk / wk)
        else:
            phi = wk / (wk + dt * uk) * ca.exp(wk * dt + uk * dt * dt / 2)
        for i in range(3):
            add(dcm(k + 1)[i] - (vrp(k)[i] + (dcm(k)[i] - vrp(k)[i]) * phi), 0.0, 0.0)
        add(omega(k + 1) - wk - dt * uk, 0.0, 0.0)
    # omega^2 - omega_dot >= minimum.
    for k in range(n):
        add(omega(k) ** 2 - u(k), p["frequency_minimum"], inf)
    # Contact support: the eCMP in the support rows of each node.
    for k in range(n):
        ecmp = ca.vertcat(vrp(k)[0], vrp(k)[1], vrp(k)[2] - g / (omega(k) ** 2 - u(k)))
        for row in p["support"][k]:
            a = row["normal"]
            lo = -inf if row["lower"] is None else row["lower"]
            add(a[0] * ecmp[0] + a[1] * ecmp[1] + a[2] * ecmp[2], lo, row["upper"])
    # Terminal rest.
    add(omega(n), p["omega_init"], p["omega_init"])
    add(u(n - 1), 0.0, 0.0)
    for i in range(3):
        add(dcm(n)[i] - vrp(n - 1)[i], 0.0, 0.0)

    ref = p["reference"]
    f = 0
    for k in range(n + 1):
        q = w["dcm_terminal"] if k == n else w["dcm_tracking"]
        for i in range(3):
            f += q[i] * (dcm(k)[i] - ref[k][i]) ** 2
    for k in range(n):
        f += w["omega_dot"] * u(k) ** 2
        for i in range(3):
            f += w["dcm_rate"][i] * (dcm(k + 1)[i] - dcm(k)[i]) ** 2
    for k in range(n - 1):
        for i in range(3):
            f += w["vrp_rate"][i] * (vrp(k + 1)[i] - vrp(k)[i]) ** 2
        f += w["omega_dot_rate"] * (u(k + 1) - u(k)) ** 2

    lbx = [-inf] * (8 * n + 4)
    ubx = [inf] * (8 * n + 4)
    for k in range(n + 1):
        lbx[8 * k + 3] = p["frequency_minimum"]
    options = {
        "print_time": False,
        "ipopt": {
            "print_level": 0,
            "sb": "yes",
            "tol": 1e-8,
            "constr_viol_tol": 1e-9,
            "mu_strategy": "monotone",
            "mu_init": 1e-3,
        },
    }
    solver = ca.nlpsol("dcm", "ipopt", {"x": x, "f": f, "g": ca.vertcat(*rows)}, options)
    return solver, dict(x0=p["initial_guess"], lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)


def main():
    with open(sys.argv[1]) as fh:
        problem = json.load(fh)
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    builds, solves = [], []
    for _ in range(repeats):
        started = time.perf_counter()
        solver, args = build(problem)
        built = time.perf_counter()
        sol = solver(**args)
        solved = time.perf_counter()
        builds.append(built - started)
        solves.append(solved - built)
    stats = solver.stats()
    builds.sort()
    solves.sort()
    print(
        json.dumps(
            {
                "status": stats["return_status"],
                "objective": float(sol["f"]),
                "iterations": stats["iter_count"],
                "build_s": builds[len(builds) // 2],
                "solve_s": solves[len(solves) // 2],
                "ipopt": ca.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
