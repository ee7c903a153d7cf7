"""Derivative estimators for INDI: alternatives to the synchronised filtered difference.

The inner INDI (thesis eq. 4.32, 4.34, Fig. 4.8) needs Ṗ_L; the thesis takes the backward
difference of the pressure through the 35 Hz low-pass H_t, and passes u_0 through the same
H_t (synchronisation). The outer INDI (eq. 5.9, 5.26, Fig. 5.3) needs q̈; the thesis takes
the double backward difference through H_r (two 10 Hz low-passes), and the measured forces
through the same H_r. This module offers other estimators, each with the same law

    u = u_0,f + Ĝ_A⁻¹ (v − Ṗ̂_L)                                          (inner, eq. 4.32)
    F_ref = F_f + Ĝ⁻¹ (v − q̈̂)                                            (outer, eq. 5.9)

Synchronisation, one rule for all linear estimators
---------------------------------------------------
Write a derivative estimator as D(z) = D_b(z) H(z), D_b = (1 − z⁻¹)/T the backward
difference (for q̈: D_b²). With the plant Ṗ_L = G u + d (eq. 4.2), D(z) P_L = H(G u + d);
taking u_0,f = H u_0 the u-terms cancel and, with α = Ĝ/G,

    Ṗ_L = (v + α (1 − H) d) / (H + α (1 − H)),                               (1)

so the disturbance leaks through as α (1 − H) d ≈ α τ ḋ at low frequency, τ the group
delay of H at DC. Every estimator here is "synchronised" by passing u_0 through its own H:

* ``filtered_difference`` (today's, thesis): H = H_t; u_0,f = H_t u_0 (the ``indi`` block,
  called as it is: bit for bit).
* ``savitzky_golay``: the least-squares slope of a polynomial of order p over the last N
  samples, at the window's end or centre: an FIR D = Σ c_j z⁻ʲ with Σ c_j = 0, so H = D/D_b
  is the FIR h_j = T Σ_{i ≤ j} c_i (length N − 1, Σ h_j = 1); u_0,f = h ∗ u_0. Exact for
  polynomials up to order p. At the centre (p = 1: anywhere, the slope of a line is one
  number) H is symmetric: delay (N − 1)/2 samples exactly.
* ``kalman``: a Kalman filter on P_L with the valve model as input, P_k = P_{k−1} +
  T (Ĝ_A u_0,k + d_{k−1}), d a random walk (``kalman_order = 1``, states [P_L, d]) or with
  a random-walk rate (``2``, states [P_L, d, ḋ]); Ṗ̂_L = Ĝ_A u_0 + d̂. The u_0 it adds is
  the one its model removed from the measurement: synchronised by construction (u_0,f =
  u_0, and the law becomes u = (v − d̂)/Ĝ_A). As an LTI filter it is INDI with
  D = L_d(z) (its response from P_L to d̂) and H = L_d/D_b. Steady-state gain from the
  discrete Riccati equation, the noise ratio q/r set by a bandwidth: the continuous limit
  of order 1 is s ω²/(s² + √2 ω s + ω²), q/r = ω⁴ — the Butterworth H_t itself at
  ω = 2π·35 Hz. Order 2 is type 2: 1 − H = O(s²), no α τ ḋ term.
* ``sliding_mode``: Levant's robust exact differentiator (Levant 1998, first order, the
  super-twisting form) on the same model-input residual: z_0 tracks P_L with
  ż_0 = Ĝ_A u_0 + z_1 − λ₁ √L |e|^½ sgn e, ż_1 = −λ₀ L sgn e, e = z_0 − P_L, λ₁ = 1.5,
  λ₀ = 1.1; Ṗ̂_L = Ĝ_A u_0 + z_1. L bounds |ḋ| (the unmodelled part), not |P̈_L|.
  Discretised by implicit Euler (Mojallizadeh, Brogliato, Acary, 2021, "Discrete-time
  differentiators", the implicit super-twisting form): solved in closed form each step,
  no chattering from the discretisation; exact (e = 0, z_1 = d) on a ramp of P_L after
  finite time, within O(L T) for |ḋ| ≤ L. Synchronised like the Kalman filter: u_0 enters
  through the model.

Which helps: 1 − H ≈ τ_d s for every type-1 estimator (a low-pass, the Kalman filter of a
random-walk d, a centred window), and at a given rejection of the lines' mode τ_d is
about H_t's; type-2 estimators (the Kalman filter of a random-walk ḋ, the end-point slope
of a quadratic fit) have 1 − H = O(s²) and, at H_t's rejection, remove the leak
(``hydrohex beyond --keys B2a``; :mod:`hydrohex.analysis.estimators`). The defaults of
:class:`IndiEstimatorSettings` are those type-2 designs.

All memory is in the state; every step costs O(N) (Savitzky–Golay) or O(1) per leg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.control import filters, force, motion
from hydrohex.hints import choices

DERIVATIVES = ("filtered_difference", "kalman", "savitzky_golay", "sliding_mode")
MOTION_DERIVATIVES = ("filtered_difference", "savitzky_golay")
FILTERED_DIFFERENCE, KALMAN, SAVITZKY_GOLAY, SLIDING_MODE = range(4)
POINTS = ("end", "centre")
#: Levant's (1998, 2003) parameters of the first-order differentiator
LEVANT_LAMBDA1, LEVANT_LAMBDA0 = 1.5, 1.1


# ----------------------------------------------------------------------------- design


def savitzky_golay_weights(window: int, order: int, derivative: int, point: str,
                           period_s: float) -> np.ndarray:
    """FIR weights c_j (j = 0 … N−1 on x_{k−j}) of the least-squares ``derivative``-th
    derivative of a polynomial of ``order`` fitted to the last N = ``window`` samples,
    evaluated at the newest sample (``point = "end"``) or at the window's centre
    (``"centre"``, t = −(N−1)T/2). Exact for polynomials up to ``order``.

    With t_j = −j T and the Vandermonde matrix V_jm = t_j^m, the fit is a = V⁺ x, and the
    derivative at t* is Σ_m a_m m!/(m−d)! t*^(m−d): c = V⁺ᵀ w."""
    if point not in POINTS:
        raise ValueError(f"point = {point!r}: must be one of {choices(POINTS)}")
    t = -np.arange(window) * period_s
    t_star = 0.0 if point == "end" else -0.5 * (window - 1) * period_s
    scale = period_s * max(1, window - 1)  # conditioning: fit in τ = t/scale
    vander = np.vander(t / scale, order + 1, increasing=True)
    w = np.zeros(order + 1)
    for m in range(derivative, order + 1):
        w[m] = math.factorial(m) / math.factorial(m - derivative) \
            * (t_star / scale) ** (m - derivative)
    return np.linalg.pinv(vander).T @ w / scale ** derivative


def synchronising_fir(weights: np.ndarray, period_s: float, times: int = 1) -> np.ndarray:
    """H = D / D_bᵗⁱᵐᵉˢ for an FIR derivative D (``weights``), D_b = (1 − z⁻¹)/T: the FIR
    u_0 (or F) must pass through to be synchronised (the cumulative sum ``times`` times;
    each division drops the last tap, which is zero for an exact derivative)."""
    h = np.asarray(weights, dtype=float)
    for _ in range(times):
        c = period_s * np.cumsum(h)
        if abs(c[-1]) > 1e-9 * max(1.0, np.abs(c).max()):
            raise ValueError("synchronising_fir: the weights are not a derivative "
                             "(their sum is not zero)")
        h = c[:-1]
    return h


def kalman_matrices(order: int, period_s: float):
    """A, C of the Kalman filter's model x = [P_L, d(, ḋ)]: P_k = P_{k−1} + T d_{k−1}
    (the input Ĝ u_0 added apart), d (or ḋ) a random walk."""
    n = order + 1
    a = np.eye(n)
    for k in range(n - 1):
        a[k, k + 1] = period_s
    c = np.zeros((1, n))
    c[0, 0] = 1.0
    return a, c


def kalman_gain(order: int, bandwidth_hz: float, period_s: float,
                noise_std_pa: float = 1.0) -> np.ndarray:
    """Steady-state (posterior) gain K of the Kalman filter, from the discrete algebraic
    Riccati equation. The measurement noise r = σ², the random walk's variance per step
    q = ω^(2n) r T² (n = order + 1, ω = 2π ``bandwidth_hz``): the continuous filter's
    innovation poles are then the Butterworth ones of radius ω (the continuous
    equivalents: r_c = r T, q_c = q / T, ω^(2n) = q_c / r_c; Kalman–Bucy for a chain of
    n integrators). K depends on q/r only."""
    from scipy.linalg import solve_discrete_are

    a, c = kalman_matrices(order, period_s)
    n = order + 1
    omega = 2.0 * math.pi * bandwidth_hz
    r = noise_std_pa ** 2
    q = np.zeros((n, n))
    q[-1, -1] = omega ** (2 * n) * r * period_s ** 2
    sigma = solve_discrete_are(a.T, c.T, q, np.array([[r]]))  # a priori covariance
    return (sigma @ c.T / (c @ sigma @ c.T + r)).ravel()


# --------------------------------------------------------------------------- settings


def _check_positive(where: str, name: str, value, integer: bool = False) -> None:
    ok = (isinstance(value, int) and not isinstance(value, bool)) if integer else \
        (isinstance(value, int | float) and not isinstance(value, bool))
    if not (ok and math.isfinite(value) and value > 0):
        kind = "a positive integer" if integer else "a positive number"
        raise ValueError(f"block_settings.{where}.{name} = {value!r}: must be {kind}")


@dataclass(frozen=True)
class IndiEstimatorSettings:
    """The inner INDI with a choice of Ṗ_L estimator (``block_settings.indi_estimator``).

    ``derivative``: ``"filtered_difference"`` (default: the ``indi`` block bit for bit;
    ``filter_hz`` replaces H_t's 35 Hz if given), ``"kalman"`` (``kalman_bandwidth_hz``,
    ``kalman_order`` 1 or 2), ``"savitzky_golay"`` (``sg_window`` N samples, ``sg_order``
    p, ``sg_point`` ``"end"`` or ``"centre"``), ``"sliding_mode"``
    (``levant_lipschitz_pa_s3``: L ≥ |ḋ| of the unmodelled Ṗ_L, Pa/s²; None: twice
    2 C_m(0) A_p max|q̈_d| of the scenario's reference, the load flow's rate). See
    :mod:`hydrohex.control.estimators` for each and its synchronisation.

    The defaults of the Kalman and the Savitzky–Golay estimators are the type-2 designs
    (1 − H = O(s²): no α τ ḋ leak) with the thesis's H_t's line-mode rejection, max |H|
    over 160–240 Hz (:func:`hydrohex.analysis.estimators.match_line_rejection`: 24.58 Hz,
    174 samples; the tests check both): order 2 at 24.5 Hz, order 2 at the end of 174
    samples (34.6 ms), at the thesis's 5 kHz (the window is in samples: at another inner
    period, match it again). Order 1 at 34.8 Hz is the same filter as H_t (the continuous
    Kalman–Bucy filter of order 1 is s H_t), the centre slope at the matched 69 samples
    has H_t's delay."""

    derivative: str = "filtered_difference"
    filter_hz: float | None = None
    kalman_bandwidth_hz: float = 24.5
    kalman_order: int = 2
    sg_window: int = 174
    sg_order: int = 2
    sg_point: str = "end"
    levant_lipschitz_pa_s3: float | None = None

    def __post_init__(self) -> None:
        w = "indi_estimator"
        if self.derivative not in DERIVATIVES:
            raise ValueError(f"block_settings.{w}.derivative = {self.derivative!r}: unknown; "
                             f"valid: {', '.join(DERIVATIVES)}")
        if self.filter_hz is not None:
            _check_positive(w, "filter_hz", self.filter_hz)
        _check_positive(w, "kalman_bandwidth_hz", self.kalman_bandwidth_hz)
        if self.kalman_order not in (1, 2) or isinstance(self.kalman_order, bool):
            raise ValueError(f"block_settings.{w}.kalman_order = {self.kalman_order!r}: must "
                             "be 1 (states [P_L, d]) or 2 ([P_L, d, ḋ])")
        _check_sg(w, self.sg_window, self.sg_order, self.sg_point, 1, 4)
        if self.levant_lipschitz_pa_s3 is not None:
            _check_positive(w, "levant_lipschitz_pa_s3", self.levant_lipschitz_pa_s3)


def _check_sg(where, window, order, point, derivative, max_order):
    _check_positive(where, "sg_order", order, integer=True)
    if not derivative <= order <= max_order:
        raise ValueError(f"block_settings.{where}.sg_order = {order!r}: must be "
                         f"{derivative} … {max_order}")
    _check_positive(where, "sg_window", window, integer=True)
    if not order + 2 <= window <= 500:
        raise ValueError(f"block_settings.{where}.sg_window = {window!r}: must be "
                         f"sg_order + 2 = {order + 2} … 500 samples")
    if point not in POINTS:
        raise ValueError(f"block_settings.{where}.sg_point = {point!r}: must be one of "
                         f"{choices(POINTS)}")


@dataclass(frozen=True)
class IndiMotionEstimatorSettings:
    """The outer (joint-space) INDI with a choice of q̈ estimator
    (``block_settings.indi_motion_estimator``): ``"filtered_difference"`` (default: the
    outer ``indi`` block bit for bit) or ``"savitzky_golay"`` (the least-squares second
    derivative over ``sg_window`` samples of the outer period, order ``sg_order`` ≥ 2, at
    ``sg_point``; the measured forces through the synchronising FIR D/D_b²).

    The Savitzky–Golay default is the cubic's end-point second derivative over the
    shortest window with the noise gain of the thesis's D_b² H_r (198 samples at 1 kHz,
    :func:`hydrohex.analysis.estimators.match_motion_noise`; the tests check it): delay
    at 1 Hz 10 ms against H_r's 46 ms. (The centre of a quadratic fit at the same noise,
    97 samples, is H_r's delay again: 48 ms.)"""

    derivative: str = "filtered_difference"
    sg_window: int = 198
    sg_order: int = 3
    sg_point: str = "end"

    def __post_init__(self) -> None:
        w = "indi_motion_estimator"
        if self.derivative not in MOTION_DERIVATIVES:
            raise ValueError(f"block_settings.{w}.derivative = {self.derivative!r}: unknown; "
                             f"valid: {', '.join(MOTION_DERIVATIVES)}")
        _check_sg(w, self.sg_window, self.sg_order, self.sg_point, 2, 4)


# ---------------------------------------------------------------------- inner: packing


class EstimatorParams(NamedTuple):
    """``base`` the ``indi`` block's :class:`~hydrohex.control.force.InnerParams` (its H_t
    replaced if ``filter_hz`` is given); ``mode`` (``FILTERED_DIFFERENCE`` …);
    ``kalman_gain`` (3,) K (zeros past the order), ``kalman_order``; ``sg_d`` (N,) the FIR
    derivative, ``sg_h`` (N − 1,) its synchronising FIR; ``levant_l`` L (Pa/s²)."""

    base: force.InnerParams
    mode: int
    kalman_gain: np.ndarray
    kalman_order: int
    sg_d: np.ndarray
    sg_h: np.ndarray
    levant_l: float


class EstimatorState(NamedTuple):
    """``base`` the ``indi`` block's state; ``x`` (6, 3) the Kalman / Levant states;
    ``p_buffer`` (6, 2N), ``u_buffer`` (6, 2(N − 1)) the Savitzky–Golay windows (doubled
    ring buffers, :func:`fir_push`), ``position[0]`` the newest sample's index."""

    base: force.InnerState
    x: np.ndarray
    p_buffer: np.ndarray
    u_buffer: np.ndarray
    position: np.ndarray


def pack_estimator_params(base: force.InnerParams, settings: IndiEstimatorSettings,
                          levant_l: float = 1.0, filter_damping: float | None = None,
                          ) -> EstimatorParams:
    """The kernels' parameters from the ``indi`` block's and the settings."""
    period = base.period
    if settings.filter_hz is not None:
        damping = filters.BUTTERWORTH_DAMPING if filter_damping is None else filter_damping
        base = base._replace(ht=np.ascontiguousarray(
            filters.lowpass2(settings.filter_hz, damping, period)))
    mode = DERIVATIVES.index(settings.derivative)
    gain = np.zeros(3)
    if mode == KALMAN:
        if 2.0 * settings.kalman_bandwidth_hz * period >= 1.0:
            raise ValueError(f"block_settings.indi_estimator.kalman_bandwidth_hz = "
                             f"{settings.kalman_bandwidth_hz!r}: must be below the Nyquist "
                             f"frequency {0.5 / period:g} Hz")
        k = kalman_gain(settings.kalman_order, settings.kalman_bandwidth_hz, period)
        gain[:k.size] = k
    sg_d, sg_h = np.zeros(2), np.zeros(1)
    if mode == SAVITZKY_GOLAY:
        sg_d = savitzky_golay_weights(settings.sg_window, settings.sg_order, 1,
                                      settings.sg_point, period)
        sg_h = synchronising_fir(sg_d, period)
    return EstimatorParams(base=base, mode=mode, kalman_gain=gain,
                           kalman_order=int(settings.kalman_order),
                           sg_d=np.ascontiguousarray(sg_d), sg_h=np.ascontiguousarray(sg_h),
                           levant_l=float(levant_l))


def default_lipschitz(scn) -> float:
    """L of the sliding-mode estimator from a scenario: 2 × 2 C_m(0) A_p max|q̈_d|, the
    rate of the load flow's pressure term −2 C_m A_p q̇ (eq. 4.2) at the reference's
    largest jack acceleration, with a factor 2 of margin (Pa/s²)."""
    from hydrohex import trajectories
    from hydrohex.mechanics import joint_trajectory
    from hydrohex.parameters import pack_mechanics

    b = scn.hydraulic_belief
    times = np.arange(0.0, scn.end_s + 0.5 * scn.outer_period_s, scn.outer_period_s)
    pose, rate, acc = trajectories.evaluate_checked(scn.trajectory, times)
    jt = joint_trajectory(times, pose, rate, acc, pack_mechanics(scn.belief))
    qdd = float(np.abs(jt.qdd).max())
    return 2.0 * 2.0 * b.oil_stiffness(0.0) * b.piston_area_m2 * max(qdd, 0.1)


def pack_estimator(scn, settings):
    """``pack`` of the ``indi_estimator`` block: the ``indi`` block's params (from the
    belief) and the estimator's."""
    from hydrohex.blocks.controllers import _pack_inner

    if not isinstance(settings, IndiEstimatorSettings):
        raise ValueError(f"block_settings.indi_estimator = {settings!r}: must be an "
                         "IndiEstimatorSettings or a table of its fields")
    base = _pack_inner(scn, None)
    if settings.filter_hz is not None and 2.0 * settings.filter_hz * scn.inner_period_s >= 1:
        raise ValueError(f"block_settings.indi_estimator.filter_hz = {settings.filter_hz!r}: "
                         f"must be below the Nyquist frequency {0.5 / scn.inner_period_s:g} Hz")
    levant = (settings.levant_lipschitz_pa_s3 if settings.levant_lipschitz_pa_s3 is not None
              else default_lipschitz(scn) if settings.derivative == "sliding_mode" else 1.0)
    return pack_estimator_params(base, settings, levant, scn.indi.filter_damping)


def make_estimator_state(p: EstimatorParams) -> EstimatorState:
    z = np.zeros
    return EstimatorState(force.make_state(p.base), z((6, 3)), z((6, 2 * p.sg_d.size)),
                          z((6, 2 * p.sg_h.size)), z(1))


# ---------------------------------------------------------------------- inner: kernels


@njit(cache=True, error_model="numpy")
def estimator_init(state, measurement, force_ref, p):
    """The ``indi`` block's start, and every estimator at rest on the first measurement
    (Ṗ̂_L = Ĝ_A u_0: no disturbance, the windows full of the first sample)."""
    force.init_state(state.base, measurement, force_ref, p.base)
    for i in range(6):
        state.x[i, 0] = measurement[i]
        state.x[i, 1] = 0.0
        state.x[i, 2] = 0.0
        u0 = state.base.command[i]
        for j in range(state.p_buffer.shape[1]):
            state.p_buffer[i, j] = measurement[i]
        for j in range(state.u_buffer.shape[1]):
            state.u_buffer[i, j] = u0
    state.position[0] = 0.0


@njit(cache=True, error_model="numpy")
def kalman_step(x, i, y, gu, gain, order, period):
    """One predict–update of leg ``i``'s Kalman filter (state ``x[i]``): measurement y
    (Pa), model input Ĝ_A u_0 = ``gu`` (Pa/s). Returns Ṗ̂_L = Ĝ_A u_0 + d̂."""
    pm = x[i, 0] + period * (gu + x[i, 1])
    dm = x[i, 1] + period * x[i, 2] if order == 2 else x[i, 1]
    e = y - pm
    x[i, 0] = pm + gain[0] * e
    x[i, 1] = dm + gain[1] * e
    if order == 2:
        x[i, 2] += gain[2] * e
    return gu + x[i, 1]


@njit(cache=True, error_model="numpy")
def levant_step(x, i, y, gu, lipschitz, period):
    """One implicit-Euler step of Levant's first-order differentiator with the model input
    (leg ``i``, state ``x[i] = [z_0, z_1]``). With a = z_0 + T (Ĝ u_0 + z_1) − y the
    predicted error, e⁺ solves e + T λ₁ √L |e|^½ sgn e + T² λ₀ L Sgn e ∋ a: e⁺ = 0 if
    |a| ≤ T² λ₀ L (then z_1⁺ = z_1 − a/T), else e⁺ = sgn(a) s², s the positive root of
    s² + T λ₁ √L s − (|a| − T² λ₀ L) = 0 and z_1⁺ = z_1 − T λ₀ L sgn a. Returns Ṗ̂_L."""
    a = x[i, 0] + period * (gu + x[i, 1]) - y
    band = period * period * LEVANT_LAMBDA0 * lipschitz
    if abs(a) <= band:
        x[i, 1] -= a / period
        x[i, 0] = y
    else:
        sign = 1.0 if a > 0.0 else -1.0
        c = period * LEVANT_LAMBDA1 * np.sqrt(lipschitz)
        b = abs(a) - band
        s = 2.0 * b / (c + np.sqrt(c * c + 4.0 * b))  # the positive root, without cancellation
        x[i, 0] = y + sign * s * s
        x[i, 1] -= period * LEVANT_LAMBDA0 * lipschitz * sign
    return gu + x[i, 1]


@njit(cache=True, error_model="numpy")
def fir_push(buffer, i, n, k, x):
    """Write sample ``x`` of channel ``i`` into its doubled ring buffer (``buffer[i]`` of
    2n: slot k mod n and its twin n later), so that the last n samples are contiguous:
    x_{k−j} = buffer[i, k mod n + n − j], j = 0 … n − 1. Returns the newest index."""
    pos = k % n
    buffer[i, pos] = x
    buffer[i, pos + n] = x
    return pos + n


@njit(cache=True, error_model="numpy")
def fir_dot(weights, buffer, i, newest):
    """Σ_j w_j x_{k−j} over the doubled ring buffer (:func:`fir_push`)."""
    acc = 0.0
    for j in range(weights.size):
        acc += weights[j] * buffer[i, newest - j]
    return acc


@njit(cache=True, error_model="numpy")
def sg_step(state, i, y, u0, p, k):
    """Leg ``i``'s Savitzky–Golay slope of P_L and the synchronised u_0,f = h ∗ u_0 (the
    newest sample's index ``k``). Returns (Ṗ̂_L, u_0,f)."""
    newest = fir_push(state.p_buffer, i, p.sg_d.size, k, y)
    dp = fir_dot(p.sg_d, state.p_buffer, i, newest)
    newest = fir_push(state.u_buffer, i, p.sg_h.size, k, u0)
    return dp, fir_dot(p.sg_h, state.u_buffer, i, newest)


@njit(cache=True, error_model="numpy")
def indi_estimator_step(state, measurement, force_ref, qd_ref, p, out, diag):
    """Practical INDI, u = u_0,f + Ĝ_A⁻¹ (v − Ṗ̂_L), v = K_p (F_ref/A_p − P_L) (eq. 4.32),
    with the estimator ``p.mode`` (see the module docstring); the filtered difference is
    :func:`hydrohex.control.force.indi_step` itself."""
    if p.mode == FILTERED_DIFFERENCE:
        force.indi_step(state.base, measurement, force_ref, qd_ref, p.base, out, diag)
        return
    b, sb = p.base, state.base
    k = int(state.position[0]) + 1
    if p.mode == SAVITZKY_GOLAY:  # keep the index bounded (a multiple of both lengths)
        k = k % (p.sg_d.size * (p.sg_d.size - 1))
    state.position[0] = k
    for i in range(6):
        pl = measurement[i]
        u0 = measurement[6 + i] / b.spool_stroke if b.use_spool else sb.command[i]
        g = force.control_effectiveness(measurement[18 + i], pl, u0, b)
        if p.mode == KALMAN:
            dp = kalman_step(state.x, i, pl, g * u0, p.kalman_gain, p.kalman_order, b.period)
            uf = u0
        elif p.mode == SLIDING_MODE:
            dp = levant_step(state.x, i, pl, g * u0, p.levant_l, b.period)
            uf = u0
        else:
            dp, uf = sg_step(state, i, pl, u0, p, k)
        v = b.kp * (force_ref[i] / b.area - pl)
        u = min(1.0, max(-1.0, uf + (v - dp) / g))
        diag[i] = v
        sb.command[i] = u
        out[i] = u


# ---------------------------------------------------------------------- outer: packing


class MotionEstimatorParams(NamedTuple):
    """``base`` the outer ``indi`` block's :class:`~hydrohex.control.motion.OuterParams`;
    ``mode``; ``sg_d`` (N,) the FIR second derivative of q, ``sg_h`` (N − 2,) the
    synchronising FIR on the measured forces."""

    base: motion.OuterParams
    mode: int
    sg_d: np.ndarray
    sg_h: np.ndarray


class MotionEstimatorState(NamedTuple):
    base: motion.OuterState
    q_buffer: np.ndarray
    f_buffer: np.ndarray
    position: np.ndarray


def pack_motion_estimator(scn, settings):
    """``pack`` of the ``indi_motion_estimator`` block."""
    from hydrohex.blocks.controllers import _pack_outer

    if not isinstance(settings, IndiMotionEstimatorSettings):
        raise ValueError(f"block_settings.indi_motion_estimator = {settings!r}: must be an "
                         "IndiMotionEstimatorSettings or a table of its fields")
    base = _pack_outer(scn, None)
    mode = MOTION_DERIVATIVES.index(settings.derivative)
    sg_d, sg_h = np.zeros(3), np.zeros(1)
    if mode == 1:
        sg_d = savitzky_golay_weights(settings.sg_window, settings.sg_order, 2,
                                      settings.sg_point, scn.outer_period_s)
        sg_h = synchronising_fir(sg_d, scn.outer_period_s, times=2)
    return MotionEstimatorParams(base, mode, np.ascontiguousarray(sg_d),
                                 np.ascontiguousarray(sg_h))


def make_motion_estimator_state(p: MotionEstimatorParams) -> MotionEstimatorState:
    z = np.zeros
    return MotionEstimatorState(motion.make_state(p.base), z((6, 2 * p.sg_d.size)),
                                z((6, 2 * p.sg_h.size)), z(1))


@njit(cache=True, error_model="numpy")
def motion_estimator_init(state, measurement, reference, p):
    motion.init_state(state.base, measurement, reference, p.base)
    for i in range(6):
        for j in range(state.q_buffer.shape[1]):
            state.q_buffer[i, j] = measurement[i]
        for j in range(state.f_buffer.shape[1]):
            state.f_buffer[i, j] = measurement[12 + i]
    state.position[0] = 0.0


@njit(cache=True, error_model="numpy")
def indi_motion_estimator_step(state, measurement, reference, p, work, out):
    """Joint-space INDI, F_ref = F_f + Ĝ⁻¹ (v − q̈̂) (eq. 5.9, 5.26) with q̈̂ the
    least-squares second derivative and F_f = h ∗ F; the filtered difference is
    :func:`hydrohex.control.motion.indi_step` itself."""
    if p.mode == 0:
        motion.indi_step(state.base, measurement, reference, p.base, work, out)
        return
    n, m = p.sg_d.size, p.sg_h.size
    k = (int(state.position[0]) + 1) % (n * m)
    state.position[0] = k
    sb = state.base
    for i in range(6):
        newest = fir_push(state.q_buffer, i, n, k, measurement[i])
        sb.qdd_f[i] = fir_dot(p.sg_d, state.q_buffer, i, newest)
        newest = fir_push(state.f_buffer, i, m, k, measurement[12 + i])
        sb.force_f[i] = fir_dot(p.sg_h, state.f_buffer, i, newest)
    motion_indi_law(sb, measurement, reference, p.base, work, out)


@njit(cache=True, error_model="numpy")
def motion_indi_law(state, measurement, reference, p, work, out):
    """The law of :func:`hydrohex.control.motion.indi_step` on given ``state.qdd_f`` and
    ``state.force_f``."""
    for i in range(6):
        state.a[i] = p.inverse_scale * (
            reference[30 + i] + p.indi_kp * (reference[18 + i] - measurement[i])
            + p.indi_kd * (reference[24 + i] - measurement[6 + i]) - state.qdd_f[i])
    if p.g_mode == motion.G_CONSTANT:
        for r in range(6):
            acc = 0.0
            for k in range(6):
                acc += p.g_constant[r, k] * state.a[k]
            out[r] = acc
    else:
        if p.g_mode == motion.G_AT_MEASURED:
            motion._measured_pose(state, measurement, p)
            pose = state.pose
        else:
            pose = reference[0:6]
        motion.apply_inverse_effectiveness(pose, reference[6:12], state.a, p, work, state.b,
                                           out)
    for i in range(6):
        out[i] += state.force_f[i]
