"""Speed of the mechanics kernels and of the rigid body stepped at 5 kHz, against MuJoCo.

Measures, on one core:

- microseconds per call of the M/η/H assembly, forward dynamics, inverse dynamics and one
  forward-kinematics solve (each called in a compiled loop, so Python's call overhead is
  excluded; random states of the workspace);
- the real-time factor of the rigid body alone (legs as constant force sources holding
  the neutral pose, full leg inertia) stepped at 0.2 ms by the engine's ``steps``
  (force-source legs: RK4 plus the engine's per-step checks), and in the same run the
  same hexapod stepped by MuJoCo (RK4, same step, :mod:`benchmarks.mujoco_step`), as a
  ratio per step;
- the closed loop (feedforward + PD at 1 kHz) on profile 2 through :func:`simulate`.

Run ``uv run python -m benchmarks.mechanics``; writes ``benchmarks/results/mechanics.json``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from benchmarks.common import best_of, write
from hydrohex import mechanics as mc
from hydrohex.mechanics import kernels as mk
from hydrohex.parameters import load_parameters, pack_mechanics
from hydrohex.simulation import Scenario, simulate
from hydrohex.simulation import kernels as sk
from hydrohex.simulation.run import engine_of, pack_plant

STEP_S = 2e-4


@njit(cache=True)
def _loop_terms(states, p, w):
    acc = 0.0
    for k in range(states.shape[0]):
        mk.dynamics_terms(states[k, 0:6], states[k, 6:12], p, w, True)
        acc += w.eta[0]
    return acc


@njit(cache=True)
def _loop_forward(states, force, p, w, out):
    acc = 0.0
    for k in range(states.shape[0]):
        mk.forward_dynamics(states[k, 0:6], states[k, 6:12], force, p, w, True, out)
        acc += out[0]
    return acc


@njit(cache=True)
def _loop_inverse(states, p, w, out):
    acc = 0.0
    for k in range(states.shape[0]):
        mk.inverse_dynamics(states[k, 0:6], states[k, 6:12], states[k, 12:18], p, w, True, out)
        acc += out[0]
    return acc


@njit(cache=True)
def _loop_fk(lengths, guess, p, out):
    its = 0
    for k in range(lengths.shape[0]):
        its += mk.forward_kinematics(lengths[k], guess, p, 20, 1e-10, out)
    return its


def _random_states(mech, n, rng):
    poses = rng.uniform(-1, 1, (n, 6)) * np.array([0.3, 0.3, 0.3, 0.15, 0.15, 0.2])
    rates = rng.uniform(-1, 1, (n, 6)) * np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
    accs = rng.uniform(-1, 1, (n, 6)) * 5.0
    return np.ascontiguousarray(np.hstack([poses, rates, accs]))


def kernel_timings(params, n: int = 20000) -> dict:
    mech = pack_mechanics(params)
    rng = np.random.default_rng(1)
    states = _random_states(mech, n, rng)
    w = mk.make_work()
    out = np.zeros(6)
    force = mc.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), mech)
    lengths = np.array([mc.inverse_kinematics(s[0:6], mech).lengths_m for s in states[:2000]])
    guess = np.zeros(6)
    for fn in (lambda: _loop_terms(states[:10], mech, w),
               lambda: _loop_forward(states[:10], force, mech, w, out),
               lambda: _loop_inverse(states[:10], mech, w, out),
               lambda: _loop_fk(lengths[:10], guess, mech, out)):
        fn()  # compile or load from the cache
    its = _loop_fk(lengths, guess, mech, out)
    return {
        "mass_matrix_eta_H_us": best_of(lambda: _loop_terms(states, mech, w)) / n * 1e6,
        "forward_dynamics_us": best_of(lambda: _loop_forward(states, force, mech, w, out))
        / n * 1e6,
        "inverse_dynamics_us": best_of(lambda: _loop_inverse(states, mech, w, out)) / n * 1e6,
        "forward_kinematics_solve_us": best_of(lambda: _loop_fk(lengths, guess, mech, out))
        / len(lengths) * 1e6,
        "forward_kinematics_mean_iterations": its / len(lengths),
    }


def rigid_body_vs_mujoco(params, sim_s: float = 10.0) -> dict:
    from benchmarks.mujoco_step import mujoco_step_time_us

    scn = Scenario(machine=params)
    plant, engine = pack_plant(scn), engine_of(scn)  # force-source legs: the rigid body
    n_steps = round(sim_s / STEP_S)
    w = sk.make_engine_work(12)
    w.command[:] = mc.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), plant.mech)
    engine.steps(np.zeros(12), 0, 10, STEP_S, 5, plant, w)  # compile or load from the cache
    wall = best_of(lambda: engine.steps(np.zeros(12), 0, n_steps, STEP_S, 5, plant, w), 3)
    ours_us = wall / n_steps * 1e6
    mujoco_us = mujoco_step_time_us(params, n_steps=n_steps // 4)
    return {
        "plant_step_s": STEP_S,
        "ours_us_per_rk4_step": ours_us,
        "ours_real_time_factor": STEP_S / (ours_us * 1e-6),
        "mujoco_us_per_rk4_step": mujoco_us,
        "mujoco_real_time_factor": STEP_S / (mujoco_us * 1e-6),
        "speedup_per_step_vs_mujoco": mujoco_us / ours_us,
    }


def closed_loop(params) -> dict:
    scn = Scenario(machine=params)
    simulate(Scenario(machine=params, duration_s=0.01))  # load the compiled engine
    wall = best_of(lambda: simulate(scn), 3)
    return {"scenario": "profile2 with lead-in, force-source legs, feedforward+PD 1 kHz",
            "simulated_s": scn.end_s, "wall_s": wall, "real_time_factor": scn.end_s / wall}


def main() -> dict:
    params = load_parameters()
    result = {"kernels": kernel_timings(params), "rigid_body_5khz": rigid_body_vs_mujoco(params),
              "closed_loop_force_source": closed_loop(params)}
    path = write("mechanics", result)
    for section, values in result.items():
        print(section)
        for key, value in values.items():
            print(f"  {key:40s} {value:.4g}" if isinstance(value, float) else
                  f"  {key:40s} {value}")
    print(f"wrote {path}")
    return result


if __name__ == "__main__":
    main()
