"""The experiment and sweep tables of the console: 80 columns, readable units, the spread
in the means' row order, and the swept settings as columns of the sweep's results."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrohex.experiments import EXPERIMENTS, FAULT_EXPERIMENTS, Task, tasks_of
from hydrohex.experiments.sweep import read_table, run_sweep, swept_settings
from hydrohex.report import console as text
from hydrohex.report import reproduce as rp

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden_quick_metrics.csv"


@pytest.fixture(scope="module")
def quick_rows():
    """Every quick run's metrics (the golden file), with a long error on the failed run."""
    rows = pd.read_csv(GOLDEN)
    rows["error"] = ["" if s == "ok" else "SimulationError: simulation diverged at t = "
                     "1.2340 s: the platform's velocity is not finite (run_chunk) " * 2
                     for s in rows.status]
    return rows


@pytest.mark.parametrize("key", sorted(EXPERIMENTS))
def test_every_experiments_table_fits_80_columns_with_its_findings_metrics(quick_rows, key):
    e = EXPERIMENTS[key]
    table = rp.level_table(quick_rows, e)
    columns = text.columns_for(table, e)
    out = text.render(table, columns)
    lines = out.splitlines()
    assert max(map(len, lines)) <= 80, out
    assert len(lines) >= 2 + len(table)  # the header's two lines, a line per level
    for level in table.index:
        assert any(line.startswith(level[:30]) for line in lines[2:]), level
    read = [m for m in text.finding_metrics(e) if m in table and table[m].notna().any()]
    assert read and read[0] in columns  # what the thesis's finding is judged on, first
    assert len(columns) >= min(3, len(text.columns_for(table, e, width=1000)))


def test_units_are_the_readable_ones(quick_rows):
    e = EXPERIMENTS["F6"]
    table = rp.level_table(quick_rows, e)
    columns = text.columns_for(table, e)
    lines = text.render(table, columns).splitlines()
    assert columns[0] == "force_error_rms"
    assert lines[0].split()[:4] == ["level", "F", "err", "RMS"]
    assert "% A_p P_s" in lines[1] and "mm" in lines[1]
    row = next(line for line in lines if line.startswith("CdP Φ_n ×1.5"))
    values = row[len("CdP Φ_n ×1.5"):].split()
    assert values[0] == f"{100 * table.loc['CdP Φ_n ×1.5', 'force_error_rms']:.3g}"  # %
    k = columns.index("leg_error_max_m")
    assert values[k] == f"{1e3 * table.loc['CdP Φ_n ×1.5', 'leg_error_max_m']:.3g}"  # mm
    assert values[-1] == "ok"


def test_a_failed_level_says_so_and_its_error_follows_in_one_line(quick_rows):
    e = EXPERIMENTS["S5"]
    out = text.render(rp.level_table(quick_rows, e), text.columns_for(
        rp.level_table(quick_rows, e), e))
    lines = out.splitlines()
    assert next(ln for ln in lines if ln.startswith("smallest λ 0.45")).endswith("failed")
    assert lines[-1].startswith("  smallest λ 0.45: SimulationError: simulation diverged")
    assert len(lines[-1]) == 80 and lines[-1].endswith("…")


def test_the_fault_catalogues_long_levels_and_own_columns_fit():
    e = FAULT_EXPERIMENTS["FI"]
    rng = np.random.default_rng(1)
    rows = pd.DataFrame([{"experiment": "FI", "level": lv, "repetition": 0, "run_id": lv,
                          "status": "ok", "error": "", "leg_error_max_m": rng.uniform(0, 0.1),
                          "health_warnings": 2, "end_stop_impact_m_s": rng.uniform(-1, 0),
                          "cavitation_count": 1234.0, "valve_saturation_share_max": 0.42,
                          "limit_cycle_amplitude": 0.27, "supervisor_trip_s": 2.263,
                          "supervisor_reason": "supply below half its nominal"}
                         for lv in e.levels])
    table = rp.level_table(rows, e)
    columns = text.columns_for(table, e)
    out = text.render(table, columns)
    assert max(map(len, out.splitlines())) <= 80, out
    assert columns[0] == "leg_error_max_m"  # the experiment's own columns, in its order
    assert set(columns) <= set(e.columns)
    long = "length sensor dropout | indi | safety"  # a long level, shortened
    assert long[:text.LEVEL_WIDTH - 1] + "…" in out and long not in out


def test_the_spread_has_the_means_rows_and_columns(quick_rows):
    e = EXPERIMENTS["O3"]
    rows = pd.concat([quick_rows.assign(repetition=r, z_error_rms_m=quick_rows.z_error_rms_m
                                        * (1 + 0.1 * r)) for r in range(3)])
    table = rp.level_table(rows, e)
    spread = text.spread_table(rows, e, table.index)
    assert list(spread.index) == list(table.index) == list(e.levels)  # not alphabetical
    columns = text.columns_for(table, e)
    lines = text.render(spread, columns, status=False).splitlines()
    assert lines[0].split()[:4] == text.render(table, columns).splitlines()[0].split()[:4]
    assert [ln.split("  ")[0] for ln in lines[2:]] == list(table.index)
    k = columns.index("z_error_rms_m")
    level = "feedforward + PD, mass +50 %"
    expected = np.std(rows[(rows.experiment == "O3") & (rows.level == level)].z_error_rms_m,
                      ddof=1)
    row = next(ln for ln in lines if ln.startswith(level))
    assert row[len(level):].split()[k] == f"{1e3 * expected:.3g}"


def test_the_swept_settings_are_columns_of_the_results():
    tasks = tasks_of([EXPERIMENTS["F6"], EXPERIMENTS["F4"], EXPERIMENTS["S5"]], quick=True)
    swept = swept_settings(tasks)
    f6 = swept.loc[[t.run_id for t in tasks if t.experiment == "F6"]]
    assert list(f6.dropna(axis=1, how="all").columns) == ["inner_controller",
                                                         "flow_belief_scale"]
    assert f6.loc["F6__CdP_n_1.5__r0", "flow_belief_scale"] == 1.5
    assert f6.loc["F6__CdP_n_1.5__r0", "inner_controller"] == "cdp"
    f4 = swept.loc[[t.run_id for t in tasks if t.experiment == "F4"]].dropna(axis=1,
                                                                              how="all")
    # a level that leaves the setting out has the Scenario's default, 2e-4 s
    assert f4.inner_period_s.tolist() == [2e-4, 4e-4, 1e-3, 2e-3, 2e-4]
    s5 = swept.loc[[t.run_id for t in tasks if t.experiment == "S5"]]
    assert s5.loc["S5__smallest_0.45__r0", "outer_filter_hz"] == "none"  # H_r off
    assert s5.loc["S5__smallest_0.45__r0", "profile_kwargs"] == '{"lead_in": false}'
    assert pd.isna(s5.loc["S5__mass_-30__r0", "outer_smallest_eigenvalue"])


def test_a_sweeps_table_and_level_table_carry_the_swept_values(tmp_path):
    rig = {"kind": "rig", "duration_s": 0.1, "valve": "ideal", "inner_controller": "indi"}
    tasks = [Task("X", f"α {a}", r, {**rig, "alpha": a, "seed": r})
             for a in (0.8, 1.2) for r in range(2)]
    rows = run_sweep(tasks, tmp_path, workers=1, progress=False)
    assert (rows.status == "ok").all()
    written = pd.read_parquet(tmp_path / "metrics.parquet")
    assert sorted(written.alpha) == [0.8, 0.8, 1.2, 1.2]
    assert "seed" not in written  # differs between the repetitions, not the levels
    assert read_table(tmp_path).columns.difference(written.columns).empty
    e = EXPERIMENTS["S4"].__class__(key="X", title="", section="", base=rig,
                                    levels={"α 1.2": {}, "α 0.8": {}}, findings=())
    table = rp.level_table(written, e)
    assert list(table.index) == ["α 1.2", "α 0.8"]
    assert table.columns[0] == "alpha" and table.alpha.tolist() == [1.2, 0.8]
