"""jamshear's kernel and LAMMPS's granular pair styles side by side, on one packing.

    python3 docs/lammps_bench.py [N] [STEPS]     # default N = 4000, 2000 steps

Builds the packing of ``jamshear bench`` (N bidisperse disks at phi = 0.87, mu = 0.01,
relaxed by the dynamics, :func:`jamshear.engine.bench.make_packing`), then times, one
thread each, in one process and interleaved (best of 3; the machines here are noisy):

* jamshear's kernel (portable, the default), unsheared, stress every step;
* LAMMPS ``pair_style gran/hooke/history`` (k_n = k_t = 1, Coulomb 0.01) and
  ``pair_style granular`` (``hooke`` + ``linear_history`` tangential, the same
  constants), 2d (``atom_style sphere``, ``fix nve/sphere`` + ``fix enforce2d``),
  dt = 0.05, a bin neighbour list with the same skin (0.25) and the same disks.

Only the speed is compared (LAMMPS's damping is mass-scaled, jamshear's is not; the
force law agreement was checked separately). Needs the ``lammps`` Python package
(``pip install lammps``), whose library is linked against MPICH (Debian:
``apt-get install libmpich12``; if it looks for libmpi.so.12, a symbolic link to
libmpich.so.12 in a folder on LD_LIBRARY_PATH). Prints one table row per code,
ns per particle-step.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from jamshear.errors import JamshearError, script_exit


def _args(argv: list[str]) -> tuple[int, int]:
    if len(argv) > 2:
        raise JamshearError(f"expected at most 2 arguments (N, STEPS), got {len(argv)}")
    try:
        n = int(argv[0]) if argv else 4000
        steps = int(argv[1]) if len(argv) > 1 else 2000
    except ValueError as exc:
        raise JamshearError(f"N and STEPS must be integers: {exc}") from None
    if n < 64 or n % 2 or steps < 10:
        raise JamshearError(f"N = {n}, STEPS = {steps}: N must be even and >= 64, STEPS >= 10")
    return n, steps


def _lammps():
    try:
        from lammps import lammps
    except ImportError:
        raise JamshearError(
            "the lammps Python package is not installed (pip install lammps)"
        ) from None
    try:
        return lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except OSError as exc:
        raise JamshearError(f"the LAMMPS library does not load: {exc}") from None


def _data_file(path: Path, st) -> None:
    """A LAMMPS data file of the packing: 2d, atom_style sphere, area density 4/pi so
    that a disk of diameter d has jamshear's mass d^2."""
    lines = ["jamshear packing", "", f"{st.n} atoms", "1 atom types", ""]
    box = float(st.box_length)
    lines += [f"0 {box!r} xlo xhi", f"0 {box!r} ylo yhi", "-0.5 0.5 zlo zhi"]
    lines += ["", "Atoms # sphere", ""]
    rho = 4.0 / math.pi
    for i, ((x, y), d) in enumerate(zip(st.position, st.diameter, strict=True)):
        lines.append(f"{i + 1} 1 {float(d)!r} {rho!r} {float(x)!r} {float(y)!r} 0.0")
    lines += ["", "Velocities", ""]
    for i, ((vx, vy), w) in enumerate(zip(st.velocity, st.angular_velocity, strict=True)):
        lines.append(f"{i + 1} {float(vx)!r} {float(vy)!r} 0.0 0.0 0.0 {float(w)!r}")
    path.write_text("\n".join(lines) + "\n")


PAIR_STYLES = {
    "LAMMPS gran/hooke/history": (
        "pair_style gran/hooke/history 1.0 1.0 2.0 2.0 0.01 1",
        "pair_coeff * *",
    ),
    "LAMMPS granular (hooke + linear_history)": (
        "pair_style granular",
        "pair_coeff * * hooke 1.0 1.0 tangential linear_history 1.0 1.0 0.01 damping mass_velocity",
    ),
}


def _time_lammps(data: Path, style: str, coeff: str, n: int, steps: int) -> float:
    lmp = _lammps()
    lmp.commands_string(
        f"""
        units lj
        dimension 2
        atom_style sphere
        boundary p p p
        comm_modify vel yes
        read_data {data}
        {style}
        {coeff}
        neighbor 0.25 bin
        neigh_modify delay 0 every 1 check yes
        fix 1 all nve/sphere
        fix 2 all enforce2d
        timestep 0.05
        thermo 0
        run 100
        """
    )
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        lmp.command(f"run {steps} pre no post no")
        best = min(best, time.perf_counter() - t)
    lmp.close()
    return best / (steps * n) * 1e9


def _time_jamshear(st, steps: int) -> float:
    from jamshear.engine.simulation import Simulation

    sim = Simulation(st)
    out = np.empty((steps, 8))
    sim.advance(100, out=out)
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        sim.advance(steps, out=out)
        best = min(best, time.perf_counter() - t)
    return best / (steps * st.n) * 1e9


def main(argv: list[str] | None = None) -> int:
    n, steps = _args(sys.argv[1:] if argv is None else argv)
    _lammps().close()  # fail early, with one line, if LAMMPS is not usable
    from jamshear.engine.bench import machine_description, make_packing

    st = make_packing(n, 0.87, 0.01)
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "packing.data"
        _data_file(data, st)
        rows = {"jamshear (portable kernel)": []}
        rows.update({k: [] for k in PAIR_STYLES})
        for _ in range(2):  # interleaved: the machine's speed drifts
            rows["jamshear (portable kernel)"].append(_time_jamshear(st, steps))
            for name, (style, coeff) in PAIR_STYLES.items():
                rows[name].append(_time_lammps(data, style, coeff, n, steps))
    print(f"N = {n}, phi = 0.87, mu = 0.01, {steps} steps, 1 thread, {machine_description()}")
    print("| code | ns per particle-step (best) |")
    print("|---|---|")
    for name, v in rows.items():
        print(f"| {name} | {min(v):.1f} |")
    return 0


if __name__ == "__main__":
    script_exit(main, "lammps_bench.py")
