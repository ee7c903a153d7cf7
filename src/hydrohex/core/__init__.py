"""The compiled layer's shared machinery: the one RK4, the one numerical Jacobian, the one
state layout, and stable identities for block kernels passed to the engine.

Block kernels (a valve's ``derivatives``, a controller's ``step`` …) are handed to the
compiled engine as first-class function arguments, so the engine compiles for the blocks a
run uses and nothing else. Numba keys a compiled specialisation on the types of its
arguments, and the type of a function argument names the function by a random identifier
per process; :func:`stable_identity` replaces it with one derived from the function's
module, name and source, so that the engine's compiled specialisations are found again in
the on-disk cache by the next process — and are not found once the block's source changed.
"""

from hydrohex.core.identity import identity, stable_identity

__all__ = ["identity", "stable_identity"]
