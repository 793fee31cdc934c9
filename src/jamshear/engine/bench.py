"""Benchmark: ns per particle-step of the shear kernel (stress evaluated every step).

The packing is N random disks at phi, relaxed (overlaps removed by the dynamics)
for ``relax_steps`` steps at friction mu, then sheared with gamma0 = 1e-4,
omega = 1e-4 for ``steps`` steps on one thread. The first (JIT-compile) call is
excluded; the figure is the best of ``repeats`` timed calls.

:func:`pass_breakdown` times the kernel's passes one by one on the same state
(gather + geometry, contact law, scatter, each over the chunks of the pair list; kick +
drift with the kinetic sums and checks; and the three pair passes together as the
kernel runs them), to show where a step goes.
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np
from numba import njit

from jamshear.engine import integrator as K
from jamshear.engine.integrator import pair_passes
from jamshear.engine.pair_passes import CHUNK, contact_pass, gather_pairs, scatter_pairs
from jamshear.engine.params import ContactParams
from jamshear.engine.particle_passes import kick_drift
from jamshear.engine.simulation import Oscillation, Simulation, fastmath_requested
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


def _startup_seconds() -> float:
    """Seconds from the start of this process until the step kernel is loaded (what a
    shear job spends before its first step: interpreter, numpy, numba, h5py, numba's
    target, the cached kernels), measured on a tiny system so that no stepping counts."""
    import jamshear.engine.io  # noqa: F401  (a shear job reads and writes HDF5)
    from jamshear.engine.startup import since_process_start

    diam = bidisperse_diameters(16)
    box = box_length_for(diam, 0.5)
    pos = np.random.default_rng(0).random((16, 2)) * box
    Simulation(State.from_arrays(pos, diam, box, params=ContactParams())).load_kernels()
    return since_process_start()


def make_packing(
    n: int,
    phi: float,
    mu: float,
    seed: int = 1,
    relax_steps: int = 3000,
    normal: str = "hooke",
    tangential: str = "constant",
) -> State:
    """A dense random packing at phi: random positions, relaxed by the dynamics under
    the contact law (``normal``, ``tangential``: the sub-models of ContactParams)."""
    diam = bidisperse_diameters(n)
    box = box_length_for(diam, phi)
    rng = np.random.default_rng(seed)
    params = ContactParams(mu=mu, normal=normal, tangential=tangential)
    st = State.from_arrays(rng.random((n, 2)) * box, diam, box, params=params)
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
    normal: str = "hooke",
    tangential: str = "constant",
) -> dict[str, float]:
    """Time the shear kernel; returns a dict with ns_per_particle_step and context
    (and, if ``passes``, the per-pass breakdown of :func:`pass_breakdown`)."""
    startup = _startup_seconds()
    t0 = time.perf_counter()
    st = make_packing(n, phi, mu, seed, normal=normal, tangential=tangential)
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
        "normal": normal,
        "tangential": tangential,
        "steps": steps,
        "ns_per_particle_step": best / (steps * n) * 1e9,
        "steps_per_s": steps / best,
        "pairs_in_list": int(sim.nbr_j.size),
        "contacts": int(np.count_nonzero(sim.inc)),
        "Z": z,
        "rebuilds_during_timing": sim.rebuilds - reb0,
        "prepare_s": t_prep,
        "startup_s": startup,
        "machine": machine_description(),
        "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", "0") or 0),
        "kernel": "fastmath (CPU-dependent)" if fastmath_requested() else "portable",
        "passes_ns_per_particle": per_pass,
        # the pair passes per list pair (the kick is per particle)
        "passes_ns_per_pair": {
            k: v * n / max(int(sim.nbr_j.size), 1) for k, v in per_pass.items() if k != "kick_drift"
        },
    }


@njit(cache=True, error_model="numpy")
def _repeat_pass(which, reps, work, pairs, delta, law, dt, shift, box, control):
    """Run one pass ``reps`` times in compiled code (no Python call per repetition):
    0 gather + geometry, 1 gather + contact law, 2 scatter, 3 kick + drift (on zeroed
    forces, so that repeating it stays finite), 4 the three pair passes as the kernel
    runs them; the pair passes chunk by chunk as in the kernel."""
    m = pairs.pi.shape[0]
    for _ in range(reps):
        if which == 3:
            work.fk[:] = 0.0
            kick_drift(work, dt, 1e-8, 1e-9, 0.0, 0.0)
        elif which == 4:
            pair_passes(work, pairs, delta, law, dt, 1e-8, 1e-8, control, shift, box)
        else:
            if which == 2:
                work.fk[:] = 0.0
            for k0 in range(0, m, CHUNK):
                k1 = min(k0 + CHUNK, m)
                if which == 2:
                    scatter_pairs(pairs, work.fk, k0, k1)
                else:
                    gather_pairs(work.pk, pairs, shift, box, k0, k1)
                    if which == 1:
                        contact_pass(pairs, delta, law, dt, 1e-8, 1e-8, False, k0, k1)


def pass_breakdown(sim: Simulation, repeats: int = 200) -> dict[str, float]:
    """ns per particle of each pass of one kernel step, timed separately on copies of
    the simulation's arrays, each repeated ``repeats`` times in compiled code
    (:func:`_repeat_pass`; best of 3): gather + geometry, the contact law (timed with
    its gather, less the gather's time), the scatter, the kick + drift with its sums
    and checks, and the pair passes together (what a step's force evaluation costs).
    The bundles come from the kernel's own setup (:func:`jamshear.engine.integrator.setup`).
    """
    n = sim.n
    box = float(sim.sc[K.SC_BOX])
    particles, verlet, law, stepping = sim.kernel_bundles()
    particles = K.Particles(*(a.copy() for a in particles))
    verlet = K.Verlet(*(a.copy() for a in verlet))
    work, pairs = K.setup(particles, verlet, box, stepping)
    shift = float(sim.strain) * box
    control = K.Control(0, 1, 0, 0.0, False)
    names = {"gather_geometry": 0, "contact_law": 1, "scatter": 2, "kick_drift": 3}
    names["pair_passes"] = 4
    out: dict[str, float] = {}
    for name, which in names.items():
        args = (work, pairs, verlet.delta, law, sim.dt, shift, box, control)
        _repeat_pass(which, 1, *args)
        best = float("inf")
        for _ in range(3):
            t = time.perf_counter()
            _repeat_pass(which, repeats, *args)
            best = min(best, time.perf_counter() - t)
        out[name] = best / repeats / n * 1e9
    out["contact_law"] -= out["gather_geometry"]
    return out
