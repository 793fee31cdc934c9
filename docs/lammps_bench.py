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
and MPICH's library (``pip install lammps mpich``; see docs/lammps_common.py). Prints
one table row per code, ns per particle-step.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from lammps_common import PREAMBLE_2D, open_lammps, write_data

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
    lmp = open_lammps()
    lmp.commands_string(
        PREAMBLE_2D
        + f"""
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
    open_lammps().close()  # fail early, with one line, if LAMMPS is not usable
    from jamshear.engine.bench import machine_description, make_packing

    st = make_packing(n, 0.87, 0.01)
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "packing.data"
        write_data(
            data, st.position, st.diameter, float(st.box_length), st.velocity, st.angular_velocity
        )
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
