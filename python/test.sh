#!/usr/bin/env bash
# The Python suite: builds and installs the package with its robot extra
# (`pip install "./python[robot]"`: MuJoCo, Pinocchio, the iCub model, a QP solver) and its test
# dependencies into a fresh virtual environment, then runs its pytest suite against the
# `dcm-plan` command built by cargo (the suite compares the two), found where cargo puts it
# (`CARGO_TARGET_DIR` honoured). Ends with one line "Python: N passed, M failed"; exits 0 only
# when pytest passed and nothing failed, errored or was skipped.
#
# For testing this script itself (.ci/selftest): DCM_PYTHON_TESTS names the test files or
# folder to run instead of python/tests, and DCM_PYTHON_INSTALL=no installs only pytest (no
# package, no `dcm-plan` build).
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python="${PYTHON:-python3}"
if [ -n "${DCM_PYTHON_TESTS:-}" ]; then
  read -r -a tests <<<"$DCM_PYTHON_TESTS"
else
  tests=("$root/python/tests")
fi
install="${DCM_PYTHON_INSTALL:-yes}"
fail() {
  echo "Python: 0 passed, 1 failed"
  echo "python/test.sh: $1" >&2
  exit 1
}
started=$(date +%s)
"$python" -m venv "$work/venv" || fail "cannot make a virtual environment with $python"
pip() { "$work/venv/bin/pip" --disable-pip-version-check -q "$@"; }
if [ "$install" = no ]; then
  pip install pytest || fail "cannot install pytest"
else
  pip install numpy pytest matplotlib "dask[distributed]" || fail "cannot install the test dependencies"
  (cd "$root" && pip install "./python[robot]") || fail "pip install ./python[robot] failed"
fi
built=$(date +%s)
# Where cargo puts its builds: `target/` or $CARGO_TARGET_DIR (relative to the workspace).
target=$(cd "$root" && cargo metadata --format-version 1 --no-deps --offline |
  "$work/venv/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])') ||
  fail "cannot find cargo's target folder (cargo metadata failed)"
if [ "$install" != no ]; then
  (cd "$root" && cargo build --locked -q --bin dcm-plan && cargo build --locked -q -p dcm-planner-c) || fail "cannot build dcm-plan and the C library"
fi
export DCM_PLAN="$target/debug/dcm-plan"
# Run from outside the source tree, so that the installed package is the one tested.
(cd "$work" && MPLBACKEND=Agg "$work/venv/bin/python" -m pytest "${tests[@]}" -q \
  -p no:cacheprovider --junitxml="$work/junit.xml")
pytest_status=$?
"$work/venv/bin/python" - "$work/junit.xml" "$pytest_status" <<'PY'
import sys, xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except (OSError, ET.ParseError):
    # pytest wrote no report (it could not start): one failure.
    print("Python: 0 passed, 1 failed")
    sys.exit(1)
suite = root if root.tag == "testsuite" else root.find("testsuite")
tests, failures, errors, skipped = (int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped"))
# A skipped test is a check that did not run: it counts as failed.
failed = failures + errors + skipped
print(f"Python: {tests - failed} passed, {failed} failed")
# pytest's verdict, and no verdict without a test that ran.
sys.exit(int(sys.argv[2]) or (1 if failed or tests == 0 else 0))
PY
verdict=$?
echo "python/test.sh: install $((built - started)) s, tests $(($(date +%s) - built)) s"
exit "$verdict"
