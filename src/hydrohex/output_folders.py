"""Output folders written all or nothing: staged, then published in one step.

Every command that writes an output folder (``hydrohex run``, ``experiment``, ``sweep``,
``reproduce``, ``analyze``) writes its files into a staging folder beside the output
folder, and moves them in (renames: nothing is left to write) only once every one of them
is written. A failure before that — an exception in a run or a figure, Ctrl-C — leaves an
existing output folder exactly as it was and creates none. Ctrl-C and SIGTERM are held
while the files are moved in, and delivered after.

**Which files are a command's.** The folder's manifest, ``.hydrohex-manifest.json``, maps
each command (``run``, ``sweep F6``, ``reproduce``, ``analyze map`` …) to the files it last
published there, and is replaced as a whole. Publishing removes the files the same command
wrote before and does not write again (the comparison run no longer run, the row and the
figure of a level no longer run), moves the new ones in and records them. Files no entry
lists (the user's own) and other commands' files stay. In a folder written before the
manifest existed, the command's file-name patterns (``legacy``) stand in for its entry.

**Sweeps** (experiment, sweep, reproduce) stage in a folder of a fixed name,
``.<folder>.<command>.partial`` beside the output folder, where each run writes its row as
it finishes. A sweep that fails with finished runs keeps it (and says so); ``--resume``
continues from it and from the runs already published in the output folder, while a sweep
without ``--resume`` starts afresh. A sweep that fails before its first row leaves nothing.

The staging folder sits inside the output folder instead (hidden, and removed again) when
that folder exists and its parent is not writable or on another file system (a mount
point); a kept partial sweep then shows there.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path, PurePosixPath

log = logging.getLogger(__name__)

MANIFEST = ".hydrohex-manifest.json"


def atomic_write(path: str | Path, write: Callable[[Path], object]) -> None:
    """``write`` a temporary file beside ``path``, then rename it to ``path``; the
    temporary file is removed if the write fails."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def publish(out: str | Path, command: str, files: Mapping[str, Callable[[Path], object]],
            legacy: Iterable[str] = ()) -> None:
    """Write ``files`` (name relative to ``out`` → writer of a path) into ``out``, all or
    nothing, replacing ``command`` 's earlier files there (see the module's text)."""
    with Staging(out, command, legacy=legacy) as stage:
        for name, write in files.items():
            path = stage.path / name
            path.parent.mkdir(parents=True, exist_ok=True)
            write(path)
        stage.publish(files)


class Staging:
    """A context manager: the staging folder (:attr:`path`) of ``command`` 's files for
    the output folder ``out``; :meth:`publish` moves them in. Leaving the block without
    publishing (an exception) removes the staging folder and any folder it created —
    except a ``partial`` one holding finished work, which is kept for ``resume``.

    Parameters
    ----------
    partial
        Stage in the fixed-name folder of a sweep (kept on failure when it holds work).
    resume
        Keep what a kept partial folder holds of ``seed`` and add what ``out`` holds of
        it (hard links), for the caller to check and reuse; drop the rest.
    seed
        Names (relative to ``out``) that ``resume`` may reuse.
    legacy
        Glob patterns of the command's files in a folder without a manifest entry.
    """

    def __init__(self, out: str | Path, command: str, *, partial: bool = False,
                 resume: bool = False, seed: Iterable[str] = (),
                 legacy: Iterable[str] = ()) -> None:
        self.out, self.command = Path(out), command
        self.partial, self.resume = partial, resume
        self.seed, self.legacy = frozenset(seed), tuple(legacy)
        self.path = Path()
        self._target = self.out.resolve()
        self._created: Path | None = None
        self._published = False

    def __enter__(self) -> Staging:
        target = self._target
        if target.exists() and not target.is_dir():
            raise ValueError(f"output folder {self.out}: exists and is not a folder")
        base = _base(target)
        self._created = _first_missing(base)
        try:
            base.mkdir(parents=True, exist_ok=True)
            if not self.partial:
                self.path = Path(tempfile.mkdtemp(prefix=f".{target.name}.staging-",
                                                  dir=base))
                return self
            slug = re.sub(r"[^A-Za-z0-9.+-]+", "-", self.command)
            self.path = base / (f".hydrohex.{slug}.partial" if base == target
                                else f".{target.name}.{slug}.partial")
            if self.path.exists() and not self.resume:
                shutil.rmtree(self.path)
            self.path.mkdir(exist_ok=True)
            if self.resume:
                self._reuse()
        except BaseException:
            self._remove(base)
            raise
        return self

    def _reuse(self) -> None:
        for name in _files(self.path):
            if name not in self.seed:
                (self.path / name).unlink()
        for name in self.seed - set(_files(self.path)):
            source = self._target / name
            if _safe(name) and source.is_file():
                dest = self.path / name
                dest.parent.mkdir(parents=True, exist_ok=True)
                try:
                    os.link(source, dest)  # written only by replacing: never in place
                except OSError:
                    shutil.copy2(source, dest)

    def _holds_work(self) -> bool:
        """Whether the staging folder holds a file that is not one of ``out`` 's."""
        for name in _files(self.path):
            try:
                if os.path.samefile(self.path / name, self._target / name):
                    continue
            except OSError:
                pass
            return True
        return False

    def _remove(self, base: Path) -> None:
        if self.path != Path():
            shutil.rmtree(self.path, ignore_errors=True)
        if self._created is not None:
            _prune(base, self._created.parent)

    def __exit__(self, kind, exc, tb) -> None:
        if exc is not None and not self._published and self.partial and self._holds_work():
            log.warning("the finished runs are kept in %s; --resume continues from them",
                        self.path)
            return
        self._remove(self.path.parent)

    def publish(self, names: Iterable[str]) -> None:
        """Move the staged files ``names`` into the output folder, replacing the
        command's earlier files there (those not in ``names`` removed), and record them
        in the manifest."""
        names = sorted({PurePosixPath(n).as_posix() for n in names})
        for name in names:
            if not _safe(name) or not (self.path / name).is_file():
                raise ValueError(f"{name}: not a file staged for {self.out}")
        target, new = self._target, set(names)
        with _uninterrupted():
            target.mkdir(exist_ok=True)
            manifest = _read_manifest(target)
            old = manifest.get(self.command)
            if old is None:
                old = [p.relative_to(target).as_posix() for pattern in self.legacy
                       for p in target.glob(pattern) if p.is_file()]
            for name in set(old) - new:
                path = target / name
                if _safe(name) and (path.is_file() or path.is_symlink()):
                    path.unlink()
                    _prune(path.parent, target)
            for name in names:
                dest = target / name
                dest.parent.mkdir(parents=True, exist_ok=True)
                os.replace(self.path / name, dest)
            manifest = {k: [n for n in v if n not in new] for k, v in manifest.items()
                        if k != self.command}
            manifest = {k: v for k, v in manifest.items() if v} | {self.command: names}
            atomic_write(target / MANIFEST, lambda p: p.write_text(
                json.dumps(manifest, indent=1, sort_keys=True) + "\n"))
            self._published = True


def _base(target: Path) -> Path:
    """Where the staging folder goes: beside ``target``, or inside it where that cannot
    be renamed into it (parent not writable, or another file system)."""
    parent = target.parent
    if target.exists() and (not os.access(parent, os.W_OK | os.X_OK)
                            or parent.stat().st_dev != target.stat().st_dev):
        return target
    return parent


def _first_missing(path: Path) -> Path | None:
    """The outermost of ``path`` and its parents that does not exist (None: it exists)."""
    missing = None
    for p in (path, *path.parents):
        if p.exists():
            return missing
        missing = p
    return missing


def _prune(folder: Path, stop: Path) -> None:
    """Remove ``folder`` and its parents up to ``stop`` (excluded) while they are empty."""
    while folder != stop and stop in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent


def _files(folder: Path) -> list[str]:
    return [p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()]


def _safe(name: str) -> bool:
    """A name inside the folder (a manifest may have been edited): relative, no ``..``."""
    p = PurePosixPath(name)
    return bool(p.parts) and not p.is_absolute() and ".." not in p.parts and name != MANIFEST


def _read_manifest(folder: Path) -> dict[str, list[str]]:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: [n for n in v if isinstance(n, str)] for k, v in data.items()
            if isinstance(v, list)}


@contextlib.contextmanager
def _uninterrupted():
    """Ctrl-C and SIGTERM held (handed to their handlers when the block ends). Python runs
    signal handlers in the main thread only, whichever thread the signal reached, so a
    handler of its own holds them even with other threads (a pool's, pyarrow's) about."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    held = {s: signal.signal(s, lambda signum, frame: caught.append(signum))
            for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in held.items():
            signal.signal(s, handler)
        if caught:
            handler = held[caught[0]]
            if callable(handler):
                handler(caught[0], None)  # SIGINT: KeyboardInterrupt
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), caught[0])
