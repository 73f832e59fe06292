"""The README's Python example runs as written."""

import os
import re

import pytest

from conftest import ROOT


def test_the_readme_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib").use("Agg")
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(ROOT)
    code = blocks[0].replace('"stairs.csv"', repr(str(tmp_path / "stairs.csv")))
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "stairs.csv").read_text().startswith("t,dcm_x")
    assert not os.path.exists(ROOT / "stairs.csv")
