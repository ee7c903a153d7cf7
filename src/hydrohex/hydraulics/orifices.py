"""Compiled spool-valve metering edges: turbulent orifice and overlap leakage (thesis eq. 3.3-3.6).

One spool, four metering edges i = 1..4 (thesis Fig. 3.2). With the spool displacement x_m
(m, positive opens supply → port 1 and port 2 → return) the *signed opening* of edge i is

    s_i = x_m (-1)^(i+1) + d_i          (d_i the underlap, negative for an overlap)

and the pressure drop across it (eq. 3.4) is Δp_1 = P_s - P_1, Δp_2 = P_s - P_2,
Δp_3 = P_2 - P_t, Δp_4 = P_1 - P_t. The port flows (eq. 3.3, 3.19) are

    Φ_p1 = Φ_e(s_1, Δp_1) - Φ_e(s_4, Δp_4)      (valve → chamber 1)
    Φ_p2 = Φ_e(s_3, Δp_3) - Φ_e(s_2, Δp_2)      (chamber 2 → valve)

Edge flow Φ_e(s, Δp) (m³/s, positive in the direction of Δp)
---------------------------------------------------------------
* open, s ≥ 0 (eq. 3.3, 3.5): turbulent orifice with the clearance-rounded opening
  x = √(s² + c²):  Φ = C_d h x √(2 |Δp| / ρ) sign Δp.
* closed, s < 0 (eq. 3.6): laminar gap flow along the overlap L = -s plus the turbulent
  loss at the edge, a Φ|Φ| + b Φ = Δp with a = ρ / (2 C_d² h² c²), b = 12 η L / (h c³).
  Solved with the cancellation-free root Φ = 2 Δp / (b + √(b² + 4 a |Δp|)).

Corrections to eq. 3.6 as printed (documented, least invasive):

1. The printed turbulent coefficient ρ / (2 C_d h² c²) has C_d to the first power. With it,
   the leakage at s → 0⁻ is √C_d h c √(2Δp/ρ), the orifice at s = 0⁺ is C_d h c √(2Δp/ρ): a
   jump of 1/√C_d (+28 % for C_d = 0.611). With C_d² (the orifice law Δp = ρ/2 (Φ/(C_d A))²
   it is meant to be) both sides are C_d h c √(2Δp/ρ): continuous. Used here.
2. The printed right-hand side -Δp (with -12 η s / (h c³) Φ) gives a leakage flowing against
   the pressure drop; the physical sign (flow down the pressure drop, the same sign as the
   orifice term it is added to in eq. 3.3) is used. c_rm and c_cm are the same clearance c.

The flow is continuous in s everywhere, but has a kink at s = 0: dΦ/ds = 0 at 0⁺ (the
opening √(s² + c²) is flat there) and 12 η C_d² h / (ρ c) (independent of Δp) at 0⁻.

Laminar regularisation at Δp = 0 (C1)
-------------------------------------
√|Δp| has an infinite slope at Δp = 0: a fully open edge with Δp → 0 (a blocked piston at
full opening) drives the chamber eigenvalue E/V dΦ/dΔp → ∞ and RK4 chatters. Write the
edge flow as Φ = 2 g Δp / (g b + 2 R(|Δp| + (g b / 2)²)) with g = C_d h x √(2/ρ) (open:
b = 0, x = √(s² + c²); closed: x = c); with R(z) = √z it is exactly the two laws above. R is
replaced below the transition pressure p_tr by the C1 even continuation
R(z) = 4 √p_tr / (5 - (z/p_tr)²), so that an open edge's flow for |Δp| < p_tr is the
cubic g √p_tr (5 y - y³)/4, y = Δp/p_tr (value and slope match √ at |y| = 1; slope at 0 is
5/4 g/√p_tr, finite). Outside |Δp| < p_tr the thesis laws are reproduced exactly; the
flow is C1 in Δp for every s, and remains continuous in s at s = 0.

A Reynolds-number transition, p_Re(x) = (ρ/8)(Re_cr ν / (C_d x))² (Re = 2Φ/(hν) for a slot,
Re_cr = (C_d/δ)² ≈ 9 with Wuest's laminar δ = 0.2) runs from ~10 Pa at full opening to
~60 bar at x = c: far too narrow at full opening to tame RK4 and far too wide near null
(it would change the thesis's null leakage). So p_tr is a fixed parameter of the spool
edges (the main spool uses 1 bar, see parameters.hydraulics).

Kernels take float64 scalars and a :class:`SpoolParams`; nothing is allocated.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.core.jit import leaf


class SpoolParams(NamedTuple):
    """Packed metering-edge parameters of one spool (SI units); build with make_spool_params.

    cd : discharge coefficient C_d (-).  width : port width h (m).
    underlap_1 .. underlap_4 : d_i (m), negative = overlap.  clearance : radial clearance c (m).
    stroke : spool stroke x_max (m), |x_m| ≤ x_max.  density : ρ (kg/m³).
    viscosity : dynamic viscosity η (Pa s).  p_transition : laminar transition pressure (Pa).
    g_open : C_d h √(2/ρ), so that an open edge passes Φ = g_open x √Δp (m³ s⁻¹ m⁻¹ Pa^-½).
    k_lam : 12 η / (h c³), the laminar overlap resistance per metre of overlap, b = k_lam L
        (Pa s m⁻³ m⁻¹).
    """

    cd: float
    width: float
    underlap_1: float
    underlap_2: float
    underlap_3: float
    underlap_4: float
    clearance: float
    stroke: float
    density: float
    viscosity: float
    p_transition: float
    g_open: float
    k_lam: float


def make_spool_params(cd, width, underlaps, clearance, stroke, density, viscosity,
                      p_transition) -> SpoolParams:
    """Pack the edges of one spool from plain floats (underlaps: four values d_1..d_4, m)."""
    d1, d2, d3, d4 = (float(d) for d in underlaps)
    return SpoolParams(
        cd=float(cd), width=float(width), underlap_1=d1, underlap_2=d2, underlap_3=d3,
        underlap_4=d4, clearance=float(clearance), stroke=float(stroke),
        density=float(density), viscosity=float(viscosity), p_transition=float(p_transition),
        g_open=float(cd) * float(width) * float(np.sqrt(2.0 / float(density))),
        k_lam=12.0 * float(viscosity) / (float(width) * float(clearance) ** 3),
    )


@leaf
def soft_sqrt(z, p_tr):
    """√z for z ≥ p_tr, else the C1 even continuation 4 √p_tr / (5 - (z/p_tr)²) (z ≥ 0, Pa).

    Always ≥ √p_tr · 4/5 > 0, so it can divide.
    """
    if z >= p_tr:
        return np.sqrt(z)
    y = z / p_tr
    return 4.0 * np.sqrt(p_tr) / (5.0 - y * y)


@leaf
def edge_flow(x_open, dp, sp):
    """Flow through one metering edge (thesis eq. 3.3, 3.5, 3.6, regularised at Δp = 0).

    Parameters
    ----------
    x_open : float
        Signed opening s = x_m (-1)^(i+1) + d_i (m); s < 0 is an overlap of length -s.
    dp : float
        Pressure drop across the edge Δp (Pa), upstream minus downstream.
    sp : SpoolParams

    Returns
    -------
    float
        Flow (m³/s), positive in the direction of the pressure drop, odd in Δp, C1 in Δp,
        continuous in s.
    """
    c = sp.clearance
    if x_open >= 0.0:
        g = sp.g_open * np.sqrt(x_open * x_open + c * c)
        return g * dp / soft_sqrt(abs(dp), sp.p_transition)
    g = sp.g_open * c  # 1/√a of the turbulent edge loss
    gb = g * sp.k_lam * (-x_open)  # g · b, b the laminar overlap resistance
    half = 0.5 * gb
    return 2.0 * g * dp / (gb + 2.0 * soft_sqrt(abs(dp) + half * half, sp.p_transition))


@leaf
def spool_flows(x_m, p_s, p_t, p_1, p_2, sp):
    """Port flows of a four-edge spool (thesis eq. 3.3/3.4; eq. 3.19 for the pilot spool).

    Parameters
    ----------
    x_m : float
        Spool displacement (m); positive opens P_s → port 1 (edge 1) and port 2 → P_t (edge 3).
    p_s, p_t : float
        Supply and return pressure (Pa, absolute).
    p_1, p_2 : float
        Port pressures (Pa, absolute): chambers 1 and 2 (or the lines' valve ends).
    sp : SpoolParams

    Returns
    -------
    (float, float)
        Φ_p1, the flow from the valve into port 1, and Φ_p2, the flow from port 2 back into
        the valve (m³/s), the sign convention of eq. 3.1.
    """
    phi_1 = edge_flow(x_m + sp.underlap_1, p_s - p_1, sp)
    phi_2 = edge_flow(-x_m + sp.underlap_2, p_s - p_2, sp)
    phi_3 = edge_flow(x_m + sp.underlap_3, p_2 - p_t, sp)
    phi_4 = edge_flow(-x_m + sp.underlap_4, p_1 - p_t, sp)
    return phi_1 - phi_4, phi_3 - phi_2


@njit(cache=True, error_model="numpy")
def supply_return_flows(x_m, p_s, p_t, p_1, p_2, sp):
    """Flow drawn from the supply (edges 1 + 2) and delivered to the return (edges 3 + 4), m³/s.

    Same inputs as :func:`spool_flows`; for power and mass-balance bookkeeping.
    """
    phi_1 = edge_flow(x_m + sp.underlap_1, p_s - p_1, sp)
    phi_2 = edge_flow(-x_m + sp.underlap_2, p_s - p_2, sp)
    phi_3 = edge_flow(x_m + sp.underlap_3, p_2 - p_t, sp)
    phi_4 = edge_flow(-x_m + sp.underlap_4, p_1 - p_t, sp)
    return phi_1 + phi_2, phi_3 + phi_4
