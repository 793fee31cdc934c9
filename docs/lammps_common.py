"""What docs/lammps_bench.py and docs/lammps_moduli.py share: loading LAMMPS and
writing a jamshear packing as a LAMMPS data file.

The ``lammps`` wheel (``pip install lammps``) links against MPICH's ``libmpi.so.12``;
``pip install mpich`` puts that library in ``<prefix>/lib``, which the dynamic loader
does not search, so :func:`open_lammps` loads it first (where it is there) by its path.
"""

from __future__ import annotations

import ctypes
import math
import sys
from pathlib import Path

from jamshear.errors import JamshearError

#: area density of the disks: a disk of diameter d has jamshear's mass d^2
RHO_2D = 4.0 / math.pi
#: the start of every LAMMPS input here: 2d disks (atom_style sphere), periodic, the
#: ghost atoms' velocities communicated (the granular dashpots read them)
PREAMBLE_2D = """units lj
dimension 2
atom_style sphere
boundary p p p
comm_modify vel yes
"""


def _preload_mpi() -> None:
    for prefix in {sys.prefix, sys.base_prefix}:
        lib = Path(prefix) / "lib" / "libmpi.so.12"
        if lib.is_file():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            return


def open_lammps():
    """A LAMMPS instance with no log or screen output, or one clear error."""
    try:
        from lammps import lammps
    except ImportError:
        raise JamshearError(
            "the lammps Python package is not installed (pip install lammps mpich)"
        ) from None
    _preload_mpi()
    try:
        return lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except OSError as exc:
        raise JamshearError(
            f"the LAMMPS library does not load: {exc} (pip install mpich provides libmpi.so.12)"
        ) from None


def write_data(path: Path, pos, diam, box: float, vel=None, angvel=None, types=None) -> None:
    """A LAMMPS data file of disks: 2d, atom_style sphere, area density 4/pi, a
    triclinic box with zero tilt; ``types`` (1-based, default all 1) per disk."""
    n = len(diam)
    ntypes = int(max(types)) if types is not None else 1
    lines = ["jamshear packing", "", f"{n} atoms", f"{ntypes} atom types", ""]
    lines += [f"0 {box!r} xlo xhi", f"0 {box!r} ylo yhi", "-0.5 0.5 zlo zhi", "0 0 0 xy xz yz"]
    lines += ["", "Atoms # sphere", ""]
    for i in range(n):
        t = int(types[i]) if types is not None else 1
        x, y = float(pos[i][0]), float(pos[i][1])
        lines.append(f"{i + 1} {t} {float(diam[i])!r} {RHO_2D!r} {x!r} {y!r} 0.0")
    if vel is not None:
        lines += ["", "Velocities", ""]
        for i in range(n):
            w = float(angvel[i]) if angvel is not None else 0.0
            vx, vy = float(vel[i][0]), float(vel[i][1])
            lines.append(f"{i + 1} {vx!r} {vy!r} 0.0 0.0 0.0 {w!r}")
    path.write_text("\n".join(lines) + "\n")
