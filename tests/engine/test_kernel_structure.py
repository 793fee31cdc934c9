"""The kernel's performance structure keeps its physics: the specialised contact loops,
the particle passes, the kernel pre-load and the SciPy-free start-up.

Bit-identity with the code before these changes is checked end to end by the smoke
fingerprint (tests/pipeline/test_pipeline_e2e.py against docs/smoke_fingerprint.json,
made by commit f2832d2); these tests pin the invariants that make it hold.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from jamshear.engine import integrator as K
from jamshear.engine import pair_passes as PP
from jamshear.engine import particle_passes as QP
from jamshear.engine.bench import make_packing
from jamshear.engine.contact import HISTORY_PAPER, HISTORY_TRUNCATE
from jamshear.engine.lanes import lane_sum
from jamshear.engine.simulation import Oscillation, Simulation


@pytest.fixture(scope="module")
def sheared() -> Simulation:
    """A frictional packing (N = 128, phi = 0.86, mu = 0.1) after 300 shear steps, so
    that it has sticking and sliding contacts with tangential history."""
    sim = Simulation(make_packing(128, 0.86, 0.1, seed=3, relax_steps=1500))
    sim.run(300, shear=Oscillation(1e-2, 1e-2), record=False)
    return sim


def _bundles(sim: Simulation, history: int):
    particles, verlet, law, stepping = sim.kernel_bundles()
    particles = K.Particles(*(a.copy() for a in particles))
    verlet = K.Verlet(*(a.copy() for a in verlet))
    work, pairs = K.setup(particles, verlet, sim.box_length, stepping)
    PP.gather_pairs(work.pk, pairs, 0.013 * sim.box_length, sim.box_length)
    PP.geometry_pass(pairs)
    return verlet, law._replace(history=history), pairs


@pytest.mark.parametrize("history", [HISTORY_PAPER, HISTORY_TRUNCATE])
def test_energy_flag_changes_no_force_history_or_sum(sheared: Simulation, history: int) -> None:
    """contact_pass runs a separate loop per (history rule, energy flag); the energy loop
    must give the same forces, histories, codes and sums, plus the elastic energy."""
    res = {}
    for want in (False, True):
        verlet, law, pairs = _bundles(sheared, history)
        delta = verlet.delta.copy()
        cs = PP.contact_pass(pairs, delta, law, sheared.dt, 1e-4, 1e-4, want)
        res[want] = (cs, pairs.fpair.copy(), delta, pairs.code.copy(), pairs.part[2].copy())
    (c0, f0, d0, k0, _), (c1, f1, d1, k1, pu) = res[False], res[True]
    assert np.array_equal(f0, f1) and np.array_equal(d0, d1) and np.array_equal(k0, k1)
    assert (c0.sigma_c, c0.virial, c0.n_contact, c0.n_slide_gain) == (
        c1.sigma_c,
        c1.virial,
        c1.n_contact,
        c1.n_slide_gain,
    )
    assert c0.u_el == 0.0 and c1.u_el == lane_sum(pu) and c1.u_el > 0.0
    assert np.count_nonzero(k1 == 1.0) > 0 and np.count_nonzero(k1 == 3.0) > 0  # both kinds


def test_history_rules_differ_only_on_sliding_contacts(sheared: Simulation) -> None:
    """The two instances of the loop differ where they must: coulomb-truncate resets a
    sliding contact's spring to the cap (k_t |delta| = mu F_n^el), the paper rule keeps
    it; sticking and open pairs are the same under both."""
    out = {}
    for h in (HISTORY_PAPER, HISTORY_TRUNCATE):
        verlet, law, pairs = _bundles(sheared, h)
        delta = verlet.delta.copy()
        PP.contact_pass(pairs, delta, law, sheared.dt, 1e-4, 1e-4, False)
        out[h] = (delta, pairs.code.copy(), pairs.geo[2].copy(), pairs.fpair.copy())
    dp, cp, xi, fp = out[HISTORY_PAPER]
    dt_, ct, _, ft = out[HISTORY_TRUNCATE]
    assert np.array_equal(cp, ct) and np.array_equal(fp, ft)  # same forces this step
    slide = ct == 3.0
    assert np.array_equal(dp[~slide], dt_[~slide])
    law = sheared.kernel_bundles()[2]
    np.testing.assert_allclose(law.k_t * np.abs(dt_[slide]), law.mu * law.k_n * xi[slide])


def test_particle_passes_sum_their_own_terms(sheared: Simulation) -> None:
    """kick_drift + kinetic_pass + post_kick (kept as three passes: one fused loop was
    1.5x slower): the kinetic sums are the fixed-order sums of the per-particle terms,
    the energies those of kinetic_energies on the new velocities, the estimate
    v + dt/2 F/m, and the checks flag a particle whose step is too long."""
    particles, verlet, law, stepping = sheared.kernel_bundles()
    particles = K.Particles(*(a.copy() for a in particles))
    work, _ = K.setup(particles, K.Verlet(*verlet), sheared.box_length, stepping)
    QP.kick_drift(work, sheared.dt, 1e-4, 5e-6)
    ks = QP.kinetic_pass(work, 1.0, 2.0)
    err, dmax2 = QP.post_kick(work, sheared.dt)
    assert err == -1 and dmax2 == np.max(work.dispx**2 + work.dispy**2)
    assert (ks.ke_old, ks.ke_rot_old) == (1.0, 2.0)
    assert ks.sigma_k == lane_sum(work.fk[3::4].copy())
    assert ks.virial_k == lane_sum(work.pk[5::8].copy())
    m = work.mass
    np.testing.assert_array_equal(work.part[0], 0.5 * m * (work.vx * work.vx + work.vy * work.vy))
    assert (ks.ke, ks.ke_rot) == (lane_sum(work.part[0].copy()), lane_sum(work.part[1].copy()))
    est = work.vx + work.half * work.fk[0::4] * work.inv_m
    np.testing.assert_array_equal(work.pk[2::8], est)
    # a particle moved too far in one step is reported by index
    work.fk[4 * 5] = 1e9
    QP.kick_drift(work, sheared.dt, 0.0, 0.0)
    err, _ = QP.post_kick(work, sheared.dt)
    assert err == 5


def test_load_kernels_changes_nothing(sheared: Simulation) -> None:
    """The zero-step kernel call that pre-loads the kernel leaves every array as it was,
    and the run after it is the run without it."""
    a = Simulation(sheared.to_state())
    b = Simulation(sheared.to_state())
    before = {k: v.copy() for k, v in vars(b).items() if isinstance(v, np.ndarray)}
    b.load_kernels()
    for k, v in before.items():
        assert np.array_equal(getattr(b, k), v), k
    ta = a.run(50, shear=Oscillation(1e-3, 0.05))
    tb = b.run(50, shear=Oscillation(1e-3, 0.05))
    for k in ta:
        assert np.array_equal(ta[k], tb[k]), k


def test_engine_starts_without_scipy_linalg() -> None:
    """A fresh engine process loads numba's target without importing scipy.linalg (the
    BLAS probe, ~0.5 s), still runs the kernel, and can import SciPy afterwards."""
    code = (
        "import sys\n"
        "from jamshear.engine.bench import make_packing\n"
        "make_packing(32, 0.7, 0.1, relax_steps=20)\n"
        "assert 'scipy.linalg' not in sys.modules, sorted(sys.modules)\n"
        "from jamshear.engine.startup import since_process_start\n"
        "t = since_process_start()\n"
        "assert 0.0 < t < 300.0, t\n"
        "import scipy.linalg\n"
        "print('ok', scipy.linalg.norm([3.0, 4.0]))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["ok", "5.0"]
