"""Output folders written all or nothing, by every command (issue 11, item 7).

Each command is driven through ``main`` with a failure injected part way — after some of
its files would have been written — and the output folder compared with a snapshot of its
names and contents: a folder that existed is byte-identical, one that did not is not
created. A success replaces the command's earlier files (those it no longer writes
included) and keeps the user's own. The sweep commands run in this process on fake runs
(no simulation), so that a failure can be injected inside a run.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import Executor, Future

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from hydrohex import cli
from hydrohex.cli import main
from hydrohex.experiments import EXPERIMENTS, Experiment, Finding
from hydrohex.report import reproduce as rp


def _snapshot(folder):
    """Every file and folder under ``folder``: its relative name and its bytes."""
    return {p.relative_to(folder).as_posix(): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


class _InProcess(Executor):
    """Runs each task at once in this process; an exception that is not an ``Exception``
    (Ctrl-C) ends the sweep there, as it would in the sweep's own process."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


def _experiment(key, levels):
    return Experiment(key, f"test experiment {key}", "§0", {"kind": "rig"},
                      {lv: {"duration_s": 0.1} for lv in levels},
                      (Finding("a finding", "always", lambda t: "x", lambda t: True),),
                      figure="leg_error")


@pytest.fixture
def fake_runs(monkeypatch):
    """Sweeps in this process on fake runs; ``fake_runs.fail_at = n`` makes the n-th run
    (from 1) raise ``fake_runs.error``; ``fake_runs.calls`` counts the runs."""
    from hydrohex.experiments import runs

    class State:
        calls, fail_at, error = 0, None, KeyboardInterrupt

    def execute(settings, machine=None):
        State.calls += 1
        if State.calls == State.fail_at:
            raise State.error()
        t = np.arange(20) * 5e-3
        wave = np.outer(np.sin(t * (10 + State.calls)), np.ones(6))
        ds = xr.Dataset({"jack_length": (("time", "leg"), wave),
                         "jack_length_ref": (("time", "leg"), np.zeros_like(wave))},
                        coords={"time": t, "leg": np.arange(1, 7)})
        return {"leg_error_max_m": 1e-3 * State.calls}, ds

    monkeypatch.setattr(runs, "execute", execute)
    monkeypatch.setattr(cli, "_executor", lambda args: (_InProcess(), None))
    monkeypatch.setitem(EXPERIMENTS, "T1", _experiment("T1", ("a", "b", "c")))
    return State


def _fail_after(monkeypatch, module, name, error=None):
    """``module.name`` does its work (writes its files), then raises ``error`` (a full
    disk)."""
    real = getattr(module, name)

    def broken(*args, **kwargs):
        real(*args, **kwargs)
        raise error or OSError("disk full")

    monkeypatch.setattr(module, name, broken)


EXPERIMENT = ["experiment", "T1", "--no-progress", "--output"]


def test_a_failed_experiment_leaves_its_folder_as_it_was(tmp_path, fake_runs, monkeypatch,
                                                         capsys):
    out = tmp_path / "out"
    assert main([*EXPERIMENT, str(out)]) == 0
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    assert "figures/T1.png" in before and "runs/T1__c__r0.nc" in before

    # a figure that fails after it was written: nothing of the new run is published
    with monkeypatch.context() as m:
        _fail_after(m, rp, "figure")
        assert main([*EXPERIMENT, str(out)]) == 2
    assert "disk full" in capsys.readouterr().err
    assert _snapshot(out) == before

    # Ctrl-C in the second run
    fake_runs.calls, fake_runs.fail_at = 0, 2
    assert main([*EXPERIMENT, str(out)]) == 130  # Ctrl-C: one line, exit 130
    assert _snapshot(out) == before

    # a success with a level fewer: the command's earlier files all replaced, the dropped
    # level's row and signals removed, the user's file kept
    fake_runs.fail_at = None
    monkeypatch.setitem(EXPERIMENTS, "T1", _experiment("T1", ("a", "b")))
    assert main([*EXPERIMENT, str(out)]) == 0
    after = _snapshot(out)
    assert after["notes.txt"] == b"the user's"
    assert not any("T1__c__" in name for name in after)
    assert after["figures/T1.png"] != before["figures/T1.png"]
    assert sorted(pd.read_parquet(out / "metrics.parquet").level) == ["a", "b"]
    assert {n for n in after if not n.startswith(".")} == {
        "notes.txt", "metrics.parquet", "figures", "figures/T1.png", "figures/T1_metrics.png",
        "runs",
        "runs/T1__a__r0.parquet", "runs/T1__a__r0.nc", "runs/T1__b__r0.parquet",
        "runs/T1__b__r0.nc"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


def test_a_failed_experiment_creates_no_folder_and_keeps_its_runs_for_resume(
        tmp_path, fake_runs, monkeypatch, capsys):
    out = tmp_path / "new" / "out"
    fake_runs.fail_at = 1  # Ctrl-C in the first run: nothing to keep
    assert main([*EXPERIMENT, str(out)]) == 130  # Ctrl-C: one line, exit 130
    assert list(tmp_path.iterdir()) == []

    # the figure fails after every run finished: no output folder, the runs kept beside
    # it for --resume, which runs none of them again
    fake_runs.calls, fake_runs.fail_at = 0, None
    with monkeypatch.context() as m:
        _fail_after(m, rp, "figure")
        assert main([*EXPERIMENT, str(out)]) == 2
    err = capsys.readouterr().err
    assert not out.exists()
    kept = [p for p in (tmp_path / "new").iterdir()]
    assert len(kept) == 1 and kept[0].name.endswith(".partial") and kept[0].name in err
    assert fake_runs.calls == 3
    assert main([*EXPERIMENT, str(out), "--resume"]) == 0
    assert fake_runs.calls == 3
    assert sorted(p.name for p in (tmp_path / "new").iterdir()) == ["out"]
    assert len(pd.read_parquet(out / "metrics.parquet")) == 3

    # without --resume a kept partial run is not reused
    with monkeypatch.context() as m:
        _fail_after(m, rp, "figure")
        assert main([*EXPERIMENT, str(out)]) == 2
    assert main([*EXPERIMENT, str(out)]) == 0
    assert fake_runs.calls == 9


SWEEP = ["sweep", "T1", "--repetitions", "2", "--no-progress", "--output"]


def test_a_failed_sweep_summary_leaves_the_previous_summary(tmp_path, fake_runs,
                                                            monkeypatch, capsys):
    out = tmp_path / "sw"
    assert main([*SWEEP, str(out)]) == 0
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    assert len(pd.read_parquet(out / "metrics.parquet")) == 6

    # the summary fails after the table of rows is written
    for args in ([], ["--resume"]):
        with monkeypatch.context() as m:
            _fail_after(m, rp, "level_table", ValueError("broken summary"))
            assert main([*SWEEP, str(out), *args]) == 2
        assert "broken summary" in capsys.readouterr().err
        assert _snapshot(out) == before

    # a resumed sweep reuses the published rows and replaces the summary
    calls = fake_runs.calls
    assert main([*SWEEP, str(out), "--resume"]) == 0
    assert fake_runs.calls == calls
    # one repetition fewer: the second repetition's rows go with the new summary
    assert main([*SWEEP[:3], "1", *SWEEP[4:], str(out)]) == 0
    after = _snapshot(out)
    assert not any("__r1" in name for name in after) and after["notes.txt"] == b"the user's"


def test_a_sweep_that_fails_before_its_first_row_leaves_no_folder(tmp_path, fake_runs):
    fake_runs.fail_at = 1
    assert main([*SWEEP, str(tmp_path / "sw")]) == 130  # Ctrl-C: one line, exit 130
    assert list(tmp_path.iterdir()) == []


def test_run_sweep_failing_before_its_first_row_leaves_no_folder(tmp_path):
    """The library's sweep (which writes where it is told, as it goes) too."""
    from hydrohex.experiments import Task, run_sweep

    class Interrupted(Executor):
        def submit(self, fn, /, *args, **kwargs):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep([Task("X", "a", 0, {"kind": "rig"})], tmp_path / "new" / "sw",
                  Interrupted(), progress=False)
    assert list(tmp_path.iterdir()) == []


REPRODUCE = ["reproduce", "--no-progress", "--output"]


def test_a_failed_reproduce_leaves_its_folder_as_it_was(tmp_path, fake_runs, monkeypatch,
                                                        capsys):
    monkeypatch.setattr(rp, "EXPERIMENTS", {"T1": _experiment("T1", ("a", "b")),
                                            "T2": _experiment("T2", ("x",))})
    out = tmp_path / "rep"
    assert main([*REPRODUCE, str(out)]) == 0
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    assert {"figures/T2.png", "report.md", "report.html", "runs/T2__x__r0.nc"} <= set(before)

    # report.md is written, then the HTML fails
    with monkeypatch.context() as m:
        m.setattr(rp, "_html", lambda *a: (_ for _ in ()).throw(OSError("disk full")))
        assert main([*REPRODUCE, str(out)]) == 2
    assert "disk full" in capsys.readouterr().err
    assert _snapshot(out) == before
    fake_runs.fail_at = fake_runs.calls + 2  # Ctrl-C in the second run
    assert main([*REPRODUCE, str(out)]) == 130  # Ctrl-C: one line, exit 130
    assert _snapshot(out) == before

    # without T2: its figure and runs leave with the old report
    fake_runs.fail_at = None
    monkeypatch.setattr(rp, "EXPERIMENTS", {"T1": _experiment("T1", ("a", "b"))})
    assert main([*REPRODUCE, str(out)]) == 0
    after = _snapshot(out)
    assert not any("T2" in name for name in after)
    assert "## T2" not in (out / "report.md").read_text()
    assert after["notes.txt"] == b"the user's"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]

    new = tmp_path / "new"
    with monkeypatch.context() as m:
        m.setattr(rp, "_html", lambda *a: (_ for _ in ()).throw(OSError("disk full")))
        assert main([*REPRODUCE, str(new)]) == 2
    assert not new.exists()


@pytest.fixture
def quick_analysis(monkeypatch):
    """analyze map and bode on stand-ins of the analysis (what they write is the point)."""
    from hydrohex.analysis import linear, mimo

    monkeypatch.setattr(mimo, "workspace_map", lambda srs, belief, poses, **kw:
                        np.full(len(poses), 0.9))
    monkeypatch.setattr(linear, "linearise", lambda scenario: None)
    monkeypatch.setattr(linear, "frequency_response", lambda lin, freqs, i, j:
                        1.0 / (1 + 1j * freqs / 200.0))


def _write_then_fail(monkeypatch, cls, name):
    """``cls.name`` writes a few bytes to its path, then fails (a full disk)."""
    def broken(self, path, *args, **kwargs):
        with open(path, "wb") as f:
            f.write(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(cls, name, broken)


def test_a_failed_analysis_leaves_its_folder_as_it_was(tmp_path, quick_analysis,
                                                       monkeypatch, capsys):
    import matplotlib.figure

    out = tmp_path / "analysis"
    for what in (["map", "--poses", "5"], ["bode"]):
        assert main(["analyze", *what, "--output", str(out)]) == 0
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    assert set(before) == {"notes.txt", "eigenvalue_map.csv", "eigenvalue_map.png",
                           "bode.png"} | {
        n for n in before if n.startswith(".")}
    for what, cls, name in ((["map", "--poses", "5"], pd.DataFrame, "to_csv"),
                            (["bode"], matplotlib.figure.Figure, "savefig")):
        with monkeypatch.context() as m:
            _write_then_fail(m, cls, name)
            assert main(["analyze", *what, "--output", str(out)]) == 2
            assert "disk full" in capsys.readouterr().err
            assert _snapshot(out) == before
            assert main(["analyze", *what, "--output", str(tmp_path / "new")]) == 2
            assert not (tmp_path / "new").exists()
    # one analysis does not remove another's file; a rerun replaces its own
    assert main(["analyze", "bode", "--line", "none", "--output", str(out)]) == 0
    assert main(["analyze", "map", "--poses", "7", "--output", str(out)]) == 0
    after = _snapshot(out)
    assert {"notes.txt", "bode.png", "bode_lines_none.png"} <= set(after)
    assert after["bode.png"] == before["bode.png"]
    assert len(pd.read_csv(out / "eigenvalue_map.csv")) == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["analysis"]


RUN = ["run", "--profile", "profile1", "--duration", "0.5", "--actuator", "force_source",
       "--no-progress", "--output"]


def test_a_failed_run_leaves_its_folder_as_it_was(tmp_path, monkeypatch, capsys):
    from hydrohex.report import figures

    out = tmp_path / "run"
    assert main([*RUN, str(out)]) == 0
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    assert {"run.nc", "run_feedforward_pd.nc", "metrics.csv"} <= set(before)
    # the figure of another run fails after the two datasets were written
    longer = [a.replace("0.5", "0.6") for a in RUN]
    with monkeypatch.context() as m:
        _fail_after(m, figures, "comparison_figure")
        assert main([*longer, str(out)]) == 2
        assert _snapshot(out) == before
        assert main([*longer, str(tmp_path / "new")]) == 2
        assert not (tmp_path / "new").exists()
    assert "disk full" in capsys.readouterr().err
    # the comparison's file of the earlier run leaves with it
    assert main([*RUN, str(out), "--compare-with", "none"]) == 0
    after = _snapshot(out)
    assert "run_feedforward_pd.nc" not in after and after["notes.txt"] == b"the user's"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


# ------------------------------------------------------------- the helper on its own

def _writes(text):
    return lambda path: path.write_text(text)


def _names(folder):
    return {n for n, data in _snapshot(folder).items() if data is not None and n[0] != "."}


def test_a_command_replaces_only_its_own_files(tmp_path):
    import json

    from hydrohex.output_folders import MANIFEST, publish

    out = tmp_path / "out"
    publish(out, "a", {"x.txt": _writes("a"), "sub/y.txt": _writes("a")})
    publish(out, "b", {"z.txt": _writes("b"), "x.txt": _writes("b")})  # b takes x over
    (out / "mine.txt").write_text("the user's")
    publish(out, "a", {"w.txt": _writes("a2")})  # a writes neither x nor sub/y again
    assert _names(out) == {"mine.txt", "w.txt", "x.txt", "z.txt"}  # sub/ went with y
    assert (out / "x.txt").read_text() == "b"
    assert json.loads((out / MANIFEST).read_text()) == {"a": ["w.txt"],
                                                        "b": ["x.txt", "z.txt"]}
    # a manifest edited to name a file outside the folder is not followed
    (tmp_path / "outside.txt").write_text("keep")
    (out / MANIFEST).write_text(json.dumps({"a": ["../outside.txt", str(tmp_path)]}))
    publish(out, "a", {"w.txt": _writes("a3")})
    assert (tmp_path / "outside.txt").read_text() == "keep"
    (out / MANIFEST).write_text("not json")  # unreadable: as if there were none
    publish(out, "b", {"z.txt": _writes("b2")})
    assert _names(out) == {"mine.txt", "w.txt", "x.txt", "z.txt"}
    with pytest.raises(ValueError, match="exists and is not a folder"):
        publish(out / "mine.txt", "a", {"w.txt": _writes("a")})


def test_ctrl_c_while_the_files_move_in_comes_after_they_all_moved(tmp_path):
    """Ctrl-C after the first file moved in: publish moves the rest, then raises
    KeyboardInterrupt. In a process of its own with the default Ctrl-C handler: in the
    suite's process the handling depended on what ~1900 earlier tests had left (it failed
    there at random; its children inherited SIGINT ignored)."""
    code = textwrap.dedent("""
        import os, signal, sys
        from pathlib import Path
        from hydrohex.output_folders import publish

        # Ctrl-C as an interactive process has it: the suite's process (this one's
        # parent) is at times found with SIGINT ignored, which a child inherits
        signal.signal(signal.SIGINT, signal.default_int_handler)
        out, real = Path(sys.argv[1]), os.replace

        def replace(src, dst):
            real(src, dst)
            if os.path.basename(dst) == "a.txt":
                os.kill(os.getpid(), signal.SIGINT)

        os.replace = replace
        try:
            publish(out, "c", {n: (lambda p, n=n: p.write_text(n)) for n in ("a.txt", "b.txt")})
        except KeyboardInterrupt:
            print("interrupted after", *sorted(p.name for p in out.iterdir()
                                               if not p.name.startswith(".")))
    """)
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "interrupted after a.txt b.txt"
    assert _names(out) == {"a.txt", "b.txt"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_staging_inside_a_folder_whose_parent_cannot_take_it(tmp_path, monkeypatch):
    """Parent not writable (or another file system): staged inside, hidden, removed."""
    from hydrohex.output_folders import publish

    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("the user's")
    before = _snapshot(out)
    monkeypatch.setattr(os, "access", lambda *args, **kwargs: False)

    staged = []

    def broken(path):
        staged.append(path.parent.parent)
        path.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        publish(out, "c", {"a.txt": _writes("1"), "b.txt": broken})
    assert staged == [out]
    assert _snapshot(out) == before
    publish(out, "c", {"a.txt": _writes("1")})
    assert _names(out) == {"a.txt", "mine.txt"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert not [p for p in out.iterdir() if "staging" in p.name]


#: the environment as the suite found it (earlier tests may leave variables set)
PRISTINE_ENV = dict(os.environ)


@pytest.mark.skipif(not hasattr(os, "killpg"), reason="process groups: POSIX")
def test_ctrl_c_ends_a_sweep_soon_and_leaves_its_folder_as_it_was(tmp_path):
    """A real Ctrl-C (SIGINT to the sweep's process group, its pool's workers included):
    the sweep ends after the runs in flight, not after every queued run (8000 here), its
    finished runs kept beside the output folder, the folder untouched."""
    out = tmp_path / "sw"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")
    before = _snapshot(out)
    def fresh_signals():  # a user's shell: default dispositions, whatever the suite set
        for s in (signal.SIGINT, signal.SIGTERM, signal.SIGCHLD):
            signal.signal(s, signal.SIG_DFL)

    proc = subprocess.Popen(
        [sys.executable, "-m", "hydrohex.cli", "sweep", "S4", "--repetitions", "2000",
         "--workers", "1", "--no-progress", "--output", str(out)],
        start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        env=PRISTINE_ENV, preexec_fn=fresh_signals)
    runs = tmp_path / ".sw.sweep-S4.partial" / "runs"
    deadline = time.monotonic() + 300
    while len(list(runs.glob("*.parquet"))) < 2:
        assert proc.poll() is None and time.monotonic() < deadline, "sweep ended too early"
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        err = proc.communicate(timeout=60)[1].decode()
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("the sweep went on after Ctrl-C")
    assert proc.returncode == 130 and "hydrohex: interrupted" in err
    assert f"the finished runs are kept in {runs.parent}" in err
    assert 2 <= len(list(runs.glob("*.parquet"))) < 8000
    assert _snapshot(out) == before
