"""Shared fixtures: one small packing made through the CLI, for the CLI and restart tests."""

from __future__ import annotations

import contextlib
import io
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from types import SimpleNamespace

import pytest

#: N = 64 disks, seed 1, mu = 0.01, compressed 0.75 -> 0.87 in steps of 0.01
#: (paths relative to the fixture's directory, so a rerun elsewhere gives identical files)
PREPARE_ARGS = ("prepare", "--n", "64", "--seed", "1", "--mu", "0.01", "--out", "init.h5")
COMPRESS_ARGS = (
    "compress",
    "--in",
    "init.h5",
    "--mu",
    "0.01",
    "--phi-stop",
    "0.87",
    "--dphi",
    "0.01",
    "--save-phi",
    "0.85,0.87",
    "--out",
    "comp.h5",
)


def _jamshear(args: tuple[str, ...], cwd: Path) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", *args, "--quiet"],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, f"jamshear {' '.join(args)} failed:\n{r.stderr}"


@pytest.fixture(scope="session")
def packing(tmp_path_factory: pytest.TempPathFactory) -> SimpleNamespace:
    """``dir`` holding ``init.h5`` (prepared state) and ``comp.h5`` (states at phi 0.85, 0.87),
    made with ``prepare_args`` then ``compress_args`` (plus ``--quiet``) run in ``dir``."""
    d = tmp_path_factory.mktemp("packing")
    _jamshear(PREPARE_ARGS, d)
    _jamshear(COMPRESS_ARGS, d)
    return SimpleNamespace(
        dir=d,
        init=d / "init.h5",
        comp=d / "comp.h5",
        prepare_args=PREPARE_ARGS + ("--quiet",),
        compress_args=COMPRESS_ARGS + ("--quiet",),
    )


def _main_here(args: Sequence[object], cwd: Path) -> tuple[int, str, str]:
    """``jamshear.cli.main(args)`` from ``cwd`` in this process -> (status, stdout, stderr).

    Saves the interpreter and kernel start-up of a subprocess. An argparse error gives its
    exit status; the SIGTERM handler that ``shear`` installs is undone afterwards.
    """
    from jamshear import cli
    from jamshear.engine import protocols

    out, err = io.StringIO(), io.StringIO()
    handler = signal.getsignal(signal.SIGTERM)
    try:
        with (
            contextlib.chdir(cwd),
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
        ):
            try:
                rc = cli.main([str(a) for a in args])
            except SystemExit as e:
                rc = e.code if isinstance(e.code, int) else 1
    finally:
        signal.signal(signal.SIGTERM, handler)
        protocols.STOP.requested = False
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="session")
def jamshear_main() -> Callable[[Sequence[object], Path], tuple[int, str, str]]:
    """``jamshear_main(args, cwd) -> (status, stdout, stderr)``: the CLI run in-process."""
    return _main_here


#: the test files that take minutes, first in the collection: the two test processes
#: (pytest-xdist, a file whole in one of them) then start on them and share the short
#: files at the end, instead of one process starting the SLURM test last
LONG_FILES = (
    "tests/pipeline/test_slurm.py",
    "tests/pipeline/test_pipeline_e2e.py",
    "tests/engine/test_determinism.py",
    "tests/pipeline/test_systematics.py",
    "tests/pipeline/test_workflow.py",
)


def pytest_collection_modifyitems(
    session: pytest.Session, config: pytest.Config, items: list
) -> None:
    """Long files first (:data:`LONG_FILES`), every file's tests kept together and in order."""
    rank = {f: i for i, f in enumerate(LONG_FILES)}
    items.sort(key=lambda it: rank.get(it.nodeid.split("::")[0], len(LONG_FILES)))


def pytest_configure(config: pytest.Config) -> None:
    """In the controller of a parallel run, compile the engine's kernels once before the
    test processes start (a tiny prepare, compression and shear into a temporary folder):
    on a fresh clone both would otherwise compile the same functions at once, each
    ~40 s of CPU; numba's cache then serves them (and every subprocess they start)."""
    if hasattr(config, "workerinput") or not config.getoption("numprocesses", None):
        return
    if config.getoption("collectonly", False):
        return
    import tempfile

    with tempfile.TemporaryDirectory(prefix="jamshear-warm-") as tmp:
        for args in (PREPARE_ARGS, COMPRESS_ARGS,
                     ("shear", "--in", "comp.h5", "--phi", "0.87", "--gamma0", "1e-4",
                      "--omega", "0.5", "--periods", "1", "--samples-per-period", "8",
                      "--out", "warm.h5")):  # fmt: skip
            subprocess.run(
                [sys.executable, "-m", "jamshear.cli", *args, "--quiet"],
                cwd=tmp, capture_output=True, timeout=600, check=False,
            )  # fmt: skip
