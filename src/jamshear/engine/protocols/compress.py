"""Compression (Sec. II of the paper): phi raised in steps of dphi with the affine
rescale of Eqs. 12-13, relaxing after every step (at least ``relax_min_steps`` steps so
that the forces created by the rescale act, then until T < T_th), logging phi, P, Z, the
steps taken and the final T, and saving the state at each requested phi."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from jamshear.engine import io
from jamshear.engine.params import ParameterError, check_mu, check_phi, check_positive
from jamshear.engine.protocols.prepare import DEFAULT_RELAX_MAX_STEPS, DEFAULT_RELAX_MIN_STEPS
from jamshear.engine.simulation import Simulation
from jamshear.engine.state import State
from jamshear.errors import JamshearError
from jamshear.naming import canon
from jamshear.progress import Progress, log


def compression_grid(
    phi_init: float,
    phi_stop: float,
    dphi: float,
    fine: tuple[float, float, float] | None = None,
) -> list[float]:
    """phi_init + k dphi for k = 1.. up to phi_stop, rounded to 10 significant digits.

    ``fine = (start, stop, step)``: inside [start, stop] the steps are ``step`` instead
    (start, start + step, ..., stop, App. D's dphi = 1e-4 near the transition); the
    coarse points strictly inside the window are replaced, those outside are kept.
    """
    check_positive(dphi, "dphi")
    k_max = int(math.floor((phi_stop - phi_init) / dphi + 1e-6))
    coarse = [float(canon(phi_init + k * dphi)) for k in range(1, k_max + 1)]
    if fine is None:
        return coarse
    a, b, step = (float(x) for x in fine)
    check_positive(step, "fine step")
    if not (phi_init < a <= b):
        raise ParameterError("fine", fine, f"need phi_init = {phi_init} < START <= STOP")
    n = int(math.floor((min(b, phi_stop) - a) / step + 1e-6))
    pts = {float(canon(a + j * step)) for j in range(n + 1) if a + j * step <= phi_stop + 1e-12}
    tol = 1e-9 * max(1.0, abs(b))
    pts.update(p for p in coarse if p < a - tol or p > b + tol)
    return sorted(pts)


def parse_save_range(spec: str) -> list[float]:
    """'START:STOP:STEP' -> the list START, START+STEP, ... <= STOP (canonical floats)."""
    try:
        a, b, c = (float(x) for x in spec.split(":"))
    except ValueError:
        raise ParameterError(
            "save_range", spec, "expected START:STOP:STEP, e.g. 0.83:0.88:0.001"
        ) from None
    if not (c > 0 and b >= a):
        raise ParameterError("save_range", spec, "need STEP > 0 and STOP >= START")
    k = int(math.floor((b - a) / c + 1e-6))
    return [float(canon(a + i * c)) for i in range(k + 1)]


def compress(
    state: State,
    out: str | os.PathLike[str],
    mu: float,
    phi_stop: float,
    dphi: float,
    T_th: float = 1e-8,
    save_phis: Sequence[float] = (),
    relax_min_steps: int = DEFAULT_RELAX_MIN_STEPS,
    max_relax_steps: int = DEFAULT_RELAX_MAX_STEPS,
    attrs: dict | None = None,
    quiet: bool = False,
    fine: tuple[float, float, float] | None = None,
) -> dict[str, np.ndarray]:
    """Compress ``state`` to ``phi_stop`` in steps of ``dphi`` at friction ``mu``
    (steps of ``fine[2]`` inside ``[fine[0], fine[1]]``, see :func:`compression_grid`).

    The initial state is first re-relaxed at its own phi with the new mu (its
    tangential history reset), so every mu starts from the same configuration.
    Writes the compression file ``out`` (states at ``save_phis``, and the log).
    """
    check_mu(mu)
    check_phi(phi_stop, "phi_stop")
    check_positive(T_th, "T_th")
    phi0 = float(canon(state.phi))
    if phi_stop <= phi0:
        raise ParameterError("phi_stop", phi_stop, f"must exceed the input's phi = {phi0}")
    grid = compression_grid(phi0, phi_stop, dphi, fine)
    if not grid:
        raise ParameterError("dphi", dphi, f"must not exceed phi_stop - phi = {phi_stop - phi0:g}")
    grid_set = {canon(p): p for p in grid}
    wanted: dict[str, float] = {}
    for p in save_phis:
        key = canon(p)
        if key not in grid_set:
            raise JamshearError(
                f"save phi {p!r} is not on the compression grid {phi0} + k * {dphi:g} "
                + (f"(steps of {fine[2]:g} in {fine[0]}..{fine[1]}) " if fine else "")
                + f"(up to {grid[-1]}): choose phi values on that grid"
            )
        wanted[key] = grid_set[key]
    sim = Simulation(state)
    sim.set_mu(mu)
    sim.reset_history()
    cols: dict[str, list[float]] = {c: [] for c in io.COMPRESSION_LOG_COLUMNS}
    root = {
        **(attrs or {}),
        **{k: v for k, v in sim.params.as_dict().items()},
        "seed": int(state.seed),
        "n": int(state.n),
        "dphi": float(dphi),
        "T_th": float(T_th),
        "phi_init": phi0,
        "phi_stop": float(phi_stop),
        "relax_min_steps": int(relax_min_steps),
    }
    if fine is not None:
        root["fine"] = np.asarray(fine, dtype=float)
    prog = Progress(f"compress mu={canon(mu)}", len(grid), quiet=quiet)
    unrelaxed = 0
    with io.CompressionWriter(out, root) as writer:
        steps, ok, temp = sim.relax(T_th, relax_min_steps, max_relax_steps)
        phi_old = phi0
        for k, phi in enumerate(grid):
            sim.rescale(math.sqrt(phi_old / phi))
            phi_old = phi
            steps, ok, temp = sim.relax(T_th, relax_min_steps, max_relax_steps)
            if not ok:
                unrelaxed += 1
            obs = sim.observables()  # P at the relaxed state (probe step on a copy)
            z, zraw, _ = sim.coordination()
            cols["phi"].append(phi)
            cols["pressure"].append(obs["pressure"])
            cols["Z"].append(z if z > 0 else float("nan"))
            cols["Z_raw"].append(zraw)
            cols["relax_steps"].append(steps)
            cols["T_final"].append(temp)
            cols["n_contacts"].append(int(sim.inc.sum()))
            if canon(phi) in wanted:
                st = sim.to_state()
                writer.add_state(phi, st)
            prog.update(
                k + 1, f"phi={phi}, P={obs['pressure']:.3g}, Z={z:.3f}, relax {steps} steps"
            )
        log_cols = {
            c: np.asarray(v, dtype=np.int64 if c in ("relax_steps", "n_contacts") else np.float64)
            for c, v in cols.items()
        }
        writer.set_log(log_cols)
    prog.finish(len(grid), f"{unrelaxed} steps hit the relaxation limit")
    if unrelaxed:
        log(f"warning: {unrelaxed} compression steps did not reach T < {T_th:g}", quiet)
    return log_cols
