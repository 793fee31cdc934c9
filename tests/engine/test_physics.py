"""Physics tests of the engine: analytic results, conservation laws, invariances.

Tolerances are stated next to each assertion with the reason for them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jamshear.engine import io
from jamshear.engine.contact import HISTORY_PAPER, HISTORY_TRUNCATE, contact_force
from jamshear.engine.moduli import moduli_per_period, run_moduli
from jamshear.engine.params import ContactParams
from jamshear.engine.protocols import compress, prepare, shear
from jamshear.engine.simulation import Oscillation, Simulation
from jamshear.engine.state import State, bidisperse_diameters, box_length_for
from jamshear.errors import BlowUpError


# ----------------------------------------------------------------------------- helpers
def two_disks(dt: float, v0: float = 0.01, velocity_mode: int = 2) -> tuple[float, float]:
    """Head-on collision of two large disks; returns (restitution, contact time)."""
    box = 10.0
    pos = np.array([[4.0, 5.0], [5.0 + 6 * v0 * dt, 5.0]])
    vel = np.array([[v0, 0.0], [-v0, 0.0]])
    st = State.from_arrays(pos, np.array([1.0, 1.0]), box, velocity=vel, dt=dt)
    sim = Simulation(st, velocity_mode=velocity_mode)
    trace = sim.run(int(round(20.0 / dt)))
    e = -(sim.vel[0, 0] - sim.vel[1, 0]) / (2 * v0)
    t_contact = float(trace["n_contact"].sum()) * dt
    return float(e), t_contact


@pytest.fixture(scope="module")
def dense_state(tmp_path_factory) -> State:
    """N = 64 frictional packing (mu = 0.01) compressed to phi = 0.87 from a seed."""
    init, _ = prepare(64, 0.75, 3, ContactParams(mu=0.01), quiet=True)
    out = tmp_path_factory.mktemp("dense") / "comp.h5"
    compress(init, out, 0.01, 0.87, 0.002, save_phis=[0.87], quiet=True)
    return io.load_state(out, phi=0.87)


# ----------------------------------------------------------------------------- contact law
def test_restitution_converges_to_exp_minus_pi():
    e_exact = math.exp(-math.pi)
    e, tc = two_disks(0.002)
    # acceptance: within 0.5 % at dt = 0.002 (second-order dashpot velocity estimate)
    assert abs(e / e_exact - 1) < 5e-3
    # contact time pi tau for k = 1, reduced mass 1/2, eta = 1 (omega_d = 1): within 1 %
    assert abs(tc / math.pi - 1) < 1e-2
    # convergence: the error shrinks as dt -> 0
    e_mid, _ = two_disks(0.01)
    assert abs(e - e_exact) < abs(e_mid - e_exact)


def test_restitution_at_paper_dt_is_reported():
    """At dt = 0.05 both dashpot velocity estimates deviate by under 10 % (README numbers)."""
    e_ext, _ = two_disks(0.05, velocity_mode=2)
    e_half, _ = two_disks(0.05, velocity_mode=0)
    e_exact = math.exp(-math.pi)
    assert abs(e_ext / e_exact - 1) < 0.10
    assert abs(e_half / e_exact - 1) < 0.10
    # the half-step (plain leapfrog) estimate converges only to first order
    e_half_fine, _ = two_disks(0.002, velocity_mode=0)
    assert abs(e_half_fine / e_exact - 1) > abs(two_disks(0.002)[0] / e_exact - 1)


def _pair(delta, vt=0.0, xi=0.1, mu=0.5, history=HISTORY_PAPER, k_t=1.0, eta_t=1.0):
    # i above j, n = (0, 1), t = (-1, 0); relative tangential velocity vt along t
    dy = 1.0 - xi
    return contact_force(
        0.0, dy, -vt, 0.0, 0.0, 0.0, 1.0, 1.0, delta, 1.0, k_t, 1.0, eta_t, mu, history
    )


def test_stick_force_is_spring():
    touching, fx, fy, ti, tj, dnew, xi, pw, sliding = _pair(delta=0.02, mu=0.5)
    assert touching and not sliding
    # F_t = -k_t delta along t = (-1, 0): fx = +k_t delta
    assert fx == pytest.approx(0.02, rel=1e-14)
    assert fy == pytest.approx(0.1, rel=1e-14)  # k_n xi, no normal velocity
    assert dnew == pytest.approx(0.02)  # v_t = 0: history unchanged
    assert ti == pytest.approx(-0.5 * fx * -1.0)  # -(d/2) F_t . t with F_t . t = -k_t delta


def test_slide_force_is_coulomb_cap():
    for history in (HISTORY_PAPER, HISTORY_TRUNCATE):
        touching, fx, fy, ti, tj, dnew, xi, pw, sliding = _pair(delta=0.2, mu=0.5, history=history)
        assert sliding
        assert abs(fx) == pytest.approx(0.5 * 0.1, rel=1e-14)  # mu F_n^el, dashpot excluded
        if history == HISTORY_PAPER:
            assert dnew == 0.2  # frozen while sliding (Eq. 7)
        else:
            assert abs(dnew) == pytest.approx(0.05)  # k_t |delta| = mu F_n^el


def test_open_contact_resets_history():
    touching, fx, fy, *_rest = contact_force(
        0.0, 1.2, 0, 0, 0, 0, 1.0, 1.0, 0.3, 1, 1, 1, 1, 0.5, 0
    )
    assert not touching and fx == 0.0 and fy == 0.0 and _rest[2] == 0.0 and _rest[3] < 0


@pytest.mark.parametrize("history", [HISTORY_PAPER, HISTORY_TRUNCATE])
def test_closed_tangential_loop_dissipates(history):
    """Drive v_t around a closed loop at constant normal load: the work on the contact is >= 0."""
    dt = 0.05
    delta = 0.0
    work = 0.0  # work done by the external drive = -sum F_t v_t dt
    n_slide = 0
    for step in range(4000):
        vt = 0.01 * math.sin(2 * math.pi * (step + 0.5) / 1000)
        touching, fx, fy, ti, tj, delta, xi, pw, sliding = _pair(
            delta, vt=vt, mu=0.3, history=history
        )
        ft_along_t = -fx  # t = (-1, 0)
        work -= ft_along_t * vt * dt
        n_slide += sliding
        if not sliding:  # Eq. 7: the history integrates only while sticking
            delta += vt * dt
    assert n_slide > 0  # the loop reaches the Coulomb cap (amplitude 0.016 > mu F / k_t = 0.03?)
    assert work > 0.0


# ----------------------------------------------------------------------------- conservation
def _elastic_packing(dt: float, params: ContactParams | None = None) -> Simulation:
    diam = bidisperse_diameters(128)
    box = box_length_for(diam, 0.88)
    rng = np.random.default_rng(7)
    st = State.from_arrays(rng.random((128, 2)) * box, diam, box, dt=0.05)
    relax = Simulation(st, max_step_displacement=1.0)
    relax.relax(1e-30, 4000, 4000)  # damped: remove the big overlaps of random placement
    st = relax.to_state()
    st.params = params or ContactParams(eta_n=0.0, eta_t=0.0, mu=0.0)
    st.dt = dt
    st.neighbours.tangential_displacement[:] = 0.0
    st.velocity = np.random.default_rng(8).normal(scale=2e-3, size=(128, 2))
    st.force_prev[:] = 0.0
    return Simulation(st)


def _energy_error(dt: float, t_total: float) -> tuple[float, np.ndarray]:
    sim = _elastic_packing(dt)
    tr = sim.run(int(round(t_total / dt)))
    e = tr["U"] + tr["KE"] + tr["KE_rot"]
    return float(np.max(np.abs(e - e[0])) / e[0]), e


def test_energy_conserved_second_order():
    err1, e1 = _energy_error(0.05, 500.0)  # 1e4 steps
    err2, _ = _energy_error(0.025, 500.0)
    assert err1 < 1e-2  # acceptance: below 1 % at dt = 0.05
    # leapfrog is second order: halving dt cuts the error ~4x (3..5 allows for the
    # finite-dt discreteness of contact events)
    assert 3.0 < err1 / err2 < 5.5
    # no drift: the mean of the last tenth equals the mean of the first tenth within the
    # oscillation amplitude / 10
    n = e1.size // 10
    assert abs(e1[-n:].mean() - e1[:n].mean()) < 0.1 * err1 * e1[0]


def test_energy_conserved_with_tangential_springs():
    """All contacts sticking (mu large), no dashpots: rotation + tangential springs conserve E.

    Checks the torque sign (Eq. 8) against v_t (Eq. 6) and the leapfrog update of the
    history (updating it with the velocity at t_n instead pumps energy in without
    bound). Small velocities keep the contact network fixed: a contact that opens
    discards its spring energy k_t delta^2 / 2 (history reset, a property of the model,
    not an integration error), which would mask the dt^2 scaling.
    """
    diam = bidisperse_diameters(128)
    box = box_length_for(diam, 0.88)
    st = State.from_arrays(np.random.default_rng(7).random((128, 2)) * box, diam, box)
    relax = Simulation(st, max_step_displacement=1.0)
    relax.relax(1e-30, 40_000, 40_000)  # damped, frictionless: a stable contact network
    base = relax.to_state()
    errs = []
    for dt in (0.05, 0.025):
        s2 = base.copy()
        s2.params = ContactParams(eta_n=0.0, eta_t=0.0, mu=100.0)
        s2.dt = dt
        s2.neighbours.tangential_displacement[:] = 0.0
        s2.velocity = np.random.default_rng(8).normal(scale=1e-5, size=(128, 2))
        s2.force_prev[:] = 0.0
        tr = Simulation(s2).run(int(round(500.0 / dt)))
        e = tr["U"] + tr["KE"] + tr["KE_rot"]
        assert np.ptp(tr["n_contact"]) == 0  # the network did not change
        assert tr["KE_rot"].mean() > 0.1 * tr["KE"].mean()  # rotations really take part
        errs.append(float(np.max(np.abs(e - e[0])) / tr["KE"][0]))
    assert errs[0] < 1e-2  # 1 % of the kinetic energy (0.6 % measured)
    assert 3.5 < errs[0] / errs[1] < 4.5  # second order (4.00 measured)


def test_momentum_conserved_to_roundoff(dense_state):
    st = dense_state.copy()
    st.velocity = np.random.default_rng(1).normal(scale=1e-3, size=st.velocity.shape)
    sim = Simulation(st)
    p0 = (sim.mass[:, None] * sim.vel).sum(axis=0)
    sim.run(3000, record=False)
    p1 = (sim.mass[:, None] * sim.vel).sum(axis=0)
    scale = np.abs(sim.mass[:, None] * sim.vel).sum()
    # pairwise forces cancel exactly; only summation round-off remains
    assert np.all(np.abs(p1 - p0) < 1e-13 * max(scale, 1e-3))


# ----------------------------------------------------------------------------- Lees-Edwards
def test_affine_shear_without_contacts_gives_zero_contact_stress():
    rng = np.random.default_rng(2)
    n = 16
    box = 20.0
    # a grid of well-separated disks: no contact at any strain of the run
    g = np.arange(4) * 5.0 + 1.0
    pos = np.array([(x, y) for x in g for y in g]) + rng.random((n, 2)) * 0.1
    st = State.from_arrays(pos, np.ones(n), box)
    sim = Simulation(st)
    tr = sim.run(4000, shear=Oscillation(gamma0=0.05, omega=2 * math.pi / 4000 / 0.05))
    assert np.all(tr["sigma_contact"] == 0.0)
    assert np.all(tr["n_contact"] == 0)
    # SLLOD: peculiar velocities stay zero, particles follow the affine flow
    assert np.max(np.abs(sim.vel)) < 1e-12


@pytest.mark.parametrize("strain", [0.0, 0.13, 0.5, 0.77, 1.0, -0.31])
def test_pair_across_boundary_feels_interior_force(strain):
    box = 8.0
    sep = np.array([0.37, 0.81])  # |sep| = 0.89 < 1: overlapping large disks
    # interior reference
    ref = State.from_arrays(
        np.array([[4.0, 4.0], [4.0, 4.0] - sep]),
        np.ones(2),
        box,
        params=ContactParams(mu=0.3),
        strain=strain,
    )
    sim_ref = Simulation(ref)
    sim_ref.run(1, record=False)
    # across the y boundary: i near y = 0, j's image below it sits at (x_j - s, y_j - L)
    s = strain * box
    xi, yi = 2.5, 0.3
    xj = (xi - sep[0] + s) % box
    yj = yi - sep[1] + box
    st = State.from_arrays(
        np.array([[xi, yi], [xj, yj]]), np.ones(2), box, params=ContactParams(mu=0.3), strain=strain
    )
    sim = Simulation(st)
    sim.run(1, record=False)
    np.testing.assert_allclose(sim.fprev, sim_ref.fprev, rtol=1e-12, atol=1e-14)
    assert np.any(sim.fprev != 0.0)


def test_boundary_pair_under_shear_flow_matches_interior():
    """With gdot != 0 the image across y moves with the box: same dashpot force."""
    box = 8.0
    sep = np.array([0.2, 0.9])
    osc = dict(gamma0=0.1, omega=0.3)
    ref = State.from_arrays(np.array([[4.0, 4.0], [4.0, 4.0] - sep]), np.ones(2), box)
    st = State.from_arrays(
        np.array([[2.0, 0.2], [2.0 - sep[0], 0.2 - sep[1] + box]]), np.ones(2), box
    )
    a, b = Simulation(ref), Simulation(st)
    ta = a.run(40, shear=Oscillation(**osc))
    tb = b.run(40, shear=Oscillation(**osc))
    np.testing.assert_allclose(tb["sigma_contact"], ta["sigma_contact"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(b.fprev, a.fprev, rtol=1e-9, atol=1e-15)


# ----------------------------------------------------------------------------- restarts
def test_restart_mid_run_is_bit_identical(dense_state, tmp_path):
    osc = Oscillation(
        gamma0=1e-3, omega=1e-2, step0=dense_state.step, gamma_base=dense_state.strain
    )
    a = Simulation(dense_state)
    ta = a.run(3000, shear=osc)
    b = Simulation(dense_state)
    tb1 = b.run(1700, shear=osc)
    io.save_state(tmp_path / "mid.h5", b.to_state())
    c = Simulation(io.load_state(tmp_path / "mid.h5"))
    tb2 = c.run(1300, shear=osc)
    assert np.array_equal(a.pos, c.pos)
    assert np.array_equal(a.vel, c.vel)
    assert np.array_equal(a.delta, c.delta)
    assert np.array_equal(ta["sigma"], np.concatenate([tb1["sigma"], tb2["sigma"]]))


def test_run_cut_into_calls_is_bit_identical(dense_state):
    """A run split into calls of odd lengths (each call re-packs the kernel's rows from
    the saved velocities and forces) equals one call, bit for bit, under shear."""
    osc = Oscillation(gamma0=0.2, omega=0.05, step0=dense_state.step, gamma_base=dense_state.strain)
    a = Simulation(dense_state)
    ta = a.run(2000, shear=osc)
    b = Simulation(dense_state)
    parts = [b.run(k, shear=osc) for k in (1, 333, 17, 649, 1000)]
    assert a.rebuilds > 0  # the split also crosses neighbour-list rebuilds
    for name in ("pos", "vel", "angvel", "delta", "fprev", "tprev"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for col in ("sigma", "pressure", "T"):
        assert np.array_equal(ta[col], np.concatenate([p[col] for p in parts])), col


def test_history_carried_across_rebuilds(dense_state):
    """Forcing list rebuilds (tiny skin) must not change the dynamics beyond round-off."""
    osc = Oscillation(
        gamma0=2e-2, omega=1e-2, step0=dense_state.step, gamma_base=dense_state.strain
    )
    st = dense_state.copy()
    st.neighbours = None
    st.attrs["_contacts"] = (
        dense_state.neighbours.pairs[dense_state.neighbours.in_contact.astype(bool)],
        dense_state.neighbours.tangential_displacement[
            dense_state.neighbours.in_contact.astype(bool)
        ],
    )
    big = Simulation(st, skin=0.9)
    small = Simulation(st, skin=0.02)
    tr_big = big.run(4000, shear=osc)
    tr_small = small.run(4000, shear=osc)
    assert small.rebuilds >= 10 and big.rebuilds <= 2
    assert np.count_nonzero(small.delta) > 0
    # same contacts in the same (i, j) order: only wrapping round-off differs
    np.testing.assert_allclose(tr_small["sigma"], tr_big["sigma"], rtol=1e-7, atol=1e-12)
    # and losing the history would be visible: reset it and the stress departs
    lost = Simulation(st, skin=0.9)
    lost.reset_history()
    tr_lost = lost.run(4000, shear=osc)
    assert np.max(np.abs(tr_lost["sigma"] - tr_big["sigma"])) > 1e3 * np.max(
        np.abs(tr_small["sigma"] - tr_big["sigma"]) + 1e-18
    )


def test_blow_up_names_step_and_particle(dense_state):
    st = dense_state.copy()
    st.velocity[0] = [50.0, 0.0]  # 2.5 diameters per step
    sim = Simulation(st)
    step0 = sim.step
    # particle 0 is the lowest index, so it is the one reported even if the kick spreads
    with pytest.raises(BlowUpError, match=rf"step {step0}: particle 0 "):
        sim.run(10)


def test_nan_velocity_is_a_blow_up(dense_state):
    sim = Simulation(dense_state)
    sim.vel[0, 1] = np.nan
    with pytest.raises(BlowUpError, match="particle 0 .*not finite"):
        sim.run(3)


# ----------------------------------------------------------------------------- moduli
def test_moduli_of_kelvin_voigt_signal():
    """sigma = s0 + G gamma + eta gdot gives back G and G'' = eta omega (Eqs. 14, A1)."""
    dt, omega, gamma0 = 0.05, 2e-2, 1e-7
    n = int(math.ceil(2 * 2 * math.pi / (omega * dt)))
    t = np.arange(n) * dt
    sigma = (
        3e-3 + 0.27 * gamma0 * (1 - np.cos(omega * t)) + 1.5 * gamma0 * omega * np.sin(omega * t)
    )
    m = moduli_per_period(sigma, gamma0, omega, dt)
    # the constant s0 / gamma0 = 3e4 must not leak (least-squares Fourier coefficient)
    np.testing.assert_allclose(m["G_storage"], 0.27, rtol=1e-6)
    np.testing.assert_allclose(m["G_loss"], 1.5 * omega, rtol=1e-6)


def test_moduli_ignore_a_linear_stress_drift():
    """A slow relaxation s t on top of the Kelvin-Voigt stress leaves G and G'' unchanged:
    the drift column of the fit takes it (without it G'' would be off by -2 s / (w gamma0),
    here -2e-9 / (2e-2 * 1e-7) = -1, 33 times G'' = 0.03)."""
    dt, omega, gamma0, s = 0.05, 2e-2, 1e-7, 1e-9
    n = int(math.ceil(3 * 2 * math.pi / (omega * dt)))
    t = np.arange(n) * dt
    sigma = (
        3e-3
        + 0.27 * gamma0 * (1 - np.cos(omega * t))
        + 1.5 * gamma0 * omega * np.sin(omega * t)
        + s * t
    )
    m = moduli_per_period(sigma, gamma0, omega, dt)
    np.testing.assert_allclose(m["G_storage"], 0.27, rtol=1e-6)
    np.testing.assert_allclose(m["G_loss"], 1.5 * omega, rtol=1e-6)
    # and the residual is ~0, so the block noise estimate says so
    assert np.all(m["G_storage_noise"] < 1e-6 * 0.27)


def test_run_moduli_mean_and_the_larger_of_block_and_spread():
    """The run's G is the mean over the measured periods; its noise the larger of the
    block estimate sqrt(sum n_p^2) / M and the standard error std(G_p) / sqrt(M)."""
    mod = {
        "period": np.arange(1, 6),
        "G_storage": np.array([9.0, 1.0, 1.2, 0.8, 1.0]),  # period 1: the transient
        "G_loss": np.array([5.0, 0.1, 0.1, 0.1, 0.1]),
        "G_storage_noise": np.full(5, 0.01),
        "G_loss_noise": np.full(5, 0.04),
    }
    r = run_moduli(mod, 2)
    assert r["n_measured_periods"] == 4
    assert r["G_storage"] == pytest.approx(1.0, rel=1e-15)
    assert r["G_storage_noise_block"] == pytest.approx(0.01 * 2 / 4)
    spread = np.std([1.0, 1.2, 0.8, 1.0], ddof=1) / 2
    assert r["G_storage_spread"] == pytest.approx(spread)
    assert r["G_storage_noise"] == pytest.approx(spread)  # the periods scatter more
    # G'' is the same in every period: the block estimate (0.02) is the larger one
    assert r["G_loss_spread"] == 0.0
    assert r["G_loss_noise"] == pytest.approx(0.04 * 2 / 4)
    one = run_moduli(mod, 5)  # one measured period: no spread, the block estimate
    assert math.isnan(one["G_storage_spread"]) and one["G_storage_noise"] == 0.01


@pytest.fixture(scope="module")
def dense_state_mu1(tmp_path_factory) -> State:
    """N = 64 packing at mu = 1 (App. A's friction), phi = 0.87."""
    init, _ = prepare(64, 0.75, 3, ContactParams(mu=1.0), quiet=True)
    out = tmp_path_factory.mktemp("dense1") / "comp.h5"
    compress(init, out, 1.0, 0.87, 0.002, save_phis=[0.87], quiet=True)
    return io.load_state(out, phi=0.87)


def test_kelvin_voigt_dense_packing(dense_state_mu1, tmp_path):
    """App. A (mu = 1): G independent of omega, G'' proportional to omega, at small gamma0.

    (At mu = 0.01 weak contacts slide even at gamma0 = 1e-5 and add a rate-independent
    frictional loss to G'', so App. A's mu = 1 is the clean Kelvin-Voigt case.)
    """
    dense_state = dense_state_mu1
    res = {}
    for omega in (1e-2, 3e-3, 1e-3):
        # a quieter start (T_start, PHYSICS.md practical notes): the compression state is
        # relaxed only to T < 1e-8 and still creeps; 40000 more steps settle it
        res[omega] = shear(
            dense_state,
            tmp_path / f"w{omega}.h5",
            1e-5,
            omega,
            periods=2,
            samples_per_period=20,
            T_start=1e-13,
            T_start_max_steps=40_000,
            quiet=True,
        )
    gs = np.array([res[w]["G_storage"] for w in res])
    noise = np.array([res[w]["G_storage_noise"] for w in res])
    assert np.all(gs > 0.05)  # a dense jammed packing is a solid (sign of Eq. 15)
    # G flat in omega within 3 noise estimates plus 5 %
    assert np.ptp(gs) < 3 * noise.max() + 0.05 * gs.mean()
    gl = np.array([res[w]["G_loss"] for w in res])
    w = np.array(list(res))
    slope = np.polyfit(np.log(w), np.log(gl), 1)[0]
    assert slope == pytest.approx(1.0, abs=0.15)
