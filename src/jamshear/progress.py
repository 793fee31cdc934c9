"""Progress lines on stderr (steps done, rate, time left) for long work."""

from __future__ import annotations

import sys
import time


class Progress:
    """Prints ``label: 1200/25000 steps (4.8%), 8.1e+03 steps/s, 0:00:29 left`` at most
    every ``every`` seconds, plus a final line. Silent when ``quiet``."""

    def __init__(self, label: str, total: int, every: float = 5.0, quiet: bool = False) -> None:
        self.label = label
        self.total = max(int(total), 1)
        self.every = every
        self.quiet = quiet
        self.t0 = time.monotonic()
        self.last = self.t0
        self.done0 = 0

    def start_at(self, done: int) -> None:
        """Mark ``done`` steps as already done before this process (a resumed run)."""
        self.done0 = done

    def update(self, done: int, extra: str = "", force: bool = False) -> None:
        now = time.monotonic()
        if self.quiet or (not force and now - self.last < self.every):
            return
        self.last = now
        el = max(now - self.t0, 1e-9)
        rate = (done - self.done0) / el
        left = (self.total - done) / rate if rate > 0 else float("nan")
        frac = 100.0 * done / self.total
        eta = _hms(left) if left == left else "?"
        msg = (
            f"{self.label}: {done}/{self.total} steps ({frac:.1f}%), {rate:.3g} steps/s, {eta} left"
        )
        if extra:
            msg += f", {extra}"
        print(msg, file=sys.stderr, flush=True)

    def finish(self, done: int, extra: str = "") -> None:
        if self.quiet:
            return
        el = time.monotonic() - self.t0
        msg = f"{self.label}: done, {done} steps in {_hms(el)}"
        if extra:
            msg += f", {extra}"
        print(msg, file=sys.stderr, flush=True)


def log(msg: str, quiet: bool = False) -> None:
    if not quiet:
        print(msg, file=sys.stderr, flush=True)


def _hms(sec: float) -> str:
    sec = int(round(sec))
    return f"{sec // 3600}:{(sec % 3600) // 60:02d}:{sec % 60:02d}"
