"""``hydrohex reproduce --quick``: the whole report, every experiment, verdicts computed."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pandas as pd

from hydrohex.experiments import EXPERIMENTS
from hydrohex.report import reproduce as rp


def test_quick_reproduce_covers_every_experiment_with_computed_verdicts(tmp_path):
    start = time.perf_counter()
    summary = rp.reproduce(tmp_path, quick=True, workers=2, progress=False)
    minutes = (time.perf_counter() - start) / 60
    assert minutes < 10  # the budget on 2 cores (measured: about 1.5 min)

    md = (tmp_path / "report.md").read_text()
    html = (tmp_path / "report.html").read_text()
    for key, e in EXPERIMENTS.items():
        assert f"## {key}: {e.title}" in md
        assert f"<h2 id='{key}'>{key}:" in html and f"<a href='#{key}'>{key}</a>" in html
    assert "data:image/png;base64," in html  # self-contained
    # the first line says how many hold and which experiments miss, as the table does
    score = rp.scorecard(summary)
    assert md.splitlines()[2] == f"**{score}**"
    counts = rp.summary_counts(summary)
    assert score.startswith(f"{counts['yes']} of {len(summary)} findings reproduced; not: ")
    rows = [line for line in md.splitlines() if re.match(r"\| \[[MFOS]\d\]\(#", line)]
    assert len(rows) == sum(len(e.findings) for e in EXPERIMENTS.values()) == len(summary)

    # every verdict is the finding's criterion on the written metrics, recomputed here
    table = pd.read_parquet(tmp_path / "metrics.parquet")
    recomputed = [v for e in EXPERIMENTS.values()
                  for v in rp.verdicts(e, rp.level_table(table, e))]
    assert [v["holds"] for v in recomputed] == [v["holds"] for v in summary]
    assert all(v["holds"] is not None for v in summary)  # every finding measured
    # the findings our model does not share, each explained in the README: a change of
    # physics or control that flips any verdict shows here
    differ = {(v["experiment"], v["thesis"][:20]) for v in summary if not v["holds"]}
    assert differ == {("F6", "INDI equivalent to n"), ("F8", "INDI's RMS about 0.0"),
                      ("F8", "ρ = max|e|/max|q̇|: "), ("O1", "max z error 0.88 mm "),
                      ("O3", "dual INDI 0.42 mm no")}

    # the reproduction's metrics to 1e-9 relative, as the golden file has them (sensor
    # quantisation would turn any last-bit change into another noise draw). It was the
    # engine before the open-blocks redesign (main at 0564b74); issue 15 moved it on
    # purpose: x_m sampled with P_L, nominal beliefs with the lines' oil, the chapters'
    # K_p presets, S5 of one model (its legless view in columns of its own); then the
    # machine's own error sources (estimated jack velocity, lap scatter, friction), the
    # port width for 1 m/s with the laps, F8/F9 on the identified Φ_n, Chapter 5's 3970 kg;
    # and ρ left undefined (empty) for O5's two holds, where it was the error over q̇'s noise
    golden = pd.read_csv(GOLDEN).set_index("run_id").sort_index()
    ours = table.set_index("run_id").sort_index()
    assert list(ours.index) == list(golden.index)
    assert (ours.status == golden.status).all()
    for column in golden.columns.drop(["experiment", "level", "repetition", "status"]):
        np.testing.assert_allclose(ours[column].astype(float), golden[column].astype(float),
                                   rtol=1e-9, atol=0, err_msg=column)


GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden_quick_metrics.csv"


def test_a_bar_in_a_finding_does_not_break_the_markdown_row():
    from hydrohex.report.reproduce import _markdown

    verdict = {"experiment": "F8", "thesis": "ρ", "source": "ρ = max|e|/max|q̇|",
               "ours": "|x|", "criterion": "c", "holds": True}
    row = _markdown([], [verdict], True, 1.0).splitlines()[-1]
    assert row.replace("\\|", "").count("|") == 6  # five cells


def test_the_scorecard_names_each_missed_experiment_once_with_its_count():
    summary = [{"experiment": k, "holds": h} for k, h in
               (("F1", True), ("F8", False), ("F8", False), ("O1", False), ("S5", None))]
    assert rp.scorecard(summary) == ("1 of 5 findings reproduced; not: F8 (2), O1; "
                                       "1 not measured.")
    assert rp.scorecard(summary[:1], rp.BEYOND) == "1 of 1 claims hold."
    assert "not: <F8> (2), <O1>;" in rp.scorecard(summary, key=lambda k: f"<{k}>")
