"""Step and frequency responses of a servo-valve block alone.

Any valve block (:class:`hydrohex.blocks.Valve`: ``ideal``, ``second_order``,
``three_stage`` or a user's), named or given as its spec, with its parameters as a machine
(:class:`~hydrohex.parameters.MachineParameters`: the block packs its own section), as the
block's own TOML section (e.g. :class:`~hydrohex.parameters.valves.ThreeStageValve`, for
the built-ins) or already packed (the kernels' NamedTuple, which carries ``x_max``).
Responses are of the normalised spool position x_m / x_max to the command u_r, so a
perfect valve has gain 1 and phase 0.

Two independent formulations of the frequency response check each other:

* linearisation: a central-difference Jacobian of the block's derivatives at its null
  state gives (A, B, C), and H(jω) = C (jω I - A)⁻¹ B / x_max;
* simulation: a small sinusoid through the nonlinear block with the one RK4 (command
  evaluated at the Runge-Kutta stage times), the fundamental fitted by least squares over
  whole periods after the start-up transient.
"""

from __future__ import annotations

import math

import numpy as np

from hydrohex import blocks
from hydrohex.core.integrate import SIXTHS, numerical_jacobian, rk4_for
from hydrohex.hydraulics import valves as vk

DEFAULT_RETURN_PRESSURE_PA = 1.0e5
#: the largest RK4 step of a valve alone (s): |λ_max| h ≤ 1, and at most this
MAX_STEP_S = 1e-4


def _packed(valve, params):
    """(spec, kernel parameters) of a valve block and its parameters."""
    from hydrohex.parameters import MachineParameters, ParameterError

    spec = blocks.resolve("valve", valve)
    if isinstance(params, MachineParameters):
        return spec, spec.pack(params)
    if hasattr(params, "_fields"):  # already the kernels' NamedTuple
        return spec, params
    if spec.pack_section is None:
        raise ParameterError(f"valve = {spec.name!r}: give a machine or the packed "
                             f"parameters, not a {type(params).__name__}")
    return spec, spec.pack_section(params)


def null_state(valve, params, p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA
               ) -> np.ndarray:
    """The valve's equilibrium at u_r = 0 (empty for a valve without states)."""
    spec, vp = _packed(valve, params)
    return np.asarray(spec.null_state(vp, p_s, p_t), dtype=float)


def simulate(valve, params, u_half: np.ndarray, dt: float, p_s: float,
             p_t: float = DEFAULT_RETURN_PRESSURE_PA, x0: np.ndarray | None = None):
    """Integrate the valve from ``x0`` (default: the null state) under a command.

    ``u_half`` is the command sampled every dt/2 (length 2n + 1 for n steps). Returns
    (t (n+1,), states (n+1, n_x), x_m (n+1,)); a valve without states has none.
    """
    spec, vp = _packed(valve, params)
    u_half = np.ascontiguousarray(u_half, dtype=float)
    n = (u_half.shape[0] - 1) // 2
    t = dt * np.arange(n + 1)
    if spec.n_states == 0:
        empty = np.zeros(0)
        x_m = np.array([spec.spool_position(empty, 0, u, vp) for u in u_half[::2]])
        return t, np.zeros((n + 1, 0)), x_m
    x = (null_state(spec, vp, p_s, p_t) if x0 is None else np.array(x0, dtype=float))
    out = np.zeros((n + 1, x.shape[0]))
    run = vk.TabulatedCommand(spec.derivatives, u_half, float(p_s), float(p_t), vp)
    rk4_for(vk.tabulated_rates, SIXTHS).recorded(x, dt, run, out)
    return t, out, out[:, spec.output_index(vp, out[0])].copy()


def step_response(valve, params, amplitude: float, duration: float, dt: float,
                  p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> dict:
    """Response to a command step 0 → ``amplitude`` at t = 0 from the null state.

    Returns a dict: ``t`` (s), ``x_m`` (m), ``x_m_norm`` (x_m / x_max), ``states``.
    """
    n = round(duration / dt)
    u_half = np.full(2 * n + 1, float(amplitude))
    t, states, x_m = simulate(valve, params, u_half, dt, p_s, p_t)
    x_max = _packed(valve, params)[1].x_max
    return {"t": t, "x_m": x_m, "x_m_norm": x_m / x_max, "states": states}


def linearise(valve, params, p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
              rel_step: float = 1e-6):
    """(A, B, C, x0): the valve linearised at its null state by central differences.

    ẋ = A δx + B δu_r, x_m = C δx (C picks the state that is x_m, m).
    """
    from hydrohex.parameters import ParameterError

    spec, vp = _packed(valve, params)
    if spec.n_states == 0:
        raise ParameterError(f"valve = {spec.name!r}: has no states to linearise")
    x0 = null_state(spec, vp, p_s, p_t)
    dx = np.zeros(spec.n_states)

    def f(x, u):
        spec.derivatives(x, 0, u, p_s, p_t, vp, dx)
        return dx.copy()

    a = numerical_jacobian(lambda x: f(x, 0.0), x0, rel_step)
    b = (f(x0, rel_step) - f(x0, -rel_step)) / (2 * rel_step)
    c = np.zeros(spec.n_states)
    c[spec.output_index(vp, x0)] = 1.0
    return a, b, c, x0


def null_eigenvalues(valve, params, p_s: float,
                     p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> np.ndarray:
    """Eigenvalues (1/s) of the valve linearised at null, sorted by decreasing modulus."""
    a = linearise(valve, params, p_s, p_t)[0]
    lam = np.linalg.eigvals(a)
    return lam[np.argsort(-np.abs(lam))]


def linear_frequency_response(valve, params, freqs_hz, p_s: float,
                              p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> np.ndarray:
    """H(j 2π f) = x_m / (u_r x_max) of the linearised valve (complex array)."""
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    spec, vp = _packed(valve, params)
    if spec.n_states == 0:
        return np.ones(freqs_hz.shape, dtype=complex)
    a, b, c, _ = linearise(spec, vp, p_s, p_t)
    eye = np.eye(a.shape[0])
    return np.array([c @ np.linalg.solve(2j * np.pi * f * eye - a, b)
                     for f in freqs_hz]) / vp.x_max


def _max_step(spec, vp, p_s: float, p_t: float) -> float:
    if spec.n_states == 0:
        return MAX_STEP_S
    lam = np.abs(null_eigenvalues(spec, vp, p_s, p_t)).max()
    return min(MAX_STEP_S, 1.0 / lam)


def simulated_frequency_response(valve, params, freqs_hz, p_s: float,
                                 amplitude: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
                                 settle_s: float = 0.03, min_periods: int = 3) -> np.ndarray:
    """H(j 2π f) from sinusoids u_r = amplitude sin(2π f t) through the nonlinear kernel."""
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    spec, vp = _packed(valve, params)
    x_max = vp.x_max
    dt_max = _max_step(spec, vp, p_s, p_t)
    out = np.zeros(freqs_hz.shape, dtype=complex)
    for k, f in enumerate(freqs_hz):
        period = 1.0 / f
        per_period = max(math.ceil(period / dt_max), 200)
        dt = period / per_period
        n_settle = math.ceil(settle_s / period)
        n_meas = max(min_periods, math.ceil(0.02 / period))
        n = (n_settle + n_meas) * per_period
        t_half = 0.5 * dt * np.arange(2 * n + 1)
        u_half = amplitude * np.sin(2 * np.pi * f * t_half)
        t, _, x_m = simulate(spec, vp, u_half, dt, p_s, p_t)
        sel = slice(n_settle * per_period, n)  # whole periods, the last sample excluded
        w = 2 * np.pi * f * t[sel]
        basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
        coef = np.linalg.lstsq(basis, x_m[sel] / x_max, rcond=None)[0]
        out[k] = (coef[0] + 1j * coef[1]) / amplitude
    return out


def frequency_response(valve, params, freqs_hz, p_s: float, amplitude: float,
                       p_t: float = DEFAULT_RETURN_PRESSURE_PA, simulate_too: bool = True
                       ) -> dict:
    """Both formulations: dict(freqs_hz, linear, simulated) of complex x_m / (u_r x_max).

    ``simulated`` is None when ``simulate_too`` is False.
    """
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    lin = linear_frequency_response(valve, params, freqs_hz, p_s, p_t)
    sim = (simulated_frequency_response(valve, params, freqs_hz, p_s, amplitude, p_t)
           if simulate_too else None)
    return {"freqs_hz": freqs_hz, "linear": lin, "simulated": sim}


def _crossing(freqs, values, target):
    """First frequency where ``values`` falls through ``target`` (log-linear interpolation)."""
    below = np.nonzero(values <= target)[0]
    if below.size == 0 or below[0] == 0:
        return math.nan
    i = below[0]
    lf0, lf1 = math.log(freqs[i - 1]), math.log(freqs[i])
    v0, v1 = values[i - 1], values[i]
    return math.exp(lf0 + (target - v0) / (v1 - v0) * (lf1 - lf0))


def bandwidth(valve, params, p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
              f_min_hz: float = 1.0, f_max_hz: float = 5000.0) -> dict:
    """Small-signal bandwidths of the linearised valve (Hz).

    ``phase90_hz``: where the phase of x_m/u_r first reaches -90°; ``minus3db_hz``: where
    the gain first falls to 1/√2. ``inf`` for a valve without states (the ideal one).
    """
    spec, vp = _packed(valve, params)
    if spec.n_states == 0:
        return {"phase90_hz": math.inf, "minus3db_hz": math.inf}
    freqs = np.geomspace(f_min_hz, f_max_hz, 4000)
    h = linear_frequency_response(spec, vp, freqs, p_s, p_t)
    phase = np.degrees(np.unwrap(np.angle(h)))
    gain = np.abs(h)
    return {"phase90_hz": _crossing(freqs, phase, -90.0),
            "minus3db_hz": _crossing(freqs, gain, 1.0 / math.sqrt(2.0))}

