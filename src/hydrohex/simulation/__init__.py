"""Plant assembly, the compiled multirate engine and the result object.

``tracking_metrics`` (pandas, xarray) is imported on first use, so that a run starts
simulating without waiting for them.
"""

from hydrohex.blocks import BlockError
from hydrohex.simulation.calibration import Calibration, calibrate_valve_offsets
from hydrohex.simulation.run import Scenario, SimulationError, simulate
from hydrohex.simulation.steppable import Plant

__all__ = ["BlockError", "Calibration", "Plant", "Scenario", "SimulationError",
           "calibrate_valve_offsets", "simulate", "tracking_metrics"]


def __getattr__(name: str):
    if name == "tracking_metrics":
        from hydrohex.simulation.result import tracking_metrics

        return tracking_metrics
    raise AttributeError(f"module 'hydrohex.simulation' has no attribute {name!r}")
