#!/usr/bin/env bash
# Regenerates the README's benchmark table: builds dcm-plan, installs CasADi (PyPI) into a
# virtual environment beside the build, and runs bench/run.py. Arguments pass through
# (e.g. --repeats 11 --sizes 40,80).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --bin dcm-plan --example export_nlp --example bench_library -p dcm-plan
cargo build --release --locked -p dcm-planner --example write_yaml
venv=target/bench-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet "casadi==3.8.2"
"$venv/bin/python" bench/run.py --python "$venv/bin/python" "$@"
