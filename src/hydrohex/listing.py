"""What can be named: the experiments, the blocks of every kind and the trajectory profiles
with their options (``hydrohex list``).

:func:`experiments`, :func:`blocks` and :func:`profiles` return the rows;
:func:`text` formats them for an 80-column terminal.
"""

from __future__ import annotations

import inspect
import re
import textwrap

WIDTH = 80
WHAT = ("experiments", "blocks", "profiles")


def experiments() -> list[tuple[str, str, str]]:
    """(key, title, section) of every experiment: the thesis's, the fault catalogue and
    those beyond the thesis."""
    from hydrohex.experiments import BEYOND_EXPERIMENTS, EXPERIMENTS, FAULT_EXPERIMENTS

    return [(e.key, e.title, e.section) for e in (*EXPERIMENTS.values(),
                                                   *FAULT_EXPERIMENTS.values(),
                                                   *BEYOND_EXPERIMENTS.values())]


def _stem(key: str) -> tuple[str, int] | None:
    """``("F", 6)`` of ``F6``, ``("B1", ord("a"))`` of ``B1a``; None for a key in no
    series (``FI``, ``B3F2``)."""
    match = re.fullmatch(r"([A-Za-z]+)(\d+)", key)
    if match:
        return match[1], int(match[2])
    match = re.fullmatch(r"([A-Za-z]+\d+)([a-z])", key)
    return (match[1], ord(match[2])) if match else None


def key_ranges(keys) -> str:
    """Keys in their order, each series of three or more written first … last:
    ``M1 … M3, F1 … F9, S4``; ``B1a … B1e, B3F2``."""
    runs: list[list[str]] = []
    for key in keys:
        stem, last = _stem(key), runs[-1][-1] if runs else None
        before = _stem(last) if last is not None else None
        if stem and before and stem[0] == before[0] and stem[1] == before[1] + 1:
            runs[-1].append(key)
        else:
            runs.append([key])
    return ", ".join(f"{run[0]} … {run[-1]}" if len(run) > 2 else ", ".join(run)
                     for run in runs)


def experiment_keys() -> str:
    """Every experiment key, by registry, for help texts (from the registries, so that
    a new experiment is named without editing the help)."""
    from hydrohex.experiments import BEYOND_EXPERIMENTS, EXPERIMENTS, FAULT_EXPERIMENTS

    return "; ".join(f"{key_ranges(registry)} ({what})" for registry, what in (
        (EXPERIMENTS, "the thesis"), (FAULT_EXPERIMENTS, "the fault catalogue"),
        (BEYOND_EXPERIMENTS, "beyond the thesis")) if registry)


def blocks() -> dict[str, list[tuple[str, str]]]:
    """(name, description) of every registered block, by kind (data-flow order), and the
    two rigid-body variants (``mechanics``)."""
    from hydrohex import blocks as registry

    out = {kind: [(name, registry.resolve(kind, name).description)
                  for name in registry.names(kind)] for kind in registry.kinds()}
    out["mechanics"] = [("full", "the platform and the legs' cylinder and piston inertia"),
                        ("legless", "the platform alone (the legs massless)")]
    return out


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "(auto)"  # chosen by the profile from its other options
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value) if isinstance(value, str) else f"{value:g}" if isinstance(
        value, float) else str(value)


def profiles() -> list[tuple[str, str, list[tuple[str, str]]]]:
    """(name, what, [(option, default)]) of every profile of
    :data:`hydrohex.trajectories.PROFILES`; the options are the ``profile_kwargs``."""
    from hydrohex import trajectories

    out = []
    for name, factory in trajectories.PROFILES.items():
        doc = inspect.getdoc(factory) or ""
        what = " ".join(doc.split("\n\n")[0].split())
        options = [(p.name, _toml(p.default)) for p in
                   inspect.signature(factory).parameters.values()
                   if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        out.append((name, what, options))
    return out


def _wrapped(first: str, text: str, indent: int, width: int) -> list[str]:
    return textwrap.wrap(text, width=width, initial_indent=first.ljust(indent),
                         subsequent_indent=" " * indent, break_on_hyphens=False) or [first]


def text(what: str | None = None, width: int = WIDTH) -> str:
    """The list ``what`` (``experiments``, ``blocks``, ``profiles``; None: all three)."""
    if what is not None and what not in WHAT:
        raise ValueError(f"list {what!r}: unknown; valid: {', '.join(WHAT)}")
    lines: list[str] = []
    for part in WHAT if what is None else (what,):
        if lines:
            lines.append("")
        if part == "experiments":
            rows = experiments()
            lines.append("experiments (hydrohex experiment KEY, hydrohex sweep KEY):")
            key_w = max(len(k) for k, _, _ in rows) + 2
            for key, title, section in rows:
                lines += _wrapped(f"  {key}", f"{title} ({section})", key_w + 2, width)
        elif part == "blocks":
            lines.append("blocks, by scenario key (a user's block: 'file.py:NAME' or "
                         "'module:NAME'):")
            for kind, rows in blocks().items():
                lines.append(f"  {kind}")
                name_w = max(len(n) for n, _ in rows) + 2
                for name, description in rows:
                    lines += _wrapped(f"    {name}", description, name_w + 4, width)
        else:
            lines.append("trajectory profiles (profile = NAME, options in profile_kwargs):")
            rows = profiles()
            name_w = max(len(n) for n, _, _ in rows) + 4
            for name, doc, options in rows:
                lines += _wrapped(f"  {name}", doc.replace("``", ""), name_w, width)
                lines += _wrapped("", "options: " + ", ".join(
                    f"{k}={v}" for k, v in options), name_w, width)
    return "\n".join(lines)
