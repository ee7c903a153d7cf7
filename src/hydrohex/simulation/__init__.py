"""Plant assembly, the compiled multirate engine and the result object.

``tracking_metrics`` and ``pose_values`` (pandas, xarray) are imported on first use, so
that a run starts simulating without waiting for them.
"""

from hydrohex.blocks import BlockError
from hydrohex.simulation.calibration import Calibration, calibrate_valve_offsets
from hydrohex.simulation.run import Scenario, SimulationError, simulate
from hydrohex.simulation.steppable import Plant

__all__ = ["BlockError", "Calibration", "Plant", "Scenario", "SimulationError",
           "calibrate_valve_offsets", "pose_values", "simulate", "tracking_metrics"]


def __getattr__(name: str):
    if name in ("tracking_metrics", "pose_values"):
        from hydrohex.simulation import result

        return getattr(result, name)
    raise AttributeError(f"module 'hydrohex.simulation' has no attribute {name!r}")
