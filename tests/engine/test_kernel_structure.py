"""The kernel's performance structure keeps its physics: the specialised contact loops,
the vector passes (bit for bit their scalar forms, tails included), the chunked pair
passes, the kernel pre-load and the SciPy-free start-up.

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
    m = pairs.pi.shape[0]
    assert m <= PP.CHUNK  # one chunk: the buffers hold every pair
    PP.gather_pairs(work.pk, pairs, 0.013 * sim.box_length, sim.box_length, 0, m)
    return verlet, law._replace(history=history), pairs


def _contact(pairs, delta, law, dt, want):
    m = pairs.pi.shape[0]
    nc, ns = PP.contact_pass(pairs, delta, law, dt, 1e-4, 1e-4, want, 0, m)
    return PP.contact_sums(pairs, want, nc, ns)


@pytest.mark.parametrize("history", [HISTORY_PAPER, HISTORY_TRUNCATE])
def test_energy_flag_changes_no_force_history_or_sum(sheared: Simulation, history: int) -> None:
    """contact_pass runs a separate loop per (history rule, energy flag); the energy loop
    must give the same forces, histories, codes and sums, plus the elastic energy."""
    res = {}
    for want in (False, True):
        verlet, law, pairs = _bundles(sheared, history)
        delta = verlet.delta.copy()
        cs = _contact(pairs, delta, law, sheared.dt, want)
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
        _contact(pairs, delta, law, sheared.dt, False)
        out[h] = (delta, pairs.code.copy(), pairs.geo[2].copy(), pairs.fpair.copy())
    dp, cp, xi, fp = out[HISTORY_PAPER]
    dt_, ct, _, ft = out[HISTORY_TRUNCATE]
    assert np.array_equal(cp, ct) and np.array_equal(fp, ft)  # same forces this step
    slide = ct == 3.0
    assert np.array_equal(dp[~slide], dt_[~slide])
    law = sheared.kernel_bundles()[2]
    np.testing.assert_allclose(law.k_t * np.abs(dt_[slide]), law.mu * law.k_n * xi[slide])


def test_particle_pass_sums_its_own_terms(sheared: Simulation) -> None:
    """kick_drift: the kinetic sums are the fixed-order sums of the per-particle terms,
    the energies those of kinetic_energies on the new velocities, the estimate
    v + dt/2 F/m, and the checks flag a particle whose step is too long."""
    particles, verlet, law, stepping = sheared.kernel_bundles()
    particles = K.Particles(*(a.copy() for a in particles))
    work, _ = K.setup(particles, K.Verlet(*verlet), sheared.box_length, stepping)
    vx0, vy0 = work.vx.copy(), work.vy.copy()
    ks, err, dmax2 = QP.kick_drift(work, sheared.dt, 1e-4, 5e-6, 1.0, 2.0)
    assert err == -1 and dmax2 == np.max(work.dispx**2 + work.dispy**2)
    assert (ks.ke_old, ks.ke_rot_old) == (1.0, 2.0)
    m = work.mass
    vxn = 0.5 * (vx0 + work.vx)
    vyn = 0.5 * (vy0 + work.vy)
    assert ks.sigma_k == lane_sum(-(m * vxn * vyn))
    assert ks.virial_k == lane_sum(m * (vxn * vxn + vyn * vyn))
    assert (ks.ke, ks.ke_rot) == QP.kinetic_energies(work)
    est = work.vx + work.half * work.fk[0::4] * work.inv_m
    np.testing.assert_array_equal(work.pk[2::8], est)
    # a particle moved too far in one step is reported by index
    work.fk[4 * 5] = 1e9
    _, err, _ = QP.kick_drift(work, sheared.dt, 0.0, 0.0, 0.0, 0.0)
    assert err == 5


@pytest.fixture(scope="module")
def odd() -> Simulation:
    """A packing whose N (133) is not a multiple of 8, so that the kick has a scalar
    tail, with velocities, rotation and a tangential history (mu = 0.1, sheared)."""
    sim = Simulation(make_packing(133, 0.86, 0.1, seed=5, relax_steps=600))
    sim.run(200, shear=Oscillation(1e-2, 1e-2), record=False)
    return sim


def _work(sim: Simulation):
    particles, verlet, law, stepping = sim.kernel_bundles()
    particles = K.Particles(*(a.copy() for a in particles))
    verlet = K.Verlet(*(a.copy() for a in verlet))
    return K.setup(particles, verlet, sim.box_length, stepping)


def test_vector_kick_is_the_scalar_kick_bit_for_bit(odd: Simulation) -> None:
    """kick_drift (four particles per vector, eight lanes of sums, a scalar tail) gives
    the bits of _kick_one applied to one particle after the other, and its sums are
    lane_sum over _kinetic_terms."""
    dt, gdot, dgamma = odd.dt, 3e-4, 2e-5
    vec, _ = _work(odd)
    ref, _ = _work(odd)
    ks, err, dmax2 = QP.kick_drift(vec, dt, gdot, dgamma, 0.0, 0.0)
    terms = []
    for i in range(odd.n):
        *_, vxn, vyn = QP._kick_one(i, ref, dt, gdot, dgamma)
        terms.append(QP._kinetic_terms(i, ref, vxn, vyn))
    for name in ("x", "y", "vx", "vy", "w", "dispx", "dispy"):
        a, b = getattr(vec, name), getattr(ref, name)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name
    rows = [0, 1, 2, 3, 4, 6, 7]  # the packed rows but slot 5 (scratch)
    a, b = vec.pk.reshape(-1, 8)[:, rows], ref.pk.reshape(-1, 8)[:, rows]
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    for lane in range(3):  # fx, fy, torque (the fourth slot is scratch)
        assert np.array_equal(vec.fk[lane::4], ref.fk[lane::4]), lane
    ke, kr, sg, kv = (np.array(t) for t in zip(*terms, strict=True))
    assert (ks.ke, ks.ke_rot, ks.sigma_k, ks.virial_k) == (
        lane_sum(ke),
        lane_sum(kr),
        lane_sum(sg),
        lane_sum(kv),
    )
    assert err == -1 and dmax2 == np.max(ref.dispx**2 + ref.dispy**2)


def test_vector_gather_and_scatter_are_the_scalar_forms(odd: Simulation) -> None:
    """gather_pairs (four pairs per vector, a scalar tail, two chunks) gives the numpy
    elementwise form of the separations, velocities and geometry bit for bit, and
    scatter_pairs the sums of one pair after the other in list order."""
    work, pairs = _work(odd)
    m = pairs.pi.shape[0]
    assert m % 4 != 0 or m % 8 != 0  # a tail in at least one of the passes
    rng = np.random.default_rng(1)
    work.pk[:] += rng.normal(size=work.pk.shape) * 1e-3
    shift, box = 0.0137 * odd.box_length, odd.box_length
    pk = work.pk
    i = pairs.pi.astype(np.int64) * 8
    j = pairs.pj.astype(np.int64) * 8
    dx = pk[i] - pk[j] + pairs.ox + pairs.oy * shift
    dy = pk[i + 1] - pk[j + 1] + pairs.oy * box
    r2 = dx * dx + dy * dy
    r = np.sqrt(r2)
    inv_r = 1.0 / np.where(r2 > 0.0, r, 1.0)
    want = [
        dx,
        dy,
        pk[i + 2] - pk[j + 2],
        pk[i + 3] - pk[j + 3],
        pk[i + 6] - pk[j + 6],
        pk[i + 7] - pk[j + 7],
        pk[i + 4] + pk[j + 4],
        np.where(r2 > 0.0, dx * inv_r, 1.0),
        dy * inv_r,
        pairs.dij - r,
    ]
    fpair = rng.normal(size=(3, m))
    fpair[:, ::5] = -0.0
    fk = np.zeros_like(work.fk)
    for k0 in range(0, m, 64):  # chunks of 64 pairs (the buffers hold the whole list)
        k1 = min(k0 + 64, m)
        PP.gather_pairs(pk, pairs, shift, box, k0, k1)
        got = [pairs.g[q, : k1 - k0] for q in range(7)] + [
            pairs.geo[q, : k1 - k0] for q in range(3)
        ]
        for q, (a, b) in enumerate(zip(got, want, strict=True)):
            assert np.array_equal(a.view(np.uint64), b[k0:k1].view(np.uint64)), (q, k0)
        pairs.fpair[:, : k1 - k0] = fpair[:, k0:k1]
        PP.scatter_pairs(pairs, fk, k0, k1)
    ref = np.zeros_like(work.fk)
    for k in range(m):
        a, b = 4 * int(pairs.pi[k]), 4 * int(pairs.pj[k])
        ref[a] += fpair[0, k]
        ref[a + 1] += fpair[1, k]
        ref[a + 2] += fpair[2, k]
        ref[b] -= fpair[0, k]
        ref[b + 1] -= fpair[1, k]
        ref[b + 2] += fpair[2, k]
    assert np.array_equal(fk.view(np.uint64), ref.view(np.uint64))


def test_chunk_size_changes_no_bit(odd: Simulation) -> None:
    """The kernel's pair passes chunk by chunk: the forces, histories and sums do not
    depend on where the chunks end (one chunk, or chunks of 8 and of 36 pairs)."""
    out = []
    for chunk in (None, 8, 36):
        work, pairs = _work(odd)
        m = pairs.pi.shape[0]
        delta = odd.kernel_bundles()[1].delta.copy()
        law = odd.kernel_bundles()[2]
        shift = 0.01 * odd.box_length
        work.fk[:] = 0.0
        step = chunk or m
        nc = ns = 0
        for k0 in range(0, m, step):
            k1 = min(k0 + step, m)
            PP.gather_pairs(work.pk, pairs, shift, odd.box_length, k0, k1)
            c, s = PP.contact_pass(pairs, delta, law, odd.dt, 1e-4, 1e-4, True, k0, k1)
            nc += c
            ns += s
            PP.scatter_pairs(pairs, work.fk, k0, k1)
        cs = PP.contact_sums(pairs, True, nc, ns)
        out.append((work.fk.copy(), delta, pairs.code.copy(), cs))
    for fk, delta, code, cs in out[1:]:
        assert np.array_equal(fk, out[0][0]) and np.array_equal(delta, out[0][1])
        assert np.array_equal(code, out[0][2]) and cs == out[0][3]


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
