"""Time a Snakemake run and split its CPU into the jobs' own and Snakemake's.

    python3 docs/time_workflow.py [--out timing.json] -- snakemake --cores 2 reproduce-paper

Runs the command in the current folder, samples the ``snakemake`` process (the
command's own pid) from /proc once a second: its user + system CPU (its own threads
only, not its children's), its thread count; the last sample before it exits is the
total. After it ends, the jobs' CPU is the sum over the benchmark files under
results/benchmarks of :func:`jamshear.pipeline.benchmarks.read_benchmark` (the
benchmark's CPU plus the warm worker child's, where the job ran in the worker). Prints
one line and, with ``--out``, writes the numbers as JSON. A benchmark, not a test:
quote it with the machine (``lscpu``) and the commit.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path


def proc_cpu(pid: int) -> tuple[float, int] | None:
    """(user + system CPU seconds of the process itself, threads), None if gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat[stat.rindex(")") + 2 :].split()
    tick = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / tick, int(fields[17])


def cpu_model() -> str:
    try:
        info: dict[str, str] = {}
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            k, _, v = ln.partition(":")
            info.setdefault(k.strip(), v.strip())
        family = info.get("cpu family", "?")
        return f"{info.get('model name', '?')} (family {family}), {os.cpu_count()} cpus"
    except OSError:
        return platform.processor() or "unknown"


def jobs_cpu(results: Path) -> dict[str, float]:
    from jamshear.pipeline.benchmarks import read_benchmark

    cpu = wall = 0.0
    n = in_worker = 0
    for tsv in sorted((results / "benchmarks").rglob("*.tsv")):
        cost = read_benchmark(tsv)
        if cost is None:
            continue
        cpu += cost.cpu_s
        wall += cost.wall_s
        n += 1
        in_worker += cost.in_worker
    return {"jobs": n, "jobs_in_worker": in_worker, "jobs_cpu_s": cpu, "jobs_wall_s": wall}


def main() -> int:
    ap = argparse.ArgumentParser(prog="time_workflow.py")
    ap.add_argument("--out", default=None, help="write the numbers here (JSON)")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="-- snakemake ...")
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        ap.error("no command after --")
    t0 = time.time()
    proc = subprocess.Popen(cmd)
    cpu, threads = 0.0, 0
    while proc.poll() is None:
        s = proc_cpu(proc.pid)
        if s is not None:
            cpu, threads = s[0], max(threads, s[1])
        time.sleep(1.0)
    wall = time.time() - t0
    res = {
        "command": " ".join(cmd),
        "rc": proc.returncode,
        "wall_s": round(wall, 1),
        "snakemake_cpu_s": round(cpu, 2),
        "snakemake_max_threads": threads,
        "machine": cpu_model(),
        **{
            k: round(v, 1) if isinstance(v, float) else v
            for k, v in jobs_cpu(Path("results")).items()
        },
    }
    res["snakemake_share_of_jobs_cpu"] = (
        round(res["snakemake_cpu_s"] / res["jobs_cpu_s"], 4) if res["jobs_cpu_s"] else None
    )
    line = ", ".join(f"{k} {v}" for k, v in res.items())
    print(f"time_workflow.py: {line}", file=sys.stderr)
    if a.out:
        Path(a.out).write_text(json.dumps(res, indent=1) + "\n")
    return int(proc.returncode != 0)


if __name__ == "__main__":
    sys.exit(main())
