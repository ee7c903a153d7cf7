"""What a run's dataset says about where it came from (its provenance attributes).

Every dataset of :func:`hydrohex.simulation.simulate` and of the single-actuator rig
carries, in its attributes (all text or numbers, so they survive NetCDF):

``machine``
    The plant's name, ``"SRS (modified)"`` when it is named like a built-in set but differs
    from it in any value (:func:`hydrohex.parameters.export.label`).
``parameters_toml``, ``parameters_digest``
    The plant's whole parameter set as a parameter file's text (it loads back equal:
    :func:`hydrohex.parameters.parameters_from_toml`) and a short digest of it.
``belief_toml``, ``belief_digest``
    The controllers' belief of the machine (the outer loop's model), in the same form.
``hydraulic_belief_toml``
    The force controller's hydraulic belief (:class:`~hydrohex.control.inner.HydraulicBelief`),
    a ``[hydraulic_belief]`` table; absent without hydraulics.
``scenario_toml``
    The resolved scenario's plain settings: every field but the machine and the beliefs,
    the blocks by name, the controllers' settings, the supply profile and the faults as
    tables, the trajectory by its name, type and scalar fields.
``settings_toml``
    When the run was built from scenario settings (``hydrohex run``, an experiment's run):
    those settings, as a scenario file would give them.
``hydrohex_version``, ``source_commit``, ``source_uncommitted_changes``
    The package's version (its metadata) and, when its source is a git checkout, the
    commit (``git rev-parse HEAD`` at run time) and whether the package's files differ from
    it (1) or not (0). Without git, or outside a checkout, the commit is absent: finding
    it never fails a run.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import subprocess
from pathlib import Path

from hydrohex import toml_text

PACKAGE = Path(__file__).resolve().parents[1]


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(PACKAGE), *args], capture_output=True,
                              text=True, timeout=10,
                              env={**os.environ, "GIT_OPTIONAL_LOCKS": "0"})
    except (OSError, subprocess.SubprocessError, ValueError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


@functools.cache
def source_commit() -> dict:
    """``{"source_commit": sha, "source_uncommitted_changes": 0 | 1}`` when the package's
    source is tracked in a git checkout (not merely lying inside someone's repository, as
    an installed package in a project's virtual environment may), else ``{}``."""
    try:
        if not _git("ls-files", "--", "__init__.py"):  # not tracked here: not our checkout
            return {}
        sha = _git("rev-parse", "HEAD")
        if not sha:
            return {}
        status = _git("status", "--porcelain", "--untracked-files=no", "--", ".")
        out = {"source_commit": sha}
        if status is not None:
            out["source_uncommitted_changes"] = int(bool(status))
        return out
    except Exception:  # provenance never fails a run
        return {}


def version() -> str:
    from hydrohex import __version__

    return __version__


def _plain_fields(obj) -> dict:
    """A dataclass's plain fields: text, numbers, booleans, short tuples of them, nested
    dataclasses as tables (arrays of samples and private fields left out)."""
    out: dict = {}
    for f in dataclasses.fields(obj):
        if f.name.startswith("_"):
            continue
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out[f.name] = _plain_fields(value)
        elif isinstance(value, str | bool | int | float) or (
                isinstance(value, tuple) and len(value) <= 64
                and all(isinstance(v, int | float | str | tuple) for v in value)):
            out[f.name] = value
    return out


def scenario_dict(scn) -> dict:
    """The resolved scenario's plain settings (see the module's text)."""
    from hydrohex import blocks

    skip = {"machine", "belief", "hydraulic_belief", "trajectory", "faults", "block_settings"}
    out: dict = {}
    kinds = set(blocks.kinds())
    for f in dataclasses.fields(scn):
        if f.name in skip:
            continue
        value = getattr(scn, f.name)
        if f.name in kinds:
            out[f.name] = blocks.block_name(f.name, value)
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            out[f.name] = _plain_fields(value)
        else:
            out[f.name] = value
    out["end_s"] = scn.end_s
    out["trajectory"] = {"type": type(scn.trajectory).__name__,
                         **_plain_fields(scn.trajectory)}
    out["block_settings"] = {name: (_plain_fields(v) if dataclasses.is_dataclass(v) else v)
                             for name, v in scn.block_settings.items()}
    if scn.faults:
        out["faults"] = [_plain_fields(f) for f in scn.faults]
    return out


def _hydraulic_belief_toml(belief) -> str:
    return toml_text.dumps({"hydraulic_belief": _plain_fields(belief)})


def machine_attributes(machine, belief=None, hydraulic_belief=None) -> dict:
    """The parameter attributes of a dataset: the plant's, the controllers' beliefs."""
    from hydrohex.parameters.export import digest, label, to_toml

    note = "written into a hydrohex run's dataset"
    attrs = {"machine": label(machine),
             "parameters_toml": to_toml(machine, f"The plant's parameter set, {note}."),
             "parameters_digest": digest(machine)}
    if belief is not None:
        attrs["belief_toml"] = to_toml(belief, "The controllers' belief of the machine, "
                                               f"{note}.")
        attrs["belief_digest"] = digest(belief)
    if hydraulic_belief is not None:
        attrs["hydraulic_belief_toml"] = _hydraulic_belief_toml(hydraulic_belief)
    return attrs


def attributes(scn) -> dict:
    """Every provenance attribute of a scenario's dataset (see the module's text)."""
    attrs = machine_attributes(scn.machine, scn.belief, scn.hydraulic_belief)
    attrs["scenario_toml"] = toml_text.dumps(scenario_dict(scn))
    attrs.update(code_attributes())
    return attrs


def code_attributes() -> dict:
    """hydrohex's version and, when known, the source commit."""
    return {"hydrohex_version": version(), **source_commit()}


def settings_toml(settings: dict) -> str:
    """Scenario settings (a scenario file's keys) as the text of a scenario file."""
    return toml_text.dumps(settings)
