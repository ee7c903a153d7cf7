"""Compiled kinematics and Newton-Euler dynamics of a 6-UPS hexapod with inertial legs.

Conventions
-----------
Frames: x forward, y right, z down. The pose is ``z = [c, Φ]``: ``c`` the position of the
platform frame's origin in the base frame (m), ``Φ = [φ, θ, ψ]`` roll, pitch, yaw (rad) with
``T_ba = Rz(ψ) Ry(θ) Rx(φ)``. The platform velocity is ``s = [ċ, ω]`` with ω the angular
velocity in the base frame; ``ω = E(Φ) Φ̇``. Every vector below is in the base frame.

Each leg i runs from its lower gimbal ``b_i`` (universal joint on the base) to its upper
gimbal ``u_i = c + q_i``, ``q_i = T_ba p_i`` (spherical joint on the platform). Its two parts
are the cylinder (mass m1, transverse inertia i1 about its centre of gravity at r1 from the
lower gimbal) and the piston (m2, i2, centre of gravity at r2 from the upper gimbal).

Leg dynamics (the terms Q_i and V_i of thesis eq. 3.28, derived here)
-------------------------------------------------------------------
The thesis (after Dasgupta & Mruthyunjaya 1998) writes the force that the platform exerts
on leg i at its upper gimbal as ``F_s = Q_i A_i + V_i - F_i l_i`` with
``A_i = c̈ + ω̇ × q_i`` (eq. 3.27-3.29) but does not give Q_i and V_i. With
``L l = u - b``, ``u̇ = ċ + ω × q``, ``L̇ = l·u̇``, the leg's angular velocity (no spin about
its own axis, whose inertia is neglected) is ``W = l × u̇ / L`` and ``l̇ = W × l``. Then:

* ``Ẇ = (l × ü)/L - 2 L̇ W / L``  (uses ``l̇ × u̇ = -L̇ W``),
* ``l̈ = P ü / L - 2 (L̇/L) l̇ - |W|² l``, with the transverse projector ``P = E - l lᵀ``,
* cog accelerations ``a1 = r1 l̈`` and ``a2 = ü - r2 l̈``.

The leg's moment balance about the fixed point b (eq. 3.24; the universal joint carries no
moment because the axial inertia is zero, and ``W × I W = 0`` for ``I = i (E - l lᵀ)``):
``L l × F_s = D``, ``D = m1 r1 l × a1 + m2 (L - r2) l × a2 + (i1 + i2) Ẇ - m_g l × g``,
``m_g = m1 r1 + m2 (L - r2)``. Inserting the kinematics:
``D = (I_b/L) l × ü - 2 (L̇/L) I_c W - m_g l × g`` with
``I_b = m1 r1² + m2 (L - r2)² + i1 + i2`` (the leg's inertia about b) and
``I_c = m1 r1² + i1 + i2 - m2 r2 (L - r2)``. Its transverse part gives
``F_s,⊥ = D × l / L`` (eq. 3.25). The piston's axial Newton equation (eq. 3.26) gives
``l·F_s = m2 (l·ü + r2 |W|²) - m2 l·g - F``. Together, with ``ü = A + ω × (ω × q)``:

    Q = m2 l lᵀ + (I_b / L²) P
    V = m2 r2 |W|² l - 2 (L̇ / L²) I_c l̇ - m2 (l·g) l - (m_g / L) P g + Q (ω × (ω × q))

Platform (eq. 3.30-3.33): with R = T_ba r_cog and I_p = T_ba I T_baᵀ the closed form is
``M(z) ṡ + η(z, s) = H F`` with ``H_i = [l_i; q_i × l_i]`` (so H = J_q,sᵀ),

    M = [[M_p E, -M_p R̃], [M_p R̃, I_p + M_p (|R|² E - R Rᵀ)]]
        + Σ [[Q_i, -Q_i q̃_i], [q̃_i Q_i, -q̃_i Q_i q̃_i]]
    η = [M_p (ω × (ω × R) - g); ω × I_p ω + M_p R × ((ω·R) ω - g)] + Σ [V_i; q_i × V_i]

The legless model (thesis §5.3.3) is the same with m1 = m2 = i1 = i2 = 0.

All kernels work on float64 arrays and write into arrays passed in: nothing is allocated
per step, except in the convenience wrappers marked so. The parameters
(:class:`MechParams`) are float tuples and the dynamics' scratch is one structured record
(:data:`MECH_WORK`), so that the engine, which inlines these kernels into its step loop,
does no reference counting for them (their docstrings say why).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.core.jit import leaf


class MechParams(NamedTuple):
    """Packed mechanical parameters (SI units) for the kernels.

    upper : 6 upper gimbals p_i in the platform frame, each an (x, y, z) float tuple.
    lower : 6 lower gimbals b_i in the base frame, each an (x, y, z) float tuple.
    mass : platform mass (kg).  cog : (x, y, z) platform centre of gravity, platform frame (m).
    inertia : platform inertia about its cog, platform frame (kg m²), as 3 rows of 3 floats.
    m1, m2, i1, i2, r1, r2 : leg cylinder/piston mass (kg), transverse inertia (kg m²),
        cog distance from the lower/upper gimbal (m).
    gravity : (x, y, z) gravity acceleration in the base frame (m/s²).

    The vectors and matrices are float tuples (``upper[i][k]``, ``inertia[a][b]``), not
    arrays: the engine inlines the kernels into its step loop, and every inlined binding of
    a NamedTuple that holds arrays costs an atomic reference-count increment and decrement
    per array; float tuples are plain values and cost nothing.
    """

    upper: tuple
    lower: tuple
    mass: float
    cog: tuple
    inertia: tuple
    m1: float
    m2: float
    i1: float
    i2: float
    r1: float
    r2: float
    gravity: tuple


#: The scratch arrays of the dynamics kernels, as the fields of one structured record
#: (allocate with :func:`make_work`; the kernels read them as attributes, ``w.rot``).
#: A record rather than a NamedTuple of arrays: its fields are views into one buffer that
#: the compiled code does not reference-count, whereas every binding of a NamedTuple of
#: arrays in an inlined kernel can cost an atomic increment and decrement per array (numba
#: prunes them only in simple control flow). Fixed shapes, so one compiled type.
MECH_WORK = np.dtype([
    ("rot", np.float64, (3, 3)),  # T_ba
    ("q", np.float64, (6, 3)),  # gimbal offsets T_ba p_i
    ("l", np.float64, (6, 3)),  # unit leg vectors
    ("length", np.float64, (6,)),  # leg lengths
    ("mass_matrix", np.float64, (6, 6)),
    ("eta", np.float64, (6,)),
    ("h", np.float64, (6, 6)),  # force transformation H
    ("lu", np.float64, (6, 6)),  # scratch for the linear solves
    ("rhs", np.float64, (6,)),
    ("vec", np.float64, (6,)),  # scratch
    ("m3", np.float64, (4, 3, 3)),  # scratch
    ("r3", np.float64, (3,)),  # scratch
], align=True)


def make_work() -> np.record:
    """Allocate the scratch of the dynamics kernels: a zeroed :data:`MECH_WORK` record."""
    return np.zeros(1, MECH_WORK).view(np.recarray)[0]


# --------------------------------------------------------------------------- rotations


@leaf
def rotation_matrix(phi, theta, psi, out):
    """T_ba = Rz(ψ) Ry(θ) Rx(φ): platform-frame vectors to the base frame."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    out[0, 0] = cp * ct
    out[0, 1] = cp * st * sf - sp * cf
    out[0, 2] = cp * st * cf + sp * sf
    out[1, 0] = sp * ct
    out[1, 1] = sp * st * sf + cp * cf
    out[1, 2] = sp * st * cf - cp * sf
    out[2, 0] = -st
    out[2, 1] = ct * sf
    out[2, 2] = ct * cf


@njit(cache=True, error_model="numpy")
def euler_rate_matrix(theta, psi, out):
    """E(Φ) with ω = E Φ̇ (ω in the base frame, ZYX Euler angles)."""
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    out[0, 0] = cp * ct
    out[0, 1] = -sp
    out[0, 2] = 0.0
    out[1, 0] = sp * ct
    out[1, 1] = cp
    out[1, 2] = 0.0
    out[2, 0] = -st
    out[2, 1] = 0.0
    out[2, 2] = 1.0


@njit(cache=True, error_model="numpy")
def euler_rates_to_omega(pose, pose_rate, pose_acc, s, sdot):
    """Platform velocity s = [ċ, ω] and acceleration ṡ from Euler-angle rates.

    ω = E Φ̇ and ω̇ = E Φ̈ + Ė Φ̇.
    """
    theta, psi = pose[4], pose[5]
    dphi, dth, dpsi = pose_rate[3], pose_rate[4], pose_rate[5]
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    for k in range(3):
        s[k] = pose_rate[k]
        sdot[k] = pose_acc[k]
    s[3] = cp * ct * dphi - sp * dth
    s[4] = sp * ct * dphi + cp * dth
    s[5] = -st * dphi + dpsi
    a, b, g = pose_acc[3], pose_acc[4], pose_acc[5]
    sdot[3] = cp * ct * a - sp * b + (-sp * dpsi * ct - cp * st * dth) * dphi - cp * dpsi * dth
    sdot[4] = sp * ct * a + cp * b + (cp * dpsi * ct - sp * st * dth) * dphi - sp * dpsi * dth
    sdot[5] = -st * a + g - ct * dth * dphi


@leaf
def omega_to_euler_rates(theta, psi, omega, out):
    """Φ̇ = E(Φ)⁻¹ ω (singular at θ = ±90°, far outside any hexapod's workspace)."""
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    dphi = (cp * omega[0] + sp * omega[1]) / ct
    out[0] = dphi
    out[1] = -sp * omega[0] + cp * omega[1]
    out[2] = omega[2] + st * dphi


# --------------------------------------------------------------------------- kinematics


@leaf
def leg_geometry(pose, p, rot, q, l, length):
    """Inverse kinematics: gimbal offsets q_i, unit leg vectors l_i and lengths L_i.

    eq. 3.23: L_i l_i = c + T_ba p_i - b_i.
    """
    rotation_matrix(pose[3], pose[4], pose[5], rot)
    for i in range(6):
        pu, pl = p.upper[i], p.lower[i]
        ss = 0.0
        for k in range(3):
            qk = rot[k, 0] * pu[0] + rot[k, 1] * pu[1] + rot[k, 2] * pu[2]
            q[i, k] = qk
            dk = pose[k] + qk - pl[k]
            l[i, k] = dk
            ss += dk * dk
        li = np.sqrt(ss)
        length[i] = li
        for k in range(3):
            l[i, k] /= li


@leaf
def jacobian_from_geometry(q, l, jac):
    """J_q,s (eq. 5.2): rows [l_iᵀ, (q_i × l_i)ᵀ], so that q̇ = J s."""
    for i in range(6):
        jac[i, 0] = l[i, 0]
        jac[i, 1] = l[i, 1]
        jac[i, 2] = l[i, 2]
        jac[i, 3] = q[i, 1] * l[i, 2] - q[i, 2] * l[i, 1]
        jac[i, 4] = q[i, 2] * l[i, 0] - q[i, 0] * l[i, 2]
        jac[i, 5] = q[i, 0] * l[i, 1] - q[i, 1] * l[i, 0]


@njit(cache=True, error_model="numpy")
def joint_motion(pose, s, sdot, p, rot, q, l, length, qd, qdd):
    """Leg lengths, velocities and accelerations from the platform motion.

    q̇_i = l_i·u̇_i and q̈_i = l_i·ü_i + (|u̇_i|² - q̇_i²)/L_i (the velocity-product term),
    with ü_i = c̈ + ω̇ × q_i + ω × (ω × q_i).
    """
    leg_geometry(pose, p, rot, q, l, length)
    w0, w1, w2 = s[3], s[4], s[5]
    for i in range(6):
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        ud = (s[0] + w1 * q2 - w2 * q1, s[1] + w2 * q0 - w0 * q2, s[2] + w0 * q1 - w1 * q0)
        # ω × q and ω × (ω × q)
        a0, a1, a2 = w1 * q2 - w2 * q1, w2 * q0 - w0 * q2, w0 * q1 - w1 * q0
        c0, c1, c2 = w1 * a2 - w2 * a1, w2 * a0 - w0 * a2, w0 * a1 - w1 * a0
        e0 = sdot[0] + sdot[4] * q2 - sdot[5] * q1 + c0
        e1 = sdot[1] + sdot[5] * q0 - sdot[3] * q2 + c1
        e2 = sdot[2] + sdot[3] * q1 - sdot[4] * q0 + c2
        v = l[i, 0] * ud[0] + l[i, 1] * ud[1] + l[i, 2] * ud[2]
        qd[i] = v
        uu = ud[0] * ud[0] + ud[1] * ud[1] + ud[2] * ud[2]
        qdd[i] = l[i, 0] * e0 + l[i, 1] * e1 + l[i, 2] * e2 + (uu - v * v) / length[i]


# --------------------------------------------------------------------------- linear algebra


@leaf
def solve_inplace(a, b, n):
    """Solve a x = b for x (written into b) by Gaussian elimination with partial pivoting.

    ``a`` is overwritten. Returns the smallest absolute pivot (0 if singular).
    """
    smallest = np.inf
    for col in range(n):
        piv = col
        best = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > best:
                best = abs(a[r, col])
                piv = r
        if best < smallest:
            smallest = best
        if best == 0.0:
            return 0.0
        if piv != col:
            for k in range(n):
                tmp = a[col, k]
                a[col, k] = a[piv, k]
                a[piv, k] = tmp
            tmp = b[col]
            b[col] = b[piv]
            b[piv] = tmp
        inv = 1.0 / a[col, col]
        for r in range(col + 1, n):
            f = a[r, col] * inv
            if f != 0.0:
                for k in range(col + 1, n):
                    a[r, k] -= f * a[col, k]
                b[r] -= f * b[col]
    for col in range(n - 1, -1, -1):
        acc = b[col]
        for k in range(col + 1, n):
            acc -= a[col, k] * b[k]
        b[col] = acc / a[col, col]
    return smallest


@njit(cache=True, error_model="numpy")
def solve_transposed(a, b, out, lu):
    """out = a⁻ᵀ b for a 6×6 matrix, using ``lu`` as scratch. Returns the smallest pivot."""
    for r in range(6):
        out[r] = b[r]
        for k in range(6):
            lu[r, k] = a[k, r]
    return solve_inplace(lu, out, 6)


# --------------------------------------------------------------------------- dynamics


@leaf
def _add_leg_terms(i, s, p, q, l, length, mm, eta, m3):
    """Add leg i's Q_i and V_i (module docstring) to the mass matrix and η."""
    L = length[i]
    lx, ly, lz = l[i, 0], l[i, 1], l[i, 2]
    q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
    w0, w1, w2 = s[3], s[4], s[5]
    # gimbal velocity, leg rate and the transverse velocity l̇ = (u̇ - L̇ l)/L
    u0 = s[0] + w1 * q2 - w2 * q1
    u1 = s[1] + w2 * q0 - w0 * q2
    u2 = s[2] + w0 * q1 - w1 * q0
    ld = lx * u0 + ly * u1 + lz * u2
    t0, t1, t2 = (u0 - ld * lx) / L, (u1 - ld * ly) / L, (u2 - ld * lz) / L
    w_sq = t0 * t0 + t1 * t1 + t2 * t2  # |W|² = |l̇|²
    lp = L - p.r2
    i_b = p.m1 * p.r1 * p.r1 + p.m2 * lp * lp + p.i1 + p.i2
    i_c = p.m1 * p.r1 * p.r1 + p.i1 + p.i2 - p.m2 * p.r2 * lp
    m_g = p.m1 * p.r1 + p.m2 * lp
    g0, g1, g2 = p.gravity[0], p.gravity[1], p.gravity[2]
    lg = lx * g0 + ly * g1 + lz * g2
    kt = i_b / (L * L)
    # Q = m2 l lᵀ + kt (E - l lᵀ)
    lv = (lx, ly, lz)
    Q = m3[0]
    for a in range(3):
        for b in range(3):
            Q[a, b] = (p.m2 - kt) * lv[a] * lv[b]
        Q[a, a] += kt
    # V without the centripetal part
    ka = p.m2 * p.r2 * w_sq - p.m2 * lg + m_g / L * lg
    kb = -2.0 * ld / (L * L) * i_c
    kg = -m_g / L
    v0 = ka * lx + kb * t0 + kg * g0
    v1 = ka * ly + kb * t1 + kg * g1
    v2 = ka * lz + kb * t2 + kg * g2
    # + Q ω × (ω × q)
    a0, a1, a2 = w1 * q2 - w2 * q1, w2 * q0 - w0 * q2, w0 * q1 - w1 * q0
    c0, c1, c2 = w1 * a2 - w2 * a1, w2 * a0 - w0 * a2, w0 * a1 - w1 * a0
    v0 += Q[0, 0] * c0 + Q[0, 1] * c1 + Q[0, 2] * c2
    v1 += Q[1, 0] * c0 + Q[1, 1] * c1 + Q[1, 2] * c2
    v2 += Q[2, 0] * c0 + Q[2, 1] * c1 + Q[2, 2] * c2
    eta[0] += v0
    eta[1] += v1
    eta[2] += v2
    eta[3] += q1 * v2 - q2 * v1
    eta[4] += q2 * v0 - q0 * v2
    eta[5] += q0 * v1 - q1 * v0
    # QX = Q q̃ (q̃ x = q × x); blocks [[Q, -Q q̃], [q̃ Q, -q̃ Q q̃]]
    qt = m3[1]
    qt[0, 0], qt[0, 1], qt[0, 2] = 0.0, -q2, q1
    qt[1, 0], qt[1, 1], qt[1, 2] = q2, 0.0, -q0
    qt[2, 0], qt[2, 1], qt[2, 2] = -q1, q0, 0.0
    qq = m3[2]
    for a in range(3):
        for b in range(3):
            qq[a, b] = Q[a, 0] * qt[0, b] + Q[a, 1] * qt[1, b] + Q[a, 2] * qt[2, b]
    for a in range(3):
        for b in range(3):
            mm[a, b] += Q[a, b]
            mm[a, 3 + b] -= qq[a, b]
            mm[3 + b, a] -= qq[a, b]  # q̃ Q = -(Q q̃)ᵀ
            acc = 0.0
            for k in range(3):
                acc += qt[a, k] * qq[k, b]
            mm[3 + a, 3 + b] -= acc


@leaf
def dynamics_terms(pose, s, p, w, with_legs):
    """Assemble M(z), η(z, s) and H(z) (eq. 3.33) into ``w.mass_matrix``, ``w.eta``, ``w.h``.

    Also leaves the inverse kinematics (rot, q, l, length) in ``w``.
    """
    rot, mm, eta = w.rot, w.mass_matrix, w.eta
    leg_geometry(pose, p, rot, w.q, w.l, w.length)
    mass = p.mass
    R = w.r3
    for k in range(3):
        R[k] = rot[k, 0] * p.cog[0] + rot[k, 1] * p.cog[1] + rot[k, 2] * p.cog[2]
    # I_p = T I Tᵀ
    ti = w.m3[0]
    for a in range(3):
        for b in range(3):
            ti[a, b] = rot[a, 0] * p.inertia[0][b] + rot[a, 1] * p.inertia[1][b] \
                + rot[a, 2] * p.inertia[2][b]
    ip = w.m3[3]
    for a in range(3):
        for b in range(3):
            ip[a, b] = ti[a, 0] * rot[b, 0] + ti[a, 1] * rot[b, 1] + ti[a, 2] * rot[b, 2]
    r2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2]
    for a in range(6):
        for b in range(6):
            mm[a, b] = 0.0
    for a in range(3):
        mm[a, a] = mass
        for b in range(3):
            mm[3 + a, 3 + b] = ip[a, b] - mass * R[a] * R[b]
        mm[3 + a, 3 + a] += mass * r2
    # -M R̃ (top right) and M R̃ (bottom left)
    mm[0, 4], mm[0, 5] = -mass * -R[2], -mass * R[1]
    mm[1, 3], mm[1, 5] = -mass * R[2], -mass * -R[0]
    mm[2, 3], mm[2, 4] = -mass * -R[1], -mass * R[0]
    for a in range(3):
        for b in range(3):
            mm[3 + b, a] = mm[a, 3 + b]
    w0, w1, w2 = s[3], s[4], s[5]
    g = p.gravity
    # ω × (ω × R) and ω × I_p ω
    a0, a1, a2 = w1 * R[2] - w2 * R[1], w2 * R[0] - w0 * R[2], w0 * R[1] - w1 * R[0]
    eta[0] = mass * (w1 * a2 - w2 * a1 - g[0])
    eta[1] = mass * (w2 * a0 - w0 * a2 - g[1])
    eta[2] = mass * (w0 * a1 - w1 * a0 - g[2])
    h0 = ip[0, 0] * w0 + ip[0, 1] * w1 + ip[0, 2] * w2
    h1 = ip[1, 0] * w0 + ip[1, 1] * w1 + ip[1, 2] * w2
    h2 = ip[2, 0] * w0 + ip[2, 1] * w1 + ip[2, 2] * w2
    wr = w0 * R[0] + w1 * R[1] + w2 * R[2]
    b0, b1, b2 = wr * w0 - g[0], wr * w1 - g[1], wr * w2 - g[2]
    eta[3] = w1 * h2 - w2 * h1 + mass * (R[1] * b2 - R[2] * b1)
    eta[4] = w2 * h0 - w0 * h2 + mass * (R[2] * b0 - R[0] * b2)
    eta[5] = w0 * h1 - w1 * h0 + mass * (R[0] * b1 - R[1] * b0)
    if with_legs:
        for i in range(6):
            _add_leg_terms(i, s, p, w.q, w.l, w.length, mm, eta, w.m3)
    jacobian_from_geometry(w.q, w.l, w.lu)
    for a in range(6):
        for b in range(6):
            w.h[a, b] = w.lu[b, a]


@leaf
def forward_dynamics(pose, s, force, p, w, with_legs, sdot):
    """Platform acceleration ṡ = M⁻¹ (H F - η). Returns the smallest pivot of M."""
    dynamics_terms(pose, s, p, w, with_legs)
    for a in range(6):
        acc = -w.eta[a]
        for b in range(6):
            acc += w.h[a, b] * force[b]
            w.lu[a, b] = w.mass_matrix[a, b]
        sdot[a] = acc
    return solve_inplace(w.lu, sdot, 6)


@njit(cache=True, error_model="numpy")
def inverse_dynamics(pose, s, sdot, p, w, with_legs, force):
    """Leg forces F = H⁻¹ (M ṡ + η). Returns the smallest pivot of H (0: singular)."""
    dynamics_terms(pose, s, p, w, with_legs)
    for a in range(6):
        acc = w.eta[a]
        for b in range(6):
            acc += w.mass_matrix[a, b] * sdot[b]
            w.lu[a, b] = w.h[a, b]
        force[a] = acc
    return solve_inplace(w.lu, force, 6)


@leaf
def rigid_body_derivatives(x, force, p, w, with_legs, dx):
    """Continuous block: state x = [c, Φ, ċ, ω] (12), input leg forces (6), dx = ẋ."""
    omega_to_euler_rates(x[4], x[5], x[9:12], w.vec)
    for k in range(3):
        dx[k] = x[6 + k]
        dx[3 + k] = w.vec[k]
    return forward_dynamics(x[0:6], x[6:12], force, p, w, with_legs, dx[6:12])


# --------------------------------------------------------------------------- forward kinematics


@njit(cache=True, error_model="numpy")
def forward_kinematics(lengths, guess, p, max_iter, tol, pose):
    """Newton-Raphson solution of L(z) = lengths, starting from ``guess``.

    ∂L/∂z = J_q,s · blockdiag(E₃, E(Φ)). Stops when the Newton step is below ``tol`` in
    every coordinate (m, rad). Writes the pose and returns the number of iterations, or -1
    when it did not converge (or met a singular Jacobian).
    """
    rot = np.empty((3, 3))
    q = np.empty((6, 3))
    l = np.empty((6, 3))
    length = np.empty(6)
    jac = np.empty((6, 6))
    emat = np.empty((3, 3))
    step = np.empty(6)
    for k in range(6):
        pose[k] = guess[k]
    for it in range(1, max_iter + 1):
        leg_geometry(pose, p, rot, q, l, length)
        jacobian_from_geometry(q, l, jac)
        euler_rate_matrix(pose[4], pose[5], emat)
        # chain rule for the angular part: ∂L/∂Φ = J_ω E
        for i in range(6):
            j3, j4, j5 = jac[i, 3], jac[i, 4], jac[i, 5]
            for b in range(3):
                jac[i, 3 + b] = j3 * emat[0, b] + j4 * emat[1, b] + j5 * emat[2, b]
            step[i] = lengths[i] - length[i]
        if solve_inplace(jac, step, 6) < 1e-12:
            return -1
        biggest = 0.0
        for k in range(6):
            pose[k] += step[k]
            if abs(step[k]) > biggest:
                biggest = abs(step[k])
        if not np.isfinite(biggest) or biggest > 10.0:
            return -1
        if biggest < tol:
            return it
    return -1
