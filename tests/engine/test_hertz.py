"""The non-harmonic contact laws (issue 19): Hertz normal force, Mindlin tangential stiffness.

Physics: the Hertzian contact time against its closed form (the constant checked by
quadrature), energy conservation with the dashpots off (second order in dt, for both
sub-models), the static force law, the energy balance of closed tangential loops under
mindlin's history rule, and the restart bit-identity of runs under the new laws. Records:
the law is in the state and run files (absent = the paper's law), and a command asking
for another law than its input state's is refused with one line and no file.
Tolerances are stated next to each assertion with the reason for them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from jamshear.engine import io
from jamshear.engine.contact import (
    HISTORY_PAPER,
    HISTORY_TRUNCATE,
    NORMAL_HERTZ,
    NORMAL_HOOKE,
    TANGENTIAL_CONSTANT,
    TANGENTIAL_MINDLIN,
    contact_force,
    mindlin_increment,
)
from jamshear.engine.params import ContactParams, ParameterError
from jamshear.engine.simulation import Oscillation, Simulation
from jamshear.engine.state import State, bidisperse_diameters, box_length_for
from jamshear.errors import SchemaError

Main = Callable[[Sequence[object], Path], tuple[int, str, str]]
HERTZ_MINDLIN = {"normal": "hertz", "tangential": "mindlin"}


# ----------------------------------------------------------------------------- contact time
def hertz_integral(n: int = 40) -> float:
    """int_0^1 du / sqrt(1 - u^(5/2)) by Gauss-Legendre after u = 1 - s^2, which removes
    the inverse square-root singularity at u = 1 (the integrand becomes analytic)."""
    s, w = np.polynomial.legendre.leggauss(n)
    s, w = 0.5 * (s + 1.0), 0.5 * w
    u = 1.0 - s * s
    return float(np.sum(w * 2.0 * s / np.sqrt(1.0 - u**2.5)))


def test_hertz_contact_time_constant() -> None:
    """t_c = 2 (xi_max / v) I with xi_max = (5 m_eff v^2 / (4 k_n))^(2/5) (energy
    m_eff v^2 / 2 = 2 k_n xi_max^(5/2) / 5), so t_c = 2 I (5 m_eff / (4 k_n))^(2/5) v^(-1/5)
    and the constant is 2 I = (4/5) B(2/5, 1/2) = 2.94328 (quoted as 2.9432)."""
    c = 2.0 * hertz_integral()
    beta = math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
    assert c == pytest.approx(0.8 * beta, rel=1e-10)  # quadrature = closed form (round-off)
    assert abs(c - 2.9432) < 1e-4  # the constant, to its 4 decimals
    assert 2.0 * hertz_integral(20) == pytest.approx(c, rel=1e-8)  # converged


def head_on(dt: float, v_rel: float) -> tuple[float, float]:
    """Head-on collision of two large disks (m = 1 each, m_eff = 1/2) under hertz without
    dashpots: (contact time, restitution)."""
    v0 = 0.5 * v_rel
    pos = np.array([[4.0, 5.0], [5.0 + 6 * v0 * dt, 5.0]])
    vel = np.array([[v0, 0.0], [-v0, 0.0]])
    law = ContactParams(eta_n=0.0, eta_t=0.0, normal="hertz")
    st = State.from_arrays(pos, np.array([1.0, 1.0]), 10.0, velocity=vel, dt=dt, params=law)
    sim = Simulation(st)
    trace = sim.run(int(round(8.0 / dt)))
    assert trace["n_contact"][-1] == 0  # the pair separated within the run
    return float(trace["n_contact"].sum()) * dt, float(-(sim.vel[0, 0] - sim.vel[1, 0]) / v_rel)


@pytest.mark.parametrize("v_rel", [0.02, 0.2])
def test_hertz_head_on_contact_time(v_rel: float) -> None:
    """The measured contact time matches 2.9432 (5 m_eff / (4 k_n))^(2/5) v^(-1/5).

    Two velocities a decade apart check the v^(-1/5) law (the times differ by 10^(1/5) =
    1.58; a harmonic contact's would not differ). The time is counted in steps, so it is
    known to one step at each end: tolerance 1.5 dt (the integration error at dt = 0.002
    is far below it; measured: 5e-3 dt and 0.5 dt).
    """
    dt = 0.002
    c = 2.0 * hertz_integral()
    expected = c * (5.0 * 0.5 / 4.0) ** 0.4 * v_rel**-0.2
    tc, e = head_on(dt, v_rel)
    assert abs(tc - expected) <= 1.5 * dt
    assert abs(e - 1.0) < 1e-6  # no dashpot: elastic (second-order leapfrog, measured 6e-9)


# ----------------------------------------------------------------------------- static law
def pair(
    delta: float,
    xi: float,
    vt: float = 0.0,
    vn: float = 0.0,
    mu: float = 10.0,
    history: int = HISTORY_PAPER,
    normal: int = NORMAL_HERTZ,
    tangential: int = TANGENTIAL_MINDLIN,
    eta: float = 0.0,
) -> tuple:
    """contact_force for i above j: n = (0, 1), t = (-1, 0), k_n = 2, k_t = 0.7, relative
    tangential velocity vt along t and normal velocity vn along n (vn < 0: approaching)."""
    return contact_force(
        0.0, 1.0 - xi, -vt, vn, 0.0, 0.0, 1.0, 1.0, delta, 2.0, 0.7, eta, eta, mu, history,
        normal, tangential,
    )  # fmt: skip


@pytest.mark.parametrize("xi", [1e-4, 0.01, 0.1])
def test_static_force_law(xi: float) -> None:
    """F_n^el = k_n xi^(3/2) (hertz), the dashpot unchanged; the mindlin spring is
    F_t^el = -k_t sqrt(xi) delta, with the stored history h = xi^(1/4) delta."""
    delta = 0.1 * xi  # F_t = 0.07 xi^(3/2): sticking below the cap mu F_n^el = 20 xi^(3/2)
    h = xi**0.25 * delta
    touching, fx, fy, ti, tj, kept, xi_out, _, sliding = pair(h, xi)
    assert touching and not sliding and xi_out == pytest.approx(xi, rel=1e-10)
    assert fy == pytest.approx(2.0 * xi**1.5, rel=1e-12)
    assert -fx == pytest.approx(-0.7 * math.sqrt(xi) * delta, rel=1e-12)  # F_t along t = -fx
    assert kept == h and ti == pytest.approx(0.5 * fx)  # -(d/2) F_t, d = 1
    # the normal dashpot is the harmonic law's: -eta_n v_n on top of k_n xi^(3/2)
    fy_damped = pair(h, xi, vn=-0.3, eta=0.5)[2]
    assert fy_damped == pytest.approx(2.0 * xi**1.5 + 0.5 * 0.3, rel=1e-12)
    # each sub-model alone: hertz + constant, hooke + mindlin
    assert pair(delta, xi, tangential=TANGENTIAL_CONSTANT)[1] == pytest.approx(0.7 * delta)
    hooke = pair(h, xi, normal=NORMAL_HOOKE)
    assert hooke[2] == pytest.approx(2.0 * xi) and hooke[1] == pytest.approx(fx, rel=1e-12)
    # the defaults of contact_force are the paper's law
    args = (0.0, 1.0 - xi, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, delta, 2.0, 0.7, 0.0, 0.0, 10.0, 0)
    assert contact_force(*args)[1:3] == contact_force(*args, NORMAL_HOOKE, TANGENTIAL_CONSTANT)[1:3]
    assert contact_force(*args)[2] == pytest.approx(2.0 * xi)


@pytest.mark.parametrize("history", [HISTORY_PAPER, HISTORY_TRUNCATE])
def test_coulomb_cap_on_hertz_elastic_force(history: int) -> None:
    """Sliding: |F_t| = mu k_n xi^(3/2) (the elastic normal force, not the dashpot), and
    coulomb-truncate puts the mindlin spring on the cap: k_t xi^(1/4) |h| = mu F_n^el."""
    xi, mu = 0.04, 0.2
    cap = mu * 2.0 * xi**1.5
    res = pair(0.5, xi, vn=-0.1, mu=mu, history=history, eta=0.5)
    fx, fy, kept, sliding = res[1], res[2], res[5], res[8]
    assert fy == pytest.approx(2.0 * xi**1.5 + 0.05, rel=1e-12)  # the dashpot acts...
    assert sliding and abs(fx) == pytest.approx(cap, rel=1e-12)  # ...but is not capped
    if history == HISTORY_TRUNCATE:
        assert 0.7 * xi**0.25 * abs(kept) == pytest.approx(cap, rel=1e-12)
    else:
        assert kept == 0.5


def test_mindlin_with_mu_zero_is_frictionless() -> None:
    """mindlin with mu = 0 is allowed and means the frictionless model: the cap makes
    F_t = 0, so a packing evolves as under the constant stiffness (same positions)."""
    diam = bidisperse_diameters(32)
    box = box_length_for(diam, 0.86)
    pos = np.random.default_rng(5).random((32, 2)) * box
    out = []
    for tangential in ("constant", "mindlin"):
        law = ContactParams(mu=0.0, tangential=tangential)
        sim = Simulation(State.from_arrays(pos, diam, box, params=law), max_step_displacement=1.0)
        sim.run(300, record=False)
        out.append(sim.pos.copy())
    np.testing.assert_allclose(out[0], out[1], rtol=0, atol=1e-14)


def test_law_names_are_checked() -> None:
    for kw in ({"normal": "hertzian"}, {"tangential": "Mindlin"}, {"normal": 1}):
        with pytest.raises(ParameterError) as e:
            ContactParams(**kw)
        ((name, value),) = kw.items()
        assert str(e.value).startswith(f"{name} = {value!r}: choose one of")
    assert ContactParams(normal="hertz").replace(mu=0.1).normal == "hertz"


# ----------------------------------------------------------------------------- tangential loops
def tangential_loop(
    rule: str, sign: float, eta_t: float = 0.0, mu: float = 10.0, n: int = 4000
) -> tuple[float, float, int]:
    """Drive a contact around a closed loop in (xi, s) -- s the relative tangential
    displacement -- with xi = 0.05 + 0.03 sign sin(th), s = 0.01 (1 - cos th), and return
    (dissipation D = W - dU, max stored energy, sliding steps). W is the work the drive
    does on the tangential force (trapezoid rule), U = k_t h^2 / 2 the stored energy.

    ``rule="engine"`` advances the history as the kernel does (contact_force for the
    force and the kept history, mindlin_increment with the overlap at the half step);
    ``rule="naive"`` keeps the displacement delta and uses F = -k_t sqrt(xi) delta,
    U = k_t sqrt(xi) delta^2 / 2 (the law without the rescaling, for comparison).
    """
    th = np.linspace(0.0, 2.0 * np.pi, n + 1)
    xi = 0.05 + 0.03 * sign * np.sin(th)
    s = 0.01 * (1.0 - np.cos(th))
    dt = 1.0
    h, u0, work, slides = 0.0, 0.0, 0.0, 0
    ft_prev = 0.0
    u_max = 0.0
    sliding = False
    for k in range(n + 1):
        vt = (s[k] - s[k - 1]) / dt if k else 0.0
        if rule == "naive":
            h += vt * dt
            ft = -0.7 * math.sqrt(xi[k]) * h - eta_t * vt
            u = 0.35 * math.sqrt(xi[k]) * h * h
        else:
            if k and not sliding:  # Eq. 7: the history advances while the contact sticks
                h += mindlin_increment(vt, 0.5 * (xi[k] + xi[k - 1]), dt)
            # i above j: v_t = -dvx along t = (-1, 0); F_t along t is -fx
            res = contact_force(
                0.0, 1.0 - xi[k], -vt, 0.0, 0.0, 0.0, 1.0, 1.0, h, 2.0, 0.7, 0.0, eta_t, mu,
                HISTORY_PAPER, NORMAL_HERTZ, TANGENTIAL_MINDLIN,
            )  # fmt: skip
            ft, h, sliding = -res[1], res[5], res[8]
            slides += sliding
            u = 0.35 * h * h
        if k:
            work -= 0.5 * (ft + ft_prev) * (s[k] - s[k - 1])
        else:
            u0 = u
        ft_prev = ft
        u_max = max(u_max, u)
    return work - (u - u0), u_max, slides


def test_closed_tangential_loop_creates_no_energy_under_mindlin() -> None:
    """Without dashpot and sliding, the kernel's rule returns the energy to where it
    started (D = 0 to the loop's discretisation, ~1e-7 of the stored energy here, both
    ways round); keeping delta instead (no rescaling) creates energy round one way."""
    for sign in (1.0, -1.0):
        d, u_max, slides = tangential_loop("engine", sign)
        assert slides == 0 and abs(d) < 1e-5 * u_max
    d_naive = [
        tangential_loop("naive", sign)[0] / tangential_loop("naive", sign)[1] for sign in (1, -1)
    ]
    assert min(d_naive) < -0.01  # the naive law: the drive gains > 1 % of the stored energy
    assert max(d_naive) > 0.01  # (and loses it the other way round)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_closed_tangential_loop_dissipates_under_mindlin(sign: float) -> None:
    """With the tangential dashpot, or with sliding (small mu), the loop dissipates."""
    d_eta, u_max, _ = tangential_loop("engine", sign, eta_t=5.0)
    assert d_eta > 1e-3 * u_max
    d_slide, _, slides = tangential_loop("engine", sign, mu=0.02)
    assert slides > 0 and d_slide > 1e-3 * u_max


# ----------------------------------------------------------------------------- conservation
def elastic_packing(law: dict[str, str], relax_steps: int) -> State:
    """N = 128 random disks at phi = 0.88, relaxed (damped, frictionless) under ``law``."""
    diam = bidisperse_diameters(128)
    box = box_length_for(diam, 0.88)
    pos = np.random.default_rng(7).random((128, 2)) * box
    st = State.from_arrays(pos, diam, box, params=ContactParams(**law))
    relax = Simulation(st, max_step_displacement=1.0)
    relax.relax(1e-30, relax_steps, relax_steps)
    return relax.to_state()


def energy_error(base: State, dt: float, law: dict[str, str], mu: float, v: float) -> dict:
    """Relative energy error of an undamped run of 500 tau from ``base`` with random
    velocities of scale ``v`` (max |E - E0| over E0 and over the initial kinetic energy)."""
    st = base.copy()
    st.params = ContactParams(eta_n=0.0, eta_t=0.0, mu=mu, **law)
    st.dt = dt
    st.neighbours.tangential_displacement[:] = 0.0
    st.velocity = np.random.default_rng(8).normal(scale=v, size=(128, 2))
    st.force_prev[:] = 0.0
    tr = Simulation(st).run(int(round(500.0 / dt)))
    e = tr["U"] + tr["KE"] + tr["KE_rot"]
    dev = float(np.max(np.abs(e - e[0])))
    return {
        "of_E": dev / e[0],
        "of_KE": dev / tr["KE"][0],
        "network_fixed": np.ptp(tr["n_contact"]) == 0,
        "rot": tr["KE_rot"].mean() / tr["KE"].mean(),
    }


def test_hertz_energy_conserved_second_order() -> None:
    """hertz, no dashpots, mu = 0, a dense packing with contacts opening and closing:
    leapfrog conserves E to second order in dt (measured 5.6e-5 of E at dt = 0.05,
    ratio 4.11 at dt/2; 3..5.5 allows for the discreteness of contact events)."""
    law = {"normal": "hertz"}
    base = elastic_packing(law, 4000)
    e1 = energy_error(base, 0.05, law, 0.0, 2e-3)
    e2 = energy_error(base, 0.025, law, 0.0, 2e-3)
    assert not e1["network_fixed"]  # contacts do open and close
    assert e1["of_E"] < 1e-3
    assert 3.0 < e1["of_E"] / e2["of_E"] < 5.5


@pytest.mark.parametrize("normal", ["hertz", "hooke"])
def test_mindlin_springs_conserve_energy_second_order(normal: str) -> None:
    """Every contact sticking (mu = 100), no dashpots: the mindlin springs, whose stiffness
    follows each contact's overlap, conserve E to second order (the history rescaling
    neither creates nor destroys energy). A fixed contact network, as in
    test_physics.test_energy_conserved_with_tangential_springs (measured: 8.6e-4 and
    3.7e-3 of KE, ratios 4.00 and 4.01)."""
    law = {"normal": normal, "tangential": "mindlin"}
    base = elastic_packing(law, 40_000)
    e1 = energy_error(base, 0.05, law, 100.0, 1e-5)
    e2 = energy_error(base, 0.025, law, 100.0, 1e-5)
    assert e1["network_fixed"] and e1["rot"] > 0.1  # rotations take part
    assert e1["of_KE"] < 1e-2
    assert 3.5 < e1["of_KE"] / e2["of_KE"] < 4.5


# ----------------------------------------------------------------------------- restarts
@pytest.fixture(scope="module")
def sheared_hm() -> State:
    """A hertz + mindlin packing (N = 64, phi = 0.86, mu = 0.1) after 400 shear steps: it
    has sticking and sliding contacts with history."""
    diam = bidisperse_diameters(64)
    box = box_length_for(diam, 0.86)
    pos = np.random.default_rng(3).random((64, 2)) * box
    st = State.from_arrays(pos, diam, box, params=ContactParams(mu=0.1, **HERTZ_MINDLIN))
    sim = Simulation(st, max_step_displacement=1.0)
    sim.relax(1e-30, 3000, 3000)
    sim.run(400, shear=Oscillation(1e-2, 1e-2), record=False)
    assert np.count_nonzero(sim.inc == 1) > 0 and np.count_nonzero(sim.inc == 3) > 0
    return sim.to_state()


def test_restart_under_hertz_mindlin_is_bit_identical(sheared_hm: State, tmp_path: Path) -> None:
    """Save mid-run, load, go on: the same bits as the uninterrupted run (the history h
    needs no state beyond the harmonic law's), and the file records the law."""
    st = sheared_hm
    osc = Oscillation(gamma0=1e-2, omega=1e-2, step0=st.step, gamma_base=st.strain)
    a = Simulation(st, skin=0.05)  # a thin skin: the run crosses list rebuilds
    ta = a.run(3000, shear=osc)
    b = Simulation(st, skin=0.05)
    tb1 = b.run(1700, shear=osc)
    io.save_state(tmp_path / "mid.h5", b.to_state())
    with h5py.File(tmp_path / "mid.h5") as f:
        assert (f.attrs["normal"], f.attrs["tangential"]) == ("hertz", "mindlin")
    loaded = io.load_state(tmp_path / "mid.h5")
    assert (loaded.params.normal, loaded.params.tangential) == ("hertz", "mindlin")
    c = Simulation(loaded)
    tb2 = c.run(1300, shear=osc)
    assert a.rebuilds > 0  # the history crossed neighbour-list rebuilds
    for name in ("pos", "vel", "angvel", "delta", "inc", "fprev", "tprev"):
        assert np.array_equal(getattr(a, name), getattr(c, name)), name
    for col in ("sigma", "pressure", "U"):
        assert np.array_equal(ta[col], np.concatenate([tb1[col], tb2[col]])), col


@pytest.mark.parametrize("law", [{"normal": "hertz"}, {"tangential": "mindlin"}])
def test_run_cut_into_calls_is_bit_identical_under_each_sub_model(
    sheared_hm: State, law: dict[str, str]
) -> None:
    """hertz + constant and hooke + mindlin (the other instances of the general loop):
    a run cut into calls of odd lengths equals one call."""
    st = sheared_hm.copy()
    st.params = ContactParams(mu=0.1, **law)
    osc = Oscillation(gamma0=1e-2, omega=1e-2, step0=st.step, gamma_base=st.strain)
    a = Simulation(st)
    ta = a.run(1000, shear=osc)
    b = Simulation(st)
    parts = [b.run(k, shear=osc) for k in (1, 333, 17, 649)]
    for name in ("pos", "vel", "angvel", "delta"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(ta["sigma"], np.concatenate([p["sigma"] for p in parts]))


# ----------------------------------------------------------------------------- records, CLI
@pytest.fixture(scope="module")
def hertz_init(tmp_path_factory: pytest.TempPathFactory, jamshear_main: Main) -> Path:
    """``jamshear prepare`` of N = 32 under hertz + mindlin."""
    d = tmp_path_factory.mktemp("hertz")
    rc, _, err = jamshear_main(
        ["prepare", "--n", 32, "--seed", 1, "--mu", 0.1, "--normal", "hertz",
         "--tangential", "mindlin", "--out", "init.h5", "--quiet"], d,
    )  # fmt: skip
    assert rc == 0, err
    return d / "init.h5"


def test_prepare_records_the_law(hertz_init: Path, packing: SimpleNamespace) -> None:
    st = io.load_state(hertz_init)
    assert (st.params.normal, st.params.tangential) == ("hertz", "mindlin")
    # the paper's law is not written: a default file is as before, and still loads
    with h5py.File(packing.init) as f:
        assert "normal" not in f.attrs and "tangential" not in f.attrs
    old = io.load_state(packing.init)
    assert (old.params.normal, old.params.tangential) == ("hooke", "constant")


REFUSED = [
    ("compress", ["--mu", "0.1", "--phi-stop", "0.8", "--dphi", "0.01", "--normal", "hooke"]),
    ("shear", ["--gamma0", "1e-4", "--omega", "0.1", "--tangential", "constant"]),
    ("run", ["--steps", "10", "--normal", "hooke"]),
]


@pytest.mark.parametrize(("cmd", "args"), REFUSED, ids=[c for c, _ in REFUSED])
def test_another_law_than_the_states_is_refused(
    cmd: str, args: list[str], hertz_init: Path, jamshear_main: Main, tmp_path: Path
) -> None:
    """A hertz + mindlin state continued under another law: one line, exit 2, no file."""
    rc, _, err = jamshear_main([cmd, "--in", hertz_init, *args, "--out", "out.h5"], tmp_path)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "does not match the state's" in lines[0], err
    opt = args[-2]
    assert f"{opt} {args[-1]}" in lines[0] and ("hertz" in lines[0] or "mindlin" in lines[0])
    assert list(tmp_path.iterdir()) == []


def test_matching_law_is_accepted(hertz_init: Path, jamshear_main: Main, tmp_path: Path) -> None:
    rc, _, err = jamshear_main(
        ["run", "--in", hertz_init, "--steps", "5", "--normal", "hertz",
         "--tangential", "mindlin", "--out", "out.h5", "--quiet"], tmp_path,
    )  # fmt: skip
    assert rc == 0, err
    assert io.load_state(tmp_path / "out.h5").params.tangential == "mindlin"


@pytest.mark.parametrize("opt", ["--normal", "--tangential"])
def test_unknown_law_name_is_one_line(opt: str, jamshear_main: Main, tmp_path: Path) -> None:
    rc, _, err = jamshear_main(
        ["prepare", "--n", 32, "--seed", 1, opt, "harmonic", "--out", "x.h5"], tmp_path
    )
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "harmonic" in err
    assert list(tmp_path.iterdir()) == []


def test_unknown_law_in_a_file_is_a_schema_error(hertz_init: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.h5"
    bad.write_bytes(hertz_init.read_bytes())
    with h5py.File(bad, "a") as f:
        f.attrs["normal"] = "hertzian"
    with pytest.raises(SchemaError, match=r"attribute normal: 'hertzian' is not one of"):
        io.load_state(bad)
