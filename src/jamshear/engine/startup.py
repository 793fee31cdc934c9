"""Start-up of an engine process: numba's CPU target loaded without SciPy, and its clock.

A shear job of the default run lasts 10-16 s, and before this module about 2.5 s of it
was start-up (measured on a 2-core AMD EPYC, docs/performance.md): importing numpy,
numba and h5py, then, at the first call of any compiled function, numba's target
"refresh", which imports numba's implementation modules. One of them,
``numba.np.arraymath``, probes for BLAS by importing ``scipy.linalg`` (0.5 s). No
engine kernel calls BLAS or LAPACK (the moduli are plain least squares summed in a
fixed order, :mod:`jamshear.engine.moduli`), so :func:`load_numba_target` loads the
target while SciPy cannot be imported: the probe fails quietly, and SciPy imports as
usual afterwards. The one consequence: ``np.dot``/``np.linalg`` inside *new* njit code
compiled later in the same process report that SciPy is missing; nothing in jamshear
compiles such code. A process that has already imported ``scipy.linalg`` (an analysis
command) is left alone.

:func:`since_process_start` is the wall time since the process started (the shear run
records it at its first step as ``startup_s``; ``jamshear bench`` prints it).
"""

from __future__ import annotations

import os
import sys
import time

_LOADED = False
#: the package whose import numba's BLAS probe triggers (``scipy.linalg.cython_blas``);
#: numba itself imports the top-level ``scipy`` (cheap) to check its version
_PROBED = "scipy.linalg"

#: perf_counter() when this module was imported: the fallback origin of
#: :func:`since_process_start` where /proc is not available
_IMPORTED_AT = time.perf_counter()


def load_numba_target() -> None:
    """Load numba's CPU target once (what the first kernel call would do), without the
    SciPy import of numba's BLAS probe. Idempotent; cheap after the first call."""
    global _LOADED
    if _LOADED:
        return
    from numba.core.registry import cpu_target

    block = _PROBED not in sys.modules
    if block:
        sys.modules[_PROBED] = None  # type: ignore[assignment]  # its import raises ImportError
    try:
        cpu_target.target_context.refresh()
    finally:
        if block and sys.modules.get(_PROBED, 0) is None:
            del sys.modules[_PROBED]
    _LOADED = True


#: wall-clock time (time.time()) the job started, where it is not this process's own
#: start: a command forked from the warm worker (:mod:`jamshear.cli.worker`) counts from
#: its job's process start, so ``startup_s`` stays "job start -> ready for the first step"
_ORIGIN: float | None = None


def set_origin(wall_time: float) -> None:
    """Count :func:`since_process_start` from ``wall_time`` (seconds since the epoch)."""
    global _ORIGIN
    _ORIGIN = wall_time


def since_process_start() -> float:
    """Seconds of wall time since this process started (from /proc on Linux, 10 ms
    resolution; elsewhere since this module was imported, which misses the interpreter's
    own start, ~50 ms), or since :func:`set_origin`'s time where one was set."""
    if _ORIGIN is not None:
        return max(0.0, time.time() - _ORIGIN)
    try:
        with open("/proc/self/stat") as fh:
            stat = fh.read()
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        # fields after the command name (which may contain spaces) start at ')'
        fields = stat[stat.rindex(")") + 2 :].split()
        start_ticks = float(fields[19])  # field 22 of proc(5): starttime
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return time.perf_counter() - _IMPORTED_AT
