"""Kill tests of ``jamshear shear`` restarts (``<out>.restart.h5`` + ``<out>.restart.prev.h5``).

A run killed with SIGKILL after some restarts were written, then started again with the
same command, ends with a file bit-identical to an uninterrupted run; SIGTERM writes a
restart and exits 143; a corrupt, truncated or tampered restart, or one of a different
run, is detected, reported with a warning and never used (the previous restart or a
clean start is used instead).

The interrupted runs are separate ``jamshear`` processes; the references and the reruns
call ``jamshear.cli.main`` in this process (the same code path, reading the restart files
from disk, without an interpreter and kernel start-up per run).
"""

from __future__ import annotations

import shutil
import signal
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from jamshear.cli import EXIT_PREEMPTED
from jamshear.engine import io
from processes import sigterm, start, wait_for

OUT = "run.h5"
LATEST, PREV = f"{OUT}.restart.h5", f"{OUT}.restart.prev.h5"
RESTART_EVERY = 3000


def shear_args(comp: Path, gamma0: str = "1e-4", *extra: str) -> list[str]:
    """N = 64, 6 periods of 12566 steps (~0.3 s of kernel time: long enough that a signal
    sent after the first restart file appears still finds the run going), restarts every
    3000."""
    return [
        "shear", "--in", str(comp), "--phi", "0.87", "--gamma0", gamma0, "--omega", "0.01",
        "--periods", "6", "--samples-per-period", "20", "--restart-every", str(RESTART_EVERY),
        *extra, "--out", OUT,
    ]  # fmt: skip


#: the jamshear_main fixture: (args, cwd) -> (exit status, stdout, stderr)
Main = Callable[[list[str], Path], tuple[int, str, str]]


def finish(main: Main, args: list[str], cwd: Path) -> str:
    """Run to completion with ``main``; check success and that the restart files are gone.
    -> stderr"""
    rc, _, err = main(args, cwd)
    assert rc == 0, f"shear failed ({rc}):\n{err}"
    assert "Traceback" not in err
    assert (cwd / OUT).exists()
    assert not (cwd / LATEST).exists() and not (cwd / PREV).exists(), "restarts not removed"
    return err


def attr(path: Path, key: str) -> int:
    with h5py.File(path, "r") as f:
        return int(f.attrs[key])


def assert_same_run(ref: Path, new: Path) -> None:
    """Bit-identical G, sigma(t) and positions, and no other difference but provenance."""
    with h5py.File(ref, "r") as a, h5py.File(new, "r") as b:
        for name in (
            "timeseries/sigma",
            "timeseries/time",
            "moduli/G_storage",
            "moduli/G_loss",
            "final_state/particles/position",
            "final_state/particles/velocity",
        ):
            assert np.array_equal(a[name][()], b[name][()]), f"{name} differs"
        for key in ("G_storage", "G_loss", "n_slide_gain"):
            assert a.attrs[key] == b.attrs[key], key
    assert io.compare_files(ref, new) == []


def temp_files(d: Path) -> list[str]:
    return sorted(p.name for p in d.glob(".*.tmp"))


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def reference(
    packing: SimpleNamespace, jamshear_main: Main, tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """The uninterrupted runs: gamma0 = 1e-4 (returned) and 2e-4 (in ``.parent / "g2"``)."""
    d = tmp_path_factory.mktemp("reference")
    (d / "g2").mkdir()
    for gamma0, cwd in (("1e-4", d), ("2e-4", d / "g2")):
        err = finish(jamshear_main, shear_args(packing.comp, gamma0), cwd)
        assert "resuming" not in err and "warning" not in err, err
    return d / OUT


@pytest.fixture(scope="module")
def killed(packing: SimpleNamespace, tmp_path_factory: pytest.TempPathFactory) -> SimpleNamespace:
    """The restart files of a run SIGKILLed once both the latest and the previous exist."""
    for attempt in range(5):
        d = tmp_path_factory.mktemp(f"killed{attempt}")
        proc = start(shear_args(packing.comp), d)
        running = wait_for(proc, [d / LATEST, d / PREV])
        proc.kill()
        proc.wait()
        # retry if it ended first or was killed while rotating its restart files
        if running and (d / LATEST).exists() and (d / PREV).exists():
            assert proc.returncode == -signal.SIGKILL
            assert not (d / OUT).exists(), "a killed run left its output file"
            latest, prev = attr(d / LATEST, "steps_done"), attr(d / PREV, "steps_done")
            assert latest == prev + RESTART_EVERY and prev % RESTART_EVERY == 0
            return SimpleNamespace(dir=d, latest=latest, prev=prev)
    pytest.fail("could not kill the run between two restarts in 5 attempts")


def copy_restarts(killed: SimpleNamespace, dest: Path) -> None:
    for name in (LATEST, PREV):
        shutil.copy2(killed.dir / name, dest / name)


# ----------------------------------------------------------------------------- SIGKILL
def test_sigkill_then_rerun_is_bit_identical(
    packing: SimpleNamespace,
    jamshear_main: Main,
    killed: SimpleNamespace,
    reference: Path,
    tmp_path: Path,
) -> None:
    copy_restarts(killed, tmp_path)
    err = finish(jamshear_main, shear_args(packing.comp), tmp_path)
    assert f"resuming from {LATEST} at step {killed.latest}/" in err, err
    assert "warning" not in err, err
    assert_same_run(reference, tmp_path / OUT)
    assert temp_files(tmp_path) == []


# ----------------------------------------------------------------------------- SIGTERM
def test_sigterm_writes_a_restart_and_exits_143(
    packing: SimpleNamespace, jamshear_main: Main, reference: Path, tmp_path: Path
) -> None:
    proc = start(shear_args(packing.comp), tmp_path)
    assert wait_for(proc, [tmp_path / LATEST]), "the run ended before its first restart"
    err = sigterm(proc)
    assert proc.returncode == EXIT_PREEMPTED == 143, err
    assert "Traceback" not in err
    assert "SIGTERM" in err and f"restart written to {LATEST}" in err, err
    assert not (tmp_path / OUT).exists()
    assert (tmp_path / LATEST).exists() and temp_files(tmp_path) == []
    done = attr(tmp_path / LATEST, "steps_done")
    assert RESTART_EVERY <= done < attr(reference, "n_steps"), done

    err = finish(jamshear_main, shear_args(packing.comp), tmp_path)
    assert f"resuming from {LATEST} at step {done}/" in err, err
    assert_same_run(reference, tmp_path / OUT)


# ----------------------------------------------------------------------------- bad restarts
def _garbage(p: Path) -> None:
    p.write_bytes(np.random.default_rng(1).integers(0, 256, p.stat().st_size, np.uint8).tobytes())


def _truncate(p: Path) -> None:
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])


def _change_data(p: Path) -> None:
    """A valid HDF5 file whose data no longer match its checksum."""
    with h5py.File(p, "r+") as f:
        f["state/particles/position"][0, 0] += 1e-9


def _change_group_attr(p: Path) -> None:
    """Only an attribute of the /state group changes (the checksum must cover it too)."""
    with h5py.File(p, "r+") as f:
        f["state"].attrs["time"] = f["state"].attrs["time"] + 1.0


def _not_a_restart(p: Path) -> None:
    """A valid HDF5 file of another kind."""
    with h5py.File(p, "w") as f:
        f.attrs["schema"] = "jamshear.state"
        f.create_dataset("particles/position", data=np.zeros((64, 2)))


@pytest.mark.parametrize(
    "corrupt", [_garbage, _change_group_attr, _not_a_restart], ids=lambda f: f.__name__[1:]
)
def test_bad_latest_restart_is_ignored_for_the_previous_one(
    corrupt,
    packing: SimpleNamespace,
    jamshear_main: Main,
    killed: SimpleNamespace,
    reference: Path,
    tmp_path: Path,
) -> None:
    copy_restarts(killed, tmp_path)
    corrupt(tmp_path / LATEST)
    err = finish(jamshear_main, shear_args(packing.comp), tmp_path)
    warn = [ln for ln in err.splitlines() if ln.startswith("warning")]
    assert len(warn) == 1 and LATEST in warn[0] and "ignoring" in warn[0], err
    assert f"resuming from {PREV} at step {killed.prev}/" in err, err
    assert_same_run(reference, tmp_path / OUT)


def test_both_restarts_bad_gives_a_clean_start_with_warnings_even_when_quiet(
    packing: SimpleNamespace,
    jamshear_main: Main,
    killed: SimpleNamespace,
    reference: Path,
    tmp_path: Path,
) -> None:
    copy_restarts(killed, tmp_path)
    _truncate(tmp_path / LATEST)
    _change_data(tmp_path / PREV)
    err = finish(jamshear_main, shear_args(packing.comp, "1e-4", "--quiet"), tmp_path)
    warn = err.splitlines()
    assert len(warn) == 2, err  # --quiet silences the progress lines, not these warnings
    assert LATEST in warn[0] and "ignoring" in warn[0], err
    assert PREV in warn[1] and "checksum" in warn[1], err
    assert_same_run(reference, tmp_path / OUT)


def test_restart_of_a_different_run_is_not_used(
    packing: SimpleNamespace,
    jamshear_main: Main,
    killed: SimpleNamespace,
    reference: Path,
    tmp_path: Path,
) -> None:
    """The restarts of the gamma0 = 1e-4 run are not used by a gamma0 = 2e-4 run."""
    copy_restarts(killed, tmp_path)
    err = finish(jamshear_main, shear_args(packing.comp, "2e-4"), tmp_path)
    warn = [ln for ln in err.splitlines() if ln.startswith("warning")]
    assert len(warn) == 2 and all("different run" in w for w in warn), err
    assert LATEST in warn[0] and PREV in warn[1] and "resuming" not in err, err
    assert_same_run(reference.parent / "g2" / OUT, tmp_path / OUT)
    with h5py.File(reference, "r") as a, h5py.File(tmp_path / OUT, "r") as b:
        assert a.attrs["gamma0"] != b.attrs["gamma0"]
        assert not np.array_equal(a["timeseries/sigma"][()], b["timeseries/sigma"][()])


# ----------------------------------------------------------------------------- restarts are inert
def test_writing_restarts_does_not_change_the_result(
    packing: SimpleNamespace, jamshear_main: Main, reference: Path, tmp_path: Path
) -> None:
    """A run without restarts equals one with a restart every 3000 steps: the restart
    schedule (which splits the kernel calls differently) must not leak into the file."""
    args = shear_args(packing.comp)
    i = args.index("--restart-every")
    finish(jamshear_main, [*args[:i], *args[i + 2 :], "--no-restart"], tmp_path)
    assert_same_run(reference, tmp_path / OUT)
