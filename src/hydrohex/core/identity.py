"""Stable identities of compiled block functions (see :mod:`hydrohex.core`)."""

from __future__ import annotations

import hashlib
import inspect


def _source_digest(py_func) -> str:
    """Digest of the whole source file of ``py_func`` (a helper it calls may change too);
    of the function alone when the file cannot be read (e.g. defined interactively)."""
    try:
        path = inspect.getsourcefile(py_func)
        with open(path, "rb") as fh:
            data = fh.read()
    except (OSError, TypeError):
        try:
            data = inspect.getsource(py_func).encode()
        except (OSError, TypeError):
            return ""
    return hashlib.sha1(data).hexdigest()[:16]


def stable_identity(dispatcher, extra: str = "") -> bool:
    """Give a numba dispatcher an identity that is the same in every process for the same
    source (module, qualified name, digest of its file, and ``extra``: a closure built for
    given blocks names them there, so that two closures of one factory differ).

    Returns False when the dispatcher already has an identity (it was pickled or passed
    before): it still works, but a function that takes it as an argument is then compiled
    afresh in every process instead of being loaded from the cache.
    """
    current = getattr(dispatcher, "_MemoMixin__uuid", None)
    if current is not None:
        return current.startswith("hydrohex-block:")
    py_func = dispatcher.py_func
    digest = _source_digest(py_func)
    if not digest:
        return False
    dispatcher._set_uuid(f"hydrohex-block:{py_func.__module__}.{py_func.__qualname__}:{digest}"
                         + (f"[{extra}]" if extra else ""))
    return True


def identity(dispatcher) -> str:
    """The identity a dispatcher has (its stable one, if it was given one)."""
    return dispatcher._uuid
