"""Bad sweep folders and tasks: an output that is a file, rows that are truncated, copied
or stale, a metrics table that cannot be written, a task with bad settings, two levels
under one id. Each is refused naming the path, the key or the levels — or, for a row that
cannot be trusted, run again and said so. The tasks are eigenvalue runs (no simulation) on
a thread pool, so the whole file takes a second or two."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pandas as pd
import pytest

from hydrohex.experiments import Experiment, Task, run_sweep, tasks_of


def _tasks(*overrides: dict) -> list[Task]:
    return [Task("X", f"level {i}", 0, {"kind": "mimo", **o}) for i, o in enumerate(overrides)]


TASKS = _tasks({"mass_belief_scale": 0.7}, {"mass_belief_scale": 1.5})


def _sweep(out, tasks=TASKS, resume=False):
    with ThreadPoolExecutor(2) as pool:
        return run_sweep(tasks, out, pool, resume=resume, progress=False)


def test_an_output_that_is_a_file_is_named(tmp_path):
    out = tmp_path / "sweep"
    out.write_text("a file")
    with pytest.raises(OSError) as err:
        _sweep(out)
    assert str(out) in str(err.value)


def test_a_runs_entry_that_is_a_file_is_named(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "runs").write_text("a file")
    with pytest.raises(OSError) as err:
        _sweep(out)
    assert "runs" in str(err.value)


def test_a_metrics_table_that_is_a_folder_is_named(tmp_path):
    out = tmp_path / "sweep"
    (out / "metrics.parquet").mkdir(parents=True)
    with pytest.raises(OSError) as err:
        _sweep(out)
    assert "metrics.parquet" in str(err.value)


@pytest.mark.parametrize(("settings", "names"), [
    ({"mass_belief_scale": 100.0}, ("mass_belief_scale = 100.0: outside the plausible",)),
    ({"cog_belief_offset_x_m": 1e9}, ("cog_belief_offset_x_m",)),
    ({"mass_belief_scale": "big"}, ("mass_belief_scale = 'big': must be a positive number",)),
    ({"bogus": 1}, ("unknown key 'bogus'",)),
    ({"kind": "lab"}, ("kind = 'lab': unknown; valid: engine, rig, mimo",)),
    ({"kind": "rig", "period_s": 0.1}, ("period_s = 0.1: too long",)),
    ({"kind": "rig", "duration_s": 1e-6}, ("duration_s = 1e-06: shorter than one period_s",)),
    ({"kind": "rig", "alpha": 1e6}, ("alpha = 1000000.0: outside",)),
])
def test_a_task_with_bad_settings_is_a_failed_row_naming_the_key(tmp_path, settings, names):
    """A sweep never stops for one bad run: its row says what was wrong with it."""
    table = _sweep(tmp_path / "sweep", [*TASKS[:1], Task("X", "bad", 0,
                                                         {"kind": "mimo", **settings})])
    bad = table.set_index("level").loc["bad"]
    assert bad["status"] == "failed"
    for name in names:
        assert name in bad["error"], bad["error"]
    assert table.set_index("level").loc["level 0", "status"] == "ok"


def _first_row(out):
    return out / "runs" / f"{TASKS[0].run_id}.parquet"


def _truncate(out):
    row = _first_row(out)
    row.write_bytes(row.read_bytes()[:40])


def _random(out):
    _first_row(out).write_bytes(b"\x00\x01garbage" * 10)


def _empty(out):
    _first_row(out).write_bytes(b"")


def _copied(out):
    """The second run's row under the first one's name."""
    runs = out / "runs"
    _first_row(out).write_bytes((runs / f"{TASKS[1].run_id}.parquet").read_bytes())


def _stale(out):
    row = pd.read_parquet(_first_row(out))
    row["digest"] = "0" * 20
    row.to_parquet(_first_row(out), index=False)


@pytest.mark.parametrize(("damage", "why"), [(_truncate, "1 unreadable"),
                                             (_random, "1 unreadable"),
                                             (_empty, "1 unreadable"),
                                             (_copied, "1 unreadable"),
                                             (_stale, "1 stored run(s) written for other")])
def test_a_resumed_sweep_reruns_a_row_it_cannot_trust_and_says_so(tmp_path, caplog, damage,
                                                                  why):
    out = tmp_path / "sweep"
    first = _sweep(out)
    damage(out)
    caplog.clear()
    again = _sweep(out, resume=True)
    assert why in caplog.text  # a warning of the hydrohex logger
    assert sorted(again["run_id"]) == sorted(first["run_id"])
    pd.testing.assert_series_equal(again.sort_values("run_id")["eigenvalue_min"].reset_index(
        drop=True), first.sort_values("run_id")["eigenvalue_min"].reset_index(drop=True))


def test_two_levels_under_one_id_are_named_when_the_tasks_are_made():
    e = Experiment("X", "clash", "§0", {"kind": "mimo"},
                   {"mass 30 %": {"mass_belief_scale": 1.3},
                    "mass 30 %!": {"mass_belief_scale": 0.7}}, ())
    with pytest.raises(ValueError, match=r"levels 'mass 30 %' and 'mass 30 %!' would be "
                                         "stored under one run id"):
        tasks_of([e])
