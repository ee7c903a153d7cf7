"""Load and validate TOML parameter sets.

A parameter file has one table per dataclass of :class:`MachineParameters` (``[geometry]``,
``[stroke]``, ``[platform]``, ``[legs]``, ``[environment]`` and the hydraulic ones of
:data:`SECTIONS`) and a top-level ``name``. Every
key carries its unit. Loading refuses missing and unknown keys (suggesting the closest valid
name) and anything that cannot describe a machine; each error is one line naming the file
and the key. Arrays must have their field's shape (``cog_m`` three numbers, the gimbals six
``[x, y, z]``); NaN and infinities are refused everywhere.

Every value is also checked against a plausible range
(:data:`hydrohex.parameters.plausibility.RANGES`: what any real hexapod can have, generously);
a file that describes something beyond them on purpose says so::

    [checks]
    plausibility = false

(or ``load_parameters(path, plausibility=False)``).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
import types
import typing
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from hydrohex.parameters import plausibility as plausible
from hydrohex.parameters.hydraulics import Actuator, MainSpool, Oil, Supply
from hydrohex.parameters.lines import TransmissionLine
from hydrohex.parameters.machine import (
    Environment,
    Geometry,
    Legs,
    MachineParameters,
    ParameterError,
    Platform,
    Stroke,
)
from hydrohex.parameters.sensors import Sensors
from hydrohex.parameters.valves import SecondOrderValve, ThreeStageValve

SECTIONS: dict[str, type] = {
    "geometry": Geometry,
    "stroke": Stroke,
    "platform": Platform,
    "legs": Legs,
    "environment": Environment,
    "oil": Oil,
    "main_spool": MainSpool,
    "actuator": Actuator,
    "supply": Supply,
    "second_order_valve": SecondOrderValve,
    "three_stage_valve": ThreeStageValve,
    "line": TransmissionLine,
    "sensors": Sensors,
}
#: Sections a parameter file may leave out (the hydraulics, for force-source-only machines).
OPTIONAL_SECTIONS = ("environment", "oil", "main_spool", "actuator", "supply",
                     "second_order_valve", "three_stage_valve", "line", "sensors")

BUILTIN_SETS = ("srs",)
#: Keys of the optional ``[checks]`` table.
CHECKS = ("plausibility",)


def _closest(name: str, valid: typing.Iterable[str]) -> str:
    match = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""


def _is_optional(tp: Any) -> bool:
    return isinstance(tp, types.UnionType) and type(None) in typing.get_args(tp)


def _shape(annotation: str) -> tuple[int | None, ...] | None:
    """The nesting of an array field from its annotation: ``(3,)`` for
    ``tuple[float, float, float]``, ``(None,)`` for ``tuple[float, ...]``, ``(None, 3)``
    for ``tuple[tuple[float, float, float], ...]``; None if the field is no array."""
    text = annotation.replace(" ", "")
    arrays = [part for part in text.split("|") if part.startswith("tuple[")]
    if not arrays:
        return None
    inner = arrays[0][len("tuple["):-1]
    if inner.startswith("tuple["):
        depth, cut = 0, 0
        for i, ch in enumerate(inner):
            depth += {"[": 1, "]": -1}.get(ch, 0)
            if depth == 0 and ch == "]":
                cut = i + 1
                break
        return (None, *_shape(inner[:cut]))  # the loader's nested arrays: tuple[..., ...]
    items = inner.split(",")
    return (None,) if items[-1] == "..." else (len(items),)


def _shape_text(shape: tuple[int | None, ...]) -> str:
    if len(shape) == 1:
        return "an array of numbers" if shape[0] is None else f"an array of {shape[0]} numbers"
    outer = "an array" if shape[0] is None else f"an array of {shape[0]}"
    return f"{outer} of arrays of {shape[1]} numbers, e.g. [[x, y, z], ...]"


def _number(where: str, value: Any, what: str = "must be a number") -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{where}: {what}")
    if not math.isfinite(value):
        raise ParameterError(f"{where}: must be a finite number")
    return float(value)


def _array(where: str, value: Any, shape: tuple[int | None, ...]) -> tuple:
    """A nested TOML array of numbers as nested tuples of floats, checked against
    ``shape`` (a ragged or wrongly sized array is named with the shape it must have)."""
    if not isinstance(value, list):
        raise ParameterError(f"{where}: must be {_shape_text(shape)}")
    if shape[0] is not None and len(value) != shape[0]:
        raise ParameterError(f"{where}: has {len(value)} entries, must be {_shape_text(shape)}")
    if len(shape) == 1:
        return tuple(_number(where, v, f"must be {_shape_text(shape)}") for v in value)
    if not all(isinstance(v, list) for v in value):
        raise ParameterError(f"{where}: must be {_shape_text(shape)}")
    return tuple(_array(where, v, shape[1:]) for v in value)


def _convert(section: str, key: str, value: Any, annotation: str) -> Any:
    """Check a TOML value against the field's declared type, converting arrays to tuples."""
    where = f"[{section}] {key} = {value!r}"
    options = annotation.replace(" ", "").split("|")
    shape = _shape(annotation)
    if isinstance(value, list) and shape is not None:
        return _array(where, value, shape)
    if "float" in options:
        return _number(where, value)
    if "int" in options:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{where}: must be an integer")
        return value
    if "bool" in options:
        if not isinstance(value, bool):
            raise ParameterError(f"{where}: must be true or false")
        return value
    if "str" in options:
        if not isinstance(value, str):
            raise ParameterError(f"{where}: must be a string")
        return value
    if shape is not None:
        raise ParameterError(f"{where}: must be {_shape_text(shape)}")
    return value


def _build_section(section: str, cls: type, table: Any, plausibility: bool) -> Any:
    if not isinstance(table, dict):
        raise ParameterError(f"[{section}]: must be a table")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in table:
        if key not in fields:
            raise ParameterError(f"[{section}] {key}: unknown key{_closest(key, fields)}")
    kwargs = {}
    for name, f in fields.items():
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if name not in table:
            if required:
                raise ParameterError(f"[{section}] {name}: missing")
            continue
        kwargs[name] = _convert(section, name, table[name], str(f.type))
    if plausibility:
        plausible.check_section(section, kwargs)
    return _built(f"[{section}]", cls, kwargs)


def _built(where: str, cls: type, kwargs: dict) -> Any:
    """``cls(**kwargs)``; a value its checks cannot even evaluate (an overflow, a division
    by zero: only possible with the plausibility checks off) is named by its section."""
    try:
        return cls(**kwargs)
    except ParameterError:
        raise
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ParameterError(f"{where}: its values cannot be evaluated ({first}); check them "
                             "for a typo") from None


def _checks(data: dict[str, Any]) -> bool:
    """The ``[checks]`` table: whether to check plausibility (true unless it says false)."""
    table = data.get("checks", {})
    if not isinstance(table, dict):
        raise ParameterError("[checks]: must be a table")
    for key, value in table.items():
        if key not in CHECKS:
            raise ParameterError(f"[checks] {key}: unknown key{_closest(key, CHECKS)}")
        if not isinstance(value, bool):
            raise ParameterError(f"[checks] {key} = {value!r}: must be true or false")
    return table.get("plausibility", True)


def parameters_from_dict(data: dict[str, Any], plausibility: bool = True
                         ) -> MachineParameters:
    """Build validated :class:`MachineParameters` from a parsed TOML document.

    ``plausibility`` checks every value against the ranges of
    :mod:`hydrohex.parameters.plausibility` (as does the document unless its ``[checks]``
    table says ``plausibility = false``).
    """
    if not isinstance(data, dict):
        raise ParameterError(f"a parameter set must be a table of sections, got {data!r}")
    valid = [*SECTIONS, "name", "checks"]
    for key in data:
        if key not in valid:
            raise ParameterError(f"{key}: unknown section or key{_closest(key, valid)}")
    plausibility = plausibility and _checks(data)
    for section in SECTIONS:
        if section not in data and section not in OPTIONAL_SECTIONS:
            raise ParameterError(f"[{section}]: missing section")
    built = {s: _build_section(s, cls, data[s], plausibility)
             for s, cls in SECTIONS.items() if s in data}
    name = data.get("name", "unnamed")
    if not isinstance(name, str):
        raise ParameterError(f"name = {name!r}: must be a string")
    return _built("the machine", MachineParameters, {"name": name, **built})


def read_toml(source: str | Path, what: str = "parameter file",
              error: type[Exception] = ParameterError) -> dict[str, Any]:
    """A TOML file as a dict; every way it can be unreadable is one ``error`` naming the
    file (missing, a folder, not readable, not UTF-8, not TOML). A UTF-8 byte-order mark
    is accepted."""
    path = Path(source)
    if path.is_dir():
        raise error(f"{path}: is a folder, not a {what}")
    if not path.exists():
        raise error(f"{path}: no such {what}")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise error(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}); "
                    f"TOML files are UTF-8: save the {what} as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None


def load_parameters(source: str | Path = "srs", *, plausibility: bool = True
                    ) -> MachineParameters:
    """Load a parameter set: a built-in name (``"srs"``) or the path of a TOML file.

    Parameters
    ----------
    source : str or Path
        ``"srs"`` or a TOML file.
    plausibility : bool
        Check every value against the plausible ranges of
        :data:`hydrohex.parameters.plausibility.RANGES` (a 1e12 Pa supply, a 1e-6 Hz
        valve, a 1e-9 kg platform are refused as the typos they almost always are).
        False — or ``[checks] plausibility = false`` in the file — lets deliberate
        extremes through; the physical checks (positive masses, a real hexapod, …)
        always apply.

    Raises
    ------
    ParameterError
        One line naming the file, the key and the value (and, for an implausible value,
        the plausible range).
    """
    if not isinstance(source, str | Path):
        raise ParameterError(f"source = {source!r}: a built-in set's name "
                             f"({', '.join(BUILTIN_SETS)}) or the path of a TOML file")
    if isinstance(source, str) and source in BUILTIN_SETS:
        text = resources.files("hydrohex.parameters").joinpath(f"{source}.toml").read_text(
            encoding="utf-8")
        label = f"{source}.toml"
        data = tomllib.loads(text)
    else:
        path = Path(source)
        if not path.exists():
            raise ParameterError(f"{source}: no such parameter file (built-in sets: "
                                 f"{', '.join(BUILTIN_SETS)})")
        data, label = read_toml(path), str(path)
    try:
        return parameters_from_dict(data, plausibility=plausibility)
    except ParameterError as exc:
        raise ParameterError(f"{label}: {exc}") from None
