"""What the Snakefile's ``onstart``/``onsuccess``/``onerror`` hooks do for a local run.

Two costs of a local ``snakemake --cores 2`` run that are not the jobs' own work
(docs/performance.md, "Snakemake's own overhead"):

* **The scheduler's re-evaluation timers.** Snakemake 9's ``JobScheduler`` ends every
  scheduling pass by starting a ``threading.Timer`` that wakes one more pass after the
  job rate limiter's timespan (``--max-jobs-per-timespan``, default ``100/1s``, always
  set on the command line). Each wake-up starts another timer, and every finished job
  adds a pass that starts one more, so after k finished jobs k timer chains each wake
  the scheduler once a second: the process's CPU grows with (jobs done) x (time), 988 s
  (11 % of the jobs' CPU) in the default run on Zen 3, and a thread per chain. The rate
  limiter exists to spare a cluster's controller; a local run submits nothing, so
  :func:`drop_rate_limiter` removes it before the first pass, and the passes are then
  only those that finished jobs trigger. A cluster run (``--executor slurm``) keeps it.
  Reproducer and numbers: docs/snakemake_timers.md.
* **Start-up per job**: :func:`start_worker` starts the warm worker
  (:mod:`jamshear.cli.worker`) and points the jobs at it through ``JAMSHEAR_WORKER``;
  :func:`stop_worker` ends it.

Set ``JAMSHEAR_WORKER=off`` in the environment of ``snakemake`` to run every job in its
own process (the worker is then not started).
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time
from pathlib import Path

from jamshear.cli.worker import ENV_VAR

#: the thread-count variables Snakemake sets for a job with ``threads: 1`` (and the
#: workflow's own ENV1), set alike for the worker so that its import-time environment
#: is the jobs'
JOB_THREAD_VARS = (
    "NUMBA_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "GOTO_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)

_WORKER: subprocess.Popen | None = None
#: the private folder of its socket (removed with it)
_SOCK_DIR: Path | None = None


def _local_main(workflow: object) -> bool:
    """Whether ``workflow`` (Snakemake's) is the main process of a local run."""
    return bool(getattr(workflow, "local_exec", False)) and bool(
        getattr(workflow, "is_main_process", False)
    )


def drop_rate_limiter(workflow: object) -> bool:
    """Remove the job rate limiter of a local run's scheduler (see the module doc);
    whether it was removed. A Snakemake without the attribute is left as it is."""
    if not _local_main(workflow):
        return False
    scheduler = getattr(workflow, "scheduler", None)
    if scheduler is None or getattr(scheduler, "job_rate_limiter", None) is None:
        return False
    scheduler.job_rate_limiter = None
    return True


def start_worker(workflow: object, log_dir: str | os.PathLike[str]) -> str | None:
    """Start the warm worker for a local run and export its socket to the jobs; the
    socket's path, or None (not local, turned off, or already started). It waits for
    the worker to listen (:func:`_wait_listening`), so that no job of the run falls back
    to its own process because the worker was still warming up."""
    global _WORKER, _SOCK_DIR
    if _WORKER is not None or not _local_main(workflow):
        return None
    if os.environ.get(ENV_VAR, "") == "off":
        return None
    from jamshear.cli.worker import SOCKET_NAME, make_socket_dir

    _SOCK_DIR = make_socket_dir()
    sock = str(_SOCK_DIR / SOCKET_NAME)
    env = dict(os.environ)
    env.pop(ENV_VAR, None)
    env.update({k: "1" for k in JOB_THREAD_VARS})
    Path(log_dir).mkdir(parents=True, exist_ok=True)
    with open(Path(log_dir) / "worker.log", "a") as log:
        print(f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] starting the worker", file=log, flush=True)
        _WORKER = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "jamshear.cli",
                "worker",
                "serve",
                sock,
                "--parent",
                str(os.getpid()),
            ],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=log,
            start_new_session=True,  # Ctrl-C goes to the jobs, which pass it on
        )
    os.environ[ENV_VAR] = sock
    _wait_listening(sock)
    return sock


#: how long the workflow waits for its worker to listen before the first job starts
LISTEN_WAIT_S = 60.0


def _wait_listening(sock: str) -> bool:
    """Wait until the worker listens on ``sock`` (its warm-up takes ~1 s, longer on a
    loaded machine), or has exited, or :data:`LISTEN_WAIT_S` has passed: a job that
    starts before it listens runs in its own process, which costs its start-up and
    leaves its CPU out of the worker's count. Whether it listens."""
    deadline = time.monotonic() + LISTEN_WAIT_S
    while time.monotonic() < deadline:
        if Path(sock).exists():
            return True
        if _WORKER is None or _WORKER.poll() is not None:
            return False
        time.sleep(0.02)
    return False


def stop_worker(timeout_s: float = 30.0) -> None:
    """End the worker (SIGTERM: it stops accepting, its running children get SIGTERM)."""
    global _WORKER, _SOCK_DIR
    os.environ.pop(ENV_VAR, None)
    if _WORKER is None:
        return
    with contextlib.suppress(ProcessLookupError):
        _WORKER.terminate()
    try:
        _WORKER.wait(timeout_s)
    except subprocess.TimeoutExpired:
        _WORKER.kill()
        _WORKER.wait()
    _WORKER = None
    if _SOCK_DIR is not None:
        with contextlib.suppress(OSError):
            _SOCK_DIR.rmdir()  # the worker unlinked its socket; its empty folder goes too
        _SOCK_DIR = None
