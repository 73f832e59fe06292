"""The README's Python example runs as written, beside what README command 1 leaves."""

import shutil
import subprocess
import re

import pytest

from conftest import ROOT

# README command 1 writes these in the repository's root.
COMMAND_ONE_OUTPUTS = ("stairs.csv", "stairs.json", "stairs.svg")


def snapshot(folder):
    """The bytes of each of README command 1's outputs in `folder` (None where absent)."""
    return {
        name: (folder / name).read_bytes() if (folder / name).exists() else None
        for name in COMMAND_ONE_OUTPUTS
    }


def test_the_readme_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib").use("Agg")
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has a Python example"
    # Run as written, from a folder of its own that sees the repository's examples, with a
    # leftover `stairs.csv` (as README command 1 leaves one) that it must replace.
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    (tmp_path / "stairs.csv").write_text("a leftover of README command 1\n")
    root_before = snapshot(ROOT)
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {})
    assert (tmp_path / "stairs.csv").read_text().startswith("t,dcm_x")
    assert snapshot(ROOT) == root_before, "the example wrote into the repository"


def test_readme_command_one_outputs_are_ignored_by_git():
    """README command 1's outputs in the root never show up as changes to commit."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        ignored = (ROOT / ".gitignore").read_text().splitlines()
        assert "/stairs.*" in ignored
        return
    done = subprocess.run(
        ["git", "-C", str(ROOT), "check-ignore", *COMMAND_ONE_OUTPUTS],
        capture_output=True,
        text=True,
    )
    assert done.stdout.split() == list(COMMAND_ONE_OUTPUTS), done.stderr
