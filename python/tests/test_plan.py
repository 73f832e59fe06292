"""Plan: loading, YAML, dicts, validation messages as the command's, pickling, bad input."""

import math
import pickle
import random

import pytest

import dcm_planner as dp
from conftest import PLANS, ROOT, run

GOOD = (ROOT / "examples" / "plans" / "standing_still.yaml").read_text()


@pytest.mark.parametrize("path", PLANS, ids=[p.stem for p in PLANS])
def test_every_bundled_plan_loads_the_same_from_a_file_text_dict_and_pickle(path):
    plan = dp.Plan.load(path)
    assert plan.name == str(path)
    assert dp.Plan.from_yaml(path.read_text()) == plan
    assert dp.Plan.from_dict(plan.to_dict()) == plan
    assert dp.Plan.from_yaml(plan.to_yaml()) == plan
    back = pickle.loads(pickle.dumps(plan))
    assert back == plan and back.name == plan.name
    start, end = plan.horizon
    assert plan.nodes == math.ceil((end - start) / plan.sampling_time - 1e-9) + 1


def test_a_plan_is_not_equal_to_another_or_to_other_things():
    a, b = dp.Plan.load(PLANS[0]), dp.Plan.load(PLANS[1])
    assert a != b and a != "a plan" and a != None  # noqa: E711


def test_the_dict_is_the_yaml_schema():
    d = dp.Plan.from_yaml(GOOD).to_dict()
    assert d["com_height"] == 0.53 and d["sampling_time"] == 0.1
    assert d["contacts"]["left"][0]["position"] == [0.0, 0.07, 0.0]
    assert d["foot"]["corners"][0] == [0.1, 0.04]
    d["com_height"] = 0.6
    assert dp.Plan.from_dict(d).com_height == 0.6


BAD = [
    # (replace this, with this, field, line), as the command's own tests of bad plans.
    ("sampling_time: 0.1", "sampling_time: fast", "sampling_time", 2),
    ("sampling_time: 0.1", "sampling_time: 1.5", "sampling_time", 2),
    ("com_height: 0.53\n", "", "com_height", 1),
    ("yaw: 0,", "yw: 0,", "contacts.left[0].yw", 9),
    ("[0, 0.07, 0]", "[0, 0.07]", "contacts.left[0].position", 9),
    ("com_height: 0.53", "com_height: -1", "com_height", 1),
    ("deactivation: 2}\n  right", "deactivation: -2}\n  right", "contacts.left[0]", 9),
]


@pytest.mark.parametrize("old,new,field,line", BAD, ids=[b[2] + ":" + b[1][:12] for b in BAD])
def test_bad_plans_raise_invalid_plan_with_the_commands_message_field_and_line(tmp_path, old, new, field, line):
    assert old in GOOD
    text = GOOD.replace(old, new, 1)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(dp.InvalidPlan) as caught:
        dp.Plan.load(path)
    e = caught.value
    assert isinstance(e, dp.PlanError) and isinstance(e, ValueError)
    assert e.field is not None and e.field.startswith(field), e
    assert e.line == line, e
    done = run("plan", str(path))
    assert done.returncode == 2
    assert done.stderr.strip() == f"dcm-plan: {e}"
    # From text: the same field and line, the text named `<string>`.
    with pytest.raises(dp.InvalidPlan) as from_text:
        dp.Plan.from_yaml(text)
    assert (from_text.value.field, from_text.value.line) == (e.field, e.line)
    assert str(from_text.value) == str(e).replace(str(path), "<string>", 1)
    # The exception pickles with its attributes.
    back = pickle.loads(pickle.dumps(e))
    assert (type(back), str(back), back.field, back.line) == (type(e), str(e), e.field, e.line)


def test_a_dict_gets_the_files_messages_without_a_line():
    d = dp.Plan.from_yaml(GOOD).to_dict()
    for value, words in [("high", "expected a number"), (True, "expected a number"),
                         (float("nan"), "finite"), (10**400, "finite"), (-1, "> 0")]:
        d["com_height"] = value
        with pytest.raises(dp.InvalidPlan) as caught:
            dp.Plan.from_dict(d)
        e = caught.value
        assert e.field == "com_height" and e.line is None, (value, e)
        assert str(e).startswith("<dict>: field `com_height`: ") and words in str(e), (value, e)
    d["com_height"] = 0.53
    del d["contacts"]
    with pytest.raises(dp.InvalidPlan, match="contacts"):
        dp.Plan.from_dict(d)


def test_numpy_values_are_numbers_in_a_dict():
    np = pytest.importorskip("numpy")
    d = dp.Plan.from_yaml(GOOD).to_dict()
    d["com_height"] = np.float32(0.5)
    d["contacts"]["left"][0]["position"] = np.array([0.0, 0.07, 0.0])
    plan = dp.Plan.from_dict(d)
    assert plan.com_height == 0.5
    assert plan.to_dict()["contacts"]["left"][0]["position"] == [0.0, 0.07, 0.0]


def test_wrong_python_types_raise_type_errors_naming_where():
    d = dp.Plan.from_yaml(GOOD).to_dict()
    d["contacts"]["left"][0]["position"] = object()
    with pytest.raises(TypeError, match=r"contacts\.left\[0\]\.position"):
        dp.Plan.from_dict(d)
    with pytest.raises(TypeError, match="keys"):
        dp.Plan.from_dict({1: 2})
    with pytest.raises(dp.InvalidPlan, match="mapping"):
        dp.Plan.from_dict([1, 2, 3])
    loop = []
    loop.append(loop)
    with pytest.raises(ValueError, match="nested"):
        dp.Plan.from_dict({"contacts": loop})
    with pytest.raises(TypeError):
        dp.Plan.from_yaml(b"com_height: 1")
    with pytest.raises(TypeError):
        dp.Plan.load(42)


def test_unreadable_and_non_utf8_files_raise_invalid_plan(tmp_path):
    with pytest.raises(dp.InvalidPlan, match="cannot read the plan"):
        dp.Plan.load(tmp_path / "missing.yaml")
    path = tmp_path / "latin1.yaml"
    path.write_bytes(GOOD.encode() + b"# caf\xe9\n")
    with pytest.raises(dp.InvalidPlan, match="not UTF-8") as caught:
        dp.Plan.load(path)
    assert caught.value.line == GOOD.count("\n") + 1


def test_random_text_bytes_and_values_raise_and_never_crash(tmp_path):
    rng = random.Random(7)
    lines = GOOD.splitlines()
    junk = ["", "\0", "[", "{{", "- -", ": :", "1e999", "-.nan", "~", "!!binary AA==", "&a *a", "\t"]
    for i in range(300):
        mutated = list(lines)
        for _ in range(rng.randint(1, 3)):
            j = rng.randrange(len(mutated))
            mutated[j] = rng.choice([mutated[j][: rng.randrange(len(mutated[j]) + 1)],
                                     mutated[j] + rng.choice(junk), rng.choice(junk)])
        try:
            dp.Plan.from_yaml("\n".join(mutated))
        except dp.InvalidPlan as e:
            assert str(e).startswith("<string>")
    for i in range(100):
        path = tmp_path / f"random{i}.yaml"
        path.write_bytes(bytes(rng.randrange(256) for _ in range(rng.randrange(200))))
        with pytest.raises(dp.InvalidPlan):
            dp.Plan.load(path)
    d = dp.Plan.from_yaml(GOOD).to_dict()
    for value in [1e308, -1e308, 1e300, float("inf"), float("-inf"), float("nan"), 10**30, "", [], {}, None, [1e300] * 3]:
        for key in ["com_height", "sampling_time", "gravity", "support_margin"]:
            bad = dict(d, **{key: value})
            try:
                dp.Plan.from_dict(bad)
            except (dp.InvalidPlan, TypeError):
                pass
        bad = dp.Plan.from_yaml(GOOD).to_dict()
        bad["contacts"]["left"][0]["position"] = [value, 0, 0]
        try:
            dp.Plan.from_dict(bad)
        except (dp.InvalidPlan, TypeError):
            pass
