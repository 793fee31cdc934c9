"""The warm worker (``jamshear worker serve``, :mod:`jamshear.cli.worker`).

An engine command sent to the worker gives the file the command gives in its own
process, bit for bit; its exit status, error line and "no partial output" are the
command's; SIGTERM to the job reaches the run (restart written, exit 143, and a rerun
resumes from it); a job killed outright takes its run down with it; and a job the
worker must not run (another import-time environment, no worker listening) runs in its
own process with the same result.
"""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from jamshear.pipeline.benchmarks import read_benchmark, worker_cpu
from jamshear.provenance import VOLATILE_ATTRS
from processes import JAMSHEAR, sigterm, start, wait_for

CPU_MARK = "jamshear worker: child pid "


def shear_args(comp: Path, out: str, *extra: str) -> list[str]:
    """A short run of the shared packing (N = 64, 2 periods at omega = 0.05)."""
    return [
        "shear", "--in", str(comp), "--phi", "0.87", "--gamma0", "1e-4", "--omega", "0.05",
        "--samples-per-period", "50", *extra, "--out", out,
    ]  # fmt: skip


def long_args(comp: Path, out: str) -> list[str]:
    """6 periods at omega = 0.01 with restarts every 3000 steps (as tests/engine/
    test_restart.py): long enough that a signal sent after the first restart finds it."""
    return [
        "shear", "--in", str(comp), "--phi", "0.87", "--gamma0", "1e-4", "--omega", "0.01",
        "--periods", "6", "--samples-per-period", "20", "--restart-every", "3000",
        "--out", out,
    ]  # fmt: skip


def env_with(sock: Path | str | None, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("JAMSHEAR_WORKER", None)
    if sock is not None:
        env["JAMSHEAR_WORKER"] = str(sock)
    env.update(extra)
    return env


def run(args: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*JAMSHEAR, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def serve(sock: Path, log: Path, idle_exit_s: int = 600) -> SimpleNamespace:
    """A worker serving on ``sock`` (its stderr in ``log``), once it listens: ``sock``,
    ``log``, ``proc``."""
    with open(log, "w") as fh:
        proc = subprocess.Popen(
            [*JAMSHEAR, "worker", "serve", str(sock), "--idle-exit", str(idle_exit_s)],
            env=env_with(None),
            stdout=subprocess.DEVNULL,
            stderr=fh,
            start_new_session=True,
        )
    deadline = time.monotonic() + 120
    while not sock.exists():
        assert proc.poll() is None, log.read_text()
        assert time.monotonic() < deadline, "the worker did not start listening"
        time.sleep(0.05)
    return SimpleNamespace(sock=sock, log=log, proc=proc)


@pytest.fixture(scope="module")
def worker(tmp_path_factory: pytest.TempPathFactory) -> SimpleNamespace:
    """A worker serving on a socket in a temporary folder; its log is ``log``."""
    d = tmp_path_factory.mktemp("worker")
    w = serve(d / "w.sock", d / "worker.log")
    sock, log, proc = w.sock, w.log, w.proc
    yield SimpleNamespace(sock=sock, log=log, proc=proc)
    proc.terminate()
    proc.wait(30)
    assert "stopped" in log.read_text()
    assert not sock.exists()


def same_run(a: Path, b: Path) -> None:
    """Every dataset and every non-volatile attribute of two run files equal."""
    with h5py.File(a) as fa, h5py.File(b) as fb:

        def walk(ga: h5py.Group, gb: h5py.Group) -> None:
            assert sorted(ga) == sorted(gb)
            for k in ga:
                if isinstance(ga[k], h5py.Dataset):
                    assert np.array_equal(ga[k][()], gb[k][()]), k
                else:
                    walk(ga[k], gb[k])
            for k in set(ga.attrs) - VOLATILE_ATTRS:
                x, y = ga.attrs[k], gb.attrs[k]
                assert np.array_equal(x, y) or (x != x and y != y), k

        walk(fa, fb)


def test_a_run_through_the_worker_is_the_run_in_its_own_process(
    packing: SimpleNamespace, worker: SimpleNamespace, tmp_path: Path
) -> None:
    own = run(shear_args(packing.comp, "own.h5"), tmp_path, env_with(None))
    assert own.returncode == 0, own.stderr
    assert CPU_MARK not in own.stderr
    via = run(shear_args(packing.comp, "via.h5"), tmp_path, env_with(worker.sock))
    assert via.returncode == 0, via.stderr
    assert via.stderr.strip().splitlines()[-1].startswith(CPU_MARK), via.stderr
    same_run(tmp_path / "own.h5", tmp_path / "via.h5")
    with h5py.File(tmp_path / "via.h5") as f:  # counted from the job's start, not the worker's
        assert 0.0 <= float(f.attrs["startup_s"]) < 30.0
    log = tmp_path / "job.log"
    log.write_text(via.stderr)
    cpu = worker_cpu(log)
    assert cpu is not None and cpu[0] > 0 and cpu[1] > 10  # CPU s, MB


def test_bad_input_through_the_worker_is_one_line_and_exit_2(
    packing: SimpleNamespace, worker: SimpleNamespace, tmp_path: Path
) -> None:
    args = shear_args(packing.comp, "bad.h5")
    args[args.index("--gamma0") + 1] = "-1"
    r = run(args, tmp_path, env_with(worker.sock))
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if not ln.startswith(CPU_MARK)]
    assert "gamma0" in lines[-1] and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "bad.h5").exists()
    missing = run(
        [
            "shear",
            "--in",
            "nope.h5",
            "--phi",
            "0.87",
            "--gamma0",
            "1e-4",
            "--omega",
            "0.05",
            "--out",
            "x.h5",
        ],
        tmp_path,
        env_with(worker.sock),
    )
    assert missing.returncode == 2 and "nope.h5" in missing.stderr, missing.stderr
    assert not (tmp_path / "x.h5").exists()


def test_another_import_time_environment_runs_in_its_own_process(
    packing: SimpleNamespace, worker: SimpleNamespace, tmp_path: Path
) -> None:
    r = run(shear_args(packing.comp, "env.h5"), tmp_path, env_with(worker.sock, NUMBA_OPT="2"))
    assert r.returncode == 0, r.stderr
    assert CPU_MARK not in r.stderr
    assert "import-time environment differs" in worker.log.read_text()
    nobody = run(shear_args(packing.comp, "none.h5"), tmp_path, env_with(tmp_path / "no.sock"))
    assert nobody.returncode == 0 and CPU_MARK not in nobody.stderr, nobody.stderr
    same_run(tmp_path / "env.h5", tmp_path / "none.h5")


def test_sigterm_reaches_the_run_and_a_rerun_resumes(
    packing: SimpleNamespace, worker: SimpleNamespace, tmp_path: Path
) -> None:
    ref = run(long_args(packing.comp, "ref.h5"), tmp_path, env_with(None))
    assert ref.returncode == 0, ref.stderr
    proc = start(long_args(packing.comp, "run.h5"), tmp_path, env_with(worker.sock))
    assert wait_for(proc, [tmp_path / "run.h5.restart.h5"]), "no restart before the end"
    err = sigterm(proc)
    assert proc.returncode == 143, err
    assert "SIGTERM" in err and "restart written" in err, err
    assert not (tmp_path / "run.h5").exists()
    again = run(long_args(packing.comp, "run.h5"), tmp_path, env_with(worker.sock))
    assert again.returncode == 0 and "resuming from run.h5.restart.h5" in again.stderr
    same_run(tmp_path / "ref.h5", tmp_path / "run.h5")


def test_a_killed_job_takes_its_run_down(
    packing: SimpleNamespace, worker: SimpleNamespace, tmp_path: Path
) -> None:
    proc = start(long_args(packing.comp, "k.h5"), tmp_path, env_with(worker.sock))
    assert wait_for(proc, [tmp_path / "k.h5.restart.h5"]), "no restart before the end"
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 60
    while "its job went away" not in worker.log.read_text():
        assert time.monotonic() < deadline, worker.log.read_text()
        time.sleep(0.05)
    import re

    pid = re.findall(r"pid (\d+): its job went away", worker.log.read_text())[-1]
    while f"pid {pid}: exit" not in worker.log.read_text():  # the child has ended
        assert time.monotonic() < deadline, worker.log.read_text()
        time.sleep(0.05)
    assert not (tmp_path / "k.h5").exists()  # the run stopped (restart written), no output
    assert worker.proc.poll() is None  # the worker itself goes on


def test_read_benchmark_adds_the_worker_childs_cpu(tmp_path: Path) -> None:
    bench = tmp_path / "results" / "benchmarks" / "sim" / "x.tsv"
    log = tmp_path / "results" / "logs" / "sim" / "x.log"
    bench.parent.mkdir(parents=True)
    log.parent.mkdir(parents=True)
    bench.write_text(
        "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
        "6.5\t0:00:06\t20.1\t30\t10\t12\t0\t1\t2.0\t0.11\n"
    )
    plain = read_benchmark(bench)
    assert plain is not None and not plain.in_worker
    assert (plain.wall_s, plain.cpu_s, plain.max_rss_mb) == (6.5, 0.11, 20.1)
    log.write_text("shear: done\njamshear worker: child pid 12: cpu 6.250 s, max rss 95.5 MB\n")
    cost = read_benchmark(bench)
    assert cost is not None and cost.in_worker
    assert cost.wall_s == 6.5 and cost.cpu_s == pytest.approx(6.36) and cost.max_rss_mb == 95.5
    assert read_benchmark(tmp_path / "missing.tsv") is None


def test_the_workflow_hooks_act_on_a_local_main_process_only() -> None:
    from jamshear.cli import workflow_hooks

    def wf(local: bool, main: bool) -> SimpleNamespace:
        sched = SimpleNamespace(job_rate_limiter=object())
        return SimpleNamespace(local_exec=local, is_main_process=main, scheduler=sched)

    local = wf(True, True)
    assert workflow_hooks.drop_rate_limiter(local)
    assert local.scheduler.job_rate_limiter is None
    assert not workflow_hooks.drop_rate_limiter(local)  # nothing left to drop
    for other in (wf(False, True), wf(True, False)):  # a cluster run, a job step
        assert not workflow_hooks.drop_rate_limiter(other)
        assert other.scheduler.job_rate_limiter is not None
        assert workflow_hooks.start_worker(other, "unused") is None
    assert not workflow_hooks.drop_rate_limiter(SimpleNamespace())  # another Snakemake
