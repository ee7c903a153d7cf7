"""``hydrohex reproduce``: every experiment of the thesis, its figures, and the verdicts.

Runs the tasks of every experiment (:mod:`hydrohex.experiments`) as one sweep, then writes
``report.md`` and a self-contained ``report.html`` (figures inlined) with, per experiment,
the metrics of every level, a figure where the thesis has one, and the table "thesis's
figure | our figure | same finding?". Every verdict is a finding's criterion evaluated on
the measured metrics. The folder is written all or nothing (:func:`reproduce`).
"""

from __future__ import annotations

import base64
import html
import re
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from hydrohex.experiments import EXPERIMENTS, Experiment, read_table, run_sweep, tasks_of
from hydrohex.experiments.sweep import staging, task_files, with_settings
from hydrohex.report.units import readable


def setting_columns(rows: pd.DataFrame) -> list[str]:
    """The columns of a sweep's rows that are settings (the swept values,
    :func:`hydrohex.experiments.sweep.swept_settings`), not metrics."""
    from hydrohex.experiments.runs import SETTINGS

    return [c for c in rows.columns if c in SETTINGS or c.startswith("setting_")]


def level_table(rows: pd.DataFrame, experiment: Experiment) -> pd.DataFrame:
    """One row per level: the settings that differ between the levels (when the rows carry
    them, as :func:`~hydrohex.experiments.read_table` with the tasks gives them), the mean
    of every metric over its repetitions, and ``status`` (``ok``, or the first error of a
    failed repetition)."""
    rows = rows[rows.experiment == experiment.key]
    order = [lv for lv in experiment.levels if lv in set(rows.level)]
    from hydrohex.analysis import health

    details = [] if experiment.health else [c for c in health.COLUMNS
                                             if c != "health_warnings"]
    settings = setting_columns(rows)
    numeric = rows.drop(columns=["experiment", "repetition", "run_id", "status", "error",
                                 "pid", "wall_s", "digest", "signals", *details, *settings],
                        errors="ignore")
    table = numeric.groupby("level").mean(numeric_only=True).reindex(order)
    table = table.dropna(axis=1, how="all")  # metrics this experiment's runs do not make
    swept = rows.groupby("level")[settings].first().reindex(order).dropna(axis=1, how="all")
    status = rows.groupby("level").apply(
        lambda g: "ok" if (g.status == "ok").all() else g.error[g.status != "ok"].iloc[0],
        include_groups=False)
    table["status"] = status.reindex(order)
    if experiment.health and "supervisor_reason" in rows:
        table["supervisor_reason"] = rows.groupby("level").supervisor_reason.first()
    if experiment.columns:
        table = table[[c for c in experiment.columns if c in table.columns]]
    return pd.concat([swept, table], axis=1)


def health_warnings(rows: pd.DataFrame, experiment: Experiment) -> list[str]:
    """The health warnings of an experiment's runs, "level (repetition r): warning"."""
    rows = rows[rows.experiment == experiment.key]
    if "health_warning_text" not in rows:
        return []
    out = []
    for _, row in rows.iterrows():
        if isinstance(row.health_warning_text, str) and row.health_warning_text:
            out += [f"{row.level} (repetition {row.repetition}): {w}"
                    for w in row.health_warning_text.split("\n")]
    return out


def verdicts(experiment: Experiment, table: pd.DataFrame) -> list[dict]:
    """Each finding with our figure and whether it holds (or why it could not be judged)."""
    out = []
    for f in experiment.findings:
        try:
            ours, holds = f.ours(table), bool(f.holds(table))
        except (KeyError, ValueError, TypeError, ZeroDivisionError) as exc:
            ours, holds = f"not measured ({type(exc).__name__}: {exc})", None
        out.append({"experiment": experiment.key, "thesis": f.thesis,
                    "criterion": f.criterion, "ours": ours, "holds": holds,
                    "source": f.source})
    return out


def _datasets(experiment: Experiment, out_dir: Path) -> dict:
    """The signals of each level's first repetition that the folder holds."""
    import xarray as xr

    from hydrohex.experiments.sweep import Task

    out = {}
    for level in experiment.levels:
        path = out_dir / "runs" / f"{Task(experiment.key, level, 0, {}).run_id}.nc"
        if path.exists():
            out[level] = xr.load_dataset(path)
    return out


def _saved(fig, out_dir: Path, name: str) -> Path:
    from hydrohex.report.experiment_figures import save

    path = out_dir / "figures" / name
    path.parent.mkdir(exist_ok=True)
    save(fig, path)
    return path


def figure(experiment: Experiment, out_dir: Path, machine=None) -> Path | None:
    """The experiment's figure, ``figures/KEY.png``: its signal over time for every level
    (repetition 0, :func:`hydrohex.report.experiment_figures.time_series`), or S4's and
    S5's analysis (:func:`hydrohex.report.analysis_figures.for_experiment`, of ``machine``:
    default the SRS); None if it has none or no run of it is in ``out_dir``."""
    from hydrohex.report import analysis_figures, experiment_figures

    if experiment.figure is None:
        return None
    if experiment.figure in analysis_figures.ANALYSES:
        fig = analysis_figures.for_experiment(experiment, machine)
    else:
        datasets = _datasets(experiment, out_dir)
        if not datasets:
            return None
        fig = experiment_figures.time_series(experiment, datasets)
    return _saved(fig, out_dir, f"{experiment.key}.png")


def summary_figure(experiment: Experiment, table: pd.DataFrame, out_dir: Path) -> Path | None:
    """``figures/KEY_metrics.png``: the metrics its findings judge against the level
    (:func:`hydrohex.report.experiment_figures.summary`); None without them."""
    from hydrohex.report.experiment_figures import summary

    fig = summary(experiment, table)
    return None if fig is None else _saved(fig, out_dir, f"{experiment.key}_metrics.png")


def figures(experiment: Experiment, table: pd.DataFrame, out_dir: Path,
            machine=None) -> list[Path]:
    """The experiment's figures: :func:`figure` and :func:`summary_figure`, those it has."""
    return [p for p in (figure(experiment, out_dir, machine),
                        summary_figure(experiment, table, out_dir)) if p is not None]


@dataclass(frozen=True)
class Wording:
    """The words of a report: its title, the headers of the claim and verdict columns, and
    the line under an experiment that corresponds to no figure of the thesis."""

    title: str = "hydrohex: the thesis reproduced"
    claim: str = "the thesis says (and where)"
    verdict: str = "same finding?"
    no_figure: str = "The thesis states this result in its text (no figure); ours: the " \
                     "figures below."
    held: str = "findings reproduced"


#: ``hydrohex reproduce``'s words, and ``hydrohex beyond``'s (this project's claims)
THESIS = Wording()
BEYOND = Wording("hydrohex: beyond the thesis", "claim (and what it rests on)", "holds?",
                 "This project's claims, beyond the thesis; the figures below.",
                 "claims hold")


def scorecard(summary: list[dict], wording: Wording = THESIS, key=str) -> str:
    """The report's first line: how many findings hold, and the experiments of those that
    do not, each once with the number it misses ("F8 (2)"), written by ``key`` (a link)."""
    counts = summary_counts(summary)
    missed = Counter(v["experiment"] for v in summary if v["holds"] is False)
    text = f"{counts['yes']} of {len(summary)} {wording.held}"
    if missed:
        text += "; not: " + ", ".join(key(k) + (f" ({n})" if n > 1 else "")
                                      for k, n in missed.items())
    if counts["not measured"]:
        text += f"; {counts['not measured']} not measured"
    return text + "."


def _thesis_line(e: Experiment, wording: Wording = THESIS) -> str:
    """Which figure of the thesis the experiment's corresponds to."""
    return (f"Thesis {e.thesis_figure}; ours: the figures below." if e.thesis_figure else
            wording.no_figure)


def verdict_text(v) -> str:
    """yes / no / not measured for a finding's ``holds``."""
    return {True: "yes", False: "no", None: "not measured"}[v]


def _cited(v: dict) -> str:
    """The thesis's figure with the sentence its criterion tests."""
    return f"{v['thesis']} — {v['source']}" if v.get("source") else v["thesis"]


def _markdown(sections, summary, quick, minutes, wording: Wording = THESIS) -> str:
    score = scorecard(summary, wording)
    lines = [f"# {wording.title}", "", f"**{score}**", "",
             "Experiments: " + " · ".join(f"[{e.key}](#{e.key})" for e, *_ in sections), "",
             f"{'Quick run (shorter runs, fewer levels)' if quick else 'Full run'}, "
             f"{minutes:.1f} min. Every verdict is the stated criterion evaluated on the "
             "metrics below.", "", f"| experiment | {wording.claim} | our figure | criterion "
             f"| {wording.verdict} |", "|---|---|---|---|---|"]
    def cell(text) -> str:  # a "|" in a cell (|e|, |q̇|) would end it
        return str(text).replace("|", "\\|")

    lines += [f"| [{v['experiment']}](#{v['experiment']}) | {cell(_cited(v))} | "
              f"{cell(v['ours'])} | {cell(v['criterion'])} | {verdict_text(v['holds'])} |"
              for v in summary]
    for e, table, figs, warns in sections:
        lines += ["", f'<a id="{e.key}"></a>', "", f"## {e.key}: {e.title} ({e.section})", "",
                  _thesis_line(e, wording), "",
                  readable(table).to_markdown() if len(table) else "(no runs)"]
        if warns:
            lines += ["", "Run health:", ""] + [f"- {w}" for w in warns]
        lines += ["", " ".join(f"![{e.key}](figures/{fig.name})" for fig in figs)] if figs \
            else []
    return "\n".join(lines) + "\n"


def _html(sections, summary, quick, minutes, wording: Wording = THESIS) -> str:
    def cell(x):
        return f"<td>{html.escape(str(x))}</td>"

    def link(key):
        return f"<a href='#{html.escape(key)}'>{html.escape(key)}</a>"

    def row(v):
        text = verdict_text(v["holds"])
        return (f"<tr><td>{link(v['experiment'])}</td>{cell(_cited(v))}{cell(v['ours'])}"
                f"{cell(v['criterion'])}<td class='{text.replace(' ', '-')}'>{text}</td></tr>")

    score = scorecard(summary, wording, link)  # the missed experiments linked
    rows = "".join(row(v) for v in summary)
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "experiment", wording.claim, "our figure", "criterion", wording.verdict))
    contents = " · ".join(link(e.key) for e, *_ in sections)
    body = [f"<h1>{html.escape(wording.title)}</h1><p class='score'>{score}</p>"
            f"<p>Experiments: {contents}</p><p>{'Quick' if quick else 'Full'} run, "
            f"{minutes:.1f} min. Every verdict is the stated criterion evaluated on the "
            f"metrics.</p><table><tr>{head}</tr>{rows}</table>"]
    for e, table, figs, warns in sections:
        body.append(f"<h2 id='{html.escape(e.key)}'>{e.key}: {html.escape(e.title)} "
                    f"({e.section})</h2><p>{html.escape(_thesis_line(e, wording))}</p>")
        if len(table):
            levels = readable(table).reset_index().to_html(classes="levels", border=0,
                                                            index=False)
            # a long text cell (a level's name, its settings) wraps; numbers do not
            levels = re.sub(r"<td>([^<]{25,})</td>", r"<td class='text'>\1</td>", levels)
            body.append(f"<div class='table'>{levels}</div>")
        if warns:
            body.append("<p>Run health:</p><ul>" + "".join(
                f"<li>{html.escape(w)}</li>" for w in warns) + "</ul>")
        if figs:
            body.append("<div class='figures'>" + "".join(
                f"<img alt='{e.key}: {fig.stem}' src='data:image/png;base64,"
                f"{base64.b64encode(fig.read_bytes()).decode()}'>" for fig in figs) + "</div>")
    style = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:0 1em}"
             "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;"
             "padding:3px 5px}.table{overflow-x:auto;max-width:100%}"
             "table.levels{font-size:11px}table.levels td{text-align:right;"
             "white-space:nowrap}table.levels td.text{white-space:normal;text-align:left;"
             "min-width:12em;max-width:22em;overflow-wrap:anywhere}"
             "table.levels th{max-width:9em;white-space:normal}"
             ".yes{background:#d4f4d4}.no{background:#f8d0d0}.score{font-size:1.2em;"
             "font-weight:bold}"
             ".figures img{max-width:100%;display:block;margin:0.5em 0}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>"
            f"{html.escape(wording.title)}</title><style>{style}</style></head><body>"
            f"{''.join(body)}</body></html>\n")


#: the files of a report folder written before the folder's manifest
LEGACY = ("runs/*.parquet", "runs/*.nc", "figures/*.png", "metrics.parquet", "report.md",
          "report.html")


def reproduce(out_dir: str | Path, *, quick: bool = False, keys=None, executor=None,
              workers: int | None = None, resume: bool = False,
              progress: bool = True, settings: dict | None = None,
              registry: dict | None = None, wording: Wording = THESIS,
              command: str = "reproduce") -> list[dict]:
    """Run the experiments ``keys`` of ``registry`` (default: all of the thesis's,
    :data:`~hydrohex.experiments.EXPERIMENTS`), write the reports; returns the verdicts.

    ``out_dir`` is written all or nothing (:mod:`hydrohex.output_folders`): the runs, the
    table, the figures and the reports are published together once all are written,
    replacing the earlier report's files (those of experiments no longer run included); a
    failure leaves the folder as it was, the finished runs kept beside it for ``resume``.
    ``settings`` are added to every run's (``params``, ``params_set``: another machine).
    ``wording`` gives the reports' title and headers; ``command`` names the folder's writer
    in its manifest."""
    registry = EXPERIMENTS if registry is None else registry
    experiments = [registry[k] for k in (keys or registry)]
    tasks = with_settings(tasks_of(experiments, quick), settings or {})
    from hydrohex.experiments.runs import machine_of

    machine = machine_of(settings or {})  # S5's figure is of the machine the runs are of
    start = time.perf_counter()
    with staging(out_dir, command, tasks, resume=resume, legacy=LEGACY) as stage:
        out = stage.path
        run_sweep(tasks, out, executor, workers=workers, resume=resume, progress=progress)
        rows = read_table(out, tasks)
        sections, summary = [], []
        for e in experiments:
            table = level_table(rows, e)
            sections.append((e, table, figures(e, table, out, machine),
                             health_warnings(rows, e)))
            summary += verdicts(e, table)
        minutes = (time.perf_counter() - start) / 60
        (out / "report.md").write_text(_markdown(sections, summary, quick, minutes, wording))
        (out / "report.html").write_text(_html(sections, summary, quick, minutes, wording))
        stage.publish([*task_files(tasks, out), "metrics.parquet", "report.md", "report.html",
                       *(f"figures/{fig.name}" for _, _, figs, _ in sections
                         for fig in figs)])
    return summary


def summary_counts(summary: list[dict]) -> dict:
    """How many findings hold, do not hold, or could not be measured."""
    values = np.array([verdict_text(v["holds"]) for v in summary])
    return {k: int((values == k).sum()) for k in ("yes", "no", "not measured")}
