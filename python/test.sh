#!/usr/bin/env bash
# The Python suite: builds and installs the package with its robot extra
# (`pip install "./python[robot]"`: MuJoCo, Pinocchio, the iCub model, a QP solver) and its test
# dependencies into a fresh virtual environment, then runs its pytest suite against the
# `dcm-plan` command built by cargo (the suite compares the two). Ends with one line
# "Python: N passed, M failed".
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python="${PYTHON:-python3}"
fail() {
  echo "Python: 0 passed, 1 failed"
  echo "python/test.sh: $1" >&2
  exit 1
}
started=$(date +%s)
"$python" -m venv "$work/venv" || fail "cannot make a virtual environment with $python"
pip() { "$work/venv/bin/pip" --disable-pip-version-check -q "$@"; }
pip install numpy pytest matplotlib "dask[distributed]" || fail "cannot install the test dependencies"
(cd "$root" && pip install "./python[robot]") || fail "pip install ./python[robot] failed"
built=$(date +%s)
(cd "$root" && cargo build --locked -q --bin dcm-plan) || fail "cannot build dcm-plan"
export DCM_PLAN="$root/target/debug/dcm-plan"
# Run from outside the source tree, so that the installed package is the one tested.
(cd "$work" && MPLBACKEND=Agg "$work/venv/bin/python" -m pytest "$root/python/tests" -q \
  -p no:cacheprovider --junitxml="$work/junit.xml")
"$work/venv/bin/python" - "$work/junit.xml" <<'PY'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
suite = root if root.tag == "testsuite" else root.find("testsuite")
tests, failures, errors, skipped = (int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped"))
# A skipped test is a check that did not run: it counts as failed.
print(f"Python: {tests - failures - errors - skipped} passed, {failures + errors + skipped} failed")
PY
echo "python/test.sh: install $((built - started)) s, tests $(($(date +%s) - built)) s"
