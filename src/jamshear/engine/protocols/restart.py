"""Restart files of a shear run: written every ``restart_every`` steps and on SIGTERM,
so that a killed run resumes bit-identically.

A restart file holds the simulation state (section-1 layout in ``/state``), the stress
series so far and the samples taken, a fingerprint of the run's input and arguments (a
restart of another run is ignored) and a checksum of everything (a corrupt or truncated
file is ignored, with a warning; the previous restart is tried next).
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
from pathlib import Path

import h5py
import numpy as np

from jamshear.engine import io
from jamshear.engine.simulation import Simulation
from jamshear.engine.state import State
from jamshear.progress import log
from jamshear.provenance import atomic_path


class _StopFlag:
    """Set by the SIGTERM handler; the shear loop checks it after every kernel chunk."""

    requested = False


STOP = _StopFlag()


def install_sigterm_handler() -> None:
    """On SIGTERM set a flag; the shear loop writes a restart and stops at the next chunk."""

    def _handler(signum: int, frame: object) -> None:  # noqa: ARG001
        STOP.requested = True

    signal.signal(signal.SIGTERM, _handler)


def run_fingerprint(state: State, args: dict) -> str:
    """sha256 of the input state's particles and the run's arguments: a restart file is
    used only by the run that wrote it."""
    h = hashlib.sha256()
    for arr in (state.position, state.velocity, state.angular_velocity, state.diameter):
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update(json.dumps(args, sort_keys=True).encode())
    return h.hexdigest()


def restart_paths(out: str | os.PathLike[str]) -> tuple[Path, Path]:
    """(latest, previous) restart files next to the output."""
    out = Path(out)
    return out.with_name(out.name + ".restart.h5"), out.with_name(out.name + ".restart.prev.h5")


def _checksum(f: h5py.File) -> str:
    """sha256 of every object, dataset and attribute of ``f`` except ``checksum`` itself."""
    h = hashlib.sha256()

    def visit(name: str, obj: h5py.Group | h5py.Dataset) -> None:
        h.update(name.encode())
        if isinstance(obj, h5py.Dataset):
            h.update(f"{obj.dtype.str}{obj.shape}".encode())
            h.update(np.ascontiguousarray(obj[()]).tobytes())
        for key in sorted(obj.attrs):  # group/dataset attributes (e.g. /state step, box)
            h.update(key.encode())
            h.update(repr(obj.attrs[key]).encode())

    f.visititems(visit)
    for key in sorted(f.attrs):
        if key != "checksum":
            h.update(key.encode())
            h.update(repr(f.attrs[key]).encode())
    return h.hexdigest()


def write_restart(
    path: Path,
    prev: Path,
    sim: Simulation,
    done: int,
    fp: str,
    sigma: np.ndarray,
    samples: dict[str, list[float]],
) -> None:
    """Write the restart file ``path`` after ``done`` shear steps (atomically), keeping the
    previous one as ``prev``: the stress series ``sigma[:done]``, the ``samples`` so far,
    the simulation state and the run fingerprint ``fp``."""
    if path.exists():
        os.replace(path, prev)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["schema"] = "jamshear.restart"
            f.attrs["schema_version"] = 1
            f.attrs["fingerprint"] = fp
            f.attrs["steps_done"] = np.int64(done)
            f.attrs["n_slide_gain"] = np.int64(sim.slide_gain)
            io.write_state_group(f.create_group("state"), sim.to_state())
            f.create_dataset("series/sigma", data=sigma[:done])
            for k, v in samples.items():
                f.create_dataset(f"samples/{k}", data=np.asarray(v, dtype=np.float64))
            f.attrs["checksum"] = _checksum(f)


def read_restart(path: Path, fp: str, quiet: bool) -> tuple | None:
    """(state, steps_done, sigma, samples) from a valid restart, else None (with a warning).

    Warnings are printed even when ``quiet``: a restart file is never dropped silently.
    """
    if not path.exists():
        return None
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("schema") != "jamshear.restart":
                raise ValueError("not a jamshear restart file")
            if f.attrs.get("checksum") != _checksum(f):
                raise ValueError("checksum mismatch (corrupt or truncated)")
            if f.attrs.get("fingerprint") != fp:
                log(
                    f"warning: {path} belongs to a different run (arguments or input differ); "
                    "ignoring it",
                )
                return None
            done = int(f.attrs["steps_done"])
            sigma = f["series/sigma"][()]
            samples = {k: list(f[f"samples/{k}"][()]) for k in f["samples"]}
        state = io.load_state(path, group="/state")
        if sigma.shape[0] != done:
            raise ValueError("series length does not match steps_done")
        return state, done, sigma, samples
    except Exception as exc:  # noqa: BLE001 - any failure means: do not use this file
        log(f"warning: ignoring restart file {path}: {exc}")
        return None
