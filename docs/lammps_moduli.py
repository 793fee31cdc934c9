"""G and G'' from jamshear and from LAMMPS's ``pair_style granular`` on one packing.

    python3 docs/lammps_moduli.py [--n 256] [--phi 0.86] [--omega 2e-3] [--periods 3]
                                  [--rows frictionless,sticking,...] [--json OUT]

The cross-check of the physics that a faster kernel could break (issue 29). LAMMPS
makes the packing (N bidisperse disks, diameters 1 and 1/1.4, placed at random at
phi = 0.5 and compressed to ``--phi`` with frictionless damped dynamics, then at rest),
and both codes shear that packing from rest: gamma(t) = gamma0 (1 - cos omega t) for
``--periods`` periods, dt = 0.05, G and G'' the mean over periods 2 ... of the Fourier
projections of the contact shear stress (:func:`jamshear.engine.moduli.moduli_of_period`,
the same function for both series). One row per regime:

* frictionless (mu = 0), sticking (mu = 1; every contact sticks at this amplitude) and
  sliding (mu = 0.01, coulomb-truncate, gamma0 large enough that contacts slide), the
  paper's harmonic law (k_n = k_t = 1, eta_n = eta_t = 1);
* hertz (F_n^el = k_n xi^(3/2)) at mu = 100, where no contact slides: at mu = 1 a few
  contacts of tiny overlap (F_n^el ~ xi^(3/2) -> 0) slide, and there the two codes'
  Coulomb caps differ (N = 256: 5-7 of 548 contacts, G'' 7-15 % apart);
* hertz + mindlin (k_t sqrt(xi)) at mu = 1. At mu = 100 the two differ by 2 % in G and
  9 % in G'' (N = 256), an open difference: LAMMPS's mindlin history does not rescale
  with the overlap as jamshear's energy-conserving one does (docs/physics.md), which
  matters where the springs grow large.

How each code is set up to be the same model, and where they cannot be:

* LAMMPS: ``atom_style sphere`` in 2d, ``fix nve/sphere disc`` (I = m d^2 / 8, as here),
  ``fix enforce2d``, area density 4/pi (m = d^2), ``pair_style granular`` with ``hooke``
  or ``hertz`` normal (its hertz is k a xi with a = sqrt(R xi): the coefficient is
  k_n / sqrt(R) per pair of types, R = R_i R_j / (R_i + R_j)), ``damping velocity``
  (eta_n v_n), ``tangential linear_history`` or ``mindlin`` (k_t / sqrt(R) likewise)
  with x_gamma_t = eta_t / eta_n. The strain is ``fix deform xy variable ... remap x``.
* jamshear runs with the half-step velocities in the dashpots (``velocity_mode = 0``),
  as LAMMPS's velocity Verlet does; the coulomb-truncate history (LAMMPS's rule);
  dt = 0.01 in both (the paper's 0.05 is unstable in LAMMPS with a tangential dashpot).
* LAMMPS caps F_t at mu |F_n| (elastic + damping), jamshear at mu F_n^el; LAMMPS resets
  a sliding spring so that spring + dashpot sit on the cap, jamshear the spring alone:
  both differ only on sliding contacts, by the dashpot force (small at these rates).
* LAMMPS's Lees-Edwards has no SLLOD. With ``remap x`` its particles are moved with
  the box but their velocities carry no streaming part, so neither the contact
  dashpots nor the tangential springs (whose history integrates the relative velocity)
  see the affine part of the motion: at mu = 1 that halves G (measured: 0.234 against
  0.497 at N = 64). Here the box drives the packing through its periodic images
  (``remap v``: an image's velocity includes the box's shear rate) and the particles
  move by their own velocities, which then contain the whole relative motion; at
  omega << the sound-crossing rate the packing follows quasi-statically, as it does
  under SLLOD, and both codes see the same relative motion at every contact (what
  SLLOD's -gdot p_y term changes is second order in the rate).
* LAMMPS sets the box tilt at the end of a step: read from the tilt it logs, the stress
  series is projected on the strain its forces actually saw.

Prints a Markdown table (the rows of docs/validation.md) and, with ``--json``, writes
the numbers. Needs ``pip install lammps mpich`` (docs/lammps_common.py).
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lammps_common import PREAMBLE_2D, open_lammps, write_data

from jamshear.cli.args import Parser
from jamshear.errors import JamshearError, script_exit

#: the time step: the paper's 0.05 is unstable in LAMMPS with a tangential dashpot
#: (velocity Verlet: at rest, a mu = 1 packing's kinetic energy grows, 2e-7 -> 1e-6 in
#: 1200 steps), stable at 0.01
DT = 0.01
K_N = K_T = ETA_N = ETA_T = 1.0
RATIO = 1.4  # diameter ratio of the bidisperse disks


@dataclass(frozen=True)
class Row:
    """One regime: its contact law and amplitude."""

    name: str
    mu: float
    history: str
    normal: str
    tangential: str
    gamma0: float


ROWS = {
    r.name: r
    for r in (
        Row("frictionless", 0.0, "coulomb-truncate", "hooke", "constant", 1e-5),
        Row("sticking", 1.0, "coulomb-truncate", "hooke", "constant", 1e-5),
        Row("sliding", 0.01, "coulomb-truncate", "hooke", "constant", 1e-3),
        Row("hertz", 100.0, "coulomb-truncate", "hertz", "constant", 1e-5),
        Row("hertz-mindlin", 1.0, "coulomb-truncate", "hertz", "mindlin", 1e-5),
    )
}


def _args(argv: list[str]):
    ap = Parser(prog="lammps_moduli.py", description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--phi", type=float, default=0.86)
    ap.add_argument("--omega", type=float, default=2e-3)
    ap.add_argument("--periods", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dt", type=float, default=DT)
    ap.add_argument("--rows", default=",".join(ROWS))
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    if a.n < 16 or a.n % 2:
        raise JamshearError(f"--n {a.n}: must be even and >= 16")
    if not 0.5 < a.phi < 0.95:
        raise JamshearError(f"--phi {a.phi}: must be in (0.5, 0.95)")
    if not 0.0 < a.omega <= 0.1:
        raise JamshearError(f"--omega {a.omega}: must be in (0, 0.1]")
    if not 0.0 < a.dt <= 0.05:
        raise JamshearError(f"--dt {a.dt}: must be in (0, 0.05]")
    if a.periods < 2:
        raise JamshearError(f"--periods {a.periods}: must be >= 2 (period 1 is dropped)")
    a.rows = [r.strip() for r in a.rows.split(",") if r.strip()]
    bad = [r for r in a.rows if r not in ROWS]
    if bad or not a.rows:
        raise JamshearError(f"--rows {','.join(bad) or '(empty)'}: choose from {', '.join(ROWS)}")
    return a


def _diameters(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Diameters (half 1, half 1/1.4) and LAMMPS types (1 large, 2 small)."""
    types = np.where(np.arange(n) < n // 2, 1, 2)
    return np.where(types == 1, 1.0, 1.0 / RATIO), types


def make_packing(
    n: int, phi: float, seed: int, dt: float = DT
) -> tuple[np.ndarray, np.ndarray, float]:
    """LAMMPS's packing: random disks at phi = 0.5 compressed to ``phi`` with
    frictionless hooke contacts and a viscous drag, then relaxed at the final box until
    the kinetic energy per disk is below 1e-20 (or 4e5 steps). Returns (positions,
    diameters, box side)."""
    diam, types = _diameters(n)
    area = float(np.sum(math.pi * diam**2 / 4))
    box0, box1 = math.sqrt(area / 0.5), math.sqrt(area / phi)
    rng = np.random.default_rng(seed)
    lmp = open_lammps()
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "init.data"
        write_data(data, rng.random((n, 2)) * box0, diam, box0, types=types)
        lmp.commands_string(
            PREAMBLE_2D
            + f"""
            atom_modify map array
            read_data {data}
            pair_style granular
            pair_coeff * * hooke {K_N} {ETA_N} tangential linear_nohistory 0.0 0.0 damping velocity
            neighbor 0.3 bin
            neigh_modify delay 0 every 1 check yes
            fix 1 all nve/sphere disc
            fix 2 all enforce2d
            fix 3 all viscous 0.1
            timestep {dt}
            thermo 0
            fix 4 all deform 1 x final 0 {box1!r} y final 0 {box1!r} remap x
            run {int(2000 / dt)}
            unfix 4
            run {int(2000 / dt)}
            unfix 3
            variable ke equal ke
            """
        )
        for _ in range(40):
            lmp.command(f"run {int(500 / dt)}")
            if lmp.extract_variable("ke") / n < 1e-20:
                break
        nlocal = lmp.extract_global("nlocal")
        x = np.array(lmp.numpy.extract_atom("x")[:nlocal, :2], dtype=np.float64)
        ids = np.array(lmp.numpy.extract_atom("id")[:nlocal], dtype=np.int64)
        ke = lmp.extract_variable("ke") / n
        lo = lmp.extract_box()[0]
        lmp.close()
    order = np.argsort(ids)
    pos = np.mod(x[order] - np.array(lo[:2]), box1)
    if not ke < 1e-12:
        raise JamshearError(f"LAMMPS's packing did not come to rest: KE per disk {ke:.3g}")
    return pos, diam, box1


def _reff(d1: float, d2: float) -> float:
    r1, r2 = d1 / 2, d2 / 2
    return r1 * r2 / (r1 + r2)


def _pair_coeffs(row: Row) -> list[str]:
    """LAMMPS pair_coeff lines for the two disk types (the hertz and mindlin
    coefficients scaled by 1 / sqrt(R) per pair of types)."""
    dl = {1: 1.0, 2: 1.0 / RATIO}
    out = []
    for a, b in ((1, 1), (1, 2), (2, 2)):
        s = 1.0 / math.sqrt(_reff(dl[a], dl[b]))
        kn = K_N * s if row.normal == "hertz" else K_N
        kt = K_T * s if row.tangential == "mindlin" else K_T
        tang = "mindlin" if row.tangential == "mindlin" else "linear_history"
        out.append(
            f"pair_coeff {a} {b} {row.normal} {kn!r} {ETA_N!r} tangential {tang} {kt!r} "
            f"{ETA_T / ETA_N!r} {row.mu!r} damping velocity"
        )
    return out


def _moduli(sigma: np.ndarray, steps: np.ndarray, gamma0: float, omega: float, dt: float):
    """(G, G'') of each full period after the first (mean), from the stress at the
    given strain steps."""
    from jamshear.engine.moduli import moduli_of_period, period_bounds

    bounds = period_bounds(int(steps[-1]) + 1, omega, dt)
    gs, gl = [], []
    for a, b in bounds[1:]:
        sel = (steps >= a) & (steps < b)
        g, g2, _, _ = moduli_of_period(sigma[sel], steps[sel], gamma0, omega, dt)
        gs.append(g)
        gl.append(g2)
    return float(np.mean(gs)), float(np.mean(gl)), len(gs)


def run_jamshear(pos, diam, box, row: Row, omega: float, periods: int, dt: float) -> dict:
    """jamshear's G, G'' and its contacts (all, sliding) at the end."""
    from jamshear.engine.moduli import steps_for_periods
    from jamshear.engine.params import ContactParams
    from jamshear.engine.simulation import Oscillation, Simulation
    from jamshear.engine.state import State

    params = ContactParams(
        k_n=K_N,
        k_t=K_T,
        eta_n=ETA_N,
        eta_t=ETA_T,
        mu=row.mu,
        history=row.history,
        normal=row.normal,
        tangential=row.tangential,
    )
    sim = Simulation(State.from_arrays(pos, diam, box, params=params, dt=dt), velocity_mode=0)
    nsteps = steps_for_periods(periods, omega, dt)
    t = time.perf_counter()
    tr = sim.run(nsteps, shear=Oscillation(row.gamma0, omega))
    wall = time.perf_counter() - t
    g, g2, m = _moduli(tr["sigma_contact"], np.arange(nsteps), row.gamma0, omega, dt)
    inc = sim.inc
    return {
        "G": g,
        "G_loss": g2,
        "periods_measured": m,
        "contacts": int(np.count_nonzero(inc)),
        "sliding": int(np.count_nonzero(inc == 3)),
        "wall_s": wall,
    }


def run_lammps(pos, diam, box, row: Row, omega: float, periods: int, dt: float) -> dict:
    """LAMMPS's G, G'' on the same packing from rest (the stress of each step projected
    on the strain its forces saw, read from the tilt it logs)."""
    from jamshear.engine.moduli import steps_for_periods

    _, types = _diameters(len(diam))
    nsteps = steps_for_periods(periods, omega, dt)
    lmp = open_lammps()
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "packing.data"
        out = Path(tmp) / "stress.txt"
        write_data(data, pos, diam, box, types=types)
        lmp.commands_string(
            "\n".join(
                [
                    PREAMBLE_2D,
                    f"read_data {data}",
                    "pair_style granular",
                    *_pair_coeffs(row),
                    "neighbor 0.3 bin",
                    "neigh_modify delay 0 every 1 check yes",
                    "fix 1 all nve/sphere disc",
                    "fix 2 all enforce2d",
                    f"timestep {dt}",
                    "thermo 0",
                    "compute pv all pressure NULL virial",
                    "variable t equal elaplong*dt",
                    f"variable tilt equal {box!r}*{row.gamma0!r}*(1-cos({omega!r}*v_t))",
                    f"variable rate equal {box!r}*{row.gamma0!r}*{omega!r}*sin({omega!r}*v_t)",
                    "variable gam equal xy/lx",
                    f"fix 4 all ave/time 1 1 1 c_pv[4] v_gam file {out} format ' %.17g'",
                    "fix 3 all deform 1 xy variable v_tilt v_rate remap v",
                ]
            )
        )
        t = time.perf_counter()
        lmp.command(f"run {nsteps}")
        wall = time.perf_counter() - t
        lmp.close()
        tab = np.loadtxt(out, comments="#")
    step, pxy, gam = tab[:, 0].astype(np.int64), tab[:, 1], tab[:, 2]
    # the strain its forces saw: the tilt logged at the end of step n is the strain of
    # step n or n - 1 (which of the two, read from the log)
    want = row.gamma0 * (1 - np.cos(omega * step * dt))
    lag = int(np.argmin([np.max(np.abs(gam - np.roll(want, s))) for s in (0, 1)]))
    g, g2, m = _moduli(-pxy, step - lag, row.gamma0, omega, dt)
    return {"G": g, "G_loss": g2, "periods_measured": m, "tilt_lag_steps": lag, "wall_s": wall}


def main(argv: list[str] | None = None) -> int:
    a = _args(sys.argv[1:] if argv is None else argv)
    open_lammps().close()  # fail early, with one line, if LAMMPS is not usable
    from jamshear.engine.bench import machine_description

    t0 = time.perf_counter()
    pos, diam, box = make_packing(a.n, a.phi, a.seed, a.dt)
    print(
        f"packing: LAMMPS, N = {a.n}, phi = {a.phi}, seed {a.seed} "
        f"({time.perf_counter() - t0:.0f} s); omega = {a.omega}, {a.periods} periods, "
        f"dt = {a.dt}; {machine_description()}",
        flush=True,
    )
    print(
        "| regime | mu | gamma0 | contacts (sliding) | G jamshear | G LAMMPS | dG | "
        "G'' jamshear | G'' LAMMPS | dG'' |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    res = {"n": a.n, "phi": a.phi, "omega": a.omega, "periods": a.periods, "dt": a.dt, "rows": {}}
    for name in a.rows:
        row = ROWS[name]
        j = run_jamshear(pos, diam, box, row, a.omega, a.periods, a.dt)
        lmp = run_lammps(pos, diam, box, row, a.omega, a.periods, a.dt)
        dg = lmp["G"] / j["G"] - 1
        dgl = lmp["G_loss"] / j["G_loss"] - 1
        res["rows"][name] = {
            "row": row.__dict__,
            "jamshear": j,
            "lammps": lmp,
            "rel_diff_G": dg,
            "rel_diff_G_loss": dgl,
        }
        print(
            f"| {name} ({row.normal} + {row.tangential}) | {row.mu:g} | {row.gamma0:g} | "
            f"{j['contacts']} ({j['sliding']}) | {j['G']:.5g} | {lmp['G']:.5g} | "
            f"{100 * dg:+.2f} % | {j['G_loss']:.5g} | {lmp['G_loss']:.5g} | "
            f"{100 * dgl:+.2f} % |",
            flush=True,
        )
    if a.json:
        a.json.write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    script_exit(main, "lammps_moduli.py")
