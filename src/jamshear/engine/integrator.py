"""SLLOD + Lees-Edwards leapfrog kernel (Eqs. 9-11, 15) on flat numpy arrays.

One call of :func:`advance` runs up to ``nsteps`` steps entirely in numba. Step n:

1. forces at t_n from positions r(n) and a velocity estimate v(n) for the dashpots:
   ``velocity_mode = 0`` uses the half-step velocities v(n - 1/2), w(n - 1/2) (plain
   leapfrog; restitution converges to exp(-pi) only to first order in dt);
   ``velocity_mode = 2`` (default) extrapolates the translational velocity,
   v(n) = v(n - 1/2) + dt/2 F(n-1)/m (second order: restitution within 0.1 % of
   exp(-pi) at dt = 0.002), and keeps w(n - 1/2): extrapolating the angular velocity
   too was tried and is unstable for the stiff rotational-tangential dashpot of
   small disks (I = m d^2/8): a dense mu = 1 packing never relaxes;
   relative velocities include the streaming part gdot(t_n) dy_ij;
2. kick: p(n + 1/2) = p(n - 1/2) + dt [F(n) - gdot(t_n) p_y(n) x^] (SLLOD; p_y(n) is
   the mean of the two half steps), w(n + 1/2) = w(n - 1/2) + dt T(n) / I;
3. drift: r(n + 1) = r(n) + dt p(n + 1/2)/m + [gamma(n + 1) - gamma(n)] y(n + 1/2) x^,
   the exact strain increment so that particles follow the Lees-Edwards images;
4. per-step observables at t_n: contact and kinetic shear stress (Eq. 15), pressure,
   elastic energy, kinetic energies (mean of the two half steps), temperature;
5. neighbour-list rebuild when the skin criterion trips (see :mod:`neighbours`).

The strain is a function of the integer step only, gamma(n) = gamma_base +
gamma0 (1 - cos(omega (n - n0) dt)), so results do not depend on how a run is cut
into calls; every piece of state lives in the arrays, which makes restarts exact.

Arguments come in named tuples (numba passes them as structs): :class:`Particles`
(the State's arrays), :class:`Verlet` (neighbour list and history), :class:`Law`,
:class:`Stepping`, :class:`Drive` (the strain), :class:`Control` (steps, stop rule).

Layout of a step (chosen by measurement, see docs/performance.md; the passes are in
:mod:`jamshear.engine.pair_passes`, :mod:`jamshear.engine.particle_passes`, their
vector loads and stores in :mod:`jamshear.engine.simd`): the half Verlet list is
flattened into pair arrays (i, j, image offsets, d_ij) at every rebuild, then, chunk
by chunk (:func:`pair_passes`: 2048 pairs, so that the per-pair buffers stay in cache),

* ``gather_pairs`` loads the packed 64-byte particle rows of four pairs at a time as
  vectors, takes their differences, transposes them into one vector per quantity and
  computes the unit normals and overlaps on those vectors;
* ``contact_pass`` applies the contact law (:func:`jamshear.engine.contact.pair_force`)
  to all pairs of the chunk with masks instead of branches, so that LLVM vectorises it
  -- a fused gather + law loop is latency-bound (the sqrt -> division -> Coulomb test
  chain does not overlap across pairs) and was 1.7x slower;
* ``scatter_pairs`` adds the pair forces to the particles (Newton's third law), one
  vector read-modify-write per particle row;

then ``kick_drift`` kicks and drifts four particles at a time in vector lanes, packs
the rows for the next gather with the dashpot velocity estimate, takes the kinetic sums
in the fixed lanes and runs the checks.

Arithmetic is strict IEEE everywhere (no fast-math flags: no re-association, no FMA
contraction), so vectorised elementwise code gives the same bits for every vector
width; the sums (stress, virial, energies, the temperature of the stop rule) are
taken in a fixed lane order (:func:`jamshear.engine.lanes.lane_sum`) and the strain
uses :mod:`jamshear.engine.trig`. Results are bit-identical on every x86-64 CPU
(tests/engine/test_determinism.py), and runs, restarts and runs cut into calls are
bit-identical to each other.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from jamshear.engine import trig
from jamshear.engine.contact import NORMAL_HOOKE, TANGENTIAL_CONSTANT
from jamshear.engine.neighbours import build_list, carry_history, wrap_positions
from jamshear.engine.pair_passes import (
    CHUNK,
    ContactSums,
    contact_pass,
    contact_pass_fast,
    contact_sums,
    gather_pairs,
    make_pairs,
    scatter_pairs,
)
from jamshear.engine.particle_passes import (
    kick_drift,
    kick_drift_fast,
    kinetic_energies,
    make_work,
    post_kick,
)

# indices into the scalar array ``sc`` (the box scalars that a call changes)
SC_BOX = 0
SC_STRAIN = 1
SC_TV = 2  # total variation of strain since the last build
SC_SKIN = 3
SC_SIZE = 4

# indices into the integer status array
ST_STEPS = 0  # steps done in this call
ST_ERROR = 1  # 0 ok, 1 blow-up
ST_ERR_PARTICLE = 2
ST_ERR_STEP = 3
ST_REBUILDS = 4
ST_SLIDE_GAIN = 5  # sliding events with F_t v_t > 0 (paper-rule trap)
ST_RELAXED = 6  # 1 if the T < T_th stop condition was met
ST_SIZE = 7

# per-step output columns
OUT_SIGMA_C, OUT_SIGMA_K, OUT_PRESSURE, OUT_T, OUT_U, OUT_KE, OUT_KR, OUT_NCONTACT = range(8)
OUT_SIZE = 8


class Particles(NamedTuple):
    """The per-particle arrays of a State (updated in place by :func:`advance`).

    ``fprev``/``tprev`` are the forces and torques of the last evaluation (they feed
    the next call's velocity estimate), ``disp`` the non-affine displacement since the
    last neighbour-list build.
    """

    pos: np.ndarray  # (N, 2)
    vel: np.ndarray  # (N, 2), peculiar velocity at t - dt/2
    angvel: np.ndarray  # (N,)
    diam: np.ndarray  # (N,)
    mass: np.ndarray  # (N,)
    inertia: np.ndarray  # (N,)
    fprev: np.ndarray  # (N, 2)
    tprev: np.ndarray  # (N,)
    disp: np.ndarray  # (N, 2)


class Verlet(NamedTuple):
    """Half Verlet list in CSR form with image indices and the per-pair history
    (see :mod:`jamshear.engine.neighbours`); a rebuild replaces all six arrays."""

    start: np.ndarray  # (N + 1,) int64
    nbr_j: np.ndarray  # (M,) int64
    kx: np.ndarray  # (M,) int64
    ky: np.ndarray  # (M,) int64
    delta: np.ndarray  # (M,) float64, tangential history
    inc: np.ndarray  # (M,) uint8, contact flag (0 open, 1 sticking, 3 sliding)


class Law(NamedTuple):
    """Contact-law parameters (:class:`jamshear.engine.params.ContactParams`)."""

    k_n: float
    k_t: float
    eta_n: float
    eta_t: float
    mu: float
    history: int  # jamshear.engine.contact.HISTORY_PAPER or HISTORY_TRUNCATE
    normal: int  # NORMAL_HOOKE or NORMAL_HERTZ
    tangential: int  # TANGENTIAL_CONSTANT or TANGENTIAL_MINDLIN


class Stepping(NamedTuple):
    """Integration settings: time step, dashpot velocity estimate (0 half-step,
    2 extrapolated), the blow-up limit (fraction of a diameter per step) and whether
    the opt-in fast-math passes run (results then depend on the CPU; see
    :data:`jamshear.engine.simulation.FASTMATH_ENV`)."""

    dt: float
    velocity_mode: int
    max_step_displacement: float
    fastmath: bool


class Drive(NamedTuple):
    """The imposed strain, gamma(step) = gamma_base + gamma0 (1 - cos(omega (step -
    step0) dt)) if ``shear_on``, else the strain is held fixed."""

    shear_on: bool
    gamma_base: float
    gamma0: float
    omega: float
    step0: int


class Control(NamedTuple):
    """What one call does: ``nsteps`` steps from ``step_start``; if ``T_th > 0`` it
    stops after the first step n >= relax_min_steps (counted from step_start) whose
    temperature T(n + 1/2) < T_th; the elastic energy column only if ``want_energy``."""

    step_start: int
    nsteps: int
    relax_min_steps: int
    T_th: float
    want_energy: bool


@njit(cache=True)
def strain_at(step: int, gamma_base: float, gamma0: float, omega: float, step0: int, dt: float):
    """gamma(t) = gamma_base + gamma0 (1 - cos(omega t)), t = (step - step0) dt (with
    :func:`jamshear.engine.trig.cos`, the same bits on every CPU)."""
    t = (step - step0) * dt
    return gamma_base + gamma0 * (1.0 - trig.cos(omega * t))


@njit(cache=True, error_model="numpy")
def setup(particles, verlet, box, stepping):
    """The working bundles of a kernel call, ``(work, pairs)`` (shared with the
    benchmark): structure-of-arrays copies of the particles with the packed rows for
    the first gather, and the flat pair list."""
    half = 0.5 * stepping.dt if stepping.velocity_mode == 2 else 0.0
    p = particles
    work = make_work(
        p.pos,
        p.vel,
        p.angvel,
        p.disp,
        p.diam,
        p.mass,
        p.inertia,
        p.fprev,
        half,
        stepping.max_step_displacement,
    )
    v = verlet
    pairs = make_pairs(v.start, v.nbr_j, v.kx, v.ky, v.inc, p.diam, box)
    return work, pairs


@njit(cache=True, error_model="numpy")
def advance(particles, verlet, sc, law, stepping, drive, control, out, status):
    """Advance the system by up to ``control.nsteps`` steps (see module docstring).

    Arrays are updated in place; the neighbour list is returned because a rebuild
    replaces it (a :class:`Verlet`). ``out`` has shape (nsteps, OUT_SIZE) and
    receives the observables at t_n of every step done; ``sc`` the box scalars
    (SC_*), ``status`` the counters (ST_*).

    Each step runs the passes gather + geometry -> contact law -> scatter over the
    chunks of a flat pair list (:func:`pair_passes`), then kick + drift with the
    velocity estimate, the kinetic sums and the checks on structure-of-arrays copies
    of the particle data and, when the skin criterion trips, a rebuild.
    """
    n = particles.pos.shape[0]
    diam = particles.diam
    box = sc[SC_BOX]
    skin = sc[SC_SKIN]
    dt = stepping.dt
    fast = stepping.fastmath
    # the fast-math contact pass is the paper's law's; the other laws run the portable one
    fast_law = fast and law.normal == NORMAL_HOOKE and law.tangential == TANGENTIAL_CONSTANT
    shear_on = drive.shear_on
    gamma_base = drive.gamma_base
    gamma0 = drive.gamma0
    omega = drive.omega
    shear_step0 = drive.step0
    area = box * box
    dmax = 0.0
    for i in range(n):
        if diam[i] > dmax:
            dmax = diam[i]
    status[ST_STEPS] = 0
    status[ST_RELAXED] = 0
    work, pairs = setup(particles, verlet, box, stepping)
    x = work.x
    y = work.y
    pos = particles.pos
    delta = verlet.delta
    ke_old, kr_old = kinetic_energies(work)
    # the strain at steps n - 1, n, n + 1: a function of the integer step alone, so each
    # value is computed once and handed on (the same bits as computing it again)
    step = control.step_start
    gamma_n = strain_at(step - 1, gamma_base, gamma0, omega, shear_step0, dt)
    gamma_np1 = strain_at(step, gamma_base, gamma0, omega, shear_step0, dt)
    for s in range(control.nsteps):
        step = control.step_start + s
        if shear_on:
            gamma_nm1 = gamma_n
            gamma_n = gamma_np1
            gamma_np1 = strain_at(step + 1, gamma_base, gamma0, omega, shear_step0, dt)
            gdot = gamma0 * omega * trig.sin(omega * (step - shear_step0) * dt)
        else:
            gamma_n = sc[SC_STRAIN]
            gamma_np1 = gamma_n
            gdot = 0.0
        shift = gamma_n * box
        # streaming rate at the previous half step, for the history increment
        if shear_on and step > shear_step0:
            gdot_half = (gamma_n - gamma_nm1) / dt
        else:
            gdot_half = 0.0
        # forces at t_n
        if fast_law:
            cs = _pair_passes_fast(
                work, pairs, delta, law, dt, gdot, gdot_half, control, shift, box
            )
        else:
            cs = pair_passes(work, pairs, delta, law, dt, gdot, gdot_half, control, shift, box)
        status[ST_SLIDE_GAIN] += int(cs.n_slide_gain)
        # kick + drift
        dgamma = gamma_np1 - gamma_n
        if fast:
            ks = kick_drift_fast(work, dt, gdot, dgamma, ke_old, kr_old)
            err, dmax2 = post_kick(work, dt)
        else:
            ks, err, dmax2 = kick_drift(work, dt, gdot, dgamma, ke_old, kr_old)
        ke_old = ks.ke
        kr_old = ks.ke_rot
        sc[SC_STRAIN] = gamma_np1
        sc[SC_TV] += abs(dgamma)
        temp = ks.ke / n
        out[s, OUT_SIGMA_C] = cs.sigma_c / area
        out[s, OUT_SIGMA_K] = ks.sigma_k / area
        out[s, OUT_PRESSURE] = 0.5 * (cs.virial + ks.virial_k) / area
        out[s, OUT_T] = temp
        out[s, OUT_U] = cs.u_el
        out[s, OUT_KE] = 0.5 * (ks.ke + ks.ke_old)
        out[s, OUT_KR] = 0.5 * (ks.ke_rot + ks.ke_rot_old)
        out[s, OUT_NCONTACT] = cs.n_contact
        status[ST_STEPS] = s + 1
        if err >= 0:
            status[ST_ERROR] = 1
            status[ST_ERR_PARTICLE] = err
            status[ST_ERR_STEP] = step
            break
        # neighbour list maintenance
        dmx = math.sqrt(dmax2)
        if 2.0 * dmx + sc[SC_TV] * (dmax + 2.0 * dmx) >= skin:
            _codes_to_inc(pairs.code, verlet.inc)
            for i in range(n):
                pos[i, 0] = x[i]
                pos[i, 1] = y[i]
            shift1 = gamma_np1 * box
            wrap_positions(pos, box, shift1)
            for i in range(n):
                x[i] = pos[i, 0]
                y[i] = pos[i, 1]
                work.pk[8 * i] = x[i]
                work.pk[8 * i + 1] = y[i]
                work.dispx[i] = 0.0
                work.dispy[i] = 0.0
            start_n, nbr_n, kx_n, ky_n = build_list(pos, diam, box, shift1, skin)
            delta, inc_n = carry_history(
                verlet.start, verlet.nbr_j, delta, verlet.inc, start_n, nbr_n
            )
            verlet = Verlet(start_n, nbr_n, kx_n, ky_n, delta, inc_n)
            pairs = make_pairs(start_n, nbr_n, kx_n, ky_n, inc_n, diam, box)
            sc[SC_TV] = 0.0
            status[ST_REBUILDS] += 1
        if control.T_th > 0.0 and s + 1 >= control.relax_min_steps and temp < control.T_th:
            status[ST_RELAXED] = 1
            break
    # write back; the forces of the last evaluation feed the next call's estimate
    for i in range(n):
        pos[i, 0] = x[i]
        pos[i, 1] = y[i]
        particles.vel[i, 0] = work.vx[i]
        particles.vel[i, 1] = work.vy[i]
        particles.angvel[i] = work.w[i]
        particles.disp[i, 0] = work.dispx[i]
        particles.disp[i, 1] = work.dispy[i]
    if status[ST_STEPS] > 0:
        for i in range(n):
            particles.fprev[i, 0] = work.fk[4 * i]
            particles.fprev[i, 1] = work.fk[4 * i + 1]
            particles.tprev[i] = work.fk[4 * i + 2]
    _codes_to_inc(pairs.code, verlet.inc)
    return verlet


@njit(cache=True, error_model="numpy")
def pair_passes(work, pairs, delta, law, dt, gdot, gdot_half, control, shift, box):
    """The forces at t_n: gather -> contact law -> scatter on one chunk of the pair list
    after the other (:data:`jamshear.engine.pair_passes.CHUNK` pairs), so that the
    chunk buffers stay in cache. Every pair's arithmetic is that of one pass over all
    pairs, the scatter adds the pairs in list order and the sums are taken after the
    last chunk: the bits do not depend on the chunk size. Returns the
    :class:`jamshear.engine.pair_passes.ContactSums`."""
    work.fk[:] = 0.0
    m = pairs.pi.shape[0]
    nc = 0
    ns = 0
    for k0 in range(0, m, CHUNK):
        k1 = min(k0 + CHUNK, m)
        gather_pairs(work.pk, pairs, shift, box, k0, k1)
        c, g = contact_pass(pairs, delta, law, dt, gdot, gdot_half, control.want_energy, k0, k1)
        nc += c
        ns += g
        scatter_pairs(pairs, work.fk, k0, k1)
    return contact_sums(pairs, control.want_energy, nc, ns)


@njit(cache=True, error_model="numpy")
def _pair_passes_fast(work, pairs, delta, law, dt, gdot, gdot_half, control, shift, box):
    """:func:`pair_passes` with the fast-math contact pass (opt-in): the chunks' sums
    added (results depend on the CPU in any case)."""
    work.fk[:] = 0.0
    m = pairs.pi.shape[0]
    sig = 0.0
    vir = 0.0
    u_el = 0.0
    nc = 0.0
    ns = 0.0
    for k0 in range(0, m, CHUNK):
        k1 = min(k0 + CHUNK, m)
        gather_pairs(work.pk, pairs, shift, box, k0, k1)
        cs = contact_pass_fast(pairs, delta, law, dt, gdot, gdot_half, control.want_energy, k0, k1)
        sig += cs.sigma_c
        vir += cs.virial
        u_el += cs.u_el
        nc += cs.n_contact
        ns += cs.n_slide_gain
        scatter_pairs(pairs, work.fk, k0, k1)
    return ContactSums(sig, vir, u_el, nc, ns)


@njit(cache=True)
def _codes_to_inc(code, inc):
    """Float contact codes of the passes -> the uint8 flags kept in the state."""
    for k in range(code.shape[0]):
        inc[k] = np.uint8(code[k])


@njit(cache=True)
def coordination(
    n: int, start: np.ndarray, nbr_j: np.ndarray, inc: np.ndarray, z_min: int
) -> tuple[float, float, int]:
    """Coordination number with rattlers removed.

    Rattler rule: repeatedly remove particles with fewer than ``z_min`` contacts
    (z_min = 2 for mu > 0, 3 for mu = 0: without friction a disk needs d + 1 = 3
    contacts to be held, with friction 2), then Z = 2 (contacts among the rest) /
    (particles left). Returns (Z, Z_raw, number of rattlers); Z_raw = 2 M / N.
    """
    deg = np.zeros(n, dtype=np.int64)
    m_all = 0
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            if inc[k]:
                deg[i] += 1
                deg[nbr_j[k]] += 1
                m_all += 1
    # full adjacency (both directions) of the contact graph
    fstart = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        fstart[i + 1] = fstart[i] + deg[i]
    fill = fstart[:-1].copy()
    adj = np.empty(2 * m_all, dtype=np.int64)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            if inc[k]:
                j = nbr_j[k]
                adj[fill[i]] = j
                fill[i] += 1
                adj[fill[j]] = i
                fill[j] += 1
    removed = np.zeros(n, dtype=np.uint8)
    queue = np.empty(n, dtype=np.int64)
    qh = 0
    qt = 0
    for i in range(n):
        if deg[i] < z_min:
            removed[i] = 1
            queue[qt] = i
            qt += 1
    while qh < qt:
        i = queue[qh]
        qh += 1
        for a in range(fstart[i], fstart[i + 1]):
            j = adj[a]
            if removed[j] == 0:
                deg[j] -= 1
                if deg[j] < z_min:
                    removed[j] = 1
                    queue[qt] = j
                    qt += 1
    m = 0
    for i in range(n):
        if removed[i] == 0:
            for k in range(start[i], start[i + 1]):
                if inc[k] and removed[nbr_j[k]] == 0:
                    m += 1
    left = n - qt
    z = 2.0 * m / left if left > 0 else 0.0
    return z, 2.0 * m_all / n, qt
