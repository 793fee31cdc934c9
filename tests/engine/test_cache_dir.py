"""numba's cache folder is keyed by the engine's compiled sources (jamshear.engine):
numba itself checks only the time stamp of a cached function's own file, while the step
kernel compiles in the passes of other files, so an edit of a pass alone would
otherwise load the old kernel."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import jamshear.engine as engine


def test_the_hash_follows_the_kernel_sources_only(tmp_path: Path) -> None:
    src = Path(engine.__file__).resolve().parent
    copy = tmp_path / "engine"
    shutil.copytree(src, copy, ignore=shutil.ignore_patterns("__pycache__"))
    h0 = engine.source_hash(copy)
    assert h0 == engine.source_hash(src) == engine.source_hash(copy)
    # a protocol or the file layer (no numba code): the kernels stay cached
    shear = copy / "protocols" / "shear.py"
    shear.write_text(shear.read_text() + "\n# a comment\n")
    assert engine.source_hash(copy) == h0
    # a pass the kernel inlines: a new cache folder
    passes = copy / "particle_passes.py"
    passes.write_text(passes.read_text() + "\n# a comment\n")
    assert engine.source_hash(copy) != h0


def test_numba_uses_the_hash_folder_inside_a_given_cache_dir(tmp_path: Path) -> None:
    code = (
        "import jamshear.engine as e\n"
        "from numba.core import config\n"
        "print(config.CACHE_DIR)\n"
        "print(e.cache_dir())\n"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    used, want = r.stdout.split()
    assert used == want == str(tmp_path / f"jamshear-{engine.source_hash()}")
