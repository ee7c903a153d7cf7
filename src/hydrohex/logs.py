"""hydrohex's log and progress reports.

Every message of the library — the compile notice, progress where there is no terminal,
resume notices, kept sweep folders, and details at DEBUG level — is a record of the
``hydrohex`` logger (or one of its children, ``hydrohex.simulation.run``, …) of Python's
:mod:`logging`; the library prints nothing itself. A script shows them with, e.g.,
``logging.basicConfig(level=logging.INFO)``; unconfigured, Python shows the warnings
alone (its last-resort handler). The command line installs its own handlers
(:func:`configure`): INFO and above on stderr (``-v``: DEBUG, ``-q``: warnings only) and,
with ``--log-file``, everything with timestamps in that file.

:class:`Progress` reports the progress of a long job: a live bar on a terminal (stderr);
elsewhere — stderr piped to a file or another program — an INFO line every 10 % (not more
often than every :data:`MIN_INTERVAL_S`, and at least every :data:`HEARTBEAT_S` while
nothing completes), so that a log shows the job advancing instead of only its end.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

logger = logging.getLogger("hydrohex")

MIN_INTERVAL_S = 2.0  # the least time between two progress lines (but the last)
HEARTBEAT_S = 30.0  # the most time without a progress line while the job runs
STEP = 0.1  # a progress line at every tenth of the job


def stderr_is_terminal() -> bool:
    """Whether stderr is a terminal that can show a live display (rich's judgement)."""
    try:
        from rich.console import Console

        console = Console(stderr=True)
        return console.is_terminal and not console.is_dumb_terminal
    except Exception:
        return sys.stderr.isatty()


# ------------------------------------------------------------------ the command line's


class _Stderr(logging.StreamHandler):
    """A handler writing to whatever ``sys.stderr`` is when a record comes (a live
    display's redirection, a test's capture)."""

    def __init__(self) -> None:
        super().__init__()

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass


class _ConsoleFormat(logging.Formatter):
    """``message`` for information, ``hydrohex: warning: message`` for warnings and
    errors (the style of the command line's error lines)."""

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        if record.levelno >= logging.WARNING:
            return f"hydrohex: {record.levelname.lower()}: {text}"
        return text


class _NotFileOnly(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not getattr(record, "file_only", False)


def level_of(verbose: int = 0, quiet: int = 0) -> int:
    """The console's level for ``-v`` / ``-q`` counts: INFO, DEBUG with ``-v``, WARNING
    with ``-q``, ERROR with ``-qq``."""
    return min(logging.ERROR, max(logging.DEBUG, logging.INFO + 10 * (quiet - verbose)))


def configure(level: int = logging.INFO, log_file: str | Path | None = None) -> Callable:
    """Show the ``hydrohex`` logger's records at ``level`` and above on stderr, and every
    record (DEBUG and above, with time and logger) in ``log_file`` (appended); returns the
    function that removes these handlers again.

    Raises
    ------
    OSError
        If ``log_file`` cannot be opened for appending (named).
    """
    handlers: list[logging.Handler] = []
    console = _Stderr()
    console.setLevel(level)
    console.setFormatter(_ConsoleFormat())
    console.addFilter(_NotFileOnly())
    handlers.append(console)
    if log_file is not None:
        path = Path(log_file)
        if path.is_dir():
            raise OSError(f"--log-file {path}: is a folder")
        try:
            file = logging.FileHandler(path, mode="a", encoding="utf-8", delay=False)
        except OSError as exc:
            raise OSError(f"--log-file {path}: cannot be written ({exc.strerror or exc})"
                          ) from None
        file.setLevel(logging.DEBUG)
        file.setFormatter(logging.Formatter("%(asctime)s %(levelname)-7s %(name)s: "
                                            "%(message)s"))
        handlers.append(file)
    before = logger.level
    logger.setLevel(min(h.level for h in handlers))
    for h in handlers:
        logger.addHandler(h)

    def remove() -> None:
        for h in handlers:
            logger.removeHandler(h)
            h.close()
        logger.setLevel(before)

    return remove


def to_file(level: int, message: str, *args) -> None:
    """A record for the log file only (what the command line prints itself); nothing
    without a log file (Python's last-resort handler would print it again)."""
    if any(isinstance(h, logging.FileHandler) for h in logger.handlers):
        logger.log(level, message, *args, extra={"file_only": True})


# ------------------------------------------------------------------ progress


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = round(seconds)
    if seconds < 60:
        return f"{seconds} s"
    minutes, seconds = divmod(seconds, 60)
    if minutes < 60:
        return f"{minutes} min {seconds:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


class Progress:
    """The progress of a job of ``total`` units: a live bar on a terminal, log lines
    elsewhere (see the module docstring).

    Parameters
    ----------
    what
        The job, as the lines' first word: ``"simulating"``, ``"sweep"``.
    total
        Its size, in the units ``describe`` formats.
    describe
        ``describe(completed, total, fields) -> str``: the done part in words, e.g.
        ``"12.0 of 36.0 s simulated"``.
    enabled
        False reports nothing.
    live
        A live bar (True) or log lines (False); default: a bar if stderr is a terminal.
    log
        The logger of the lines (default ``hydrohex``).
    clock
        Seconds (``time.monotonic``), for tests.
    transient
        The live bar disappears when the job is done (else it stays).
    """

    def __init__(self, what: str, total: float, describe: Callable, *, enabled: bool = True,
                 live: bool | None = None, log: logging.Logger | None = None,
                 clock: Callable[[], float] = time.monotonic, transient: bool = True,
                 **fields) -> None:
        self.what, self.total, self.describe, self.enabled = what, float(total), describe, \
            enabled
        self.live = stderr_is_terminal() if live is None and enabled else bool(live)
        self.log = log or logger
        self.clock, self.transient = clock, transient
        self.fields = dict(fields)
        self.completed = 0.0
        self._bar = self._task = None
        self._start = self._last = 0.0
        self._step = 0  # the tenth of the job the last line reported
        self._done_reported = False

    def __enter__(self) -> Progress:
        self._start = self._last = self.clock()
        if not self.enabled:
            return self
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self._bar = Progress(TextColumn(f"[bold]{self.what}"), BarColumn(),
                                 TextColumn("{task.fields[text]}"), TimeRemainingColumn(),
                                 console=Console(stderr=True), transient=self.transient)
            self._bar.__enter__()
            self._task = self._bar.add_task(self.what, total=self.total,
                                            text=self._text())
        return self

    def _text(self) -> str:
        return self.describe(self.completed, self.total, self.fields)

    def update(self, completed: float | None = None, *, advance: float = 0.0,
               **fields) -> None:
        """Set (or advance) the done part; ``fields`` are passed to ``describe``."""
        self.completed = (self.completed if completed is None else float(completed)) + advance
        self.fields.update(fields)
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(self._task, completed=self.completed, text=self._text())
            return
        self._maybe_log()

    def tick(self) -> None:
        """Nothing new is done: a line if the job has been quiet for :data:`HEARTBEAT_S`."""
        if self.enabled and self._bar is None:
            self._maybe_log()

    def _maybe_log(self) -> None:
        now = self.clock()
        share = self.completed / self.total if self.total > 0 else 1.0
        if share >= 1.0 - 1e-12:
            if not self._done_reported:
                self._done_reported = True
                self._line(now, 1.0)
            return
        quiet = now - self._last
        if (math.floor(share / STEP + 1e-9) > self._step and quiet >= MIN_INTERVAL_S) \
                or quiet >= HEARTBEAT_S:
            self._line(now, share)

    def _line(self, now: float, share: float) -> None:
        elapsed = now - self._start
        left = elapsed * (1 - share) / share if share > 0 else math.inf
        tail = "" if share >= 1.0 - 1e-12 else f", about {_duration(left)} left"
        self.log.info("%s: %3.0f %% (%s), %s elapsed%s", self.what, 100 * min(share, 1.0),
                      self._text(), _duration(elapsed), tail)
        self._last = now
        self._step = math.floor(share / STEP + 1e-9)

    def __exit__(self, *exc) -> bool:
        if self._bar is not None:
            self._bar.__exit__(*exc)
        return False
