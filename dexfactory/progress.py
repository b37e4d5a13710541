"""Progress of long commands: a rich bar on a terminal, plain log lines (or JSON lines) elsewhere.

A batch job under a scheduler has no TTY, so a rich bar draws nothing there; :class:`JobProgress`
then prints one line at a steady interval — stage, done/total, rate, ETA, the latest status —
from a heartbeat thread, so the log shows the job is alive even while one long step (stage 1 of
a round, an MJX compile) reports nothing. With ``--log-json`` or ``DEXFACTORY_LOG_JSON=1`` each
line is one JSON object instead (``{"stage", "done", "total", "rate", "eta_s", ...}``).
"""

from __future__ import annotations

import json
import os
import threading
import time
from datetime import datetime, timezone
from typing import Callable

from rich.console import Console

LOG_JSON_ENV = "DEXFACTORY_LOG_JSON"
INTERVAL_ENV = "DEXFACTORY_LOG_INTERVAL"
DEFAULT_INTERVAL = 30.0  # seconds between plain lines: often enough for a scheduler's log, rare enough to read
MODES = ("auto", "rich", "plain", "json", "none")


def resolve_mode(mode: str = "auto", *, console: Console | None = None, log_json: bool = False) -> str:
    """The display a command uses: ``json`` if asked (flag or env), else rich on a terminal, plain off one.

    Args:
      mode: one of :data:`MODES`; ``auto`` decides as above.
      console: the console progress goes to (its ``is_terminal`` decides ``auto``).
      log_json: the command's ``--log-json`` flag.

    Returns:
      ``rich``, ``plain``, ``json`` or ``none``.
    """
    if mode not in MODES:
        raise ValueError(f"progress mode {mode!r}: use one of {', '.join(MODES)}")
    if mode != "auto":
        return mode
    if log_json or os.environ.get(LOG_JSON_ENV, "").strip().lower() in ("1", "true", "yes", "on"):
        return "json"
    console = console or Console(stderr=True)
    return "rich" if console.is_terminal else "plain"


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


class JobProgress:
    """Progress of one long command (a context manager).

    ``update`` sets how far the job is; ``event`` reports a milestone (printed at once off a
    terminal). Off a terminal a heartbeat line is printed every ``interval`` seconds, and one
    at the end.

    Args:
      stage: what is running (``synth``, ``episodes``, ...), the first word of every line.
      total: the amount of work (None if unknown).
      unit: what ``done`` counts, for plain lines.
      mode: see :func:`resolve_mode`.
      console: where lines go (default: stderr, never wrapped).
      log_json: the command's ``--log-json`` flag.
      interval: seconds between heartbeat lines (default ``DEXFACTORY_LOG_INTERVAL`` or 30).
      clock: the time source (tests).
    """

    def __init__(self, stage: str, total: float | None = None, *, unit: str = "", mode: str = "auto",
                 console: Console | None = None, log_json: bool = False, interval: float | None = None,
                 clock: Callable[[], float] = time.monotonic, start: float = 0):
        self.console = console or Console(stderr=True, soft_wrap=True)
        self.mode = resolve_mode(mode, console=self.console, log_json=log_json)
        self.stage, self.total, self.unit = stage, total, unit
        self.interval = float(interval if interval is not None else os.environ.get(INTERVAL_ENV, DEFAULT_INTERVAL))
        self.clock = clock
        self.done = float(start)
        self.status = ""
        self.fields: dict = {}
        self._start_done = float(start)
        self._t0 = clock()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._bar = None

    # -- lifecycle ---------------------------------------------------------------------------

    def __enter__(self) -> "JobProgress":
        if self.mode == "rich":
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                                 TextColumn("{task.fields[status]}"), console=self.console, transient=False)
            self._bar.start()
            self._task = self._bar.add_task(self.unit or self.stage, total=self.total, completed=self.done, status="")
        elif self.mode in ("plain", "json") and self.interval > 0:
            self._thread = threading.Thread(target=self._heartbeat, name=f"{self.stage}-progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self._bar is not None:
            self._bar.stop()
        elif self.mode in ("plain", "json") and exc_type is None:  # on an error, its message is the last line
            self.emit(final=True)

    def _heartbeat(self) -> None:
        while not self._stop.wait(self.interval):
            self.emit()

    # -- reporting ---------------------------------------------------------------------------

    def update(self, done: float | None = None, *, advance: float = 0, total: float | None = None,
               status: str | None = None, **fields) -> None:
        """Set how far the job is (no line is printed: the heartbeat prints the latest state).

        Args:
          done: the amount done so far, or None to keep it.
          advance: add this to ``done``.
          total: a new total, or None to keep it.
          status: a short description of what is running now.
          **fields: extra JSON-able values for JSON lines (round, chunk, ...).
        """
        with self._lock:
            if done is not None:
                self.done = float(done)
            self.done += advance
            if total is not None:
                self.total = total
            if status is not None:
                self.status = status
            self.fields.update(fields)
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done, total=self.total, status=self.status)

    def event(self, message: str, **fields) -> None:
        """A milestone (a round planned, the job interrupted): the status on a terminal, one line
        at once off it.

        Args:
          message: what happened.
          **fields: JSON-able values for JSON lines.
        """
        self.update(status=message)
        if self.mode == "plain":
            self._print(f"{self.stage}: {message}")
        elif self.mode == "json":
            self._print(json.dumps({"time": _now(), "stage": self.stage, "event": message, **fields}, default=str))

    def snapshot(self) -> dict:
        """The current state as one JSON-able dict (what a JSON line holds).

        Returns:
          ``stage, done, total, unit, elapsed_s, rate (per s since start), eta_s, status`` and
          the extra fields.
        """
        with self._lock:
            elapsed = max(self.clock() - self._t0, 0.0)
            rate = (self.done - self._start_done) / elapsed if elapsed > 0 else 0.0
            left = (self.total - self.done) if self.total is not None else None
            eta = left / rate if left is not None and rate > 0 else None
            return {"stage": self.stage, "done": self.done, "total": self.total, "unit": self.unit,
                    "elapsed_s": round(elapsed, 1), "rate": round(rate, 4),
                    "eta_s": None if eta is None else round(max(eta, 0.0), 1), "status": self.status, **self.fields}

    def line(self) -> str:
        """The plain progress line of :meth:`snapshot`."""
        s = self.snapshot()
        done = f"{s['done']:g}" + (f"/{s['total']:g}" if s["total"] is not None else "")
        pct = f" ({100 * s['done'] / s['total']:.0f}%)" if s["total"] else ""
        eta = "?" if s["eta_s"] is None else _duration(s["eta_s"])
        unit = f" {s['unit']}" if s["unit"] else ""
        text = f"{s['stage']}: {done}{unit}{pct}, {s['rate'] * 60:.1f}/min, ETA {eta}, elapsed {_duration(s['elapsed_s'])}"
        return text + (f" | {s['status']}" if s["status"] else "")

    def emit(self, final: bool = False) -> None:
        """Print the current state as one line now (plain or JSON; nothing in other modes).

        Args:
          final: mark the line as the last one (JSON ``"final": true``).
        """
        if self.mode == "plain":
            self._print(self.line() + (" | finished" if final else ""))
        elif self.mode == "json":
            self._print(json.dumps({"time": _now(), **self.snapshot(), **({"final": True} if final else {})},
                                   default=str))

    def _print(self, text: str) -> None:
        with self._lock:
            self.console.print(text, highlight=False, markup=False, soft_wrap=True)
            file = getattr(self.console, "file", None)
            if file is not None and hasattr(file, "flush"):
                file.flush()  # a scheduler's log file sees each line as it is written


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
