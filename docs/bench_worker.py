"""Per-job start-up with and without the warm worker, on one shear job of the default.

    python3 docs/bench_worker.py COMPRESSION_H5 [--phi 0.87] [--repeats 5] [--work DIR]

Runs the same shear job (the default's kind: N = 1000 from COMPRESSION_H5, gamma0 =
1e-4, omega = 2e-3, 3 periods, 500 samples per period) ``--repeats`` times as its own
process and as many times through a warm worker (``jamshear worker serve``, started
here), interleaved, and prints per mode the median wall time, the CPU of the job
(own process: the child's rusage; worker: the child's rusage the worker reports, plus
the client's own), and ``startup_s`` (job start -> first step, from the run file).
Checks that every run file is bit for bit the first (provenance aside) and says so. A
benchmark, not a test: quote it with the machine and the commit.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import h5py

JAMSHEAR = (sys.executable, "-m", "jamshear.cli")
MARK = "jamshear worker: child pid "


def job_args(comp: Path, phi: str, out: Path) -> list[str]:
    return [
        "shear", "--in", str(comp), "--phi", phi, "--gamma0", "1e-4", "--omega", "2e-3",
        "--periods", "3", "--samples-per-period", "500", "--out", str(out), "--quiet",
    ]  # fmt: skip


def timed(args: list[str], env: dict[str, str]) -> tuple[float, float, str]:
    """(wall s, CPU s of the job's process tree, stderr)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    r = subprocess.run([*JAMSHEAR, *args], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"bench_worker.py: error: the job failed ({r.returncode}):\n{r.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    for ln in r.stderr.splitlines():
        if ln.startswith(MARK):  # the worker child's CPU, not in our children's rusage
            cpu += float(ln.split(": cpu ")[1].split(" s")[0])
    return wall, cpu, r.stderr


def main() -> int:
    ap = argparse.ArgumentParser(prog="bench_worker.py")
    ap.add_argument("compression", type=Path)
    ap.add_argument("--phi", default="0.87")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--work", type=Path, default=Path("/tmp/jamshear-bench-worker"))
    a = ap.parse_args()
    if not a.compression.is_file():
        sys.exit(f"bench_worker.py: error: {a.compression}: no such file")
    a.work.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    env.pop("JAMSHEAR_WORKER", None)
    sock = a.work / "w.sock"
    log = open(a.work / "worker.log", "w")  # the worker's stderr, open while it runs
    worker = subprocess.Popen(
        [*JAMSHEAR, "worker", "serve", str(sock)], env=env, stderr=log, start_new_session=True
    )
    while not sock.exists():
        if worker.poll() is not None:
            sys.exit("bench_worker.py: error: the worker did not start")
        time.sleep(0.1)
    via_env = {**env, "JAMSHEAR_WORKER": str(sock)}
    rows: dict[str, list[tuple[float, float, float]]] = {"own process": [], "worker": []}
    files: list[Path] = []
    try:
        timed(job_args(a.compression, a.phi, a.work / "warm.h5"), env)  # numba cache warm
        for i in range(a.repeats):
            for mode, e in (("own process", env), ("worker", via_env)):
                out = a.work / f"{mode.split()[0]}{i}.h5"
                wall, cpu, err = timed(job_args(a.compression, a.phi, out), e)
                if (MARK in err) != (mode == "worker"):
                    sys.exit(f"bench_worker.py: error: {mode} job ran elsewhere:\n{err}")
                with h5py.File(out) as f:
                    startup = float(f.attrs["startup_s"])
                rows[mode].append((wall, cpu, startup))
                files.append(out)
    finally:
        worker.terminate()
        worker.wait()
    from jamshear.engine.io import compare_files
    from jamshear.provenance import VOLATILE_ATTRS

    diffs = [d for f in files[1:] for d in compare_files(files[0], f, VOLATILE_ATTRS | {"source"})]
    print(f"shear job: N from {a.compression.name}, phi = {a.phi}, {a.repeats} repeats each")
    print("| mode | wall s (median) | CPU s (median) | startup_s (median) |")
    print("|---|---|---|---|")
    for mode, v in rows.items():
        w, c, s = (statistics.median(x[k] for x in v) for k in range(3))
        print(f"| {mode} | {w:.3f} | {c:.3f} | {s:.3f} |")
    print("bit-identical: " + ("yes" if not diffs else f"NO: {diffs[0]}"))
    return int(bool(diffs))


if __name__ == "__main__":
    sys.exit(main())
