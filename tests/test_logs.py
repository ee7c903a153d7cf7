"""Logging: the library's messages are records of the ``hydrohex`` logger (no prints),
``-v`` / ``-q`` / ``--log-file`` on the command line, progress lines when stderr is not a
terminal, and ``hydrohex list``."""

from __future__ import annotations

import ast
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hydrohex import logs
from hydrohex.cli import main

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "hydrohex"


def test_the_library_prints_nothing_itself():
    """Only the command line prints; a notice given an explicit stream writes to it."""
    offending = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "cli.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.Call):
                continue
            name = ast.unparse(node.func)
            target = next((ast.unparse(k.value) for k in node.keywords if k.arg == "file"),
                          None)
            if name == "print" and target in (None, "sys.stdout", "sys.stderr"):
                offending.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {name}")
            if name in ("sys.stdout.write", "sys.stderr.write"):
                offending.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {name}")
    assert offending == []


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def _lines(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == "hydrohex"]


def test_progress_without_a_terminal_is_a_line_every_tenth(caplog):
    caplog.set_level(logging.INFO, logger="hydrohex")
    clock = _Clock()
    with logs.Progress("simulating", 36.0, lambda d, t, f: f"{d:.1f} of {t:.1f} s",
                       live=False, clock=clock) as bar:
        for k in range(1, 73):  # 0.5 s simulated per second of wall time
            clock.now += 1.0
            bar.update(0.5 * k)
    lines = _lines(caplog)
    assert len(lines) == 10  # 10 %, 20 %, …, 100 %
    assert lines[0] == "simulating:  11 % (4.0 of 36.0 s), 8 s elapsed, about 1 min 04 s left"
    assert lines[4].startswith("simulating:  50 % (18.0 of 36.0 s), 36 s elapsed")
    assert lines[-1] == "simulating: 100 % (36.0 of 36.0 s), 1 min 12 s elapsed"


def test_progress_lines_are_spaced_and_a_quiet_job_still_reports(caplog):
    caplog.set_level(logging.INFO, logger="hydrohex")
    clock = _Clock()
    with logs.Progress("sweep", 100, lambda d, t, f: f"{d:.0f}/{t:.0f} runs, {f['failed']} "
                       "failed", live=False, clock=clock, failed=0) as bar:
        for _ in range(50):  # fast: 50 runs in 0.5 s, not 5 lines
            clock.now += 0.01
            bar.update(advance=1)
        assert _lines(caplog) == []
        clock.now += logs.HEARTBEAT_S - 1.0
        bar.tick()
        assert len(_lines(caplog)) == 1  # half done, at last 2 s since the start
        clock.now += logs.HEARTBEAT_S
        bar.tick()  # nothing done for 30 s: a line anyway
        assert _lines(caplog)[-1].startswith("sweep:  50 % (50/100 runs, 0 failed), 1 min")
        bar.update(100, failed=3)
        bar.update(100)
    lines = _lines(caplog)
    assert len(lines) == 3 and lines[-1].startswith("sweep: 100 % (100/100 runs, 3 failed)")


def test_a_simulation_reports_its_progress_through_the_log(caplog):
    from hydrohex import trajectories
    from hydrohex.simulation import Scenario, simulate

    caplog.set_level(logging.DEBUG, logger="hydrohex")
    simulate(Scenario(trajectory=trajectories.profile1(lead_in=False), duration_s=1.0),
             progress=True)
    messages = [r.getMessage() for r in caplog.records if r.name == "hydrohex.simulation.run"]
    assert any(m.startswith("simulating 1 s: the engine for force-source legs") for m in
               messages)
    assert messages[-1].startswith("simulating: 100 % (1.0 of 1.0 s simulated)")


CMD = [sys.executable, "-m", "hydrohex.cli"]
RUN = ["run", "--actuator", "force_source", "--profile", "profile1", "--duration", "2",
       "--compare-with", "none"]


def _cli(args, **kwargs):
    env = {**os.environ, "COLUMNS": "80"}
    return subprocess.run(CMD + args, capture_output=True, text=True, env=env, timeout=600,
                          **kwargs)


def test_piped_progress_verbosity_and_log_file(tmp_path):
    log_file = tmp_path / "run.log"
    res = _cli([*RUN, "--output", str(tmp_path / "a"), "--log-file", str(log_file)])
    assert res.returncode == 0, res.stderr
    assert "simulating: 100 % (2.0 of 2.0 s simulated)" in res.stderr  # piped: a line
    assert "simulating 2 s: the engine" not in res.stderr  # DEBUG: not without -v
    text = log_file.read_text()
    assert f"DEBUG   hydrohex: hydrohex {' '.join(RUN)}" in text
    assert "DEBUG   hydrohex.simulation.run: simulating 2 s: the engine for force-source" \
        in text
    assert "INFO    hydrohex.simulation.run: simulating: 100 %" in text

    quiet = _cli(["-q", *RUN, "--output", str(tmp_path / "b")])
    assert quiet.returncode == 0 and quiet.stderr == ""
    assert "max leg position error" in quiet.stdout  # the results still print
    verbose = _cli([*RUN, "-v", "--output", str(tmp_path / "c")])  # after the command too
    assert "simulating 2 s: the engine for force-source legs" in verbose.stderr


def test_log_file_errors_and_command_errors_in_the_log(tmp_path, capsys):
    res = _cli(["--log-file", str(tmp_path), "list"])  # no logging configured: one line
    assert res.returncode == 2
    assert res.stderr == f"hydrohex: error: --log-file {tmp_path}: is a folder\n"
    assert _cli(["--log-file", str(tmp_path / "no" / "such.log"), "list"]).stderr == (
        f"hydrohex: error: --log-file {tmp_path / 'no' / 'such.log'}: cannot be written "
        "(No such file or directory)\n")
    log_file = tmp_path / "err.log"
    assert main(["run", "--log-file", str(log_file), "--profile", "profile1", "--duration",
                 "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "duration_s = -1.0: must be a positive number" in err
    assert "ERROR   hydrohex: hydrohex: error: scenario: duration_s = -1.0: must be a " \
        "positive number (exit code 2)" in log_file.read_text()
    assert not logging.getLogger("hydrohex").handlers  # removed when the command ends


def test_a_library_warning_shows_on_the_cli_and_in_the_file(tmp_path, capsys):
    from hydrohex import logs as module

    remove = module.configure(logging.WARNING, tmp_path / "w.log")
    try:
        logging.getLogger("hydrohex.experiments.sweep").warning("resume: %d stored", 2)
        logging.getLogger("hydrohex.simulation.run").info("not at -q")
    finally:
        remove()
    assert capsys.readouterr().err == "hydrohex: warning: resume: 2 stored\n"
    text = (tmp_path / "w.log").read_text()
    assert "WARNING hydrohex.experiments.sweep: resume: 2 stored" in text
    assert "INFO    hydrohex.simulation.run: not at -q" in text


def test_list_experiments_blocks_and_profiles(capsys):
    from hydrohex import blocks, trajectories
    from hydrohex.experiments import EXPERIMENTS, FAULT_EXPERIMENTS

    assert main(["list", "experiments"]) == 0
    out = capsys.readouterr().out
    flat = " ".join(out.split())
    for key, e in {**EXPERIMENTS, **FAULT_EXPERIMENTS}.items():
        assert f"{key} {e.title} ({e.section})" in flat
    assert main(["list", "blocks"]) == 0
    out = capsys.readouterr().out
    flat = " ".join(out.split())
    for kind in blocks.kinds():
        assert f"\n  {kind}\n" in out
        for name in blocks.names(kind):
            assert f"{name} {' '.join(blocks.resolve(kind, name).description.split())}" \
                in flat
    assert "legless the platform alone" in flat
    assert main(["list", "profiles"]) == 0
    out = capsys.readouterr().out
    flat = " ".join(out.split())
    for name in trajectories.PROFILES:
        assert f"\n  {name} " in out
    assert "options: amplitude_m=0.2, period_s=5," in flat and "lead_in=true" in flat
    assert main(["list"]) == 0
    everything = capsys.readouterr().out
    assert max(map(len, everything.splitlines())) <= 80
    assert everything.count("\n\n") == 2  # three parts
    with pytest.raises(SystemExit) as exit_:
        main(["list", "valves"])
    assert exit_.value.code == 2
    assert "invalid choice: 'valves'" in capsys.readouterr().err
