"""The Dask batch example on a 2-worker LocalCluster gives the serial loop's table."""

import importlib.util
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLE = ROOT / "python" / "examples" / "dask_batch.py"


def example():
    spec = importlib.util.spec_from_file_location("dask_batch", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def results(rows):
    """The rows without the measured times."""
    return [{k: v for k, v in r.items() if k != "solve_time_s"} for r in rows]


def test_a_two_worker_local_cluster_gives_the_serial_results():
    distributed = pytest.importorskip("dask.distributed")
    batch = example()
    items = batch.variants(batch.grid("0.1:0.5:3"), batch.grid("-0.15:0.15:2"))
    assert len(items) == 6
    serial = batch.run_batch(items)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        spread = batch.run_batch(items, client)
        # Two worker processes, each with the package: the plans travelled to them pickled.
        workers = client.run(lambda: __import__("dcm_planner").__version__)
        assert len(workers) == 2
    assert results(spread) == results(serial)
    assert all(r["feasible"] and r["status"] == "Solve_Succeeded" for r in serial)
    assert len({r["objective"] for r in serial}) == 6


def test_the_command_line_writes_the_table(tmp_path):
    out = tmp_path / "table.csv"
    done = subprocess.run([sys.executable, str(EXAMPLE), "--serial", "--lengths", "0.2:0.3:2",
                           "--heights=0:0.1:2", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = out.read_text().splitlines()
    assert lines[0].startswith("length,height,feasible,plausible,status,objective")
    assert len(lines) == 5 and "4 plans, 4 feasible" in done.stderr
