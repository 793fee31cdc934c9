"""Ctrl-C (SIGINT) held back while a numba kernel runs, raised when it has returned.

Python's default SIGINT handler raises KeyboardInterrupt at the next point where the
interpreter checks for signals. When that point lies inside numba's dispatcher (boxing
the arrays a kernel returns), the error path crashes the process (SIGSEGV, measured:
3 of 10 SIGINTs sent 0-3 s into a compression; numba issue #2324): the output's
temporary file was left behind and no 'interrupted' line was printed. Inside
:func:`deferred_sigint` the handler only records the signal; KeyboardInterrupt is
raised from plain Python code after the kernel call, where every ``with`` block above
(atomic writers) cleans up as usual. A kernel call lasts a second or two
(:func:`jamshear.engine.simulation.chunk_steps`), so Ctrl-C still answers at once.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator


@contextlib.contextmanager
def deferred_sigint() -> Iterator[None]:
    """Run the block with SIGINT recorded instead of raised; raise KeyboardInterrupt after
    it if one arrived. A no-op off the main thread (signals go to the main thread only)
    and where SIGINT is not Python's default handler (ignored, or a caller's own)."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    received: list[int] = []

    def _record(signum: int, frame: object) -> None:  # noqa: ARG001
        received.append(signum)

    signal.signal(signal.SIGINT, _record)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if received:
        raise KeyboardInterrupt
