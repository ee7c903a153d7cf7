"""The content-keyed compile cache and the compile notice (hydrohex.compiling).

The cache tests run a small kernel (``mechanics.kernels.euler_rate_matrix``) in fresh
processes with a private cache root, from the sources and from a copy of them elsewhere
with other modification times, and read numba's own per-dispatcher cache statistics and
the notice the process printed.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from numba import njit

import hydrohex
from hydrohex import compiling

PACKAGE = Path(hydrohex.__file__).resolve().parent

PROBE = """
import json, logging, sys
logging.basicConfig(level=logging.INFO, format="%(message)s")  # the notice is a log record
import numpy as np
import hydrohex
from hydrohex.compiling import compile_notice, compile_times
from hydrohex.mechanics import kernels as k
with compile_notice("the probe"):
    k.euler_rate_matrix(0.1, 0.2, np.zeros((3, 3)))
stats = k.euler_rate_matrix.stats
print(json.dumps({"package": hydrohex.__file__, "cache_path": stats.cache_path,
                  "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values()),
                  "compiled": [name for name, _ in compile_times()]}))
"""


def _probe(cache_home: Path, source_root: Path | None = None, **env) -> dict:
    """Run PROBE in a fresh process; its stats, and the notice it wrote to stderr."""
    environ = {k: v for k, v in os.environ.items()
               if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES", "PYTHONPATH")}
    environ["XDG_CACHE_HOME"] = str(cache_home)
    if source_root is not None:
        environ["PYTHONPATH"] = str(source_root)
    environ.update(env)
    res = subprocess.run([sys.executable, "-c", PROBE], env=environ, capture_output=True,
                         text=True, cwd=cache_home, check=True)
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["stderr"] = res.stderr
    return out


def _copy_sources(dest: Path) -> Path:
    """The package copied under ``dest`` with every file's mtime moved an hour on."""
    target = dest / "hydrohex"
    shutil.copytree(PACKAGE, target, ignore=shutil.ignore_patterns("__pycache__"))
    later = time.time() + 3600
    for dirpath, _, filenames in os.walk(target):
        for name in filenames:
            os.utime(Path(dirpath) / name, (later, later))
    return dest


def _cached(run: dict) -> bool:
    return run["hits"] == 1 and run["misses"] == 0 and not run["compiled"]


def test_a_copy_of_the_sources_elsewhere_loads_the_compiled_kernels(tmp_path):
    home = tmp_path / "cache"
    home.mkdir()
    first = _probe(home)
    assert first["misses"] == 1 and first["hits"] == 0
    assert "compiling the probe" in first["stderr"]
    assert any("euler_rate_matrix" in name for name in first["compiled"])
    digest_folder = home / "hydrohex" / f"numba-{compiling.source_digest()}"
    assert Path(first["cache_path"]) == digest_folder / "mechanics" / "kernels"

    again = _probe(home)
    assert _cached(again), again
    assert again["stderr"] == ""  # cached: no notice

    copy = _copy_sources(tmp_path / "clone")
    moved = _probe(home, copy)
    assert Path(moved["package"]).resolve().is_relative_to(copy.resolve())
    assert _cached(moved), moved
    assert moved["stderr"] == ""
    assert moved["cache_path"] == first["cache_path"]


def test_an_edit_of_another_kernel_file_compiles_afresh(tmp_path):
    home = tmp_path / "cache"
    home.mkdir()
    copy = _copy_sources(tmp_path / "clone")
    assert _probe(home, copy)["misses"] == 1
    assert _cached(_probe(home, copy))

    # the API layer is not part of the key: editing it keeps the compiled kernels
    with open(copy / "hydrohex" / "cli.py", "a") as f:
        f.write("\n# an edit outside the kernels\n")
    assert _cached(_probe(home, copy))

    # the probe lives in mechanics/kernels.py; another kernel file changes the key
    with open(copy / "hydrohex" / "hydraulics" / "orifices.py", "a") as f:
        f.write("\n_EDITED = 1\n")
    edited = _probe(home, copy)
    assert edited["misses"] == 1 and edited["hits"] == 0
    assert "compiling the probe" in edited["stderr"]
    folders = sorted(p.name for p in (home / "hydrohex").glob("numba-*"))
    assert len(folders) == 2  # the earlier digest's folder is kept (pruned after a week)


def test_numba_cache_dir_is_honoured_with_content_stamps(tmp_path):
    home, chosen = tmp_path / "cache", tmp_path / "chosen"
    home.mkdir()
    run = _probe(home, NUMBA_CACHE_DIR=str(chosen))
    assert Path(run["cache_path"]).is_relative_to(chosen / "hydrohex")
    assert not (home / "hydrohex").exists()
    copy = _copy_sources(tmp_path / "clone")
    assert _cached(_probe(home, copy, NUMBA_CACHE_DIR=str(chosen)))


def test_functions_outside_the_package_keep_numbas_own_cache(tmp_path):
    user = tmp_path / "user_block.py"
    user.write_text("from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n"
                    "    return 2.0 * x\n")
    code = ("import hydrohex, user_block; user_block.twice(1.0); "
            "print(user_block.twice.stats.cache_path)")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(XDG_CACHE_HOME=str(tmp_path / "cache"), PYTHONPATH=str(tmp_path))
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, cwd=tmp_path, check=True)
    assert Path(res.stdout.strip()) == tmp_path / "__pycache__"  # numba's in-tree default


def test_the_key_covers_the_kernel_modules_and_what_they_import():
    sources = compiling.kernel_sources()
    assert {"mechanics/kernels.py", "hydraulics/orifices.py", "control/force.py"} <= set(sources)
    assert "cli.py" not in sources and "compiling.py" not in sources
    found = compiling._imported_files(
        "mechanics/kinematics.py",
        b"from hydrohex.mechanics import kernels as k\n"
        b"from .kernels import (\n    MechParams,\n    make_work,\n)\n"
        b"from hydrohex.parameters import pack_mechanics\n"
        b"import hydrohex.hydraulics.orifices as ho\nimport numpy as np\n")
    assert found == {"mechanics/kernels.py", "parameters/__init__.py",
                     "hydraulics/orifices.py"}
    edited = dict(sources, **{"mechanics/kernels.py": sources["mechanics/kernels.py"] + b" "})
    assert compiling.source_digest(edited) != compiling.source_digest(sources)


# ------------------------------------------------------------------------ the notice

def _tiny():
    @njit  # a new function each call: compiled afresh
    def tiny(x):
        return 3.0 * x + 1.0

    return tiny


def test_the_notice_shows_only_when_something_compiles():
    tiny = _tiny()
    stream = io.StringIO()
    with compiling.compile_notice("the tiny kernel", stream=stream) as record:
        assert tiny(2.0) == 7.0
    text = stream.getvalue()
    assert text.startswith("compiling the tiny kernel (first run only; cached afterwards)")
    assert record.count >= 1
    assert f"compiled the tiny kernel: {record.count} function" in text
    names = [name for name, _ in compiling.compile_times()]
    assert any(name.endswith("._tiny.<locals>.tiny") for name in names), names
    assert ("float64",) in {(f.signature,) for f in record.functions}
    assert all(seconds >= 0.0 for _, seconds in compiling.compile_times())

    quiet = io.StringIO()
    with compiling.compile_notice("the tiny kernel", stream=quiet) as second:
        assert tiny(3.0) == 10.0  # compiled already
    assert quiet.getvalue() == "" and second.count == 0
    assert compiling.compile_times() == []


def test_the_notice_on_a_terminal_is_a_live_status(monkeypatch):
    monkeypatch.setenv("FORCE_COLOR", "1")
    monkeypatch.delenv("NO_COLOR", raising=False)
    monkeypatch.setenv("TERM", "xterm")
    stream = io.StringIO()
    with compiling.compile_notice("the tiny kernel", stream=stream) as record:
        _tiny()(1.0)
    assert record.count >= 1
    assert "\x1b[?25l" in stream.getvalue()  # rich's live display hid the cursor
    lines = stream.getvalue().strip().splitlines()
    assert "compiled the tiny kernel" in lines[-1]


def test_an_inner_notice_only_records_and_disabled_prints_nothing():
    stream = io.StringIO()
    with compiling.compile_notice("outer", stream=stream) as outer:
        with compiling.compile_notice("inner", stream=stream) as inner:
            _tiny()(1.0)
        with compiling.record_compiles() as quiet:
            _tiny()(1.0)
    assert inner.count >= 1 and quiet.count >= 1 and outer.count >= 2
    assert "inner" not in stream.getvalue() and stream.getvalue().count("compiled outer") == 1


def test_a_failed_compilation_is_not_counted():
    what = "the engine for hydraulic legs + INDI/INDI"

    @njit
    def broken(x):
        return x.no_such_attribute

    stream = io.StringIO()
    with pytest.raises(Exception, match="no_such_attribute"):
        with compiling.compile_notice(what, stream=stream) as record:
            broken(1.0)
    assert record.count == 0
    assert f"compiled {what}: 0 functions" in stream.getvalue()


def test_two_writers_of_one_index_keep_both_entries_apart(tmp_path, monkeypatch):
    """Two compilations of one function saved at once (another process, here a thread with
    its own lock file handle) each get their own data file: the second waits for the first
    instead of reading the same index and overwriting data file 1."""
    import threading

    from numba.core import caching

    compiling.configure_cache()  # installs the policy (idempotent)
    index = caching.IndexDataCacheFile(str(tmp_path), "kernel-1", "stamp")
    read = caching.IndexDataCacheFile._load_index

    def slow_read(self):
        found = read(self)
        time.sleep(0.3)  # the window in which the other writer reads the same index
        return found

    monkeypatch.setattr(caching.IndexDataCacheFile, "_load_index", slow_read)
    first = threading.Thread(target=index.save, args=("signature A", b"code of A"))
    first.start()
    time.sleep(0.1)
    index.save("signature B", b"code of B")
    first.join()
    monkeypatch.setattr(caching.IndexDataCacheFile, "_load_index", read)
    assert index.load("signature A") == b"code of A"
    assert index.load("signature B") == b"code of B"
