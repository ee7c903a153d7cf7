"""The top-level API: ``import hydrohex`` and the metrics that read what they need from a
run's dataset or its scenario."""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest

from hydrohex import trajectories
from hydrohex.analysis import metrics
from hydrohex.simulation import Scenario, simulate, tracking_metrics

PROBE = """
import json, sys
import hydrohex
before = sorted(m for m in sys.modules if m.startswith("hydrohex."))
names = {"simulate": hydrohex.simulate is __import__("hydrohex.simulation").simulation.simulate,
         "Scenario": hydrohex.Scenario.__module__,
         "load_parameters": hydrohex.load_parameters("srs").name,
         "version": hydrohex.__version__,
         "metrics": hydrohex.analysis.metrics.tracking.__name__}
print(json.dumps({"before": before, "names": names, "all": hydrohex.__all__}))
"""


def test_import_hydrohex_gives_the_api_lazily():
    out = json.loads(subprocess.run([sys.executable, "-c", PROBE], capture_output=True,
                                    text=True, check=True).stdout)
    # nothing beyond the compile cache's set-up is imported by ``import hydrohex``
    assert out["before"] == ["hydrohex.compiling"], out["before"]
    assert out["names"] == {"simulate": True, "Scenario": "hydrohex.simulation.run",
                            "load_parameters": "SRS", "version": metadata.version("hydrohex"),
                            "metrics": "tracking"}
    assert {"simulate", "Scenario", "load_parameters", "__version__"} <= set(out["all"])


def test_an_unknown_top_level_name_is_an_attribute_error():
    import hydrohex

    with pytest.raises(AttributeError, match="no attribute 'simulation_run'"):
        hydrohex.simulation_run  # noqa: B018


@pytest.fixture(scope="module")
def heave(srs):
    scn = Scenario(machine=srs, trajectory=trajectories.profile1(lead_in=False),
                   duration_s=1.0, actuator="hydraulic", inner_controller="indi")
    return scn, simulate(scn)


def test_tracking_reads_the_scale_and_the_pose_from_the_dataset(heave, srs, mech):
    scn, ds = heave
    scale = srs.actuator.piston_area_m2 * (srs.supply.supply_pressure_pa
                                           - srs.supply.return_pressure_pa)
    by_hand = {**metrics.force_errors(ds, scale, 0.5), **metrics.leg_errors(ds, 0.5),
               **metrics.cartesian_errors(ds, mech, 0.5), "rho_s": metrics.rho(ds, 0.5)}
    assert by_hand["force_error_rms"] > 0 and by_hand["z_error_max_m"] > 0
    for got in (metrics.tracking(ds, start_s=0.5), metrics.tracking(ds, scn, start_s=0.5),
                metrics.tracking(ds, machine=srs, start_s=0.5)):
        assert set(got) == set(by_hand)
        for key, value in by_hand.items():  # the recorded pose is the forward kinematics'
            np.testing.assert_allclose(got[key], value, rtol=1e-9, atol=1e-14, err_msg=key)
    assert ds.attrs["force_scale_n"] == pytest.approx(scale, rel=1e-12)
    np.testing.assert_allclose(tracking_metrics(ds, start_s=0.5).values,
                               tracking_metrics(ds, mech, 0.5).values, rtol=1e-9, atol=1e-14)


def test_the_scale_is_the_given_machines(heave, srs):
    """A machine given beside the dataset is used: a supply twice as high halves the
    normalised error (the dataset's own scale is not read then)."""
    _, ds = heave
    doubled = srs.replace_path(supply__supply_pressure_pa=2 * srs.supply.supply_pressure_pa
                               - srs.supply.return_pressure_pa)
    own = metrics.force_errors(ds)["force_error_rms"]
    assert metrics.force_errors(ds, machine=doubled)["force_error_rms"] == pytest.approx(
        own / 2, rel=1e-12)
    assert metrics.force_errors(ds, scenario=Scenario(machine=doubled))[
        "force_error_rms"] == pytest.approx(own / 2, rel=1e-12)


def test_metrics_without_what_they_need_say_so(heave):
    _, ds = heave
    old = ds.copy()
    del old.attrs["force_scale_n"]
    with pytest.raises(ValueError, match=r"no force_scale_n attribute.*pass the scenario"):
        metrics.force_errors(old)
    with pytest.raises(TypeError, match="expected a Scenario or MachineParameters, got str"):
        metrics.tracking(ds, "srs")
