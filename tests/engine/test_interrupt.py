"""jamshear.engine.interrupt.deferred_sigint: a SIGINT inside the block is held back and
raised as KeyboardInterrupt after it (the subprocess test of an interrupted compression in
test_cli.py checks the same with a real kernel call)."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from jamshear.engine.interrupt import deferred_sigint


def _send_sigint_and_wait() -> None:
    """SIGINT to this process, then some Python bytecode so that its handler runs."""
    os.kill(os.getpid(), signal.SIGINT)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.05:
        pass


@pytest.fixture(autouse=True)
def _default_sigint():
    """The tests need Python's default handler (a suite started with nohup has SIG_IGN)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_sigint_is_raised_after_the_block_not_inside() -> None:
    reached_end = False
    with pytest.raises(KeyboardInterrupt):
        with deferred_sigint():
            _send_sigint_and_wait()
            reached_end = True
    assert reached_end
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_no_sigint_no_exception_and_handler_restored() -> None:
    with deferred_sigint():
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_error_in_the_block_wins_and_the_handler_is_restored() -> None:
    with pytest.raises(ZeroDivisionError):
        with deferred_sigint():
            _ = 1 / 0
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_callers_own_handler_is_left_alone() -> None:
    seen: list[int] = []
    signal.signal(signal.SIGINT, lambda s, f: seen.append(s))
    with deferred_sigint():
        _send_sigint_and_wait()
    assert seen == [signal.SIGINT]


def test_off_the_main_thread_it_is_a_no_op() -> None:
    errors: list[BaseException] = []

    def body() -> None:
        try:
            with deferred_sigint():
                pass
        except BaseException as e:  # signal.signal off the main thread raises ValueError
            errors.append(e)

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert errors == []
