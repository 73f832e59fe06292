"""``dcm_planner.plot``: the command's pictures (``--plot``) as a matplotlib figure, for
notebooks. matplotlib is an optional dependency (``pip install matplotlib``)."""

from typing import Any, Optional

__all__ = ["plot"]

_FOOT_COLOURS = ["#3c78c8", "#c85a3c", "#3ca05a", "#9650b4", "#c8a028", "#28aab4", "#b43c78", "#6e6e6e"]


def _footprints(ax: Any, plan: Any) -> None:
    """Every footprint, one colour per foot, numbered in the order the feet are set down."""
    footprints = plan.footprints()
    feet = list(dict.fromkeys(f["foot"] for f in footprints))  # the plan's order
    labelled = set()
    prints = sorted(footprints, key=lambda f: (f["activation"], f["foot"]))
    for n, f in enumerate(prints, start=1):
        colour = _FOOT_COLOURS[feet.index(f["foot"]) % len(_FOOT_COLOURS)]
        xy = f["corners"][:, :2]
        label = None if f["foot"] in labelled else f["foot"]
        labelled.add(f["foot"])
        ax.fill(xy[:, 0], xy[:, 1], facecolor=colour, alpha=0.15, edgecolor=colour, label=label)
        centre = xy.mean(axis=0)
        ax.annotate(str(n), centre, ha="center", va="center", fontsize=7, color=colour)


def _landed(ax: Any, sim: Any) -> None:
    """The footprints step adjustment moved, outlined where they landed."""
    footprints = sim.plan.footprints()
    feet = list(dict.fromkeys(f["foot"] for f in footprints))
    labelled = False
    for planned, landed in zip(footprints, sim.summary["footholds"]):
        shift = [landed["position"][i] - planned["position"][i] for i in range(2)]
        if shift == [0.0, 0.0]:
            continue
        colour = _FOOT_COLOURS[feet.index(planned["foot"]) % len(_FOOT_COLOURS)]
        xy = planned["corners"][:, :2] + shift
        ax.fill(xy[:, 0], xy[:, 1], fill=False, edgecolor=colour, lw=2.5,
                label=None if labelled else "landed (stepped)")
        labelled = True


def _steps(ax: Any, t: Any, values: Any, **style: Any) -> None:
    """Inputs held over each interval: a step from each node to the next."""
    ax.step(t, values, where="post", **style)


def _trajectory(fig: Any, trajectory: Any) -> None:
    axes = fig.subplots(5, 1, gridspec_kw={"height_ratios": [2.3, 1, 1, 1, 1]})
    top, heights, inputs, omega, omega_dot = axes
    _footprints(top, trajectory.plan)
    top.plot(trajectory.dcm_ref[:, 0], trajectory.dcm_ref[:, 1], "--", color="0.5", label="DCM reference ξ*")
    top.plot(trajectory.dcm[:, 0], trajectory.dcm[:, 1], "-", color="k", label="DCM ξ")
    top.plot(trajectory.vrp[:-1, 0], trajectory.vrp[:-1, 1], ".", color="#c83c3c", label="VRP r")
    top.plot(trajectory.ecmp[:-1, 0], trajectory.ecmp[:-1, 1], "x", color="#3c8c3c", ms=4, label="eCMP e")
    top.set_aspect("equal", adjustable="datalim")
    top.set(title="Top view", xlabel="x [m]", ylabel="y [m]")
    t = trajectory.t
    heights.plot(t, trajectory.com[:, 2], label="CoM z")
    heights.plot(t, trajectory.dcm[:, 2], label="DCM ξ_z")
    heights.plot(t, trajectory.dcm_ref[:, 2], "--", color="0.5", label="ξ*_z")
    heights.set(title="Heights", ylabel="z [m]")
    _steps(inputs, t, trajectory.vrp[:, 2], label="VRP r_z")
    _steps(inputs, t, trajectory.ecmp[:, 2], label="eCMP e_z")
    inputs.set(title="VRP and eCMP heights", ylabel="z [m]")
    omega.plot(t, trajectory.omega, label="ω")
    limits = trajectory.plan.to_dict().get("limits", {}).get("omega")
    if limits:
        for bound in limits:
            omega.axhline(bound, color="0.6", ls=":", lw=1)
    omega.set(title="Pendulum frequency", ylabel="ω [1/s]")
    _steps(omega_dot, t, trajectory.omega_dot, label="ω̇")
    omega_dot.set(title="ω̇", ylabel="ω̇ [1/s²]", xlabel="t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)


def _simulation(fig: Any, sim: Any) -> None:
    import numpy as np

    top, error, force = fig.subplots(3, 1, gridspec_kw={"height_ratios": [2.3, 1, 1]})
    _footprints(top, sim.plan)
    _landed(top, sim)
    top.plot(sim.dcm_ref[:, 0], sim.dcm_ref[:, 1], "--", color="0.5", label="plan's DCM")
    top.plot(sim.dcm[:, 0], sim.dcm[:, 1], "-", color="k", label="measured DCM")
    top.plot(sim.ecmp[:, 0], sim.ecmp[:, 1], ",", color="#3c8c3c", label="applied eCMP")
    moved = np.linalg.norm(sim.ecmp - sim.ecmp_commanded, axis=1) > 1e-9
    if moved.any():
        top.plot(sim.ecmp_commanded[moved, 0], sim.ecmp_commanded[moved, 1], ".", ms=2,
                 color="#c83c3c", label="commanded eCMP (moved into the support)")
    for t, v in sim.pushes:
        j = min(np.searchsorted(sim.t, t), len(sim.t) - 1)
        top.annotate("", xy=(sim.com[j, 0] + 0.3 * v[0], sim.com[j, 1] + 0.3 * v[1]),
                     xytext=(sim.com[j, 0], sim.com[j, 1]), arrowprops={"arrowstyle": "->", "color": "m"})
    top.set_aspect("equal", adjustable="datalim")
    top.set(title="Top view" + (" (fell)" if sim.fell else ""), xlabel="x [m]", ylabel="y [m]")
    error.plot(sim.t, np.linalg.norm(sim.dcm - sim.dcm_ref, axis=1), label="‖ξ − ξ_ref‖")
    error.set(title="DCM error", ylabel="error [m]")
    force.plot(sim.t, sim["lambda"], label="λ")
    force.set(title="Force per unit mass and length λ", ylabel="λ [1/s²]", xlabel="t [s]")
    for ax in (error, force):
        for t in sim.t[sim.replan]:
            ax.axvline(t, color="0.85", lw=0.5, zorder=0)
        for t, _ in sim.pushes:
            ax.axvline(t, color="m", lw=1)
    for ax in (top, error, force):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)


def plot(result: Any, figure: Optional[Any] = None) -> Any:
    """Draws a :class:`~dcm_planner.Trajectory` (top view with the footprints, DCM, VRP,
    eCMP and reference; the heights, the VRP and eCMP heights, ω and ω̇ over time) or a
    :class:`~dcm_planner.Simulation` (top view with the measured DCM and the applied eCMP;
    the DCM error and λ over time, replans and pushes marked): the panels of the command's
    ``--plot``. Returns the matplotlib ``Figure`` (a new one unless ``figure`` is given)."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("dcm_planner.plot needs matplotlib: pip install matplotlib") from e
    from ._native import Simulation, Trajectory

    if isinstance(result, Trajectory):
        fig = figure or plt.figure(figsize=(11, 14), layout="constrained")
        _trajectory(fig, result)
    elif isinstance(result, Simulation):
        fig = figure or plt.figure(figsize=(11, 10), layout="constrained")
        _simulation(fig, result)
    else:
        raise TypeError(f"plot draws a Trajectory or a Simulation, not {type(result).__name__}")
    return fig
