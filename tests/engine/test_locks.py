"""One writer per output (:mod:`jamshear.locks`): a second process making the same
output waits until the first has ended, and then gives the same file."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

from test_worker import long_args, run, same_run

from jamshear.locks import holder, output_lock
from processes import start, wait_for

HOLD = """
import sys, time
from jamshear.locks import output_lock
with output_lock(sys.argv[1]):
    print("held", flush=True)
    time.sleep(float(sys.argv[2]))
"""


def test_a_second_holder_waits_for_the_first_and_the_lock_file_goes(tmp_path: Path) -> None:
    out = tmp_path / "run.h5"
    first = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out), "1.5"], stdout=subprocess.PIPE, text=True
    )
    assert first.stdout is not None and first.stdout.readline().strip() == "held"
    assert holder(out) == first.pid
    said: list[str] = []
    with output_lock(out, say=said.append):  # waits for the first's block to end
        assert holder(out) == os.getpid()
        assert first.wait(30) == 0
    assert len(said) == 1 and str(first.pid) in said[0], said
    assert not (tmp_path / "run.h5.lock").exists()


def test_a_killed_holder_releases_the_lock(tmp_path: Path) -> None:
    out = tmp_path / "k.h5"
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out), "60"], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    proc.kill()
    proc.wait()
    t0 = time.monotonic()
    with output_lock(out):  # the kernel dropped the dead holder's lock
        pass
    assert time.monotonic() - t0 < 30


def test_a_failed_command_leaves_no_folder_for_its_lock(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "run.h5"
    try:
        with output_lock(out):
            raise RuntimeError("bad input")
    except RuntimeError:
        pass
    assert not (tmp_path / "a").exists()


def test_two_shear_commands_on_one_output_run_one_after_the_other(
    packing: SimpleNamespace, tmp_path: Path
) -> None:
    """The second of two identical runs started together waits for the first (one line
    saying so), resumes or redoes it, and both leave the file a lone run gives."""
    ref = run(long_args(packing.comp, "ref.h5"), tmp_path, None)
    assert ref.returncode == 0, ref.stderr
    a = start(long_args(packing.comp, "two.h5"), tmp_path)
    assert wait_for(a, [tmp_path / "two.h5.lock"])
    b = start(long_args(packing.comp, "two.h5"), tmp_path)
    _, err_a = a.communicate(timeout=300)
    _, err_b = b.communicate(timeout=300)
    assert a.returncode == 0 and b.returncode == 0, (err_a, err_b)
    assert "is still writing it; waiting for it to end" in err_b, err_b
    same_run(tmp_path / "ref.h5", tmp_path / "two.h5")
    assert not (tmp_path / "two.h5.lock").exists()
