"""Progress lines: a live bar with rate and ETA on a terminal, periodic lines otherwise."""

from __future__ import annotations

import time


def _si(n: float) -> str:
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if n >= scale:
            return f"{n / scale:.2f}{unit}"
    return f"{n:.0f}"


class Progress:
    """Report pose-solves (or other ``unit``) done out of ``total`` to ``stream`` (stderr)."""

    def __init__(self, total: int, stream, already: int = 0, every: float = 10.0,
                 unit: str = "pose-solves", label: str = "progress"):
        self.total = total
        self.unit = unit
        self.label = label
        self.stream = stream
        self.start = time.perf_counter()
        self.base = already
        self.done = already
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.every = 0.2 if self.tty else every
        self.last = 0.0
        self.printed = None
        self.closed = False

    def update(self, rows: int, force: bool = False) -> None:
        """Add ``rows`` finished pose-solves and print when due."""
        self.done += rows
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        if force and self.printed == self.done:
            return
        self.last = now
        self.printed = self.done
        elapsed = now - self.start
        rate = (self.done - self.base) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        frac = self.done / self.total if self.total else 1.0
        eta = f"{left:.0f} s" if left != float("inf") else "?"
        text = (f"{100 * frac:5.1f}% {_si(self.done)}/{_si(self.total)} {self.unit}, "
                f"{_si(rate)}/s, ETA {eta}")
        if self.tty:
            bar = "#" * int(30 * frac)
            self.stream.write(f"\r[{bar:<30}] {text}   ")
        else:
            self.stream.write(f"{self.label}: {text}\n")
        self.stream.flush()

    def close(self) -> None:
        """Print the final state (and end the live line); once, however often called."""
        if self.closed:
            return
        self.closed = True
        self.update(0, force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
