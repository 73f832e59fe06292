"""Shared fixtures: the bundled plans and the `dcm-plan` command to compare with."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLANS = sorted((ROOT / "examples" / "plans").glob("*.yaml"))
FEASIBLE = [p for p in PLANS if p.stem != "unstoppable_push"]


def command() -> str:
    """The `dcm-plan` binary: $DCM_PLAN, else the workspace's debug or release build (in
    $CARGO_TARGET_DIR when set)."""
    given = os.environ.get("DCM_PLAN")
    if given:
        return given
    target = ROOT / os.environ.get("CARGO_TARGET_DIR", "target")
    for profile in ("debug", "release"):
        candidate = target / profile / "dcm-plan"
        if candidate.exists():
            return str(candidate)
    found = shutil.which("dcm-plan")
    if found:
        return found
    pytest.skip("no dcm-plan binary: set DCM_PLAN or run `cargo build` first")


def run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([command(), *args], capture_output=True, text=True, cwd=cwd)


def run_plan(plan: Path, tmp: Path, *extra: str):
    """The command's CSV rows (header, then rows of cells) and summary for `plan`."""
    out, summary = tmp / "out.csv", tmp / "summary.json"
    done = run("plan", str(plan), "-o", str(out), "--summary", str(summary), "-q", *extra)
    assert done.returncode == 0, done.stderr
    return out.read_text(), json.loads(summary.read_text())


@pytest.fixture(params=FEASIBLE, ids=[p.stem for p in FEASIBLE])
def feasible_plan(request) -> Path:
    return request.param
