"""Numba compilation: the content-keyed compile cache and the first-run compile notice.

The compile cache
-----------------
Numba's own cache (``cache=True``) keeps each function's compiled code in a folder derived
from the *absolute path* of its source file, and stamps it with the state of that one file
only (its modification time and size in older numba, a hash of its content in 0.68). So a
clone of the same source at another path compiles everything again, and a cached kernel
that calls or inlines a kernel of another file keeps running the old copy after that file
changed. hydrohex registers :class:`ContentCacheLocator` in front of numba's locators. For
every ``cache=True`` function defined in a file of this package it puts the compiled code
in::

    <cache root>/numba-<digest>/<module path inside the package>/

and stamps the index with the same ``<digest>``: a hash of the *content* of the package's
kernel sources together (:func:`kernel_sources`). Copying, re-cloning or touching the
sources reuses the cache; any edit of any of those files starts a fresh folder.

The cache root is ``$XDG_CACHE_HOME/hydrohex`` (default ``~/.cache/hydrohex``), or
``<NUMBA_CACHE_DIR>/hydrohex`` when ``NUMBA_CACHE_DIR`` (``numba.config.CACHE_DIR``) is set.
Folders of other digests untouched for a week are removed. Functions outside the package
(a user's own blocks) keep numba's default behaviour. If ``NUMBA_CACHE_LOCATOR_CLASSES`` is
set, numba uses that list instead and this locator is not used.

The compile notice
------------------
:func:`compile_notice` wraps a call that may compile (the first engine call of a run) and
tells the user on stderr, only if numba compiles something inside it, what is being compiled
and that it happens once; :func:`record_compiles` records quietly; :func:`compile_times`
gives the seconds spent per compiled function. Both listen to numba's ``numba:compile``
event, which numba broadcasts only when it compiles (a cache hit broadcasts nothing).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import pickle
import re
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple, TextIO

from numba.core import caching, config, event

log = logging.getLogger(__name__)

PACKAGE_DIR = os.path.dirname(os.path.realpath(__file__))
_PACKAGE = "hydrohex"
# the cache machinery itself: no kernels, and editing it must not drop the compiled kernels
_NOT_KERNELS = {"__init__.py", "compiling.py"}
_MAX_AGE_S = 7 * 86400


# ------------------------------------------------------------------- the kernel sources

_DEFINES_KERNELS = re.compile(rb"@njit\b|\bnjit\(")
_FROM_IMPORT = re.compile(rb"^[ \t]*from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#]*)",
                          re.M)
_IMPORT = re.compile(rb"^[ \t]*import[ \t]+([^\n#]+)", re.M)


def _module_file(module: str) -> str | None:
    """The package file of a dotted module name, or None if it is not one of ours."""
    parts = module.split(".")
    if parts[0] != _PACKAGE:
        return None
    base = os.path.join(PACKAGE_DIR, *parts[1:])
    for candidate in (base + ".py", os.path.join(base, "__init__.py")):
        if os.path.isfile(candidate):
            return os.path.relpath(candidate, PACKAGE_DIR)
    return None


def _module_name(rel: str) -> str:
    parts = Path(rel).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join((_PACKAGE, *parts))


def _imported_files(rel: str, text: bytes) -> set[str]:
    """The package files that ``rel`` imports (a textual scan: may include a few more)."""
    here = _module_name(rel)
    package = here if rel.endswith("__init__.py") else here.rpartition(".")[0]
    found: set[str] = set()
    for match in _FROM_IMPORT.finditer(text):
        module = match.group(1).decode()
        if module.startswith("."):
            dots = len(module) - len(module.lstrip("."))
            anchor = package.split(".")
            anchor = anchor[: len(anchor) - (dots - 1)]
            module = ".".join([*anchor, module.lstrip(".")]).rstrip(".")
        if _module_file(module) is None:
            continue
        names = match.group(2).decode().strip("() \t\n").replace("\n", " ")
        for name in filter(None, (n.split(" as ")[0].strip() for n in names.split(","))):
            sub = _module_file(f"{module}.{name}")
            if sub is not None and sub.endswith(".py") and name != "*":
                found.add(sub)  # a submodule
            else:
                found.add(_module_file(module))  # a name defined in the module
    for match in _IMPORT.finditer(text):
        for item in match.group(1).decode().split(","):
            file = _module_file(item.split(" as ")[0].strip())
            if file is not None:
                found.add(file)
    return found


def kernel_sources() -> dict[str, bytes]:
    """The sources the compiled kernels depend on, by path relative to the package.

    Every module of the package that defines compiled functions (``@njit``; not this one
    nor the package's ``__init__``), and, transitively, every package module those import:
    a kernel freezes the globals it reads (constants, tuples, other kernels) into its
    compiled code, wherever they are defined. The Python layer above (scenarios, the CLI,
    reports) is not in it: editing it keeps the compiled kernels.
    """
    texts: dict[str, bytes] = {}
    for dirpath, dirnames, filenames in os.walk(PACKAGE_DIR):
        dirnames[:] = [d for d in dirnames if d != "__pycache__" and not d.startswith(".")]
        for name in filenames:
            if name.endswith(".py"):
                path = os.path.join(dirpath, name)
                with open(path, "rb") as f:
                    texts[os.path.relpath(path, PACKAGE_DIR)] = f.read()
    todo = [rel for rel, text in texts.items()
            if rel not in _NOT_KERNELS and _DEFINES_KERNELS.search(text)]
    chosen: set[str] = set()
    while todo:
        rel = todo.pop()
        if rel in chosen:
            continue
        chosen.add(rel)
        todo.extend(_imported_files(rel, texts[rel]) - chosen - set(_NOT_KERNELS))
    return {rel: texts[rel] for rel in sorted(chosen)}


def source_digest(sources: dict[str, bytes] | None = None) -> str:
    """16 hex digits of SHA-256 over the kernel sources' paths and contents."""
    digest = hashlib.sha256()
    for rel, text in sorted((sources if sources is not None else kernel_sources()).items()):
        name = Path(rel).as_posix().encode()
        digest.update(b"%d:%s\0%d:" % (len(name), name, len(text)))
        digest.update(text)
    return digest.hexdigest()[:16]


# ------------------------------------------------------------------------ the cache

class _Cache:
    folder: str | None = None  # <root>/numba-<digest>, or None: numba's defaults apply
    digest: str | None = None


def cache_root() -> Path:
    """Where hydrohex keeps its compiled kernels (one ``numba-<digest>`` folder each)."""
    chosen = config.CACHE_DIR or os.environ.get("NUMBA_CACHE_DIR")
    if chosen:
        return Path(chosen) / _PACKAGE
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / _PACKAGE


def cache_folder() -> Path | None:
    """The folder of the current sources' compiled kernels (None if caching is off)."""
    return None if _Cache.folder is None else Path(_Cache.folder)


class ContentCacheLocator(caching._CacheLocator):
    """Numba cache locator for the package's functions: path and stamp from the content digest.

    Applies to functions whose source file lies inside this package; any other function
    falls through to numba's own locators.
    """

    def __init__(self, py_func, py_file: str, rel: str):
        self._py_file = py_file  # numba's cachability warning names it
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = os.path.join(_Cache.folder, os.path.splitext(rel)[0])

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return _Cache.digest

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file: str):
        if _Cache.folder is None or not os.path.isfile(py_file):
            return None
        real = os.path.realpath(py_file)
        if not real.startswith(PACKAGE_DIR + os.sep):
            return None
        self = cls(py_func, py_file, os.path.relpath(real, PACKAGE_DIR))
        try:
            self.ensure_cache_path()
        except OSError:
            return None  # not writable: numba's own locators are tried
        return self


# ------------------------------------------------------------------ users' blocks

#: Modules whose types may appear in a cached signature of the package's kernels.
_OWN_MODULES = ("hydrohex.", "numpy", "builtins", "collections", "typing")


def _foreign_module(ty) -> str | None:
    """The module of a user's function or NamedTuple inside the numba type ``ty``, if any."""
    from numba.core import types

    if isinstance(ty, types.Dispatcher):
        module = ty.dispatcher.py_func.__module__
        return None if module.startswith(_OWN_MODULES) else module
    if isinstance(ty, types.BaseNamedTuple):
        module = ty.instance_class.__module__
        if not module.startswith(_OWN_MODULES):
            return module
    if isinstance(ty, types.BaseTuple):
        for inner in ty.types:
            found = _foreign_module(inner)
            if found:
                return found
    return None


def _locked(method, exclusive: bool):
    """``method`` of numba's index file under a lock on ``<index>.lock`` (POSIX ``flock``).

    Numba reads an index, adds an entry and writes it back, naming the new data file after
    the entries it read: two processes compiling the same function at once (the comparison
    run beside the first, a sweep's workers) could read the same index, both write data
    file 1 and leave an index that maps one signature to the other's code. Saving holds
    the lock exclusively from the read to the data written; loading holds it shared.
    """
    import functools

    try:
        import fcntl
    except ImportError:  # not POSIX: numba's own behaviour
        return method

    @functools.wraps(method)
    def locked(self, *args):
        try:
            lock = open(self._index_path + ".lock", "a")
        except OSError:
            return method(self, *args)
        with lock:
            fcntl.flock(lock, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
            return method(self, *args)

    return locked


def _install_cache_policy() -> None:
    """Keep users' blocks out of the package's cache, survive an index that cannot be read,
    and let processes that compile at once share the cache (:func:`_locked`).

    A kernel of the package compiled for a user's block (a controller in the user's file,
    passed to the engine) has that block's function and parameter types in its signature;
    numba's cache index pickles them by reference to the user's module, so any later
    process that cannot import that module (another folder, the file renamed) would fail
    to read the engine's index at all. Such specialisations are therefore compiled in
    every process and never written to the package's cache (the user's own functions are
    cached by numba as usual, next to their file). An index that does not unpickle (one
    written before this policy, or by another version) counts as empty.
    """
    impl = getattr(caching, "CompileResultCacheImpl", None)
    if impl is None or getattr(impl.check_cachable, "_hydrohex", False):
        return
    original = impl.check_cachable

    def check_cachable(self, cres):
        if isinstance(self._locator, ContentCacheLocator) and any(
                _foreign_module(t) for t in cres.signature.args):
            return False
        return original(self, cres)

    check_cachable._hydrohex = True
    impl.check_cachable = check_cachable
    load_index = caching.IndexDataCacheFile._load_index

    def robust_load_index(self):
        try:
            return load_index(self)
        except (ImportError, AttributeError, EOFError, pickle.UnpicklingError, TypeError):
            return {}

    caching.IndexDataCacheFile._load_index = robust_load_index
    caching.IndexDataCacheFile.save = _locked(caching.IndexDataCacheFile.save, exclusive=True)
    caching.IndexDataCacheFile.load = _locked(caching.IndexDataCacheFile.load, exclusive=False)
    index_key = caching.Cache._index_key

    def stable_index_key(self, sig, codegen):
        """The package's closures (kernels built for given blocks) are keyed on what they
        captured by identity: numba pickles the captured functions whole, which does not
        give the same bytes in another process, so a closure would never be found again."""
        py_func = self._py_func
        if not (py_func.__closure__ and isinstance(self._impl.locator, ContentCacheLocator)):
            return index_key(self, sig, codegen)
        cells = [("function", value._uuid) if hasattr(value, "py_func") else
                 ("value", repr(value))
                 for value in (cell.cell_contents for cell in py_func.__closure__)]
        digest = lambda data: hashlib.sha256(data).hexdigest()
        return (sig, codegen.magic_tuple(), (digest(py_func.__code__.co_code),
                                             digest(repr(cells).encode())))

    caching.Cache._index_key = stable_index_key


def _locator_list() -> list:
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # older numba: private
    return impl._locator_classes


def configure_cache() -> Path | None:
    """Register the content-keyed cache for the package's kernels (done on import).

    Must run before any kernel module is imported: numba picks a function's locator when
    ``@njit(cache=True)`` decorates it. Returns the cache folder, or None when it cannot be
    created (numba's defaults apply then).
    """
    root = cache_root()
    _Cache.digest = source_digest()
    folder = root / f"numba-{_Cache.digest}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)  # its age is the time since last use: see _prune
    except OSError:
        _Cache.folder = None
        return None
    _Cache.folder = str(folder)
    classes = _locator_list()
    for cls in [c for c in classes if c.__name__ == ContentCacheLocator.__name__]:
        classes.remove(cls)  # a copy from an earlier import of the package
    classes.insert(0, ContentCacheLocator)  # in place: subclasses share the list
    _install_cache_policy()
    _prune(root, keep=folder)
    return folder


def _prune(root: Path, keep: Path, max_age_s: float = _MAX_AGE_S) -> None:
    """Remove digest folders unused for ``max_age_s`` (kernels of earlier sources)."""
    import shutil

    now = time.time()
    for old in root.glob("numba-*"):
        try:
            if old != keep and now - old.stat().st_mtime > max_age_s:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            pass


# --------------------------------------------------------------- the compile notice

class CompiledFunction(NamedTuple):
    """One function numba compiled (one signature of it)."""

    name: str  # module.qualname
    signature: str  # the argument types
    seconds: float  # its own compile time: without the functions compiled inside it
    inclusive_s: float  # with them


class CompileRecord:
    """What numba compiled inside a :func:`compile_notice` or :func:`record_compiles` block."""

    def __init__(self) -> None:
        self.functions: list[CompiledFunction] = []
        self.first_start: float | None = None  # time.perf_counter() of the first compile
        self.last_end: float | None = None  # and of the end of the last one
        self._stacks: dict[int, list[list[float]]] = {}

    @property
    def count(self) -> int:
        """Functions compiled so far (each signature counts)."""
        return len(self.functions)

    @property
    def seconds(self) -> float:
        """Time spent compiling (the sum of the own times)."""
        return sum(f.seconds for f in self.functions)

    def elapsed(self) -> float:
        """Seconds since the first compilation started (0 if none did)."""
        return 0.0 if self.first_start is None else time.perf_counter() - self.first_start

    @property
    def wall_s(self) -> float:
        """Seconds from the start of the first compilation to the end of the last one."""
        if self.first_start is None or self.last_end is None:
            return 0.0
        return self.last_end - self.first_start

    def times(self) -> list[tuple[str, float]]:
        """``(module.qualname, own seconds)`` per compilation, the slowest first.

        A function compiled for two signatures has two rows; ``functions`` has the
        signatures.
        """
        return [(f.name, f.seconds) for f in sorted(self.functions, key=lambda f: -f.seconds)]


class _CompileListener(event.Listener):
    def __init__(self, record: CompileRecord, changed=None):
        self.record, self.changed = record, changed

    def on_start(self, ev) -> None:
        now = time.perf_counter()
        if self.record.first_start is None:
            self.record.first_start = now
        self.record._stacks.setdefault(threading.get_ident(), []).append([now, 0.0])
        if self.changed is not None:
            self.changed()

    def on_end(self, ev) -> None:
        stack = self.record._stacks.get(threading.get_ident())
        if not stack:
            return  # started before the block
        start, inner = stack.pop()
        now = time.perf_counter()
        inclusive = now - start
        self.record.last_end = now
        # Event.is_failed is inverted in numba 0.68 (True when there is no exception)
        if getattr(ev, "_exc_details", None) is not None:
            return  # failed: its time stays with the caller that tried it
        if stack:
            stack[-1][1] += inclusive
        data = ev.data or {}
        func = getattr(data.get("dispatcher"), "py_func", None)
        name = (f"{func.__module__}.{func.__qualname__}" if func is not None
                else str(data.get("dispatcher")))
        signature = ", ".join(str(a) for a in data.get("args") or ())
        self.record.functions.append(
            CompiledFunction(name, signature, inclusive - inner, inclusive))
        if self.changed is not None:
            self.changed()


class _Notice:
    """The notice: a live status on a terminal (stderr, or ``stream``), else a line at
    start and end, records of the ``hydrohex.compiling`` logger (or lines on ``stream``)."""

    def __init__(self, what: str, record: CompileRecord, stream: TextIO | None,
                 note: str = "first run only; cached afterwards"):
        self.what, self.record, self.stream, self.note = what, record, stream, note
        self.status = None
        self.shown = False

    def __rich__(self) -> str:
        return f"compiling {self.what} ({self.note}) … {self._totals(self.record.elapsed())}"

    def _totals(self, seconds: float) -> str:
        n = self.record.count
        return f"{n} function{'s' if n != 1 else ''}, {seconds:.0f} s"

    def changed(self) -> None:
        if self.shown:
            return
        self.shown = True
        try:
            from rich.console import Console

            console = Console(file=self.stream if self.stream is not None else sys.stderr)
            if console.is_terminal and not console.is_dumb_terminal:
                self.status = console.status(self, spinner="dots")
                self.status.start()
                return
        except Exception:  # no rich, or another live display on this console
            self.status = None
        self._say(f"compiling {self.what} ({self.note}) …")

    def _say(self, text: str) -> None:
        if self.stream is None:
            log.info("%s", text)
        else:
            print(text, file=self.stream, flush=True)

    def close(self) -> None:
        if not self.shown:
            return
        if self.status is not None:
            self.status.stop()
        self._say(f"compiled {self.what}: {self._totals(self.record.wall_s)} "
                  "(cached for the next runs)")


_active = threading.local()
_last_record: CompileRecord | None = None


@contextlib.contextmanager
def compile_notice(what: str, enabled: bool = True, stream: TextIO | None = None,
                   note: str = "first run only; cached afterwards"
                   ) -> Iterator[CompileRecord]:
    """Tell the user when numba compiles inside the block; record what it compiled.

    Parameters
    ----------
    what
        What is being compiled, as a noun phrase: ``"the engine for hydraulic legs +
        INDI/INDI"`` shows ``compiling the engine for hydraulic legs + INDI/INDI (first run
        only; cached afterwards) … 37 functions, 12 s``.
    enabled
        False records without printing (as :func:`record_compiles`).
    stream
        Where to write. On a terminal (stderr by default) the notice is a live status
        (spinner, functions compiled so far, seconds); elsewhere one line when compilation
        starts and one with the totals at the end: INFO records of the
        ``hydrohex.compiling`` logger (:mod:`hydrohex.logs`), or lines on ``stream`` when
        one is given.

    Yields
    ------
    CompileRecord
        Filled as numba compiles; :func:`compile_times` reads it after the block.

    Nothing is printed if nothing is compiled (all kernels cached or compiled already). An
    inner block inside an outer one only records (one notice at a time). Enter it before a
    live progress display is started, or the two will interleave on a terminal.
    """
    global _last_record
    record = CompileRecord()
    notice = None
    if enabled and not getattr(_active, "notice", False):
        notice = _Notice(what, record, stream, note)
        _active.notice = True
    listener = _CompileListener(record, notice.changed if notice is not None else None)
    try:
        with event.install_listener("numba:compile", listener):
            yield record
    finally:
        if notice is not None:
            _active.notice = False
            notice.close()
        _last_record = record


def record_compiles() -> contextlib.AbstractContextManager[CompileRecord]:
    """Record what numba compiles inside the block, printing nothing."""
    return compile_notice("", enabled=False)


def compile_times(record: CompileRecord | None = None) -> list[tuple[str, float]]:
    """``(module.qualname, seconds)`` per function compiled in ``record``, the slowest first.

    Without ``record``: the last :func:`compile_notice` or :func:`record_compiles` block that
    ended in this process (an empty list if there was none). The seconds are each
    function's own compile time, without the functions it compiled inside it (they have
    their own rows); a leaf (:func:`hydrohex.core.jit.leaf`) has its own row, and LLVM
    inlines it into its callers afterwards.
    """
    record = record if record is not None else _last_record
    return [] if record is None else record.times()
