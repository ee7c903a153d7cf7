"""The three kinds of compiled function in hydrohex, one decorator each.

All are numba ``njit`` with the on-disk cache, numpy's error model (a division by zero is
inf or NaN, which the engine's checks catch, not an exception) and **no reference
counting** (numba's ``_nrt=False``): a compiled function that receives arrays from Python
or from another compiled function borrows them — the caller keeps them alive for the call —
so the atomic increments and decrements numba would otherwise emit around every array
passed across a call (26 arrays of the engine's scratch per call, several calls per plant
step) are not emitted. Measured: force-source plant 5.8 → 2.4 µs per step. The price: such
a function cannot allocate (no ``np.zeros`` inside; numba refuses to compile it), which no
hot-loop function should anyway. A function compiled from inside one of them inherits the
setting unless it states its own.

- :func:`kernel`: called from Python and from compiled code;
- :func:`internal`: called only from compiled code (the engine's inner functions): no
  CPython or C wrapper is generated for it (numba builds both for every compiled function
  by default; for the engine's functions, which take the whole packed plant as arguments,
  the wrappers were a quarter of the first run's compile time);
- :func:`leaf`: small functions inlined into every caller by LLVM (``forceinline``: the
  ``alwaysinline`` attribute), not by numba's own inliner, which re-types and re-lowers
  the callee's IR at every call site and made the first run several times slower to
  compile. A leaf still has its own wrappers, so tests and Python code can call it.
"""

from __future__ import annotations

from numba import njit

_COMMON = {"cache": True, "error_model": "numpy", "_nrt": False}


def kernel(fn):
    """A compiled function called from Python and from compiled code."""
    return njit(**_COMMON)(fn)


def internal(fn):
    """A compiled function called only from compiled code (no Python entry point)."""
    return njit(no_cpython_wrapper=True, no_cfunc_wrapper=True, **_COMMON)(fn)


def leaf(fn):
    """A small compiled function that LLVM inlines into its callers."""
    return njit(forceinline=True, **_COMMON)(fn)
