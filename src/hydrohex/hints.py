"""Shared wording of the one-line errors: the closest valid name, the valid choices."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def closest(name: str, valid: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` with the valid name closest to ``name``, or ``""``."""
    match = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""


def choices(valid: Iterable[str]) -> str:
    """The valid values, quoted (``'true', 'estimated'``: a word such as true reads as a
    value, not as TOML's boolean)."""
    return ", ".join(repr(str(v)) for v in valid)
