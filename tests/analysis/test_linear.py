"""Frequency response of the linearised plant: spool position to load pressure (Fig. 4.6)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from hydrohex.analysis.linear import frequency_response, linearise
from hydrohex.simulation import Scenario

OUT = Path(__file__).resolve().parents[1] / "output"


def _peaks(freqs, mag):
    inner = (mag[1:-1] > mag[:-2]) & (mag[1:-1] > mag[2:])
    return freqs[1:-1][inner]


@pytest.fixture(scope="module")
def responses(srs):
    freqs = np.logspace(0, np.log10(2000), 1500)
    out = {}
    for line in ("modal", "none"):
        lin = linearise(Scenario(machine=srs, actuator="hydraulic", line=line))
        out[line] = (lin, frequency_response(lin, freqs, 0, 0))
    return freqs, out


def test_spool_to_load_pressure_shows_the_line_resonance_near_200_hz(responses):
    freqs, out = responses
    _, h_modal = out["modal"]
    _, h_none = out["none"]
    high = freqs > 100
    modal_peaks = _peaks(freqs[high], np.abs(h_modal[high]))
    none_peaks = _peaks(freqs[high], np.abs(h_none[high]))
    assert len(modal_peaks) == 1 and 180 < modal_peaks[0] < 240
    assert len(none_peaks) == 0
    # the resonance is lightly damped: a peak well above the response around it
    k = np.argmin(np.abs(freqs - modal_peaks[0]))
    assert np.abs(h_modal[k]) > 5 * np.abs(h_modal[np.argmin(np.abs(freqs - 100))])
    OUT.mkdir(exist_ok=True)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    for line, (_, h) in out.items():
        label = "one-mode modal lines" if line == "modal" else "no lines"
        ax1.loglog(freqs, np.abs(h) / 1e5 * 1e-3, label=label)
        ax2.semilogx(freqs, np.degrees(np.unwrap(np.angle(h))), label=label)
    ax1.set_ylabel("|P_L / x_m| (bar/mm)")
    ax2.set_ylabel("phase (deg)")
    ax2.set_xlabel("frequency (Hz)")
    ax1.set_title("SRS leg 1 at neutral: spool position to load pressure at the valve "
                  "(cf. thesis Fig. 4.6)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    fig.savefig(OUT / "spool_to_load_pressure.png", dpi=120)
    plt.close(fig)


def test_low_frequency_peaks_are_the_oil_column_modes(responses, srs, mech):
    """Without lines, the resonances below 100 Hz are the linear oil-column modes."""
    from tests.simulation.test_hydraulic_plant import _linear_modes

    lin, _ = responses[1]["none"]
    modes = np.abs(np.linalg.eigvals(lin.a)) / (2 * np.pi)
    expected, _, _ = _linear_modes(srs, mech)
    # the eigenvalues of the full linearisation contain the six hand-computed modes
    for f in expected:
        assert np.min(np.abs(modes - f)) < 0.03 * f


def test_linearise_is_a_state_space_with_named_signals(responses):
    """A python-control StateSpace whose names say what each row and column is: the
    chamber load pressure's output row is P_1 − P_2 of its own leg's chamber states."""
    import control

    freqs, out = responses
    lin, h = out["modal"]
    assert isinstance(lin, control.StateSpace)
    assert lin.input_labels == [f"spool_position_leg{i}" for i in range(1, 7)]
    assert lin.output_labels[:2] == ["port_load_pressure_leg1", "port_load_pressure_leg2"]
    assert lin.output_labels[6:] == [f"load_pressure_leg{i}" for i in range(1, 7)]
    assert len(lin.state_labels) == lin.nstates == lin.x0.size
    assert lin.state_labels[:6] == ["c_x", "c_y", "c_z", "roll", "pitch", "yaw"]
    for leg in (1, 4):
        row = lin.C[lin.find_output(f"load_pressure_leg{leg}")]
        assert row[lin.find_state(f"leg{leg}_p1")] == 1.0
        assert row[lin.find_state(f"leg{leg}_p2")] == -1.0
        assert np.count_nonzero(row) == 2
        # the chambers of a loaded leg at neutral: P_1 above P_2 (the platform's weight)
        assert lin.x0[lin.find_state(f"leg{leg}_p1")] > lin.x0[lin.find_state(f"leg{leg}_p2")]
    np.testing.assert_array_equal(lin.a, lin.A)  # the NamedTuple's names still work
    by_name = frequency_response(lin, freqs, "spool_position_leg1", "port_load_pressure_leg1")
    np.testing.assert_array_equal(by_name, h)
    siso = lin["port_load_pressure_leg1", "spool_position_leg1"]
    np.testing.assert_allclose(siso(2j * np.pi * freqs[::50]), h[::50], rtol=1e-9)
    with pytest.raises(ValueError, match="output 'load_pressure_leg7': unknown; valid: port"):
        frequency_response(lin, freqs, 0, "load_pressure_leg7")
