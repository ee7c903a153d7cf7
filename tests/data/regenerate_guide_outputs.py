"""Rewrite the user guide's printed outputs whose snippet now prints something else.

Only when a change moves them on purpose (read each difference it shows, and the prose
beside the snippet):

    uv run python tests/data/regenerate_guide_outputs.py            # every snippet
    uv run python tests/data/regenerate_guide_outputs.py ID [ID …]  # those (test ids)

Each snippet runs as ``tests/test_user_guide_snippets.py`` runs it: a standalone script in
a fresh temporary folder; a snippet that fails is reported and left as it is.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_user_guide_snippets import GUIDE, snippets


def main(ids: list[str]) -> None:
    text = GUIDE.read_text(encoding="utf-8")
    for sid, code, printed in snippets(text):
        if ids and sid not in ids:
            continue
        with tempfile.TemporaryDirectory() as folder:
            (Path(folder) / "snippet.py").write_text(code, encoding="utf-8")
            done = subprocess.run([sys.executable, "snippet.py"], cwd=folder,
                                  capture_output=True, text=True)
        if done.returncode:
            print(f"{sid}: failed, left as it is\n{done.stderr[-1000:]}")
            continue
        if done.stdout == printed:
            continue
        old = f"```text\n{printed}```"
        start = text.index(old, text.index(f"```python\n{code}```"))
        text = text[:start] + f"```text\n{done.stdout}```" + text[start + len(old):]
        print(f"{sid}: now prints\n{done.stdout}")
    GUIDE.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
