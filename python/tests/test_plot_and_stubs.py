"""The notebook plot draws the trajectory's and the simulation's own numbers; the type stubs
name exactly the API the module has."""

import ast
import inspect

import numpy as np
import pytest

import dcm_planner as dp
from dcm_planner import _native
from conftest import ROOT

STAIRS = ROOT / "examples" / "plans" / "paper_stairs.yaml"


def lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_the_trajectory_plot_draws_its_panels_from_the_arrays():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    t = dp.plan(dp.Plan.load(STAIRS))
    fig = dp.plot(t)
    top, heights, inputs, omega, omega_dot = fig.axes[:5]
    dcm = lines(top)["DCM ξ"]
    np.testing.assert_array_equal(dcm.get_xdata(), t.dcm[:, 0])
    np.testing.assert_array_equal(dcm.get_ydata(), t.dcm[:, 1])
    np.testing.assert_array_equal(lines(heights)["CoM z"].get_ydata(), t.com[:, 2])
    np.testing.assert_array_equal(lines(omega)["ω"].get_ydata(), t.omega)
    assert "ω̇" in lines(omega_dot) and "eCMP e_z" in lines(inputs)
    # One patch per footprint, in the plan's colours.
    assert len(top.patches) == len(t.plan.footprints())
    fig.canvas.draw()  # renders without error


def test_the_simulation_plot_marks_replans_and_pushes():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    sim = dp.simulate(dp.Plan.load(STAIRS), pushes=[(1.5, (0.2, 0.0, 0.0))], control_rate=200.0, settle=0.5)
    fig = dp.plot(sim)
    top, error, force = fig.axes[:3]
    np.testing.assert_array_equal(lines(top)["measured DCM"].get_xdata(), sim.dcm[:, 0])
    np.testing.assert_allclose(lines(error)["‖ξ − ξ_ref‖"].get_ydata(), np.linalg.norm(sim.dcm - sim.dcm_ref, axis=1))
    np.testing.assert_array_equal(lines(force)["λ"].get_ydata(), sim["lambda"])
    vertical = [l for l in force.get_lines() if l.get_label().startswith("_")]
    assert len(vertical) == sim.summary["replans"] + 1  # every replan and the push
    with pytest.raises(TypeError, match="Trajectory or a Simulation"):
        dp.plot(dp.Plan.load(STAIRS))


def test_the_simulation_plot_outlines_the_footprints_step_adjustment_moved():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    plan = dp.Plan.load(ROOT / "examples" / "plans" / "push_recovery.yaml")
    sim = dp.simulate(plan, pushes=[(2.8, (0.75, 0.0, 0.0))], replan_horizon=2.0, step_adjustment=True,
                      replan_time_limit=5.0, control_rate=200.0, settle=0.5)
    top = dp.plot(sim).axes[0]
    outlined = [p for p in top.patches if not p.get_fill()]
    moved = [(f, p) for f, p in zip(sim.summary["footholds"], plan.footprints())
             if list(f["position"][:2]) != list(p["position"][:2])]
    assert moved and len(outlined) == len(moved)
    assert outlined[0].get_label() == "landed (stepped)"
    for patch, (landed, planned) in zip(outlined, moved):
        shift = np.array(landed["position"][:2]) - planned["position"][:2]
        np.testing.assert_allclose(patch.get_xy()[:4], planned["corners"][:, :2] + shift)
    # Without step adjustment nothing moves and nothing is outlined.
    still = dp.simulate(plan, control_rate=200.0, settle=0.5)
    assert not [p for p in dp.plot(still).axes[0].patches if not p.get_fill()]


def stub_names():
    tree = ast.parse((ROOT / "python" / "dcm_planner" / "_native.pyi").read_text())
    classes, functions = {}, set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    names.add(item.target.id)
            classes[node.name] = names
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def public(cls):
    # A class with a constructor has its signature; the others are made by the library only.
    return {n for n in vars(cls) if not n.startswith("_")} | ({"__init__"} if cls.__text_signature__ else set())


def test_the_stubs_name_every_public_class_method_and_property_and_nothing_else():
    classes, functions = stub_names()
    runtime_classes = {n for n, v in vars(_native).items() if inspect.isclass(v)}
    assert set(classes) == runtime_classes
    for name, names in classes.items():
        declared = {n for n in names if not n.startswith("_") or n == "__init__"}
        assert declared == public(getattr(_native, name)), name
        # `__getattr__` is a slot of the type (tp_getattro), not an attribute: its stub is
        # checked by the column tests (`trajectory.dcm_x`).
        for dunder in {n for n in names if n.startswith("__") and n not in ("__init__", "__getattr__")}:
            assert hasattr(getattr(_native, name), dunder), (name, dunder)
    runtime_functions = {n for n, v in vars(_native).items() if callable(v) and not inspect.isclass(v) and not n.startswith("_")}
    assert functions == runtime_functions
    assert (ROOT / "python" / "dcm_planner" / "py.typed").exists()


def test_everything_public_has_a_docstring():
    for name in dp.__all__:
        obj = getattr(dp, name)
        if callable(obj):
            assert obj.__doc__, name
        if inspect.isclass(obj) and obj.__module__ == "dcm_planner":
            for member, value in vars(obj).items():
                if not member.startswith("_"):
                    assert value.__doc__, f"{name}.{member}"
