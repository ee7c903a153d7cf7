"""Open-loop stepping of the assembled plant (no controllers), for the plant's own tests."""

from __future__ import annotations

import numpy as np
from numba import njit

from hydrohex import trajectories
from hydrohex.parameters import pack_mechanics
from hydrohex.simulation import Scenario
from hydrohex.simulation import kernels as sk
from hydrohex.simulation.run import _reference, engine_of, initial_plant


@njit(cache=True)
def _run(steps, x, command, n0, dt, n_steps, plant, w, record_every, states, xm):
    """The engine's own plant steps (every check at every step), recording on the way."""
    for i in range(6):
        w.command[i] = command[i]
    for n in range(n_steps):
        if n % record_every == 0:
            k = n // record_every
            states[k, :] = x
            xm[k, :] = w.xm_nodes[0, :]
        status, _, _ = steps(x, n0 + n, 1, dt, 1, plant, w)
        if status != sk.STATUS_OK:
            return n
    return n_steps


def assembled(machine, **kwargs):
    """Packed plant, initial state (equilibrium at neutral) and engine memory."""
    scn = Scenario(machine=machine, trajectory=trajectories.profile1(), actuator="hydraulic",
                   **kwargs)
    jt, _ = _reference(scn, np.zeros(1), pack_mechanics(scn.machine))
    return scn, *initial_plant(scn, jt)


def step_open_loop(scn, plant, x, w, command, duration_s, dt=2e-4, record_every=1, t0=0.0):
    """Step the plant of ``scn`` with a constant valve command; returns (times, states,
    spool)."""
    engine = engine_of(scn)
    n_steps = round(duration_s / dt)
    n_rec = -(-n_steps // record_every)
    states = np.full((n_rec, x.size), np.nan)
    xm = np.full((n_rec, 6), np.nan)
    done = _run(engine.steps, x, np.asarray(command, dtype=float), round(t0 / dt), dt, n_steps,
                plant, w, record_every, states, xm)
    if done != n_steps:
        raise RuntimeError(f"the plant left its stroke or diverged at step {done}")
    return np.arange(n_rec) * dt * record_every, states, xm
