"""The user guide's snippets that show their output print what the guide says they print.

Every ```python block immediately followed by a ```text block (its printed output) is one
case, found by reading the guide: a new snippet with output is tested without being listed
here. Each runs as a standalone script in a fresh temporary folder, so it must make its own
input files; its stdout must equal the text block byte for byte. After a change that moves
an output on purpose, ``tests/data/regenerate_guide_outputs.py`` rewrites the blocks (check
the prose beside each).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

GUIDE = Path(__file__).resolve().parents[1] / "docs" / "user_guide.md"

_BLOCK = r"((?:(?!```).)*)"  # a block's text: no fence inside
_PAIR = re.compile(rf"^```python\n{_BLOCK}```\n[ \t]*\n?```text\n{_BLOCK}```", re.S | re.M)
_HEADING = re.compile(r"^(##+) (.*)$", re.M)

#: snippets that cannot run standalone or in CI, by test id, with the reason. Keep it empty
#: (or tiny): a snippet that needs a file makes it itself.
SKIP: dict[str, str] = {}


def _slug(text: str, limit: int) -> str:
    return "-".join(re.findall(r"[a-z0-9_]+", text.lower()))[:limit].strip("-")


def _marker(code: str) -> str:
    """The snippet's first line that is not an import, a comment or blank."""
    for line in code.splitlines():
        s = line.strip()
        if s and not s.startswith(("import ", "from ", "#", '"""', "@")):
            return _slug(s, 24)
    return "imports"


def snippets(text: str) -> list[tuple[str, str, str]]:
    """``(test id, code, printed)`` of every python block followed by its text block; the id
    names the section (``sec03``), the subsection and a marker from the code."""
    found, counts = [], {}
    for m in _PAIR.finditer(text):
        headings = _HEADING.findall(text, 0, m.start())
        section = next(title for level, title in reversed(headings) if level == "##")
        number = int(section.split()[0])
        where = _slug(headings[-1][1] if headings[-1][1] != section else
                      section.split(" ", 1)[1], 24)
        base = f"sec{number:02d}-{where}-{_marker(m.group(1))}"
        counts[base] = counts.get(base, 0) + 1
        found.append((base if counts[base] == 1 else f"{base}-{counts[base]}", m.group(1),
                      m.group(2)))
    return found


SNIPPETS = snippets(GUIDE.read_text(encoding="utf-8"))


def test_the_snippets_are_found():
    """Every python block with output is a case: none hides behind a typo in its fences."""
    text = GUIDE.read_text(encoding="utf-8")
    outputs = len(re.findall(r"^```python\n(?:(?!```).)*```\n\s*```text\n", text, re.S | re.M))
    assert len(SNIPPETS) == outputs >= 38
    assert len({i for i, _, _ in SNIPPETS}) == len(SNIPPETS)  # unique ids


@pytest.mark.parametrize(("code", "printed"), [(c, p) for _, c, p in SNIPPETS],
                         ids=[i for i, _, _ in SNIPPETS])
def test_the_snippet_prints_what_the_guide_shows(code, printed, tmp_path, request):
    reason = SKIP.get(request.node.callspec.id)
    if reason:
        pytest.skip(reason)
    (tmp_path / "snippet.py").write_text(code, encoding="utf-8")
    done = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout == printed
