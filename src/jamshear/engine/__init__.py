"""The simulation engine: contact law, neighbour list, SLLOD kernel, protocols, files.

Imports nothing from the pipeline, analysis, figures or report layers.

Importing the package points numba's cache at a folder named after a hash of the
engine's sources (:func:`cache_dir`) before any kernel is defined. numba checks only the
time stamp of the file that holds a cached function, while the step kernel
(``integrator.advance``) compiles in the passes of ``pair_passes.py``,
``particle_passes.py``, ``contact.py``, ``simd.py``, ``lanes.py`` and ``trig.py``: after
an edit or a ``git pull`` that changes only one of those, numba would load a kernel
with the old passes in it, silently. Keyed by the sources, a changed engine compiles
afresh and an unchanged one reuses its cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: the environment variable of numba's cache folder (a user's setting is kept: the
#: engine's hash folder goes inside it)
CACHE_ENV = "NUMBA_CACHE_DIR"


def source_hash(root: Path | None = None) -> str:
    """sha256 (first 16 hex digits) of the engine's compiled sources, by relative path:
    every .py file of the engine that defines numba code (``njit`` or an ``intrinsic``),
    so that an edit of the file layer or a protocol does not recompile the kernels.
    ``root``: another copy of the engine's folder (tests)."""
    here = Path(root) if root is not None else Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(here.rglob("*.py")):
        text = path.read_bytes()
        if b"njit" not in text and b"intrinsic" not in text:
            continue
        h.update(str(path.relative_to(here)).encode())
        h.update(b"\0")
        h.update(text)
        h.update(b"\0")
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """numba's cache folder for this engine: ``$NUMBA_CACHE_DIR/jamshear-<hash>`` where
    the variable is set, else ``engine/__pycache__/jamshear-<hash>`` beside the sources."""
    base = os.environ.get(CACHE_ENV)
    root = Path(base) if base else Path(__file__).resolve().parent / "__pycache__"
    return root / f"jamshear-{source_hash()}"


def _use_cache_dir() -> None:
    from numba.core import config

    config.CACHE_DIR = str(cache_dir())


_use_cache_dir()
