"""Shared helpers of the bad-input suite: the SRS file as text and as a dict, mutated
copies, and the command line run in this process."""

from __future__ import annotations

import copy
import re
import tomllib
from importlib import resources

from hydrohex.cli import main

SRS_TEXT = resources.files("hydrohex.parameters").joinpath("srs.toml").read_text(
    encoding="utf-8")
SRS_DICT = tomllib.loads(SRS_TEXT)


def srs_dict() -> dict:
    """A fresh deep copy of the parsed SRS file."""
    return copy.deepcopy(SRS_DICT)


def with_value(section: str, key: str, value: str, text: str = SRS_TEXT) -> str:
    """The SRS file's text with ``key = <value>`` (TOML source) in ``[section]``, added if
    the section does not set it."""
    head = re.search(rf"^\[{re.escape(section)}\]\s*$", text, re.M)
    assert head is not None, section
    tail = re.search(r"^\[", text[head.end():], re.M)
    end = head.end() + (tail.start() if tail else len(text) - head.end())
    body = text[head.end():end]
    line = re.compile(rf"^{re.escape(key)}\s*=.*$", re.M)
    body = line.sub(f"{key} = {value}", body, count=1) if line.search(body) else \
        f"\n{key} = {value}{body}"
    return text[:head.end()] + body + text[end:]


def without_key(section: str, key: str, text: str = SRS_TEXT) -> str:
    """The SRS file's text without ``key`` in ``[section]``."""
    marker = "__REMOVED__"
    return re.sub(rf"^{re.escape(key)} = {marker}$\n?", "",
                  with_value(section, key, marker, text), flags=re.M)


def cli(argv: list[str], capsys) -> tuple[int, str]:
    """Run ``hydrohex argv`` in this process: its exit code and its stderr (stripped). A
    usage error (argparse's SystemExit) is an exit code too."""
    try:
        code = main(argv)
    except SystemExit as stop:
        code = stop.code
    captured = capsys.readouterr()
    return code, captured.err.strip()


def assert_one_line_error(code: int, err: str, *names: str) -> None:
    """Exit code 2, one line starting ``hydrohex``, no traceback, every name in it."""
    assert code == 2, err
    assert "Traceback" not in err, err
    assert "\n" not in err, err
    assert err.startswith("hydrohex"), err
    assert "error:" in err, err
    for name in names:
        assert name in err, f"{name!r} not in: {err}"
