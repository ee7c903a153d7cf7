"""Run metrics on synthetic records whose answers are known."""

from __future__ import annotations

import numpy as np
import xarray as xr

from hydrohex.analysis import metrics


def _record(velocity_ref: float) -> xr.Dataset:
    t = np.linspace(0.0, 2.0, 201)
    ones = np.ones((t.size, 6))
    q_ref = 1.0 + velocity_ref * t[:, None] * ones
    q = q_ref + 1e-3 * np.sin(3 * t)[:, None] * ones  # an error of at most 1 mm
    qd = velocity_ref * ones + 1e-5 * np.cos(50 * t)[:, None]  # the measured speed, a jitter
    dims = ("time", "leg")
    return xr.Dataset({"jack_length": (dims, q), "jack_length_ref": (dims, q_ref),
                       "jack_velocity": (dims, qd),
                       "jack_velocity_ref": (dims, velocity_ref * ones)},
                      coords={"time": t, "leg": np.arange(1, 7)})


def test_rho_is_the_largest_error_over_the_largest_speed():
    """Eq. 4.38: 1 mm at 0.1 m/s is 0.01 s."""
    np.testing.assert_allclose(metrics.rho(_record(0.1)), 1e-3 / (0.1 + 1e-5), rtol=1e-3)


def test_rho_is_undefined_without_motion():
    """A hold: the error over the speed's jitter would be 100 s; ρ says it is not defined."""
    assert np.isnan(metrics.rho(_record(0.0)))
