"""Run health: the detectors on signals with a known answer, and the engine's event
counters against the recorded motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from hydrohex.analysis import health
from hydrohex.experiments.runs import build_scenario
from hydrohex.simulation import simulate

SCALE = 4e4  # A_p P_s of the SRS (N)


def _synthetic(error, reference=None, command=None, duration=3.0):
    t = np.arange(0.0, duration, 1e-3)
    ref = np.zeros((t.size, 6)) if reference is None else reference(t)
    data = {"force_ref": (("time", "leg"), ref),
            "force": (("time", "leg"), ref + error(t))}
    if command is not None:
        data["valve_command"] = (("time", "leg"), command(t))
    return xr.Dataset(data, coords={"time": t, "leg": np.arange(1, 7)})


def _on_leg(k, signal):
    def f(t):
        out = np.zeros((t.size, 6))
        out[:, k] = signal(t)
        return out
    return f


def test_a_limit_cycle_is_found_with_its_frequency_and_amplitude():
    ds = _synthetic(_on_leg(2, lambda t: 0.05 * SCALE * np.sin(2 * np.pi * 37 * t)),
                    reference=lambda t: np.tile(0.3 * SCALE * np.sin(2 * np.pi * t)[:, None],
                                                (1, 6)))
    cols, warnings = health.assess(ds, SCALE)
    assert cols["limit_cycle_hz"] == 37.0
    assert cols["limit_cycle_amplitude"] == pytest.approx(0.05, rel=1e-3)
    assert any(w.startswith("oscillation: a limit cycle at 37.0 Hz") for w in warnings)


def test_a_lagging_tracker_is_no_limit_cycle():
    """A 10 Hz reference tracked at 90 %: the error's line is the reference's own."""
    ref = lambda t: np.tile(0.3 * SCALE * np.sin(2 * np.pi * 10 * t)[:, None], (1, 6))
    ds = _synthetic(lambda t: -0.1 * ref(t), reference=ref)
    cols, warnings = health.assess(ds, SCALE)
    assert cols["limit_cycle_amplitude"] == 0.0 and not warnings


def test_a_slow_error_is_no_limit_cycle_at_the_band_edge():
    ds = _synthetic(_on_leg(0, lambda t: 0.3 * SCALE * t))  # a ramp: its spectrum falls
    cols, warnings = health.assess(ds, SCALE)
    assert not warnings and math.isnan(cols["limit_cycle_hz"])


def test_a_growing_oscillation_is_reported():
    ds = _synthetic(_on_leg(4, lambda t: 1e-4 * SCALE * np.exp(4 * t)
                            * np.sin(2 * np.pi * 50.5 * t)))
    cols, warnings = health.assess(ds, SCALE)
    assert cols["limit_cycle_growth"] == pytest.approx(math.exp(4), rel=0.1)  # per second
    assert any("oscillation" in w for w in warnings)


@pytest.mark.parametrize(("share", "warned"), [(0.10, True), (0.04, False)])
def test_valve_saturation_share(share, warned):
    def command(t):
        u = np.zeros((t.size, 6))
        u[: round(share * t.size), 3] = -1.0
        return u
    cols, warnings = health.assess(_synthetic(lambda t: np.zeros((t.size, 6)),
                                              command=command), SCALE)
    assert cols["valve_saturation_share_max"] == pytest.approx(share)
    assert any(w.startswith("valve saturation") and "leg 4" in w for w in warnings) == warned


@pytest.fixture(scope="module")
def falling():
    """A belief of a fifth of the mass without PD: the platform falls into the buffers."""
    return simulate(build_scenario({
        "actuator": "hydraulic", "inner_controller": "indi", "mass_belief_scale": 0.2,
        "kp_n_m": 0.0, "kd_n_s_m": 0.0, "duration_s": 3.0}))


def test_end_stop_events_agree_with_the_recorded_motion(falling):
    ds = falling
    limit = ds_stroke_min = 2.131  # [stroke] jack_length_min_m of srs.toml
    q, t = ds.jack_length.values, ds.time.values
    for leg in range(6):
        inside = np.flatnonzero(q[:, leg] < limit)
        first = float(ds.end_stop_first_contact.values[leg])
        assert first == pytest.approx(t[inside[0]], abs=1.5e-3)  # outer tick vs record row
        k = inside[0]
        assert ds.end_stop_impact_velocity.values[leg] == pytest.approx(
            ds.jack_velocity.values[k, leg], abs=0.05)
        assert ds.end_stop_time.values[leg] <= t[-1]  # per leg, never a sum
        assert ds.end_stop_depth.values[leg] == pytest.approx(ds_stroke_min - q[:, leg].min(),
                                                             abs=1e-3)
    cols, warnings = health.of(ds)
    assert cols["end_stop_legs"] == 6
    assert cols["end_stop_first_s"] == float(ds.end_stop_first_contact.min())
    assert any(w.startswith(f"end stop: leg {cols['end_stop_first_leg']} entered its buffer")
               for w in warnings)


def test_supply_below_return_is_dated():
    ds = simulate(build_scenario({"actuator": "hydraulic", "inner_controller": "indi",
                                  "duration_s": 1.5, "supply_drop_at_s": 1.0,
                                  "supply_drop_factor": 0.8e5 / 160e5}))
    cols, warnings = health.of(ds)
    assert cols["supply_below_return_s"] == pytest.approx(1.0)
    assert any(w.startswith("supply: below the return pressure") for w in warnings)


def test_a_healthy_run_has_no_warnings():
    ds = simulate(build_scenario({"actuator": "hydraulic", "inner_controller": "indi",
                                  "duration_s": 3.0}))
    cols, warnings = health.of(ds)
    assert warnings == [] and cols["health_warnings"] == 0
