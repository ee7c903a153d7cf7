"""hydrohex: simulation and sensor-based control of hydraulic parallel robots.

Importing the package registers its compile cache (:mod:`hydrohex.compiling`): the numba
kernels are cached under ``$XDG_CACHE_HOME/hydrohex`` (default ``~/.cache/hydrohex``; under
``$NUMBA_CACHE_DIR/hydrohex`` if that is set) in a folder named after a digest of the
*content* of the kernel sources, so a clone or copy of the same sources anywhere reuses the
compiled kernels and an edit of any kernel source compiles afresh. This has to happen before
any kernel module is imported, hence here.
"""

from importlib import metadata as _metadata

from hydrohex.compiling import configure_cache as _configure_cache

_configure_cache()

try:
    __version__ = _metadata.version("hydrohex")  # the installed package's metadata
except _metadata.PackageNotFoundError:  # a source tree on the path, never installed
    __version__ = "unknown"
