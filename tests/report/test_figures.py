"""The flagship's comparison figure shows what it exists for: both controllers, the
reference, the lead-in marked, the errors in readable units."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex import trajectories
from hydrohex.parameters import load_parameters, pack_mechanics
from hydrohex.report.figures import comparison, comparison_figure, manoeuvre_start_s
from hydrohex.simulation import Scenario, simulate


def test_comparison_shows_both_controllers_the_reference_and_the_lead_in(tmp_path):
    traj = trajectories.profile1(rest_until_s=0.5, move_until_s=1.0, start_s=1.5)
    assert manoeuvre_start_s(traj) == 1.5
    assert manoeuvre_start_s(trajectories.profile1(lead_in=False)) == 0.0
    runs = {outer: simulate(Scenario(trajectory=traj, duration_s=3.0, outer_controller=outer,
                                     actuator="hydraulic", inner_controller="indi"))
            for outer in ("indi", "feedforward_pd")}
    mech = pack_mechanics(load_parameters())
    fig = comparison(runs, mech, start_s=1.5)
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert "dual INDI" in labels and "feedforward + PD" in labels
    assert any(label.startswith("reference $z_d$") for label in labels)  # heave moves
    axes = fig.axes
    for ax in axes[:4]:  # the reference panel and the three error panels (the twin: last)
        shaded = [p for p in ax.patches if np.isclose(p.get_x() + p.get_width(), 1.5)]
        assert shaded, "the lead-in is shaded up to the manoeuvre's start"
    # each error panel has one line per controller, in its own colour, in mm / mrad
    for ax in axes[1:4]:
        assert len(ax.lines) == 2 and ax.lines[0].get_color() != ax.lines[1].get_color()
    leg_error = axes[1].lines[0].get_ydata()
    expected = 1e3 * np.abs((runs["indi"].jack_length - runs["indi"].jack_length_ref)
                            .values).max(axis=1)
    np.testing.assert_allclose(leg_error, expected)
    plt.close(fig)
    path = comparison_figure(runs, mech, tmp_path / "c.png", start_s=1.5)
    assert path.stat().st_size > 30_000


def test_a_record_inside_the_lead_in_is_drawn_to_its_end_and_says_so():
    """A short run (it ends before the manoeuvre, at rest): the time axis is the record's,
    the reference panel says the reference is at rest instead of staying empty, no empty
    rotation axis, and the INDI motion loop on ideal force sources is not called dual
    INDI."""
    traj = trajectories.profile1(rest_until_s=0.5, move_until_s=1.0, start_s=1.5)
    runs = {"indi": simulate(Scenario(trajectory=traj, duration_s=0.4, outer_controller="indi",
                                      actuator="force_source"))}
    fig = comparison(runs, pack_mechanics(load_parameters()), start_s=1.5)
    t = runs["indi"].time.values
    np.testing.assert_allclose(fig.axes[3].get_xlim(), (t[0], t[-1]))
    texts = " ".join(x.get_text() for x in fig.axes[0].texts)
    assert "at rest" in texts and "starts at 1.5 s, after this record" in texts
    assert len(fig.axes[0].lines) == 1  # the resting heave, drawn
    assert not fig.axes[-1].axison  # the rotation twin, with nothing to show, hidden
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert "INDI motion loop" in labels and "dual INDI" not in labels
    assert "no force loop" in fig._suptitle.get_text()
    plt.close(fig)
