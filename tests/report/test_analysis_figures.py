"""The analysis figures (Bode, SISO INDI, eigenvalues, workspace map) and the report's
tables in readable units."""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from hydrohex.experiments import EXPERIMENTS
from hydrohex.report import analysis_figures as af
from hydrohex.report import reproduce as rp
from hydrohex.report.units import readable


def legend_is_outside(fig, legend) -> bool:
    fig.canvas.draw()  # parses the mathtext too
    renderer = fig.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    return not any(box.overlaps(ax.get_window_extent(renderer)) for ax in fig.axes)


def gridded(ax) -> bool:
    return any(line.get_visible() for line in ax.get_xgridlines())


def test_bode_overlays_both_line_models_in_db_and_degrees():
    freqs = np.logspace(0, 3, 50)
    with_lines = 1e9 / (1 + 1j * freqs / 200.0)
    without = 1e8 / (1j * freqs)
    fig = af.bode(freqs, {"modal": with_lines, "none": without}, {"modal": 214.0, "none": None})
    mag, phase = fig.axes
    curves = [ln for ln in mag.lines if len(ln.get_xdata()) == freqs.size]
    assert [ln.get_label() for ln in curves] == ["with the transmission lines",
                                                 "without the lines"]
    np.testing.assert_allclose(curves[0].get_ydata(), 20 * np.log10(np.abs(with_lines)))
    np.testing.assert_allclose(phase.lines[1].get_ydata(), -90.0)  # an integrator, in deg
    assert "dB" in mag.get_ylabel() and "deg" in phase.get_ylabel()
    assert "(Hz)" in phase.get_xlabel() and mag.get_xscale() == "log"
    assert mag.get_yscale() == "linear"  # dB, not a log axis of Pa/m
    assert gridded(mag) and gridded(phase)
    assert any("214 Hz" in ln.get_label() for ln in mag.lines)  # the resonance marked
    assert legend_is_outside(fig, mag.get_legend())
    assert "Fig. 4.6" in fig._suptitle.get_text()
    plt.close(fig)


def test_indi_stability_marks_each_alpha_and_the_bound():
    fig = af.indi_stability([0.45, 1.0])
    poles, steps = fig.axes
    points = [ln for ln in poles.lines if ln.get_marker() == "o"]
    np.testing.assert_allclose([ln.get_ydata()[0] for ln in points], [0.55 / 0.45, 0.0])
    assert any(np.allclose(ln.get_xdata(), 0.5) for ln in poles.lines)  # α = 0.5
    responses = [ln for ln in steps.lines if len(ln.get_xdata()) == 20]
    assert np.abs(responses[0].get_ydata()).max() > 10  # α = 0.45 diverges
    np.testing.assert_allclose(responses[1].get_ydata(), 1.0)  # α = 1: ẋ = v at once
    assert legend_is_outside(fig, steps.get_legend())
    plt.close(fig)


def test_eigenvalue_sweep_shows_six_eigenvalues_against_each_belief():
    """Solid: Ĝ and G of one model (the thesis's, S5's verdict): at the nominal mass all six
    are 1, at −30 % three stay 1; dashed: the controller's legless Ĝ, none 1 at nominal."""
    from hydrohex.parameters import load_parameters

    fig = af.eigenvalue_sweep(load_parameters(), marks=[("cog", 1.0, "S5: +1 m")],
                              points=11)
    mass, cog = fig.axes
    for ax in (mass, cog):
        curves = [ln for ln in ax.lines if len(ln.get_xdata()) == 11]
        assert [ln.get_linestyle() for ln in curves] == ["-"] * 6 + ["--"] * 6
        assert any(np.allclose(ln.get_ydata(), 0.5) for ln in ax.lines)  # Proposition 1
    one_model = [ln.get_ydata() for ln in mass.lines if len(ln.get_xdata()) == 11][:6]
    legless = [ln.get_ydata() for ln in mass.lines if len(ln.get_xdata()) == 11][6:]
    masses = mass.lines[0].get_xdata()
    nominal, minus_30 = np.argmin(abs(masses - 1.0)), np.argmin(abs(masses - 0.7))
    assert np.isclose(masses[nominal], 1.0) and np.isclose(masses[minus_30], 0.7)
    np.testing.assert_allclose([y[nominal] for y in one_model], 1.0, atol=1e-6)
    assert sum(abs(y[minus_30] - 1.0) < 1e-6 for y in one_model) == 3
    assert all(abs(y[nominal] - 1.0) > 0.05 for y in legless)
    at_one_metre = min(ln.get_ydata()[-1] for ln in cog.lines
                       if len(ln.get_xdata()) == 11 and ln.get_linestyle() == "-")
    assert 0.5 < at_one_metre < 0.6  # S5's finding, read off the figure
    assert [t.get_text() for t in cog.texts] == [" S5: +1 m"]
    assert legend_is_outside(fig, cog.get_legend())
    plt.close(fig)


def test_eigenvalue_map_plots_both_forms_of_g_hat_per_pose():
    poses = np.array([[0.1, 0, 0, 0, 0, 0], [0, 0, 0.2, 0, 0.1, 0]])
    fig = af.eigenvalue_map(poses, [1.07, 1.06], [0.9, 0.7])
    translation, rotation = fig.axes
    np.testing.assert_allclose(translation.lines[0].get_xdata(), [100.0, 200.0])  # mm
    np.testing.assert_allclose(rotation.lines[1].get_ydata(), [0.9, 0.7])
    np.testing.assert_allclose(rotation.lines[1].get_xdata(), [0.0, np.degrees(0.1)])
    assert legend_is_outside(fig, rotation.get_legend())
    plt.close(fig)


def test_tables_in_readable_units_without_empty_columns():
    table = pd.DataFrame({"leg_error_max_m": [1.549e-05, np.nan],
                          "force_error_rms": [0.0035, 0.017], "oscillation_hz": [np.nan] * 2,
                          "inner_period_s": [2e-4, 1e-3], "cog_belief_offset_x_m": [1.0, 0.0],
                          "status": ["ok", "diverged"]},
                         index=["INDI", "CdP"])
    shown = readable(table)
    assert list(shown.columns) == ["leg err max (mm)", "F err RMS (% A_p P_s)",
                                   "inner period (ms)", "believed cog offset x (m)", "status"]
    assert list(shown["believed cog offset x (m)"]) == ["1", "0"]
    assert list(shown["leg err max (mm)"]) == ["0.01549", "–"]
    assert list(shown["F err RMS (% A_p P_s)"]) == ["0.35", "1.7"]
    assert list(shown["inner period (ms)"]) == ["0.2", "1"]
    settings = readable(pd.DataFrame({"params_set": [
        '{"line.friction_model": "frequency_dependent", "line.n_modes": 3}', "srs"]}))
    assert list(settings.iloc[:, 0]) == [
        "line.friction_model = frequency_dependent, line.n_modes = 3", "srs"]


def test_the_html_report_names_the_thesis_figure_and_scrolls_its_tables(tmp_path):
    e = EXPERIMENTS["S5"]
    table = pd.DataFrame({"eigenvalue_min": [0.7, np.nan], "leg_error_max_m": [np.nan, 2e-3],
                          "z_error_rms_m": [np.nan] * 2, "status": ["ok", "ok"]},
                         index=["mass +50 %", "smallest λ 0.55"])
    png = tmp_path / "S5.png"
    png.write_bytes(b"\x89PNG")
    html = rp._html([(e, table, [png, png], [])], [], True, 0.1)
    assert "<div class='table'>" in html and "overflow-x:auto" in html
    assert "z err RMS" not in html and "leg err max (mm)" in html and "2" in html
    assert "The thesis states this result in its text" in html
    assert html.count("data:image/png;base64,") == 2
    md = rp._markdown([(EXPERIMENTS["F6"], table, [png], [])], [], True, 0.1)
    assert "Thesis Fig. 4.17, 4.18" in md and re.search(r"\|\s*leg err max \(mm\)\s*\|", md)
