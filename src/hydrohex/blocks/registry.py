"""Block specs, the registries, and the one place where a block's name is resolved.

A block is a spec object (:class:`Valve`, :class:`Line`, :class:`Actuator`,
:class:`InnerController`, :class:`OuterController`) that holds its compiled functions and
its Python hooks (pack, initial state). Every kind has a registry; a scenario names a block
by its registered name, by ``"module:attribute"`` (a spec in a user's module, imported on
first use) or by the spec object itself. :func:`resolve` turns any of these into the spec
— and is the only function in hydrohex that looks a block up.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydrohex.core import stable_identity
from hydrohex.hints import closest


class BlockError(ValueError):
    """A block that cannot be used: unknown name, or a spec that breaks its protocol."""


#: The arguments of every compiled function of each kind, in order (the protocol).
SIGNATURES: dict[str, dict[str, tuple[str, ...]]] = {
    "valve": {"derivatives": ("x", "o", "u", "p_s", "p_t", "params", "dx"),
              "spool_position": ("x", "o", "u", "params"),
              "advance": ("valve_x", "command", "n_nodes", "per_node", "h", "params",
                          "xm_nodes")},
    "line": {"inlet_pressure": ("x", "o", "p_out", "params"),
             "derivatives": ("x", "o", "p_out", "phi_in", "params", "dx"),
             "outlet_flow": ("x", "o", "phi_in", "params")},
    "inner_controller": {"init": ("state", "measurement", "force_ref", "params"),
                         "step": ("state", "measurement", "force_ref", "qd_ref", "params",
                                  "out", "diag")},
    "outer_controller": {"init": ("state", "measurement", "reference", "params"),
                         "step": ("state", "measurement", "reference", "params", "work",
                                  "out")},
    "supervisor": {"init": ("state", "measurement", "params"),
                   "step": ("state", "t", "measurement", "supply", "command", "params")},
}

#: Functions a block may leave out (``None``).
OPTIONAL = {("valve", "advance")}


def _check_kernel(kind: str, name: str, role: str, fn) -> None:
    expected = SIGNATURES[kind][role]
    py_func = getattr(fn, "py_func", None)
    if py_func is None or not callable(getattr(fn, "compile", None)):
        raise BlockError(f"{kind} {name!r}: {role} must be a numba.njit function "
                         f"({', '.join(expected)}), got {type(fn).__name__}")
    params = list(inspect.signature(py_func).parameters.values())
    if any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params) \
            or len(params) != len(expected):
        got = ", ".join(p.name for p in params)
        raise BlockError(f"{kind} {name!r}: {role} must take {len(expected)} arguments "
                         f"({', '.join(expected)}), got ({got})")
    stable_identity(fn)


@dataclass(frozen=True)
class _Spec:
    name: str
    description: str = ""

    kind = ""

    def _kernels(self) -> dict[str, Any]:
        """The block's compiled functions by role (an optional one it leaves out: not)."""
        roles = {role: getattr(self, role) for role in SIGNATURES.get(self.kind, {})}
        return {role: fn for role, fn in roles.items()
                if fn is not None or (self.kind, role) not in OPTIONAL}

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise BlockError(f"{self.kind} name {self.name!r}: must be an identifier")
        for role, fn in self._kernels().items():
            _check_kernel(self.kind, self.name, role, fn)


@dataclass(frozen=True)
class Valve(_Spec):
    """A servo-valve block: per leg, ``n_states`` states from offset ``o`` of the valves'
    state vector; input the normalised command u, output the main-spool position x_m.

    ``pack(machine) -> params`` builds its compiled parameters from the machine's TOML
    sections (``sections`` names them, for the error when one is missing); the params
    carry the rated stroke ``x_max`` (m). ``null_state(params, p_s, p_t) -> array`` its
    equilibrium at u = 0. ``pack_section(section) -> params`` (optional) packs from the
    valve's own section alone, for :mod:`hydrohex.analysis.valve_response`.

    ``advance`` (optional) integrates the six valves over a plant step itself — the
    classical RK4 of ``derivatives``, ``n_nodes`` × ``per_node`` steps of ``h``, writing x_m
    at the nodes into ``xm_nodes`` (n_nodes + 1, 6) and returning False on a non-finite
    state — for a valve whose rates depend on neither time nor the supply pressure and that
    is faster on scalars than through the generic RK4 of the state vector (the
    second-order valve: 2.7 → 0.5 µs per plant step above an ideal valve). The block
    harness checks it against the generic RK4.
    """

    derivatives: Any = None
    spool_position: Any = None
    n_states: int = 0
    pack: Callable = None
    null_state: Callable | None = None
    sections: tuple[str, ...] = ()
    pack_section: Callable | None = None
    advance: Any = None

    kind = "valve"

    def output_index(self, params, x0) -> int:
        """Which state is x_m: the one whose change moves ``spool_position``."""
        x0 = np.asarray(x0, dtype=float)
        base = self.spool_position(x0, 0, 0.0, params)
        for m in range(x0.size):
            x = x0.copy()
            x[m] += 1e-6
            if self.spool_position(x, 0, 0.0, params) != base:
                return m
        raise BlockError(f"valve {self.name!r}: spool_position depends on no state")


@dataclass(frozen=True)
class Line(_Spec):
    """A transmission line between a valve port and a chamber, states from offset ``o``.

    ``pack(machine, n_modes) -> (params, n_states, chamber_volume_m3)`` (the volume a
    truncated model leaves to the chamber); ``initial_state(params, p, n_states) -> array``
    the line at rest at pressure p. ``oil_volume(machine, n_modes) -> m³`` (optional; None:
    the line holds no oil) is the oil one line adds to its chamber's side, as the volume of
    chamber oil (at the ``[oil]`` bulk modulus) of the same compliance: what a controller's
    nominal hydraulic belief adds to each dead volume
    (:meth:`hydrohex.control.inner.HydraulicBelief.from_machine`).
    """

    inlet_pressure: Any = None
    derivatives: Any = None
    outlet_flow: Any = None
    pack: Callable = None
    initial_state: Callable | None = None
    sections: tuple[str, ...] = ()
    oil_volume: Callable | None = None

    kind = "line"


@dataclass(frozen=True)
class Actuator(_Spec):
    """A leg set (all six legs): ``leg_set(valve, line)`` its
    :class:`~hydrohex.simulation.kernels.LegSet` for the scenario's valve and line specs
    (which a force source ignores); ``hydraulic`` whether it has valves, lines and chambers
    (and takes a valve command).

    A hydraulic leg set with its own parameters gives ``pack_legs(machine, valve, line,
    n_line_modes, supply) -> params`` and ``initial_legs(params, valve, line, forces, p_s,
    x, valve_x)`` (None: the symmetric jack's,
    :func:`hydrohex.simulation.plant.pack_hydraulics` and
    :func:`~hydrohex.simulation.plant.initial_leg_states`); its params must carry the
    symmetric ones' fields (the engine's Python layer reads them)."""

    leg_set: Callable = None
    hydraulic: bool = False
    pack_legs: Callable | None = None
    initial_legs: Callable | None = None

    kind = "actuator"


@dataclass(frozen=True)
class InnerController(_Spec):
    """An inner (force) controller at the inner period, for all six legs.

    Compiled: ``init(state, measurement, force_ref, params)`` and
    ``step(state, measurement, force_ref, qd_ref, params, out, diag)`` (see
    :mod:`hydrohex.control.force` for the measurement; ``out`` the six normalised valve
    commands, ``diag`` six values the run records as ``pseudo_control``).
    Python: ``pack(scenario, settings) -> params`` (from the controllers' belief, never the
    plant), ``make_state(params) -> state`` (arrays, NamedTuples of arrays); ``settings`` a
    dataclass type whose instance the scenario's ``block_settings[name]`` holds (None: the
    block takes none). ``actuators``: the leg sets it can drive.
    """

    init: Any = None
    step: Any = None
    pack: Callable = None
    make_state: Callable = None
    settings: type | None = None
    actuators: tuple[str, ...] = ("hydraulic",)

    kind = "inner_controller"


@dataclass(frozen=True)
class OuterController(_Spec):
    """An outer (motion) controller at the outer period.

    Compiled: ``init(state, measurement, reference, params)`` and
    ``step(state, measurement, reference, params, work, out)`` (see
    :mod:`hydrohex.control.motion`: ``reference`` 36 values, ``out`` six force references,
    ``work`` a mechanics scratch record). Python: ``pack(scenario, settings)``,
    ``make_state(params)``, ``settings`` as for :class:`InnerController`;
    ``mechanics`` the belief's default model, ``"full"`` or ``"legless"``.
    """

    init: Any = None
    step: Any = None
    pack: Callable = None
    make_state: Callable = None
    settings: type | None = None
    mechanics: str = "full"

    kind = "outer_controller"


@dataclass(frozen=True)
class Supervisor(_Spec):
    """A safety supervisor at the inner period, under the controllers.

    Compiled: ``init(state, measurement, params)`` and
    ``step(state, t, measurement, supply, command, params)``: ``measurement`` the inner
    loop's (after any injected sensor fault), ``supply`` the supply pressure (Pa abs),
    ``command`` the six valve commands the inner controller gave, which it may overwrite.
    Python: ``pack(scenario, settings)``, ``make_state(params)``, ``settings`` as for
    :class:`InnerController`; ``events(state) -> dict | None`` what it did (for the run's
    health report); ``actuators`` the leg sets it can watch.
    """

    init: Any = None
    step: Any = None
    pack: Callable = None
    make_state: Callable = None
    settings: type | None = None
    events: Callable | None = None
    actuators: tuple[str, ...] = ("hydraulic", "force_source")

    kind = "supervisor"


SPEC_TYPES = {cls.kind: cls for cls in (Valve, Line, Actuator, InnerController,
                                        OuterController, Supervisor)}


@dataclass
class Registry:
    """The blocks of one kind, by name."""

    kind: str
    entries: dict[str, Any] = field(default_factory=dict)

    def add(self, spec) -> None:
        if not isinstance(spec, SPEC_TYPES[self.kind]):
            raise BlockError(f"{self.kind}: {spec!r} is not a {SPEC_TYPES[self.kind].__name__}")
        self.entries[spec.name] = spec

    def names(self) -> list[str]:
        return sorted(self.entries)


REGISTRIES: dict[str, Registry] = {kind: Registry(kind) for kind in SPEC_TYPES}


def register(spec):
    """Add a block (a spec object) to its kind's registry, so scenarios can name it."""
    kind = getattr(spec, "kind", None)
    if kind not in REGISTRIES:
        raise BlockError(f"register: {spec!r} is not a block spec (Valve, Line, Actuator, "
                         "InnerController, OuterController, Supervisor)")
    REGISTRIES[kind].add(spec)
    return spec


def names(kind: str) -> list[str]:
    """The registered names of a kind (for help texts and errors)."""
    return REGISTRIES[kind].names()


def _import_file(kind: str, ref: str, path: Path, label: str):
    """Import a user's block file once (its folder is put on sys.path for its own imports)."""
    path = path.resolve()
    if not path.is_file():
        raise BlockError(f"{label}: no file {path}")
    name = f"hydrohex_user_{path.stem}_{hashlib.sha1(str(path).encode()).hexdigest()[:8]}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise BlockError(f"{label}: importing {path.name} failed: "
                         f"{type(exc).__name__}: {exc}") from None
    return module


def _load(kind: str, ref: str, base: Path | None, label: str):
    module_name, _, attr = ref.rpartition(":")
    if module_name.endswith(".py"):
        path = Path(module_name)
        module = _import_file(kind, ref, path if path.is_absolute() or base is None
                              else base / path, label)
    else:
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise BlockError(f"{label}: cannot import module {module_name!r} "
                             f"({exc})") from None
    if not hasattr(module, attr):
        raise BlockError(f"{label}: module {module_name!r} has no {attr!r}")
    return getattr(module, attr)


#: How a user's block is named (help texts and errors say it the same way).
USER_BLOCK = "a user's block 'file.py:NAME' / 'module:NAME'"


def resolve(kind: str, value, base: Path | None = None, where: str | None = None):
    """The spec of block ``kind`` named by ``value``: a registered name, ``"module:attr"``,
    ``"path/to/file.py:attr"`` (relative to ``base``, default the working folder) or a
    spec object. An error names ``where`` (default ``kind = 'value'``; the command line
    gives its option, ``--compare-with 'indy'``)."""
    registry = REGISTRIES[kind]
    label = where or f"{kind} = {value!r}"
    spec = value
    if isinstance(value, str):
        if ":" in value:
            spec = _load(kind, value, base, label)
        elif value in registry.entries:
            return registry.entries[value]
        else:
            raise BlockError(f"{label}: unknown{closest(value, registry.names())}; valid: "
                             f"{', '.join(registry.names())}, or {USER_BLOCK}")
    if not isinstance(spec, SPEC_TYPES[kind]):
        raise BlockError(f"{label}: not a {SPEC_TYPES[kind].__name__} spec")
    return spec


def is_builtin(spec) -> bool:
    """Whether a block ships with hydrohex (its compiled functions live in the package)."""
    return all(getattr(fn, "py_func", fn).__module__.startswith("hydrohex.")
               for fn in spec._kernels().values()) and type(spec).__module__.startswith(
                   "hydrohex.")


def block_name(kind: str, value) -> str:
    """The name a result records for a block."""
    return resolve(kind, value).name
