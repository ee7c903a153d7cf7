"""Analysis: linearisation of the plant, frequency responses, metrics.

The modules (``metrics``, ``linear``, ``health``, ``mimo``, ``indi_stability``,
``valve_response``) are imported on first use: ``hydrohex.analysis.metrics.tracking(ds)``
works after ``import hydrohex`` alone.
"""

_MODULES = ("health", "indi_stability", "linear", "metrics", "mimo", "valve_response")


def __getattr__(name: str):
    if name in _MODULES:
        import importlib

        return importlib.import_module(f"hydrohex.analysis.{name}")
    raise AttributeError(f"module 'hydrohex.analysis' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_MODULES})
