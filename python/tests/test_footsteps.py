"""footsteps(...): the command's generator, the same plan as `dcm-plan steps`; refusals as
ValueError naming the keyword; the plans plan and walk."""

import math

import pytest

import dcm_planner as dp
from conftest import run


def test_the_plan_is_the_commands(tmp_path):
    plan = dp.footsteps(to=(2.0, 0.5, 1.0), stairs=None, width=0.16)
    out = tmp_path / "walk.yaml"
    done = run("steps", "--to", "2,0.5,1", "--width", "0.16", "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert dp.Plan.load(out).to_dict() == plan.to_dict()
    assert plan.name == "footsteps(to=(2, 0.5, 1), width=0.16)"


def test_the_walk_ends_side_by_side_at_the_target():
    plan = dp.footsteps(to=(-1.0, 2.0, math.pi))
    d = plan.to_dict()
    for foot, side in (("left", 1.0), ("right", -1.0)):
        last = d["contacts"][foot][-1]
        # Facing back (yaw π), the left foot is on the −y side of the body at (−1, 2).
        x, y, _ = last["position"]
        assert abs(x - (-1.0)) < 1e-9
        assert abs(y - (2.0 - side * 0.07)) < 1e-9
        assert abs(abs(last["yaw"]) - math.pi) < 1e-9


@pytest.mark.parametrize("stairs", [(3, 0.05, 0.3), "3:0.05:0.3", [4, -0.1, 0.25]])
def test_stairs_as_a_tuple_or_the_commands_text_plan_and_walk(stairs):
    plan = dp.footsteps(stairs=stairs)
    contacts = [c for f in plan.to_dict()["contacts"].values() for c in f]
    heights = sorted({round(c["position"][2], 9) for c in contacts})
    steps, rise = (3, 0.05) if stairs != [4, -0.1, 0.25] else (4, -0.1)
    assert heights == sorted(round(k * rise, 9) for k in range(steps + 1))
    assert all("adjust" in c for c in contacts)
    assert dp.plan(plan).summary["implausible"] == []
    middle = sum(plan.horizon) / 2.0
    sim = dp.simulate(plan, pushes=[(middle, (0.0, 0.2, 0.0))], step_adjustment=True,
                      control_rate=500.0, replan_time_limit=5.0)
    assert not sim.fell


@pytest.mark.parametrize(
    "kwargs, keyword",
    [
        ({"to": (100.1, 0.0)}, "to"),
        ({"to": (1.0, 0.0, 7.0)}, "to"),
        ({"to": (1.0,)}, "to"),
        ({"width": 0.07}, "width"),
        ({"to": (0.0, 0.0, 3.14), "width": 0.08}, "max_turn"),
        ({"stairs": (3, 0.05, 0.15)}, "stairs"),
        ({"stairs": "3:0.05"}, "stairs"),
        ({"stairs": (0, 0.05, 0.3)}, "stairs"),
        ({"stairs": (-1, 0.05, 0.3)}, "stairs"),
        ({"stairs": (3, 0.05)}, "stairs"),
        ({"stairs": (3, 0.05, 0.3), "step_length": 0.15}, "step_length"),
        ({"step_length": 0.0}, "step_length"),
        ({"step_time": 0.75}, "step_time"),
        ({"double_support": 0.8}, "double_support"),
        ({"foot": (0.16, -0.07)}, "foot"),
        ({"com_height": float("nan")}, "com_height"),
        ({"sampling_time": 0.0}, "sampling_time"),
    ],
)
def test_a_walk_that_cannot_be_raises_value_error_naming_the_keyword(kwargs, keyword):
    with pytest.raises(ValueError) as e:
        dp.footsteps(**kwargs)
    assert str(e.value).startswith(f"{keyword}:"), str(e.value)


def test_arguments_of_the_wrong_type_raise_type_error():
    for kwargs in ({"to": "2,0"}, {"to": 2.0}, {"stairs": (3.5, 0.05, 0.3)}, {"stairs": 3}):
        with pytest.raises(TypeError):
            dp.footsteps(**kwargs)
    with pytest.raises(TypeError):
        dp.footsteps((2.0, 0.0))  # keywords only


def test_the_footsteps_pages_example_runs():
    import re

    from conftest import ROOT

    text = (ROOT / "docs" / "footsteps.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "the page has its Python example"
    # Replans given the time a busy test machine needs (not what is tested here).
    code = blocks[0].replace("step_adjustment=True)", "step_adjustment=True, replan_time_limit=5.0)")
    assert code != blocks[0]
    scope = {}
    exec(compile(code, "docs/footsteps.md", "exec"), scope)
    assert not scope["sim"].fell
    assert scope["trajectory"].summary["implausible"] == []
