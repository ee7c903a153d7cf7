"""Step and frequency responses of a servo-valve alone (not a kernel module).

The valve is chosen by name (``ideal``, ``second_order``, ``three_stage``) with its parameter
dataclass (:class:`~hydrohex.parameters.valves.SecondOrderValve` or
:class:`~hydrohex.parameters.valves.ThreeStageValve`; ``ideal`` takes either and uses its
rated stroke). Responses are of the normalised spool position x_m / x_max to the command
u_r, so a perfect valve has gain 1 and phase 0.

Two independent formulations of the frequency response check each other:

* linearisation: a central-difference Jacobian of the kernel's derivatives at the null state
  gives (A, B, C), and H(jω) = C (jω I - A)⁻¹ B / x_max;
* simulation: a small sinusoid through the nonlinear kernel with a fixed-step RK4 (command
  evaluated at the Runge-Kutta stage times), the fundamental fitted by least squares over
  whole periods after the start-up transient.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hydrohex.core import stable_identity
from hydrohex.core.integrate import SIXTHS, rk4
from hydrohex.hydraulics import valves as vk
from hydrohex.parameters.machine import ParameterError
from hydrohex.parameters.valves import (
    SecondOrderValve,
    ThreeStageValve,
    pack_second_order,
    pack_three_stage,
)

VALVE_NAMES = ("ideal", "second_order", "three_stage")
DEFAULT_RETURN_PRESSURE_PA = 1.0e5
# largest RK4 step used for each valve alone (s): |λ_max| h ≈ 1 for the three-stage valve
MAX_STEP_S = {"second_order": 1e-5, "three_stage": 2e-5}


def _check_name(valve_name: str) -> None:
    if valve_name not in VALVE_NAMES:
        raise ParameterError(
            f"valve = {valve_name!r}: unknown; valid: {', '.join(VALVE_NAMES)}")


def _pack(valve_name: str, params):
    _check_name(valve_name)
    if valve_name == "three_stage":
        if not isinstance(params, ThreeStageValve):
            raise ParameterError(f"valve = 'three_stage': expects ThreeStageValve, got "
                                 f"{type(params).__name__}")
        return pack_three_stage(params)
    if valve_name == "second_order":
        if not isinstance(params, SecondOrderValve):
            raise ParameterError(f"valve = 'second_order': expects SecondOrderValve, got "
                                 f"{type(params).__name__}")
        return pack_second_order(params)
    if isinstance(params, ThreeStageValve):
        return pack_three_stage(params)
    return pack_second_order(params)


def null_state(valve_name: str, params, p_s: float,
               p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> np.ndarray:
    """The valve's equilibrium at u_r = 0 (empty for ``ideal``)."""
    vp = _pack(valve_name, params)
    if valve_name == "three_stage":
        x = np.zeros(vk.N_THREE_STAGE)
        vk.three_stage_null_state(p_s, p_t, vp, x)
        return x
    if valve_name == "second_order":
        x = np.zeros(vk.N_SECOND_ORDER)
        vk.second_order_null_state(vp, x)
        return x
    return np.zeros(0)


@njit(cache=True, error_model="numpy")
def _rates(x, t, node, ctx, dx):
    """One valve under a command tabulated at the half steps (``node`` indexes it)."""
    derivatives, u, p_s, p_t, vp = ctx
    derivatives(x, 0, u[node], p_s, p_t, vp, dx)


@njit(cache=True, error_model="numpy")
def _integrate(rates, derivatives, x, u, dt, p_s, p_t, vp, out):
    """RK4 with the command at stage times: u[2k], u[2k+1], u[2k+1], u[2k+2]; out (n+1, m)."""
    n = out.shape[0] - 1
    m = x.shape[0]
    k1, k2, k3, k4, xs = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    ctx = (derivatives, u, p_s, p_t, vp)
    out[0] = x
    for i in range(n):
        rk4(rates, x, i * dt, dt, 1, 2 * i, ctx, k1, k2, k3, k4, xs, SIXTHS)
        out[i + 1] = x


def simulate(valve_name: str, params, u_half: np.ndarray, dt: float, p_s: float,
             p_t: float = DEFAULT_RETURN_PRESSURE_PA, x0: np.ndarray | None = None):
    """Integrate the valve from ``x0`` (default: the null state) under a command.

    ``u_half`` is the command sampled every dt/2 (length 2n + 1 for n steps). Returns
    (t (n+1,), states (n+1, n_x), x_m (n+1,)); for ``ideal`` the states are empty.
    """
    vp = _pack(valve_name, params)
    u_half = np.ascontiguousarray(u_half, dtype=float)
    n = (u_half.shape[0] - 1) // 2
    t = dt * np.arange(n + 1)
    if valve_name == "ideal":
        x_m = np.array([vk.ideal_spool_position(u, vp) for u in u_half[::2]])
        return t, np.zeros((n + 1, 0)), x_m
    x = (null_state(valve_name, params, p_s, p_t) if x0 is None
         else np.array(x0, dtype=float))
    out = np.zeros((n + 1, x.shape[0]))
    if valve_name == "three_stage":
        _integrate(_rates, vk.three_stage_block_derivatives, x, u_half, dt, p_s, p_t, vp, out)
        return t, out, out[:, vk.X_M].copy()
    _integrate(_rates, vk.second_order_block_derivatives, x, u_half, dt, p_s, p_t, vp, out)
    return t, out, out[:, 0].copy()


def step_response(valve_name: str, params, amplitude: float, duration: float, dt: float,
                  p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> dict:
    """Response to a command step 0 → ``amplitude`` at t = 0 from the null state.

    Returns a dict: ``t`` (s), ``x_m`` (m), ``x_m_norm`` (x_m / x_max), ``states``.
    """
    n = round(duration / dt)
    u_half = np.full(2 * n + 1, float(amplitude))
    t, states, x_m = simulate(valve_name, params, u_half, dt, p_s, p_t)
    x_max = _pack(valve_name, params).x_max
    return {"t": t, "x_m": x_m, "x_m_norm": x_m / x_max, "states": states}


def _derivative_function(valve_name: str, vp, p_s: float, p_t: float):
    if valve_name == "three_stage":
        def f(x, u):
            dx = np.zeros(vk.N_THREE_STAGE)
            vk.three_stage_derivatives(x, u, p_s, p_t, vp, dx)
            return dx
        return f

    def g(x, u):
        dx = np.zeros(vk.N_SECOND_ORDER)
        vk.second_order_derivatives(x, u, vp, dx)
        return dx
    return g


def _state_scales(valve_name: str, vp, p_s: float) -> np.ndarray:
    """Typical magnitudes of the states, to size the finite-difference steps."""
    if valve_name == "three_stage":
        return np.array([vp.x_f0, vp.x_f0 * 1e3, 1e-4, 1e-1, p_s, p_s, p_s, vp.x_max])
    return np.array([vp.x_max, vp.x_max * vp.omega])


def linearise(valve_name: str, params, p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
              rel_step: float = 1e-6):
    """(A, B, C, x0): the valve linearised at its null state by central differences.

    ẋ = A δx + B δu_r, x_m = C δx (C picks the main spool position, m).
    """
    _check_name(valve_name)
    if valve_name == "ideal":
        raise ParameterError("valve = 'ideal': has no states to linearise")
    vp = _pack(valve_name, params)
    x0 = null_state(valve_name, params, p_s, p_t)
    f = _derivative_function(valve_name, vp, p_s, p_t)
    n = x0.shape[0]
    scales = _state_scales(valve_name, vp, p_s)
    a = np.zeros((n, n))
    for j in range(n):
        h = rel_step * scales[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        a[:, j] = (f(xp, 0.0) - f(xm, 0.0)) / (2 * h)
    h = rel_step
    b = (f(x0, h) - f(x0, -h)) / (2 * h)
    c = np.zeros(n)
    c[vk.X_M if valve_name == "three_stage" else 0] = 1.0
    return a, b, c, x0


def null_eigenvalues(valve_name: str, params, p_s: float,
                     p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> np.ndarray:
    """Eigenvalues (1/s) of the valve linearised at null, sorted by decreasing modulus."""
    a = linearise(valve_name, params, p_s, p_t)[0]
    lam = np.linalg.eigvals(a)
    return lam[np.argsort(-np.abs(lam))]


def linear_frequency_response(valve_name: str, params, freqs_hz, p_s: float,
                              p_t: float = DEFAULT_RETURN_PRESSURE_PA) -> np.ndarray:
    """H(j 2π f) = x_m / (u_r x_max) of the linearised valve (complex array)."""
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    if valve_name == "ideal":
        _check_name(valve_name)
        return np.ones(freqs_hz.shape, dtype=complex)
    a, b, c, _ = linearise(valve_name, params, p_s, p_t)
    x_max = _pack(valve_name, params).x_max
    eye = np.eye(a.shape[0])
    return np.array([c @ np.linalg.solve(2j * np.pi * f * eye - a, b) for f in freqs_hz]) / x_max


def simulated_frequency_response(valve_name: str, params, freqs_hz, p_s: float,
                                 amplitude: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
                                 settle_s: float = 0.03, min_periods: int = 3) -> np.ndarray:
    """H(j 2π f) from sinusoids u_r = amplitude sin(2π f t) through the nonlinear kernel."""
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    x_max = _pack(valve_name, params).x_max
    dt_max = MAX_STEP_S.get(valve_name, 1e-4)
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
        t, _, x_m = simulate(valve_name, params, u_half, dt, p_s, p_t)
        sel = slice(n_settle * per_period, n)  # whole periods, the last sample excluded
        w = 2 * np.pi * f * t[sel]
        basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
        coef = np.linalg.lstsq(basis, x_m[sel] / x_max, rcond=None)[0]
        out[k] = (coef[0] + 1j * coef[1]) / amplitude
    return out


def frequency_response(valve_name: str, params, freqs_hz, p_s: float, amplitude: float,
                       p_t: float = DEFAULT_RETURN_PRESSURE_PA, simulate_too: bool = True
                       ) -> dict:
    """Both formulations: dict(freqs_hz, linear, simulated) of complex x_m / (u_r x_max).

    ``simulated`` is None when ``simulate_too`` is False.
    """
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    lin = linear_frequency_response(valve_name, params, freqs_hz, p_s, p_t)
    sim = (simulated_frequency_response(valve_name, params, freqs_hz, p_s, amplitude, p_t)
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


def bandwidth(valve_name: str, params, p_s: float, p_t: float = DEFAULT_RETURN_PRESSURE_PA,
              f_min_hz: float = 1.0, f_max_hz: float = 5000.0) -> dict:
    """Small-signal bandwidths of the linearised valve (Hz).

    ``phase90_hz``: where the phase of x_m/u_r first reaches -90°; ``minus3db_hz``: where
    the gain first falls to 1/√2. ``inf`` for the ideal valve.
    """
    _check_name(valve_name)
    if valve_name == "ideal":
        return {"phase90_hz": math.inf, "minus3db_hz": math.inf}
    freqs = np.geomspace(f_min_hz, f_max_hz, 4000)
    h = linear_frequency_response(valve_name, params, freqs, p_s, p_t)
    phase = np.degrees(np.unwrap(np.angle(h)))
    gain = np.abs(h)
    return {"phase90_hz": _crossing(freqs, phase, -90.0),
            "minus3db_hz": _crossing(freqs, gain, 1.0 / math.sqrt(2.0))}

stable_identity(_rates)  # passed to _integrate as an argument: cached across processes
