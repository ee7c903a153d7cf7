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

**Partial files.** A file with ``base = "srs"`` (a built-in set, or the path of another
parameter file, relative to this file's folder) holds only what differs from its base:
each of its tables is laid over the base's table of the same name key by key, its ``name``
(if given) replaces the base's. Everything is then validated as one set, so an unknown key
is still named with the closest valid one.

**Overrides.** ``load_parameters(source, overrides={"oil.bulk_modulus_pa": 1.2e9})`` (the
command line's ``--set oil.bulk_modulus_pa=1.2e9``) sets single keys over the file (and its
base); ``name`` and ``checks.plausibility`` may be set too. An unknown section or key is
refused in one line naming it (:func:`check_overrides`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from hydrohex.hints import closest
from hydrohex.parameters import plausibility as plausible
from hydrohex.parameters.hydraulics import Actuator, MainSpool, Oil, SingleRod, Supply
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
    "single_rod": SingleRod,
    "supply": Supply,
    "second_order_valve": SecondOrderValve,
    "three_stage_valve": ThreeStageValve,
    "line": TransmissionLine,
    "sensors": Sensors,
}
#: Sections a parameter file may leave out (the hydraulics, for force-source-only machines).
OPTIONAL_SECTIONS = ("environment", "oil", "main_spool", "actuator", "single_rod", "supply",
                     "second_order_valve", "three_stage_valve", "line", "sensors")

BUILTIN_SETS = ("srs", "single_rod")
#: Keys of the optional ``[checks]`` table.
CHECKS = ("plausibility",)


_closest = closest  # ' (did you mean …?)'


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
    if "base" in data:
        raise ParameterError("base: a partial parameter file's base is resolved by "
                             "load_parameters (give the file, or merge the base in first)")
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


def parse_override(text: str, where: str = "--set") -> tuple[str, Any]:
    """``"section.key=value"`` as ``("section.key", value)``, the value read as a TOML
    literal (``1.2e9``, ``true``, ``[0.1, 0.0, -0.6]``, ``"text"``); a value that is no TOML
    literal is taken as text (``sensors.pressure_sensor_location=valve``)."""
    key, eq, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not eq or not key or not raw:
        raise ParameterError(f"{where} {text!r}: expected SECTION.KEY=VALUE, e.g. "
                             "oil.bulk_modulus_pa=1.2e9")
    try:
        parsed = tomllib.loads(f"value = {raw}")
    except tomllib.TOMLDecodeError:
        return key, raw
    return key, parsed["value"] if list(parsed) == ["value"] else raw


def check_overrides(overrides: typing.Mapping[str, Any], where: str = "--set") -> None:
    """Refuse an override of an unknown section or key (one line naming it, with the
    closest valid name)."""
    for path in overrides:
        if not isinstance(path, str):
            raise ParameterError(f"{where} {path!r}: must be a text SECTION.KEY")
        section, dot, key = path.partition(".")
        if not dot:
            if path != "name":
                raise ParameterError(f"{where} {path}: expected SECTION.KEY (e.g. "
                                     "oil.bulk_modulus_pa) or name")
            continue
        if section == "checks":
            keys: typing.Iterable[str] = CHECKS
        elif section in SECTIONS:
            keys = [f.name for f in dataclasses.fields(SECTIONS[section])]
        else:
            raise ParameterError(f"{where} {path}: unknown section [{section}]"
                                 f"{_closest(section, [*SECTIONS, 'checks'])}")
        if key not in keys:
            raise ParameterError(f"{where} {path}: unknown key in [{section}]"
                                 f"{_closest(key, keys)}")


def _apply(data: dict, overrides: typing.Mapping[str, Any]) -> dict:
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
    for path, value in overrides.items():
        section, dot, key = path.partition(".")
        if not dot:
            out[path] = value
            continue
        table = out.setdefault(section, {})
        if not isinstance(table, dict):
            raise ParameterError(f"[{section}]: must be a table")
        table[key] = value
    return out


def _merged(base: dict, data: dict) -> dict:
    """``data``'s tables laid over ``base``'s key by key (``base`` itself not changed)."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in base.items()}
    for key, value in data.items():
        if key == "base":
            continue
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key].update(value)
        else:
            out[key] = value
    return out


def _document(source: str | Path, folder: Path | None = None) -> tuple[dict, str, Path | None]:
    """A built-in set's or a file's document, its label and the folder it lies in."""
    if isinstance(source, str) and source in BUILTIN_SETS:
        text = resources.files("hydrohex.parameters").joinpath(f"{source}.toml").read_text(
            encoding="utf-8")
        return tomllib.loads(text), f"{source}.toml", None
    path = Path(source)
    if folder is not None and not path.is_absolute():
        path = folder / path
    if not path.exists():
        raise ParameterError(f"{path}: no such parameter file (built-in sets: "
                             f"{', '.join(BUILTIN_SETS)})")
    return read_toml(path), str(path), path.resolve().parent


def _resolved(data: dict, label: str, folder: Path | None, seen: tuple[str, ...]) -> dict:
    """The document with its ``base`` (and the base's base …) merged under it."""
    if not isinstance(data, dict) or "base" not in data:
        return data
    base = data["base"]
    if not isinstance(base, str) or not base:
        raise ParameterError(f"{label}: base = {base!r}: must be a built-in set's name "
                             f"({', '.join(BUILTIN_SETS)}) or the path of a parameter file")
    try:
        base_data, base_label, base_folder = _document(base, folder)
    except ParameterError as exc:
        raise ParameterError(f"{label}: base = {base!r}: {exc}") from None
    key = base if base in BUILTIN_SETS else str(Path(base_label).resolve())
    if key in seen:
        raise ParameterError(f"{label}: base = {base!r}: a cycle of bases "
                             f"({' → '.join([*seen, key])})")
    return _merged(_resolved(base_data, base_label, base_folder, (*seen, key)), data)


def _blame(text: str, label: str, overrides: typing.Mapping[str, Any]) -> str:
    """The label an error is reported under: the override it is about, else the file."""
    for path in overrides:
        section, dot, key = path.partition(".")
        about = f"[{section}] {key} " if dot else f"{path} "
        if text.startswith((about, about.rstrip() + ":")):
            return f"{label} with --set {path}"
    return label


def _hint(text: str, blamed: str) -> str:
    """An implausible override's waiver is an override too."""
    if "--set" in blamed and plausible.WAIVER in text:
        return f"{text} (or --set checks.plausibility=false)"
    return text


def parameters_from_toml(text: str, *, plausibility: bool = True,
                         overrides: typing.Mapping[str, Any] | None = None,
                         label: str = "parameter text") -> MachineParameters:
    """Build a parameter set from TOML text (a file's content, or a dataset's
    ``parameters_toml``); ``base`` names a built-in set or a path from the current
    folder."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not valid TOML: {exc}") from None
    return _built_set(data, label, None, plausibility, overrides or {})


def _built_set(data: dict, label: str, folder: Path | None, plausibility: bool,
               overrides: typing.Mapping[str, Any]) -> MachineParameters:
    check_overrides(overrides)
    data = _resolved(data, label, folder, ())
    data = _apply(data, overrides) if overrides else data
    try:
        return parameters_from_dict(data, plausibility=plausibility)
    except ParameterError as exc:
        blamed = _blame(str(exc), label, overrides)
        raise ParameterError(f"{blamed}: {_hint(str(exc), blamed)}") from None


def load_parameters(source: str | Path = "srs", *, plausibility: bool = True,
                    overrides: typing.Mapping[str, Any] | None = None
                    ) -> MachineParameters:
    """Load a parameter set: a built-in name (``"srs"``) or the path of a TOML file.

    Parameters
    ----------
    source : str or Path
        ``"srs"`` or a TOML file; a partial file names its ``base`` (see the module's text).
    plausibility : bool
        Check every value against the plausible ranges of
        :data:`hydrohex.parameters.plausibility.RANGES` (a 1e12 Pa supply, a 1e-6 Hz
        valve, a 1e-9 kg platform are refused as the typos they almost always are).
        False — or ``[checks] plausibility = false`` in the file — lets deliberate
        extremes through; the physical checks (positive masses, a real hexapod, …)
        always apply.
    overrides : mapping, optional
        ``{"section.key": value}`` set over the file (what ``--set section.key=value``
        gives on the command line); ``name`` and ``checks.plausibility`` too.

    Raises
    ------
    ParameterError
        One line naming the file, the key and the value (and, for an implausible value,
        the plausible range); an override of an unknown section or key is named as such.
    """
    if not isinstance(source, str | Path):
        raise ParameterError(f"source = {source!r}: a built-in set's name "
                             f"({', '.join(BUILTIN_SETS)}) or the path of a TOML file")
    if overrides is not None and not isinstance(overrides, typing.Mapping):
        raise ParameterError(f"overrides = {overrides!r}: must be a mapping "
                             "{'section.key': value}")
    if isinstance(source, str) and source not in BUILTIN_SETS and not Path(source).exists():
        raise ParameterError(f"{source}: no such parameter file (built-in sets: "
                             f"{', '.join(BUILTIN_SETS)})")
    data, label, folder = _document(source)
    return _built_set(data, label, folder, plausibility, overrides or {})
