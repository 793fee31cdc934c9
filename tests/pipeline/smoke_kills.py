"""Kills while jobs run in the warm worker, each followed at once by a restart: the way
tests/pipeline/test_pipeline_e2e.py makes its one smoke run.

Snakemake's process group is SIGKILLed (as a closed terminal or an OOM kill of the
session would) at three moments of the smoke run: while the worker's children run
shear jobs, during a phi_c bisection, and at a moment drawn from a seeded generator.
The worker lives in a session of its own, so its children outlive the kill until it
notices its parent has gone; the restart (``snakemake --unlock``, then the same command
with ``--rerun-incomplete``) starts at once, while they may still run. The output lock
(:mod:`jamshear.locks`) makes every restarted job wait for the old writer of its file,
so no run is lost or mixed: the finished results must equal docs/smoke_fingerprint.json
bit for bit, with no lock file left behind (the e2e tests check both).
"""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "workflow" / "Snakefile"
SMOKE = REPO / "config" / "smoke.yaml"


def _cmd(work: Path, *extra: str) -> list[str]:
    return [
        sys.executable, "-m", "snakemake", "--cores", "2", "reproduce-paper",
        "--configfile", str(SMOKE), "--snakefile", str(SNAKEFILE), "--directory", str(work),
        *extra,
    ]  # fmt: skip


def _start(work: Path, log: Path, *extra: str) -> subprocess.Popen[bytes]:
    with open(log, "ab") as fh:
        return subprocess.Popen(
            _cmd(work, *extra), cwd=REPO, stdout=fh, stderr=subprocess.STDOUT,
            start_new_session=True,
        )  # fmt: skip


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL Snakemake's whole process group (its jobs' clients too, not the worker)."""
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _wait_until(proc: subprocess.Popen[bytes], ready, timeout: float = 600) -> bool:
    """Poll ``ready()`` until true (True) or the run ended first (False)."""
    t0 = time.monotonic()
    while not ready():
        if proc.poll() is not None:
            return False
        assert time.monotonic() - t0 < timeout, "the moment never came"
        time.sleep(0.05)
    return True


def _worker_running_shear(work: Path):
    """A shear job has started: forked by the worker (its log says so), or, where the
    worker cannot serve this install, in its own process (a shear job's log exists)."""
    log = work / "results" / "logs" / "worker.log"
    runs = work / "results" / "logs" / "sim"

    def ready() -> bool:
        if log.is_file() and ": shear (" in log.read_text(errors="replace"):
            return True
        return runs.is_dir() and any(runs.rglob("runs/seed*/mu*/phi*/*.log"))

    return ready


def _bisecting(work: Path):
    def ready() -> bool:
        sim = work / "results" / "sim"
        return sim.is_dir() and any(sim.rglob("phi_c_fine/seed*/mu*/*.h5*"))

    return ready


def run_with_kills(work: Path, log: Path) -> dict:
    """The smoke run in ``work``, SIGKILLed at the three moments of the module doc and
    restarted at once after each, then run to its end: ``rc`` of the last run, ``kills``
    (how many moments found the run still going) and ``worker_folders`` (the private
    folders of every worker the runs started)."""
    rng = random.Random(20261224)
    moments = [
        ("shear jobs in the worker", _worker_running_shear(work), 0.5 + rng.random()),
        ("phi_c bisection", _bisecting(work), 0.2 + rng.random()),
        ("a random moment", lambda: True, 5.0 + 20.0 * rng.random()),
    ]
    kills = 0
    for what, ready, delay in moments:
        proc = _start(work, log, "--rerun-incomplete")
        if not _wait_until(proc, ready):
            continue  # this run finished before the moment: nothing to kill
        time.sleep(delay)
        if proc.poll() is not None:
            continue
        _kill_group(proc)
        kills += 1
        with open(log, "a") as fh:
            print(f"=== SIGKILL ({what}) after {delay:.2f} s; restarting at once ===", file=fh)
        subprocess.run(
            _cmd(work, "--unlock"), cwd=REPO, capture_output=True, check=True, timeout=300
        )
    last = _start(work, log, "--rerun-incomplete")
    rc = last.wait(1800)
    worker_log = work / "results" / "logs" / "worker.log"
    text = worker_log.read_text() if worker_log.is_file() else ""
    folders = {Path(m).parent for m in re.findall(r"listening on (\S+) \(pid", text)}
    return {"rc": rc, "kills": kills, "worker_folders": folders}
