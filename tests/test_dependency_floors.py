"""The dependency floors in pyproject.toml are real: uv's lowest-direct resolution installs
exactly them, and a subset of the suite (parameter files, experiment definitions,
trajectories, run health, faults in the compiled engine) passes on them."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUBSET = ["tests/bad_inputs/test_parameter_files.py", "tests/experiments/test_definitions.py",
          "tests/test_trajectories.py", "tests/analysis/test_health.py",
          "tests/simulation/test_faults.py"]


def _floors() -> dict[str, str]:
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    out = {}
    for dep in deps:
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)(\[[^]]*\])?>=([0-9.]+)", dep.replace(" ", ""))
        assert m, f"{dep!r}: every dependency has a floor (>=) and nothing else"
        out[m.group(1).lower()] = m.group(3)
    return out


def _same(installed: str, floor: str) -> bool:
    """1.26.0 is the floor 1.26; 13.0.0 the floor 13."""
    a, b = installed.split("."), floor.split(".")
    a += ["0"] * (len(b) - len(a))
    return a[:len(b)] == b and all(x == "0" for x in a[len(b):])


@pytest.mark.slow
def test_the_lowest_direct_versions_are_the_floors_and_pass_the_subset(tmp_path):
    uv = shutil.which("uv")
    if uv is None:
        pytest.skip("uv is not on PATH (the README's test command installs it)")
    venv = tmp_path / "lowest"
    run = lambda *cmd, **kw: subprocess.run(cmd, check=True, capture_output=True, text=True,
                                            timeout=900, **kw)
    run(uv, "venv", "-q", "-p", sys.executable, str(venv))
    python = venv / "bin" / "python"
    run(uv, "pip", "install", "-q", "--python", str(python), "--resolution", "lowest-direct",
        "-e", str(ROOT), "pytest>=8", "hypothesis>=6.100")
    versions = run(str(python), "-c", "import importlib.metadata as m, json; print(json.dumps("
                   "{d.metadata['Name'].lower(): d.version for d in m.distributions()}))")
    import json

    installed = json.loads(versions.stdout)
    for name, floor in _floors().items():
        assert _same(installed[name], floor), f"{name}: installed {installed[name]}, " \
                                              f"floor {floor}"
    # its own compile cache: the older numba must not rewrite the suite's
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    env.pop("VIRTUAL_ENV", None)
    result = subprocess.run([str(python), "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                             *SUBSET], cwd=ROOT, env=env, capture_output=True, text=True,
                            timeout=1800)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]


@pytest.mark.slow
def test_the_wheel_installs_in_a_clean_environment_and_runs(tmp_path):
    """``uv build`` gives a wheel whose package data (srs.toml, the trajectories' files)
    is inside: installed alone in a new environment, ``hydrohex run`` works."""
    uv = shutil.which("uv")
    if uv is None:
        pytest.skip("uv is not on PATH (the README's test command installs it)")
    run = lambda *cmd, **kw: subprocess.run(cmd, check=True, capture_output=True, text=True,
                                            timeout=900, **kw)
    run(uv, "build", "-q", "--wheel", "-o", str(tmp_path / "dist"), str(ROOT))
    wheel = next((tmp_path / "dist").glob("hydrohex-*.whl"))
    venv = tmp_path / "clean"
    run(uv, "venv", "-q", "-p", sys.executable, str(venv))
    run(uv, "pip", "install", "-q", "--python", str(venv / "bin" / "python"), str(wheel))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    env.pop("VIRTUAL_ENV", None)
    hydrohex = str(venv / "bin" / "hydrohex")
    checked = run(hydrohex, "params", "check", "srs", cwd=tmp_path, env=env)
    assert "valid parameter set 'SRS'" in checked.stdout
    ran = run(hydrohex, "run", "--actuator", "force_source", "--outer", "feedforward_pd",
              "--compare-with", "none", "--duration", "0.2", "--no-progress", "--output",
              str(tmp_path / "out"), cwd=tmp_path, env=env)
    assert "tracking errors" in ran.stdout
    assert (tmp_path / "out" / "run.nc").stat().st_size > 0
