"""The one Runge-Kutta integrator and the one numerical Jacobian of hydrohex.

:func:`rk4` integrates any continuous block ``derivatives(x, t, node, ctx, dx)``: ``t`` the
stage time (s), ``node`` the stage time in half steps (node0 + 0, 1, 1, 2 for the first
step, node0 + 2, 3, 3, 4 for the second …: the index of a quantity tabulated at the
stage times, such as the spool positions the plant's stages read), ``ctx`` a tuple of
whatever the block needs. The stages are four separate arrays and the state is updated in
place, so no array view is made in the loop (numba would reference-count each).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_NODE = (0.0, 0.5, 0.5, 1.0)

#: The update x += (h / d) (b1 k1 + b2 k2 + b3 k3 + b4 k4) as (d, b1, b2, b3, b4): the same
#: classical RK4 written two ways, which round differently. The plant has always been
#: integrated with WEIGHTS and the valves with SIXTHS; both are kept so that every result
#: is bit-identical to the engine before the block redesign (sensor quantisation turns a
#: last-bit difference into a different noise realisation).
WEIGHTS = (1.0, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
SIXTHS = (6.0, 1.0, 2.0, 2.0, 1.0)


@njit(cache=True, inline="always", error_model="numpy")
def rk4(derivatives, x, t, h, n_steps, node0, ctx, k1, k2, k3, k4, xs, update=WEIGHTS):
    """``n_steps`` classical RK4 steps of size ``h`` from time ``t``, in place on ``x``.

    ``node0`` is the node of the first stage (see the module's docstring); k1 … k4 and xs
    are scratch arrays of x's size; ``update`` :data:`WEIGHTS` or :data:`SIXTHS`.
    """
    n = x.shape[0]
    for step in range(n_steps):
        t0 = t + step * h
        node = node0 + 2 * step
        derivatives(x, t0, node, ctx, k1)
        c = h * _NODE[1]
        for j in range(n):
            xs[j] = x[j] + c * k1[j]
        derivatives(xs, t0 + c, node + 1, ctx, k2)
        for j in range(n):
            xs[j] = x[j] + c * k2[j]
        derivatives(xs, t0 + c, node + 1, ctx, k3)
        c = h * _NODE[3]
        for j in range(n):
            xs[j] = x[j] + c * k3[j]
        derivatives(xs, t0 + c, node + 2, ctx, k4)
        d, b1, b2, b3, b4 = update
        scale = h / d
        for j in range(n):
            x[j] += scale * (b1 * k1[j] + b2 * k2[j] + b3 * k3[j] + b4 * k4[j])


@njit(cache=True, error_model="numpy")
def rk4_recorded(derivatives, x, dt, ctx, out, update=WEIGHTS):
    """``out.shape[0] - 1`` RK4 steps of ``dt`` from t = 0, in place on ``x``, with the state
    after each step in ``out`` (row 0: the start). The stages' nodes count on (0, 1, 1, 2,
    then 2, 3, 3, 4 …), so an input tabulated at the half steps is indexed by ``node``."""
    n = out.shape[0] - 1
    m = x.shape[0]
    k1, k2, k3, k4, xs = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    out[0] = x
    for i in range(n):
        rk4(derivatives, x, i * dt, dt, 1, 2 * i, ctx, k1, k2, k3, k4, xs, update)
        out[i + 1] = x


def numerical_jacobian(fun, x0: np.ndarray, relative_step: float = 1e-6,
                       floor: float = 1e-3) -> np.ndarray:
    """Central-difference Jacobian of ``fun`` at ``x0``.

    Step per state: ``relative_step · max(|x0_j|, floor)``; truncation error O(h²) of the
    third derivative, round-off O(ε/h).
    """
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    f0 = np.asarray(fun(x0.copy()), dtype=float)
    jac = np.empty((f0.size, n))
    for j in range(n):
        h = relative_step * max(abs(x0[j]), floor)
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        jac[:, j] = (np.asarray(fun(xp), dtype=float) - np.asarray(fun(xm), dtype=float)) \
            / (2 * h)
    return jac
