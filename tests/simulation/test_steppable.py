"""The steppable plant: an external loop reproduces the engine, bad commands are refused."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hydrohex import trajectories
from hydrohex.simulation import Plant, Scenario, simulate
from hydrohex.simulation.result import pose_values

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "steppable_plant.py"


def _external_loop():
    spec = importlib.util.spec_from_file_location("steppable_plant", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.external_loop


@pytest.mark.parametrize("kwargs", [
    {"actuator": "force_source", "outer_controller": "feedforward_pd"},
    {"actuator": "hydraulic", "inner_controller": "indi", "outer_controller": "feedforward_pd"},
    {"actuator": "hydraulic", "inner_controller": "indi", "outer_controller": "indi"},
], ids=["force_source", "hydraulic-indi-ffpd", "hydraulic-dual-indi"])
def test_external_loop_reproduces_the_engine_to_1e_12(srs, kwargs):
    scn = Scenario(machine=srs, trajectory=trajectories.profile1(lead_in=False), duration_s=0.4,
                   **kwargs)
    times, poses = _external_loop()(scn)
    ds = simulate(scn)
    np.testing.assert_array_equal(times, ds.time.values)
    assert np.abs(poses - pose_values(ds)).max() <= 1e-12
    assert np.ptp(poses[:, 2]) > 1e-3  # the platform moved: the comparison means something


def test_plant_refuses_bad_commands_and_use_before_reset(srs):
    plant = Plant(Scenario(machine=srs, actuator="hydraulic", duration_s=0.1))
    with pytest.raises(RuntimeError, match="reset"):
        plant.step(np.zeros(6))
    plant.reset()
    with pytest.raises(ValueError, match="six finite numbers"):
        plant.step([0.0, 0.0, np.nan, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="six finite numbers"):
        plant.step(np.zeros(5))
    with pytest.raises(ValueError, match="n_steps"):
        plant.step(np.zeros(6), n_steps=0)


def test_open_valves_drive_the_jacks_into_their_stops_and_the_plant_says_so(srs):
    """Full opening with no controller (README validation: the jacks run out at 0.87 m/s
    and stop in the buffers): stepping 2 s from Python ends with every jack extended by
    its half stroke, held by the end-stop buffers."""
    plant = Plant(Scenario(machine=srs, trajectory=trajectories.hold(duration_s=3.0),
                           actuator="hydraulic"))
    plant.reset()
    q0 = plant.measure_outer()[:6].copy()
    plant.step(np.ones(6), n_steps=10_000)
    extension = plant.measure_outer()[:6] - q0
    assert np.all(extension > 0.9 * srs.actuator.half_stroke_m)
    assert plant.t == pytest.approx(2.0)
