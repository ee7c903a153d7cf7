"""Sweeps on any executor: process pool against a real dask.distributed cluster, a failed run
recorded, a killed sweep resumed with no run lost and none done twice."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrohex.experiments import EXPERIMENTS, Task, run_sweep, tasks_of

CHEAP = ("S4", "F1")  # single-actuator rig runs: fractions of a second each


def _numeric(table):
    table = table.sort_values("run_id").set_index("run_id")
    return table.drop(columns=["pid", "wall_s", "repetition"]).select_dtypes("number")


def test_dask_cluster_gives_the_same_metrics_as_the_process_pool(tmp_path):
    distributed = pytest.importorskip("distributed")
    tasks = tasks_of([EXPERIMENTS[k] for k in CHEAP])
    local = run_sweep(tasks, tmp_path / "local", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = run_sweep(tasks, tmp_path / "dask", client.get_executor(), progress=False)
        workers = set(remote.pid)
    assert len(local) == len(remote) == len(tasks)
    assert (remote.status == "ok").all()
    assert workers.isdisjoint({os.getpid()})  # the runs did run in the cluster's workers
    pd.testing.assert_frame_equal(_numeric(local), _numeric(remote), rtol=1e-12)


def test_a_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    tasks = [Task("X", "bad valve", 0, {"kind": "rig", "valve": "magic"}),
             Task("X", "good", 0, {"kind": "rig", "duration_s": 0.3})]
    table = run_sweep(tasks, tmp_path, workers=1, progress=False).set_index("level")
    assert table.loc["bad valve", "status"] == "failed"
    assert "valid: ideal, second_order, three_stage" in table.loc["bad valve", "error"]
    assert table.loc["good", "status"] == "ok"
    assert np.isfinite(table.loc["good", "force_error_rms"])


SWEEP_SCRIPT = textwrap.dedent("""
    import sys
    from hydrohex.experiments import EXPERIMENTS, run_sweep, tasks_of
    if __name__ == "__main__":
        tasks = tasks_of([EXPERIMENTS[k] for k in ("F4", "F2")], quick=True)
        run_sweep(tasks, sys.argv[1], workers=1, resume=True, progress=False)
""")


def test_a_killed_sweep_resumes_with_no_run_lost_and_none_done_twice(tmp_path):
    tasks = tasks_of([EXPERIMENTS[k] for k in ("F4", "F2")], quick=True)
    script = tmp_path / "sweep.py"
    script.write_text(SWEEP_SCRIPT)
    runs = tmp_path / "out" / "runs"
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path / "out")],
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while len(list(runs.glob("*.parquet"))) < 2:
        assert proc.poll() is None and time.monotonic() < deadline, "sweep ended too early"
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.parquet")}
    assert 2 <= len(before) < len(tasks)  # killed halfway

    table = run_sweep(tasks, tmp_path / "out", workers=1, resume=True, progress=False)
    assert sorted(table.run_id) == sorted(t.run_id for t in tasks)  # none lost, none twice
    assert (table.status == "ok").all()
    after = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.parquet")}
    assert all(after[name] == mtime for name, mtime in before.items())  # not redone
    assert Path(tmp_path / "out" / "metrics.parquet").exists()
