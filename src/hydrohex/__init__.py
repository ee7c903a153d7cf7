"""hydrohex: simulation and sensor-based control of hydraulic parallel robots.

The names most scripts need are here::

    import hydrohex

    ds = hydrohex.simulate(hydrohex.Scenario(duration_s=2.0))
    print(hydrohex.analysis.metrics.tracking(ds))

``simulate``, ``Scenario`` (:mod:`hydrohex.simulation`), ``load_parameters``
(:mod:`hydrohex.parameters`), ``__version__`` (the installed package's version) and the
subpackages (``hydrohex.analysis``, ``hydrohex.experiments``, ``hydrohex.trajectories``,
…) are imported on first use, so ``import hydrohex`` itself stays as fast as the compile
cache's set-up (numba) allows.

Importing the package registers its compile cache (:mod:`hydrohex.compiling`): the numba
kernels are cached under ``$XDG_CACHE_HOME/hydrohex`` (default ``~/.cache/hydrohex``; under
``$NUMBA_CACHE_DIR/hydrohex`` if that is set) in a folder named after a digest of the
*content* of the kernel sources, so a clone or copy of the same sources anywhere reuses the
compiled kernels and an edit of any kernel source compiles afresh. This has to happen before
any kernel module is imported, hence here.

Messages (compile notices, progress when not on a terminal, resume notices) are records of
the ``hydrohex`` logger (:mod:`logging`); the command line shows them on stderr.
"""

from hydrohex.compiling import configure_cache as _configure_cache

_configure_cache()

#: name → (module, attribute) of the top-level API, imported on first use
_LAZY = {
    "simulate": ("hydrohex.simulation", "simulate"),
    "Scenario": ("hydrohex.simulation", "Scenario"),
    "load_parameters": ("hydrohex.parameters", "load_parameters"),
}
#: subpackages and modules reachable as attributes without their own import
_SUBMODULES = ("analysis", "blocks", "experiments", "listing", "logs", "mechanics",
               "parameters", "report", "simulation", "trajectories")

__all__ = ["Scenario", "__version__", "load_parameters", "simulate"]


def _version() -> str:
    from importlib import metadata

    try:
        return metadata.version("hydrohex")
    except metadata.PackageNotFoundError:  # sources on sys.path without an installation
        return "0+unknown"


def __getattr__(name: str):
    import importlib

    if name == "__version__":
        value = _version()
    elif name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module), attribute)
    elif name in _SUBMODULES:
        value = importlib.import_module(f"hydrohex.{name}")
    else:
        raise AttributeError(f"module 'hydrohex' has no attribute {name!r}")
    globals()[name] = value  # looked up once
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__, *_SUBMODULES})
