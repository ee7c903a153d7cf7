"""The thesis's experiments as declarative definitions, their runs and sweeps."""

from hydrohex.experiments.definitions import EXPERIMENTS, Experiment, Finding
from hydrohex.experiments.runs import build_scenario, execute
from hydrohex.experiments.sweep import Task, read_table, run_sweep, run_task, tasks_of

__all__ = ["EXPERIMENTS", "Experiment", "Finding", "Task", "build_scenario", "execute",
           "read_table", "run_sweep", "run_task", "tasks_of"]


def get(key: str) -> Experiment:
    """The experiment ``key`` (e.g. ``"F6"``); an unknown key lists the valid ones."""
    try:
        return EXPERIMENTS[key]
    except KeyError:
        raise ValueError(f"experiment {key!r}: unknown; valid: "
                         f"{', '.join(EXPERIMENTS)}") from None
