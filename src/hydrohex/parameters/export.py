"""Parameter sets as TOML text: what ``hydrohex params show`` prints, ``params export``
writes and every run's dataset carries (``parameters_toml``, ``belief_toml``).

The text loads back to an equal :class:`~hydrohex.parameters.MachineParameters`
(:func:`hydrohex.parameters.load_parameters` of the file, or :func:`parameters_from_toml`
of the text): every section and key of the set, floats written exactly, keys left at
``None`` (the SRS's derived gimbal coordinates, the line's derived modal coefficients) left
out as the loader's default. A set beyond the plausible ranges (built in code) is written
with ``[checks] plausibility = false``, so that it loads as it is.
"""

from __future__ import annotations

import dataclasses
import hashlib
from functools import cache
from pathlib import Path

from hydrohex import toml_text
from hydrohex.parameters.machine import MachineParameters, ParameterError


def parameters_dict(machine: MachineParameters) -> dict:
    """The set as the plain tables of a parameter file (``None`` keys left out)."""
    from hydrohex.parameters.loader import SECTIONS

    if not isinstance(machine, MachineParameters):
        raise ParameterError(f"machine = {machine!r}: must be a MachineParameters")
    out: dict = {"name": machine.name}
    for section in SECTIONS:
        sub = getattr(machine, section)
        if sub is None:
            continue
        out[section] = {f.name: getattr(sub, f.name) for f in dataclasses.fields(sub)
                        if getattr(sub, f.name) is not None}
    try:
        from hydrohex.parameters.plausibility import check_machine

        check_machine(machine)
    except ParameterError:
        out["checks"] = {"plausibility": False}
    return out


def to_toml(machine: MachineParameters, comment: str | None = None) -> str:
    """The set as a parameter file's text (see the module's text); ``comment`` heads it
    (default: what wrote it)."""
    if comment is None:
        from hydrohex import __version__

        comment = (f"Parameter set {machine.name!r}, written by hydrohex {__version__}.\n"
                   "Load it with hydrohex.parameters.load_parameters(path) or --params.")
    return toml_text.dumps(parameters_dict(machine), comment)


def save_parameters(machine: MachineParameters, path: str | Path) -> Path:
    """Write the set as a TOML parameter file that loads back equal; returns the path."""
    from hydrohex.output_folders import atomic_write

    path = Path(path)
    text = to_toml(machine)
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
    return path


def digest(machine: MachineParameters) -> str:
    """A short digest of the set's values (equal sets, equal digests; the name counts)."""
    text = toml_text.dumps(parameters_dict(machine))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@cache
def _builtin(name: str) -> MachineParameters:
    from hydrohex.parameters.loader import load_parameters

    return load_parameters(name)


def label(machine: MachineParameters) -> str:
    """The machine's name, with ``" (modified)"`` when it is named like a built-in set
    (``SRS``) but differs from it in any value: a dataset never claims to be the plain
    SRS after, say, the bulk modulus was changed in Python."""
    from hydrohex.parameters.loader import BUILTIN_SETS

    for name in BUILTIN_SETS:
        builtin = _builtin(name)
        if machine.name != builtin.name:
            continue
        try:
            differs = bool(machine != builtin)
        except (ValueError, TypeError):  # numpy arrays in its fields: compare the values
            differs = digest(machine) != digest(builtin)
        if differs:
            return f"{machine.name} (modified)"
    return machine.name
