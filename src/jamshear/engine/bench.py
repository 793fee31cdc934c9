"""Benchmark: ns per particle-step of the shear kernel (stress evaluated every step).

The packing is N random disks at phi, relaxed (overlaps removed by the dynamics)
for ``relax_steps`` steps at friction mu, then sheared with gamma0 = 1e-4,
omega = 1e-4 for ``steps`` steps on one thread. The first (JIT-compile) call is
excluded; the figure is the best of ``repeats`` timed calls.

:func:`pass_breakdown` times the kernel's passes one by one on the same state
(gather, geometry, contact law, scatter, kick + drift, estimate + checks), to show
where a step goes.
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from jamshear.engine.params import ContactParams
from jamshear.engine.simulation import Oscillation, Simulation
from jamshear.engine.state import State, bidisperse_diameters, box_length_for


def machine_description() -> str:
    """CPU model and core count, for quoting benchmark figures."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cpus"


def make_packing(n: int, phi: float, mu: float, seed: int = 1, relax_steps: int = 3000) -> State:
    """A dense random packing at phi: random positions, relaxed by the dynamics."""
    diam = bidisperse_diameters(n)
    box = box_length_for(diam, phi)
    rng = np.random.default_rng(seed)
    st = State.from_arrays(rng.random((n, 2)) * box, diam, box, params=ContactParams(mu=mu))
    sim = Simulation(st, max_step_displacement=1.0)
    sim.relax(T_th=1e-30, min_steps=relax_steps, max_steps=relax_steps)
    out = sim.to_state()
    return out


def run_benchmark(
    n: int = 4000,
    phi: float = 0.87,
    mu: float = 0.01,
    steps: int = 2000,
    repeats: int = 3,
    seed: int = 1,
    passes: bool = True,
) -> dict[str, float]:
    """Time the shear kernel; returns a dict with ns_per_particle_step and context
    (and, if ``passes``, the per-pass breakdown of :func:`pass_breakdown`)."""
    t0 = time.perf_counter()
    st = make_packing(n, phi, mu, seed)
    t_prep = time.perf_counter() - t0
    sim = Simulation(st)
    osc = Oscillation(1e-4, 1e-4, sim.step, sim.strain)
    out = np.empty((steps, 8))
    sim.advance(10, shear=osc, out=out)  # warm-up (compile / cache load)
    best = float("inf")
    reb0 = sim.rebuilds
    for _ in range(repeats):
        t = time.perf_counter()
        sim.advance(steps, shear=osc, out=out)
        best = min(best, time.perf_counter() - t)
    z, _, _ = sim.coordination()
    per_pass = pass_breakdown(sim) if passes else {}
    return {
        "n": n,
        "phi": phi,
        "mu": mu,
        "steps": steps,
        "ns_per_particle_step": best / (steps * n) * 1e9,
        "steps_per_s": steps / best,
        "pairs_in_list": int(sim.nbr_j.size),
        "contacts": int(np.count_nonzero(sim.inc)),
        "Z": z,
        "rebuilds_during_timing": sim.rebuilds - reb0,
        "prepare_s": t_prep,
        "machine": machine_description(),
        "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", "0") or 0),
        "passes_ns_per_particle": per_pass,
    }


def pass_breakdown(sim: Simulation, repeats: int = 200) -> dict[str, float]:
    """ns per particle of each pass of one kernel step, timed separately on copies of
    the simulation's arrays (best of 3 x ``repeats`` calls from Python, so each figure
    includes ~1 us of call overhead; at N = 4000 that is < 0.3 ns per particle)."""
    from jamshear.engine import integrator as K

    n = sim.n
    box = float(sim.sc[K.SC_BOX])
    p = sim.params
    pi, pj, ox, oy, dij, code = K.flat_pairs(
        sim.start, sim.nbr_j, sim.kx, sim.ky, sim.inc, sim.diam, box
    )
    rad = 0.5 * sim.diam
    inv_m = 1.0 / sim.mass
    inv_i = 1.0 / sim.inertia
    dt = sim.dt
    soa = [
        np.ascontiguousarray(a)
        for a in (sim.pos[:, 0], sim.pos[:, 1], sim.vel[:, 0], sim.vel[:, 1], sim.angvel)
    ]
    soa += [np.zeros(n), np.zeros(n)]
    fk_prev = np.zeros(4 * n)
    fk_prev[0::4] = sim.fprev[:, 0]
    fk_prev[1::4] = sim.fprev[:, 1]
    pk = np.empty(8 * n)
    K.pack_rows(*soa[:5], rad, sim.diam, fk_prev, inv_m, 0.5 * dt, pk)
    g, geo, fpair = K.pair_workspace(pi.shape[0])
    red = np.zeros(8)
    fk = np.zeros(4 * n)
    delta = sim.delta.copy()
    lim2 = (0.1 * sim.diam) ** 2
    fk_kick = np.zeros(4 * n)
    pk_kick = pk.copy()
    shift = float(sim.strain) * box
    cases = {
        "gather": lambda: K.gather_pairs(pk, pi, pj, ox, oy, shift, box, g),
        "geometry": lambda: K.geometry_pass(g, dij, geo),
        "contact_law": lambda: K.contact_pass(
            g,
            geo,
            delta,
            code,
            fpair,
            1e-8,
            1e-8,
            dt,
            p.k_n,
            p.k_t,
            p.eta_n,
            p.eta_t,
            p.mu,
            p.history_code,
            False,
            red,
        ),
        "scatter": lambda: (fk.fill(0.0), K.scatter_pairs(fpair, pi, pj, fk)),
        "kick_drift": lambda: K.kick_drift(
            *soa,
            fk_kick,
            inv_m,
            inv_i,
            sim.mass,
            sim.inertia,
            rad,
            pk_kick,
            dt,
            0.5 * dt,
            1e-8,
            1e-9,
            red,
        ),
        "post_kick": lambda: K.post_kick(
            soa[2], soa[3], fk_kick, inv_m, 0.5 * dt, pk_kick, soa[5], soa[6], lim2, dt
        ),
    }
    out: dict[str, float] = {}
    for name, fn in cases.items():
        fn()
        best = float("inf")
        for _ in range(3):
            t = time.perf_counter()
            for _ in range(repeats):
                fn()
            best = min(best, time.perf_counter() - t)
        out[name] = best / repeats / n * 1e9
    return out
