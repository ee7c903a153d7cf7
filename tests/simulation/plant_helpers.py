"""Open-loop stepping of the assembled plant (no controllers), for the plant's own tests."""

from __future__ import annotations

import numpy as np
from numba import njit

from hydrohex import trajectories
from hydrohex.parameters import pack_mechanics
from hydrohex.simulation import Scenario
from hydrohex.simulation import kernels as sk
from hydrohex.simulation.run import _reference, initial_plant


@njit(cache=True)
def _run(x, command, t0, dt, n_steps, plant, w, record_every, states, xm):
    for i in range(6):
        w.command[i] = command[i]
    for n in range(n_steps):
        if n % record_every == 0:
            k = n // record_every
            states[k, :] = x
            xm[k, :] = w.xm_nodes[0, :]
        plant.legs.advance(w, t0 + n * dt, dt, plant)
        sk.rk4_step(x, command, plant, w, t0 + n * dt, dt)
        status, _ = sk._check(x, plant, w, True)
        if status != sk.STATUS_OK:
            return n
    return n_steps


def assembled(machine, **kwargs):
    """Packed plant, initial state (equilibrium at neutral) and engine memory."""
    scn = Scenario(machine=machine, trajectory=trajectories.profile1(), actuator="hydraulic",
                   **kwargs)
    jt, _ = _reference(scn, np.zeros(1), pack_mechanics(scn.machine))
    return scn, *initial_plant(scn, jt)


def step_open_loop(plant, x, w, command, duration_s, dt=2e-4, record_every=1, t0=0.0):
    """Step the plant with a constant valve command; returns (times, states, spool)."""
    n_steps = round(duration_s / dt)
    n_rec = -(-n_steps // record_every)
    states = np.full((n_rec, x.size), np.nan)
    xm = np.full((n_rec, 6), np.nan)
    done = _run(x, np.asarray(command, dtype=float), t0, dt, n_steps, plant, w, record_every,
                states, xm)
    if done != n_steps:
        raise RuntimeError(f"the plant left its stroke or diverged at step {done}")
    return np.arange(n_rec) * dt * record_every, states, xm
