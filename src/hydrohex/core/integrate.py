"""The one Runge-Kutta integrator and the one numerical Jacobian of hydrohex.

:func:`rk4_for` compiles the RK4 of any continuous block ``derivatives(x, t, node, ctx,
dx)``: ``t`` the
stage time (s), ``node`` the stage time in half steps (node0 + 0, 1, 1, 2 for the first
step, node0 + 2, 3, 3, 4 for the second …: the index of a quantity tabulated at the
stage times, such as the spool positions the plant's stages read), ``ctx`` a tuple of
whatever the block needs. The stages are four separate arrays and the state is updated in
place, so no array view is made in the loop (numba would reference-count each).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hydrohex.core.identity import identity, stable_identity
from hydrohex.core.jit import internal

_NODE = (0.0, 0.5, 0.5, 1.0)

#: The update x += (h / d) (b1 k1 + b2 k2 + b3 k3 + b4 k4) as (d, b1, b2, b3, b4): the same
#: classical RK4 written two ways, which round differently. The plant has always been
#: integrated with WEIGHTS and the valves with SIXTHS; both are kept so that every result
#: is bit-identical to the engine before the block redesign (sensor quantisation turns a
#: last-bit difference into a different noise realisation).
WEIGHTS = (1.0, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
SIXTHS = (6.0, 1.0, 2.0, 2.0, 1.0)


_BUILT: dict = {}


def rk4_for(derivatives, update=WEIGHTS):
    """The RK4 of one continuous block: a compiled ``step(x, t, h, n_steps, node0, ctx,
    k1, k2, k3, k4, xs)`` that takes ``n_steps`` classical RK4 steps of size ``h`` from
    time ``t``, in place on ``x``.

    ``derivatives`` is compiled into it (a direct call, inlined where the block allows):
    hydrohex builds one per block, once per process, and numba caches it keyed on the
    block's identity. ``node0`` is the node of the first stage (see the module's
    docstring); k1 … k4 and xs are scratch arrays of x's size; ``update`` :data:`WEIGHTS`
    or :data:`SIXTHS`.
    """
    key = (id(derivatives), update)
    if key not in _BUILT:
        _BUILT[key] = (_rk4(derivatives, update), derivatives)
    return _BUILT[key][0]


def _rk4(derivatives, update):
    d, b1, b2, b3, b4 = update

    @internal
    def rk4(x, t, h, n_steps, node0, ctx, k1, k2, k3, k4, xs):
        n = x.shape[0]
        scale = h / d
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
            for j in range(n):
                x[j] += scale * (b1 * k1[j] + b2 * k2[j] + b3 * k3[j] + b4 * k4[j])

    @njit(cache=True, error_model="numpy")
    def recorded(x, dt, ctx, out):
        """``out.shape[0] - 1`` steps of ``dt`` from t = 0 with the state after each step
        in ``out`` (row 0: the start); the nodes count on, so an input tabulated at the
        half steps is indexed by ``node``."""
        m = x.shape[0]
        k1, k2, k3, k4, xs = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
        out[0] = x
        for i in range(out.shape[0] - 1):
            rk4(x, i * dt, dt, 1, 2 * i, ctx, k1, k2, k3, k4, xs)
            out[i + 1] = x

    tag = f"{identity(derivatives)}|{update}"
    stable_identity(rk4, tag)
    stable_identity(recorded, tag)
    rk4.recorded = recorded
    return rk4


def numerical_jacobian(fun, x0: np.ndarray, relative_step: float = 1e-6,
                       floor: float = 1e-3, batch: bool = False) -> np.ndarray:
    """Central-difference Jacobian of ``fun`` at ``x0``.

    Step per state: ``relative_step · max(|x0_j|, floor)``; truncation error O(h²) of the
    third derivative, round-off O(ε/h). With ``batch``, ``fun`` takes all 2n perturbed
    states at once (rows: x0 + h_j e_j, x0 − h_j e_j for j = 0 … n−1) and returns their
    derivatives as rows (one call into compiled code instead of 2n).
    """
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    steps = relative_step * np.maximum(np.abs(x0), floor)
    xs = np.repeat(x0[None, :], 2 * n, axis=0)
    for j in range(n):
        xs[2 * j, j] += steps[j]
        xs[2 * j + 1, j] -= steps[j]
    values = (np.asarray(fun(xs), dtype=float) if batch
              else np.array([np.asarray(fun(x), dtype=float) for x in xs]))
    return ((values[0::2] - values[1::2]) / (2 * steps[:, None])).T
