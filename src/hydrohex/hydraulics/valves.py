"""Compiled servo-valves: ideal, second-order and three-stage (thesis eq. 3.11-3.22).

Every variant maps a normalised command u_r ∈ [-1, 1] (clipped) to the main spool position
x_m (m), with x_m = u_r · x_max in steady state; x_m > 0 opens supply → chamber 1 and
chamber 2 → return (the metering edges are in :mod:`hydrohex.hydraulics.orifices`).

``ideal``         no state: x_m = u_r x_max (:func:`ideal_spool_position`).
``second_order``  x = [x_m, v_m]: ẍ_m = ω² (u_r x_max - x_m) - 2 ζ ω ẋ_m with a rate limit
                  |v_m| ≤ v_max and a stroke stop at ±x_lim (:func:`second_order_derivatives`).
``three_stage``   x = [x_f, ẋ_f, x_s, ẋ_s, P_n1, P_n2, P_n3, x_m] (m, m/s, m, m/s, Pa, Pa, Pa, m):
                  torque motor, flapper-nozzle, pilot spool with feedback spring, quasi-static
                  main spool in a position loop (:func:`three_stage_derivatives`).

Signs of the three-stage valve (thesis Fig. 3.3, eq. 3.11-3.19)
---------------------------------------------------------------
x_f is the flapper displacement at the nozzles (x_f = l_f θ, θ the armature angle): x_f > 0
widens the gap of nozzle 1 (x_f0 + x_f) and narrows nozzle 2 (x_f0 - x_f), so P_n1 falls and
P_n2 rises. P_n2 pushes the pilot spool towards +x_s (eq. 3.14), which compresses chamber 1
(+A_s ẋ_s in eq. 3.15). x_s > 0 opens pilot edges 1 (P_s → main-spool end chamber m1) and
3 (end chamber m2 → P_t), so the main spool moves towards +x_m (eq. 3.19-3.20). A positive
current gives a positive torque and x_f > 0, so u = K_pm (u_r - K_ms x_m) (eq. 3.22) with
K_ms = 1/x_max closes a negative feedback loop.

Feedback spring (not printed in the thesis; Merritt ch. 5, Moog two-stage valve): the wire
hangs from the armature, its ball end sits at l_f + l_fbs below the pivot in a groove of the
pilot spool, which moves opposite to the flapper. Its tip deflection is
δ = (l_f + l_fbs) θ + x_s, the tip force K_fbs δ, so

    T_fbs = K_fbs (l_f + l_fbs) ((l_f + l_fbs) x_f / l_f + x_s),

and the force on the spool T_fbs / (l_f + l_fbs).

Torque motor (eq. 3.12): T_t = K_t i + K_b θ, K_b the magnetic (negative) spring in N m/rad
(the thesis's "K_b x_f" read with θ = x_f / l_f), i = clip(K_ca u, ±i_max) the coil current.

Flapper (eq. 3.11, multiplied by l_f): J_a θ̈ = T_t - B_a θ̇ - K_a θ - T_fbs + l_f (F_f1 - F_f2)
with the nozzle forces of eq. 3.13 (the gaps clipped at 0: a closed nozzle passes nothing).

Pilot spool (eq. 3.14): M_s ẍ_s = A_s (P_n2 - P_n1) - B_s ẋ_s - T_fbs / (l_f + l_fbs) - F_ax.
F_ax is the steady axial (Bernoulli) flow force, which always tends to close a metering edge:
each edge's jet carries the momentum flux ρ Φ_i v_i cos 69° (jet velocity C_v √(2|Δp_i|/ρ),
jet angle 69° for a sharp edge), i.e. 2 C_d C_v h_s x_i Δp_i cos 69° for an open edge (Merritt
ch. 5, steady-state flow force), evaluated with the edge flows of eq. 3.19 so that the null
region (underlap, clearance) is treated alike in flow and force. Edges 1 and 3 (opened by
+x_s) push towards -x_s, edges 2 and 4 towards +x_s. Transient flow forces are
neglected (the damping length is short in a pilot stage).

Nozzle chambers (eq. 3.15-3.18) with constant volumes V_n1 = V_n2 and V_n3; every fixed
orifice (inlets A_0, nozzle curtains π d_n gap, drain A_n3) uses the turbulent law
C_d A √(2 |Δp| / ρ) sign Δp with the same C1 regularisation below p_tr as the spool edges.

Main spool (eq. 3.19-3.21): no mass, no compressibility, so both end chambers have the same
pressure P_m, the unknown of Φ_m1(P_m) = Φ_m2(P_m) (flow into end chamber m1 = flow out of
m2); Φ_m1 - Φ_m2 falls monotonically with P_m and changes sign on [P_t, P_s], solved by a
safeguarded Newton iteration (bisection fallback, fixed budget). Then ẋ_m = Φ_m / A_m; the
spool stops at ±x_stop (slightly beyond x_max): there ẋ_m = 0 while the flow pushes outward.

The pilot edge flows (eq. 3.19 = eq. 3.3 with the pilot's parameters, edges as eq. 3.5/3.6)
use :func:`_pilot_edge_flow`, a private copy of the shared metering-edge law
(:func:`hydrohex.hydraulics.orifices.edge_flow`, same formula and regularisation) that also
returns dΦ/dΔp for the Newton solve.

Not modelled: coil inductance (the current follows u at once), pilot spool end stops (the
current limit keeps x_s below its rated opening), flapper-nozzle contact (by design the
flapper stays below half the null gap at the current limit), chamber volume change with x_s.

Stiffness: with the SRS parameters the fastest mode at null is the pilot spool on its oil
springs, λ = -2.6e3 ± 2.73e4j 1/s; fixed-step RK4 is stable for h ≤ 107 µs, so use
3 sub-steps (66.7 µs) per 0.2 ms plant step. The second-order valve needs none.

Kernels take float64 scalars/arrays and the NamedTuples below; nothing is allocated.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.core.jit import leaf


class SecondOrderParams(NamedTuple):
    """Packed second-order valve (SI). x_max: rated stroke (m); omega: natural frequency
    (rad/s); zeta: damping ratio (-); v_max: spool rate limit (m/s); x_lim: stroke stop (m);
    k_reset: rate (1/s) at which the stop pulls the states back."""

    x_max: float
    omega: float
    zeta: float
    v_max: float
    x_lim: float
    k_reset: float


class ThreeStageParams(NamedTuple):
    """Packed three-stage valve (SI units; symbols of thesis eq. 3.11-3.22).

    x_max, x_stop : rated main spool stroke, mechanical stop (m).  A_m : main spool area (m²).
    K_pm : position-loop gain (-).  K_ms : spool sensor gain 1/x_max (1/m).
    K_ca, i_max : coil current per unit command, current limit (A).
    K_t : torque constant (N m/A).  K_b : magnetic spring (N m/rad).  K_a : flexure (N m/rad).
    J_a : armature inertia (kg m²).  B_a : armature damping (N m s/rad).
    l_f : pivot to nozzle (m).  l_fbs : nozzle to feedback-spring ball (m).
    K_fbs : feedback spring tip stiffness (N/m).
    d_n : nozzle diameter (m).  A_n : nozzle area (m²).  x_f0 : null gap (m).
    A_0 : inlet orifice area (m²).  A_n3 : drain orifice area (m²).
    g_n : C_d √(2/ρ) of the first-stage orifices.  k_nf : 16 C_d² / d_n² (eq. 3.13, 1/m²).
    E_V_n, E_V_n3 : E/V of the nozzle and drain chambers (Pa/m³).
    A_s : pilot spool area (m²).  M_s : pilot spool mass (kg).  B_s : viscous friction (N s/m).
    d_s1 .. d_s4 : pilot underlaps (m).  c_s : pilot radial clearance (m).
    g_s : C_d h_s √(2/ρ) of the pilot edges.  k_lam_s : 12 η / (h_s c_s³).
    k_ff : C_v cos 69° √(2ρ), flow force per unit flow and √Δp (N s/(m³ Pa^½)).
    p_tr : regularisation pressure of all orifices (Pa).
    """

    x_max: float
    x_stop: float
    A_m: float
    K_pm: float
    K_ms: float
    K_ca: float
    i_max: float
    K_t: float
    K_b: float
    K_a: float
    J_a: float
    B_a: float
    l_f: float
    l_fbs: float
    K_fbs: float
    d_n: float
    A_n: float
    x_f0: float
    A_0: float
    A_n3: float
    g_n: float
    k_nf: float
    E_V_n: float
    E_V_n3: float
    A_s: float
    M_s: float
    B_s: float
    d_s1: float
    d_s2: float
    d_s3: float
    d_s4: float
    c_s: float
    g_s: float
    k_lam_s: float
    k_ff: float
    p_tr: float


# state indices of the three-stage valve
X_F, V_F, X_S, V_S, P_N1, P_N2, P_N3, X_M = 0, 1, 2, 3, 4, 5, 6, 7
N_THREE_STAGE = 8
N_SECOND_ORDER = 2

_NEWTON_ITERATIONS = 40


@leaf
def _clip_unit(u):
    return min(1.0, max(-1.0, u))


@njit(cache=True, error_model="numpy")
def ideal_spool_position(u_r, vp):
    """Ideal valve: x_m = clip(u_r, -1, 1) · x_max (m); ``vp`` any packed valve with x_max."""
    return _clip_unit(u_r) * vp.x_max


class TabulatedCommand(NamedTuple):
    """One valve block under a command tabulated at half steps (for :func:`tabulated_rates`)."""

    derivatives: object  # the block's derivatives(x, o, u, p_s, p_t, params, dx)
    u: np.ndarray  # the command at every half step
    p_s: float
    p_t: float
    params: object


@njit(cache=True, error_model="numpy")
def tabulated_rates(x, t, node, run, dx):
    """A valve block alone for the recorded RK4 of :func:`~hydrohex.core.integrate.rk4_for`."""
    run.derivatives(x, 0, run.u[node], run.p_s, run.p_t, run.params, dx)


class IdealParams(NamedTuple):
    """The ideal valve: only the main-spool stroke x_max (m)."""

    x_max: float


@leaf
def ideal_block_derivatives(x, o, u_r, p_s, p_t, vp, dx):
    """The ideal valve has no states."""


@leaf
def ideal_block_spool_position(x, o, u_r, vp):
    """Output of the ideal valve block: x_m = clip(u_r) x_max (m)."""
    return _clip_unit(u_r) * vp.x_max


# --------------------------------------------------------------------------- second order


@leaf
def second_order_rates(xm, v, u_r, vp):
    """(ẋ_m, v̇_m) of :func:`second_order_derivatives` from scalars: the engine's valve
    loop integrates the second-order valve on locals, with no arrays to bind."""
    rate = 2.0 * vp.zeta * vp.omega
    k = vp.k_reset
    v_c = vp.omega / (2.0 * vp.zeta) * (_clip_unit(u_r) * vp.x_max - xm)
    v_c = min(vp.v_max, max(-vp.v_max, v_c))
    acc = rate * (v_c - v)
    vel = v
    if xm >= vp.x_lim:
        vel = min(v, -k * (xm - vp.x_lim))
        if v > 0.0:
            acc = min(acc, -k * v)
    elif xm <= -vp.x_lim:
        vel = max(v, -k * (xm + vp.x_lim))
        if v < 0.0:
            acc = max(acc, -k * v)
    return vel, acc


@njit(cache=True, error_model="numpy")
def second_order_derivatives(x, u_r, vp, dx):
    """Second-order valve with rate limit and stroke stop.

    Parameters
    ----------
    x : (2,) float64
        [x_m (m), v_m (m/s)].
    u_r : float
        Normalised command (-), clipped to [-1, 1].
    vp : SecondOrderParams
    dx : (2,) float64
        Output, [ẋ_m, v̇_m].

    Notes
    -----
    Written as a velocity loop inside a position loop: the velocity command
    v_c = ω/(2ζ) (u_r x_max - x_m) is followed with the rate 2ζω,
    v̇_m = 2ζω (v_c - v_m), which is exactly ẍ_m = ω² (u_r x_max - x_m) - 2ζω ẋ_m, the
    transfer function ω² / (s² + 2ζω s + ω²). Rate limit: v_c is clipped to ±v_max, so
    |v_m| approaches v_max smoothly (time constant 1/(2ζω) = 0.76 ms at 150 Hz) and never
    exceeds it, with no windup; it engages for errors above 2ζ v_max/ω, as the current
    limit of the three-stage valve does. Stroke stop at ±x_lim (hard stop): there ẋ_m may
    only point inwards (an excess left by a Runge-Kutta step, at most h v_max, is pulled
    back at k_reset) and an outward velocity decays at least at k_reset (the spool hit the
    stop), so the spool leaves the stop as soon as the command asks. k_reset = 2ω.
    """
    dx[0], dx[1] = second_order_rates(x[0], x[1], u_r, vp)


@leaf
def second_order_block_derivatives(x, o, u_r, p_s, p_t, vp, dx):
    """The valve block form of :func:`second_order_derivatives` (states from ``o``)."""
    dx[o], dx[o + 1] = second_order_rates(x[o], x[o + 1], u_r, vp)


@leaf
def second_order_spool_position(x, o, u_r, vp):
    """Output of the second-order valve block: x_m (m)."""
    return x[o]


@njit(cache=True, error_model="numpy", _nrt=False)
def second_order_advance(valve_x, command, n_nodes, per_node, h, vp, xm_nodes):
    """The six second-order valves over ``n_nodes`` × ``per_node`` RK4 steps of ``h``,
    on scalars: the arithmetic of the classical RK4 of
    :func:`second_order_block_derivatives` (the engine's generic valve RK4, to the last
    bit), without a state array per stage. x_m at the nodes into ``xm_nodes``; False if a
    state became non-finite."""
    for i in range(6):
        o = i * N_SECOND_ORDER
        xm, v, u = valve_x[o], valve_x[o + 1], command[i]
        xm_nodes[0, i] = xm
        for k in range(n_nodes):
            for _ in range(per_node):
                k1x, k1v = second_order_rates(xm, v, u, vp)
                k2x, k2v = second_order_rates(xm + h * 0.5 * k1x, v + h * 0.5 * k1v, u, vp)
                k3x, k3v = second_order_rates(xm + h * 0.5 * k2x, v + h * 0.5 * k2v, u, vp)
                k4x, k4v = second_order_rates(xm + h * 1.0 * k3x, v + h * 1.0 * k3v, u, vp)
                xm += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
            xm_nodes[k + 1, i] = xm
        valve_x[o], valve_x[o + 1] = xm, v
        if not (np.isfinite(xm) and np.isfinite(v)):
            return False
    return True


@njit(cache=True, error_model="numpy")
def second_order_null_state(vp, x_out):
    """Equilibrium of the second-order valve at u_r = 0 (zeros) into ``x_out`` (2,)."""
    x_out[0] = 0.0
    x_out[1] = 0.0


# --------------------------------------------------------------------------- orifices


@leaf
def _soft_sqrt(z, p_tr):
    """(R, dR/dz): √z for z ≥ p_tr, else the C1 continuation 4√p_tr / (5 - (z/p_tr)²)."""
    if z >= p_tr:
        r = np.sqrt(z)
        return r, 0.5 / r
    y = z / p_tr
    den = 5.0 - y * y
    rs = np.sqrt(p_tr)
    return 4.0 * rs / den, 8.0 * rs * y / (p_tr * den * den)


@leaf
def _orifice_flow(g, dp, p_tr):
    """Fixed turbulent orifice: (Φ, dΦ/dΔp) with g = C_d A √(2/ρ), regularised below p_tr."""
    a = abs(dp)
    r, dr = _soft_sqrt(a, p_tr)
    return g * dp / r, g * (r - a * dr) / (r * r)


@njit(cache=True, error_model="numpy")
def _pilot_edge_flow(x_open, dp, vp):
    """One pilot-spool metering edge (eq. 3.19 with eq. 3.5/3.6): (Φ (m³/s), dΦ/dΔp).

    ``x_open`` is the signed opening s = x_s (-1)^(i+1) + d_si (m), ``dp`` the drop (Pa).
    Open (s ≥ 0): C_d h_s √(s² + c_s²) √(2|Δp|/ρ) sign Δp. Closed: laminar overlap flow in
    series with the edge loss, a Φ|Φ| + b Φ = Δp, b = 12 η (-s) / (h_s c_s³), solved as
    Φ = 2 g Δp / (g b + 2 √(|Δp| + (g b/2)²)), g = C_d h_s c_s √(2/ρ) (= 1/√a). Every √ is
    regularised C1 below p_tr, exactly as :func:`hydrohex.hydraulics.orifices.edge_flow`
    (kept separate because the Newton solve for P_m also needs dΦ/dΔp).
    """
    c = vp.c_s
    if x_open >= 0.0:
        g = vp.g_s * np.sqrt(x_open * x_open + c * c)
        return _orifice_flow(g, dp, vp.p_tr)
    g = vp.g_s * c
    gb = g * vp.k_lam_s * (-x_open)
    half = 0.5 * gb
    a = abs(dp)
    r, dr = _soft_sqrt(a + half * half, vp.p_tr)
    den = gb + 2.0 * r
    return 2.0 * g * dp / den, 2.0 * g * (den - 2.0 * a * dr) / (den * den)


@njit(cache=True, error_model="numpy")
def _pilot_edges(x_s, p_m, p_s, p_t, vp):
    """The four pilot edge flows (m³/s) and their slopes dΦ/dΔp at P_m1 = P_m2 = p_m.

    Edge 1: P_s → m1 (opened by +x_s), 2: P_s → m2 (by -x_s), 3: m2 → P_t (by +x_s),
    4: m1 → P_t (by -x_s); Δp_1 = Δp_2 = P_s - P_m, Δp_3 = Δp_4 = P_m - P_t (eq. 3.4).
    """
    e1, de1 = _pilot_edge_flow(x_s + vp.d_s1, p_s - p_m, vp)
    e2, de2 = _pilot_edge_flow(-x_s + vp.d_s2, p_s - p_m, vp)
    e3, de3 = _pilot_edge_flow(x_s + vp.d_s3, p_m - p_t, vp)
    e4, de4 = _pilot_edge_flow(-x_s + vp.d_s4, p_m - p_t, vp)
    return e1, e2, e3, e4, de1 + de2 + de3 + de4


@njit(cache=True, error_model="numpy")
def main_spool_pressure(x_s, p_s, p_t, vp):
    """Solve eq. 3.20/3.21 for the main-spool end-chamber pressure P_m (Pa).

    Returns (P_m, Φ_m, F_ax): Φ_m = (Φ_m1 + Φ_m2)/2 the pilot flow that moves the main
    spool (m³/s, eq. 3.19 with Φ_m1 = e1 - e4, Φ_m2 = e3 - e2) and the pilot flow force
    (N, see :func:`pilot_flow_force`). Safeguarded Newton on the monotone
    f(P) = Φ_m1 - Φ_m2 (f' = -Σ dΦ_i/dΔp < 0) in the bracket [min(P_t, P_s), max(P_t, P_s)]
    (f ≥ 0 at P_t, ≤ 0 at P_s), bisection when a Newton step leaves the bracket, at most 40
    iterations, stopping when the step is below 1e-6 Pa. A symmetric pilot gives
    P_m = (P_s + P_t)/2 at once.
    """
    lo = min(p_s, p_t)
    hi = max(p_s, p_t)
    p = 0.5 * (lo + hi)
    e1, e2, e3, e4, de = _pilot_edges(x_s, p, p_s, p_t, vp)
    for _ in range(_NEWTON_ITERATIONS):
        f = (e1 - e4) - (e3 - e2)
        if f == 0.0:
            break
        if f > 0.0:
            lo = p
        else:
            hi = p
        p_new = p + f / de if de > 0.0 else 0.5 * (lo + hi)
        if not (lo < p_new < hi):
            p_new = 0.5 * (lo + hi)
        step = abs(p_new - p)
        p = p_new
        e1, e2, e3, e4, de = _pilot_edges(x_s, p, p_s, p_t, vp)
        if step < 1e-6:
            break
    phi_m = 0.5 * ((e1 - e4) + (e3 - e2))
    return p, phi_m, pilot_flow_force(e1, e2, e3, e4, p, p_s, p_t, vp)


@njit(cache=True, error_model="numpy")
def pilot_flow_force(e1, e2, e3, e4, p_m, p_s, p_t, vp):
    """Steady axial flow force on the pilot spool F_ax (N), positive towards -x_s (eq. 3.14).

    Each edge's jet carries the momentum flux ρ Φ_i v_i cos 69° with the jet velocity
    v_i = C_v √(2 |Δp_i| / ρ): F_i = C_v cos 69° √(2 ρ |Δp_i|) |Φ_i| (for an open edge
    2 C_d C_v h x_i Δp_i cos 69°), with the edge flows of eq. 3.19 so that
    the null region (underlap, clearance) is the same as for the flow. It tends to close
    the edge: edges 1 and 3 (opened by +x_s) push towards -x_s, edges 2 and 4 towards +x_s.
    """
    r_s = np.sqrt(abs(p_s - p_m))
    r_t = np.sqrt(abs(p_m - p_t))
    return vp.k_ff * ((abs(e1) - abs(e2)) * r_s + (abs(e3) - abs(e4)) * r_t)


@njit(cache=True, error_model="numpy")
def coil_current(u_r, x_m, vp):
    """Torque-motor current i (A) of the P loop u = K_pm (u_r - K_ms x_m) (eq. 3.22), clipped."""
    u = vp.K_pm * (_clip_unit(u_r) - vp.K_ms * x_m)
    return min(vp.i_max, max(-vp.i_max, vp.K_ca * u))


# --------------------------------------------------------------------------- three stage


@njit(cache=True, error_model="numpy")
def three_stage_block_derivatives(x, o, u_r, p_s, p_t, vp, dx):
    """Three-stage servo-valve with main-spool position loop (thesis eq. 3.11-3.22).

    Parameters
    ----------
    x : float64 array, the valve's 8 states from offset ``o``
        [x_f (m), ẋ_f (m/s), x_s (m), ẋ_s (m/s), P_n1, P_n2, P_n3 (Pa, absolute), x_m (m)]:
        flapper displacement at the nozzles, pilot spool, the two nozzle (pilot end)
        chambers and the flapper (drain) chamber, main spool.
    u_r : float
        Normalised command (-), clipped to [-1, 1]; steady state x_m = u_r x_max.
    p_s, p_t : float
        Supply (also the pilot supply) and return pressure (Pa, absolute).
    vp : ThreeStageParams
    dx : float64 array, the valve's 8 derivatives from offset ``o``
        Output, the time derivatives; dx[7] is the main spool velocity ẋ_m (m/s).
    """
    x_f = x[o + X_F]
    v_f = x[o + V_F]
    x_s = x[o + X_S]
    v_s = x[o + V_S]
    p_1 = x[o + P_N1]
    p_2 = x[o + P_N2]
    p_3 = x[o + P_N3]
    x_m = x[o + X_M]
    l_f = vp.l_f
    l_w = vp.l_f + vp.l_fbs
    # torque motor (eq. 3.12, 3.22) and feedback spring
    theta = x_f / l_f
    t_t = vp.K_t * coil_current(u_r, x_m, vp) + vp.K_b * theta
    t_fbs = vp.K_fbs * l_w * (l_w * theta + x_s)
    # nozzle flows (eq. 3.17), inlet orifices (eq. 3.16), drain (eq. 3.18)
    gap_1 = max(vp.x_f0 + x_f, 0.0)
    gap_2 = max(vp.x_f0 - x_f, 0.0)
    curtain = vp.g_n * np.pi * vp.d_n
    phi_n1, _ = _orifice_flow(curtain * gap_1, p_1 - p_3, vp.p_tr)
    phi_n2, _ = _orifice_flow(curtain * gap_2, p_2 - p_3, vp.p_tr)
    phi_01, _ = _orifice_flow(vp.g_n * vp.A_0, p_s - p_1, vp.p_tr)
    phi_02, _ = _orifice_flow(vp.g_n * vp.A_0, p_s - p_2, vp.p_tr)
    phi_d, _ = _orifice_flow(vp.g_n * vp.A_n3, p_3 - p_t, vp.p_tr)
    # nozzle forces on the flapper (eq. 3.13) and the flapper (eq. 3.11)
    f_1 = vp.A_n * (p_1 + vp.k_nf * gap_1 * gap_1 * (p_1 - p_3))
    f_2 = vp.A_n * (p_2 + vp.k_nf * gap_2 * gap_2 * (p_2 - p_3))
    torque = t_t - vp.B_a * v_f / l_f - vp.K_a * theta - t_fbs + l_f * (f_1 - f_2)
    dx[o + X_F] = v_f
    dx[o + V_F] = l_f * torque / vp.J_a
    # main spool end-chamber pressure and pilot flow (eq. 3.19-3.21), pilot spool (eq. 3.14)
    _, phi_m, f_ax = main_spool_pressure(x_s, p_s, p_t, vp)
    dx[o + X_S] = v_s
    dx[o + V_S] = (vp.A_s * (p_2 - p_1) - vp.B_s * v_s - t_fbs / l_w - f_ax) / vp.M_s
    # nozzle chamber pressures (eq. 3.15, 3.18)
    dx[o + P_N1] = vp.E_V_n * (phi_01 - phi_n1 + vp.A_s * v_s)
    dx[o + P_N2] = vp.E_V_n * (phi_02 - phi_n2 - vp.A_s * v_s)
    dx[o + P_N3] = vp.E_V_n3 * (phi_n1 + phi_n2 - phi_d)
    # main spool (eq. 3.20) with its mechanical stops
    v_m = phi_m / vp.A_m
    if (x_m >= vp.x_stop and v_m > 0.0) or (x_m <= -vp.x_stop and v_m < 0.0):
        v_m = 0.0
    dx[o + X_M] = v_m


@njit(cache=True, error_model="numpy")
def three_stage_derivatives(x, u_r, p_s, p_t, vp, dx):
    """:func:`three_stage_block_derivatives` of a valve whose states are all of ``x``."""
    three_stage_block_derivatives(x, 0, u_r, p_s, p_t, vp, dx)


@leaf
def three_stage_spool_position(x, o, u_r, vp):
    """Output of the three-stage valve block: its main-spool position x_m (m)."""
    return x[o + X_M]


@njit(cache=True, error_model="numpy")
def _null_nozzle_pressure(p_3, p_s, vp):
    """P_n of a nozzle chamber at x_f = 0 given P_n3: Φ_0(P_n) = Φ_n(P_n) by bisection."""
    lo = min(p_3, p_s)
    hi = max(p_3, p_s)
    g_n = vp.g_n * np.pi * vp.d_n * vp.x_f0
    g_0 = vp.g_n * vp.A_0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f = _orifice_flow(g_0, p_s - mid, vp.p_tr)[0] - _orifice_flow(g_n, mid - p_3, vp.p_tr)[0]
        if f > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * (1.0 + abs(mid)):
            break
    return 0.5 * (lo + hi)


@njit(cache=True, error_model="numpy")
def three_stage_null_state(p_s, p_t, vp, x_out):
    """Equilibrium of the three-stage valve at u_r = 0 into ``x_out`` (8,).

    x_f = ẋ_f = x_s = ẋ_s = x_m = 0; P_n1 = P_n2 = P_n from Φ_0 = Φ_n (eq. 3.15-3.17) and
    P_n3 from Φ_n1 + Φ_n2 = drain flow (eq. 3.18), nested bisections. The same pressures are
    the equilibrium for any constant command u_r with x_m = u_r x_max (the current is then
    zero), so the engine may set x_out[7] itself.
    """
    lo = min(p_t, p_s)
    hi = max(p_t, p_s)
    g_n = vp.g_n * np.pi * vp.d_n * vp.x_f0
    g_d = vp.g_n * vp.A_n3
    for _ in range(200):
        p_3 = 0.5 * (lo + hi)
        p_n = _null_nozzle_pressure(p_3, p_s, vp)
        f = 2.0 * _orifice_flow(g_n, p_n - p_3, vp.p_tr)[0] - _orifice_flow(g_d, p_3 - p_t,
                                                                            vp.p_tr)[0]
        if f > 0.0:
            lo = p_3
        else:
            hi = p_3
        if hi - lo <= 1e-13 * (1.0 + abs(p_3)):
            break
    p_3 = 0.5 * (lo + hi)
    p_n = _null_nozzle_pressure(p_3, p_s, vp)
    for j in range(N_THREE_STAGE):
        x_out[j] = 0.0
    x_out[P_N1] = p_n
    x_out[P_N2] = p_n
    x_out[P_N3] = p_3
