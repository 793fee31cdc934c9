"""A job's measured cost: its Snakemake benchmark file and, where the job's command ran
in the warm worker (:mod:`jamshear.cli.worker`), the worker child's own CPU from the
last line of the job's log.

Snakemake's ``benchmark:`` samples the job's process tree with psutil; a command that
ran in the worker is not in that tree (it is a fork of the worker), so the benchmark's
``cpu_time`` and ``max_rss`` are those of the waiting client. The worker reports the
child's exact rusage (``wait4``) and the client writes it to the job's log as
:data:`CPU_LINE`; :func:`read_benchmark` adds it to the benchmark's CPU and takes the
larger RSS. The wall time ``s`` is the job's own either way.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from jamshear.pipeline.paths import RESULTS

#: the job log's line for a command that ran in the worker (written by the client)
CPU_LINE = "jamshear worker: child pid {pid}: cpu {cpu:.3f} s, max rss {rss_mb:.1f} MB"
_CPU_RE = re.compile(
    r"^jamshear worker: child pid (\d+): cpu ([0-9.]+) s, max rss ([0-9.]+) MB$", re.M
)


@dataclass(frozen=True)
class JobCost:
    """One job's wall time, CPU time (s) and peak memory (MB), and whether its command
    ran in the worker."""

    wall_s: float
    cpu_s: float
    max_rss_mb: float
    in_worker: bool


def worker_cpu(log: Path) -> tuple[float, float] | None:
    """(CPU s, max RSS MB) of the worker children a job's log reports, None if none."""
    try:
        text = log.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    hits = _CPU_RE.findall(text)
    if not hits:
        return None
    return sum(float(c) for _, c, _ in hits), max(float(r) for _, _, r in hits)


def log_of(tsv: Path) -> Path | None:
    """The job log beside a benchmark file (results/benchmarks/X.tsv ->
    results/logs/X.log; both are :func:`jamshear.pipeline.paths.side_path` of the same
    output), None where ``tsv`` is not under a ``benchmarks`` folder of results/."""
    parts = tsv.parts
    for i in range(len(parts) - 1, 0, -1):
        if parts[i] == "benchmarks" and parts[i - 1] == RESULTS:
            return Path(*parts[:i], "logs", *parts[i + 1 :]).with_suffix(".log")
    return None


def read_benchmark(tsv: str | Path, log: str | Path | None = None) -> JobCost | None:
    """The cost of the job whose benchmark file is ``tsv`` (rows summed, as Snakemake
    writes one per repeat), with the worker's CPU from ``log`` (default: the job log
    beside it); None where the file is missing or not a benchmark."""
    tsv = Path(tsv)
    try:
        rows = tsv.read_text(encoding="utf-8").strip().splitlines()
        head = rows[0].split("\t")
        cells = [r.split("\t") for r in rows[1:]]
        i_s = head.index("s")
        wall = sum(float(c[i_s]) for c in cells)
        cpu = sum(_num(c, head, "cpu_time") for c in cells)
        rss = max((_num(c, head, "max_rss") for c in cells), default=0.0)
    except (OSError, ValueError, IndexError):
        return None
    log_path = Path(log) if log is not None else log_of(tsv)
    extra = worker_cpu(log_path) if log_path is not None else None
    if extra is not None:
        cpu += extra[0]
        rss = max(rss, extra[1])
    return JobCost(wall, cpu, rss, extra is not None)


def _num(cells: list[str], head: list[str], col: str) -> float:
    """The float in column ``col`` ("NA" or absent: 0)."""
    try:
        return float(cells[head.index(col)])
    except (ValueError, IndexError):
        return 0.0
