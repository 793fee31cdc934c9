"""The particle passes of a kernel step (see :mod:`jamshear.engine.integrator`) and their
bundle.

:class:`Work` holds structure-of-arrays working copies of the particle data, the packed
rows that :func:`jamshear.engine.pair_passes.gather_pairs` reads, the force accumulators
and per-particle constants; :func:`make_work` sets it up. After the pair passes a step
runs :func:`kick_drift` (SLLOD kick + drift) and :func:`post_kick` (the dashpot velocity
estimate and the checks). The kinetic sums come back as a :class:`KineticSums`, taken in
fixed order (:func:`jamshear.engine.lanes.lane_sum`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from jamshear.engine.lanes import FAST_FLAGS, lane_sum


class Work(NamedTuple):
    """Particle data of a kernel call (arrays updated in place by the passes).

    ``pk`` holds 8 numbers per particle, one 64-byte row gathered by the pair pass:
    x, y, vx and vy estimated at t_n, d w(n - 1/2) / 2, d, vx and vy at n - 1/2.
    ``fk`` holds 4 accumulators per particle: fx, fy, sum of F_t (the torque after
    :func:`kick_drift`), and its kinetic stress term; ``pk[8i+5]`` (d at the start of
    a call, not read by the gather) receives its kinetic virial term; ``part`` (2, N)
    the kinetic energy terms (:func:`kinetic_energies`). ``half`` is dt/2 for the
    extrapolated velocity estimate (velocity mode 2), 0 for the half-step velocities
    (mode 0); ``lim2`` the squared largest allowed displacement of a step.
    """

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    w: np.ndarray
    dispx: np.ndarray
    dispy: np.ndarray
    diam: np.ndarray
    rad: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    inv_m: np.ndarray
    inv_i: np.ndarray
    lim2: np.ndarray
    pk: np.ndarray
    fk: np.ndarray
    part: np.ndarray
    half: float


class KineticSums(NamedTuple):
    """Sums over the particles of one kick (:func:`kinetic_pass`)."""

    sigma_k: float  # kinetic shear stress times L^2 at t_n: -sum m vx vy
    virial_k: float  # sum m |v|^2 at t_n
    ke: float  # KE(n + 1/2)
    ke_old: float  # KE(n - 1/2)
    ke_rot: float  # rotational KE(n + 1/2)
    ke_rot_old: float  # rotational KE(n - 1/2)


@njit(cache=True, error_model="numpy")
def make_work(pos, vel, angvel, disp, diam, mass, inertia, fprev, half, max_step_displacement):
    """The :class:`Work` of a kernel call: copies of the state arrays, the forces of the
    last evaluation in ``fk`` and the packed rows (:func:`pack_rows`)."""
    n = pos.shape[0]
    fk = np.zeros(4 * n)
    lim2 = np.empty(n)
    for i in range(n):
        lim = max_step_displacement * diam[i]
        lim2[i] = lim * lim  # a product, not pow (libm's pow has CPU-specific builds)
        fk[4 * i] = fprev[i, 0]
        fk[4 * i + 1] = fprev[i, 1]
    work = Work(
        pos[:, 0].copy(),
        pos[:, 1].copy(),
        vel[:, 0].copy(),
        vel[:, 1].copy(),
        angvel.copy(),
        disp[:, 0].copy(),
        disp[:, 1].copy(),
        diam,
        0.5 * diam,
        mass,
        inertia,
        1.0 / mass,
        1.0 / inertia,
        lim2,
        np.empty(8 * n),
        fk,
        np.empty((2, n)),
        half,
    )
    pack_rows(work)
    return work


@njit(cache=True, inline="always", error_model="numpy")
def _kick_one(i, work, dt, gdot, dgamma):
    """Kick + drift of particle i (SLLOD leapfrog); packs its row (all but the
    velocity estimate) and turns its F_t sum into the torque. Returns (vx, vy, w) at
    n - 1/2 and n + 1/2 and p_x(n), p_y(n) / m (means of the half steps)."""
    a = 4 * i
    fk = work.fk
    vx0 = work.vx[i]
    vy0 = work.vy[i]
    w0 = work.w[i]
    ax = fk[a] * work.inv_m[i]
    ay = fk[a + 1] * work.inv_m[i]
    tq = -work.rad[i] * fk[a + 2]
    fk[a + 2] = tq
    vy1 = vy0 + dt * ay
    vyn = 0.5 * (vy0 + vy1)
    vx1 = vx0 + dt * (ax - gdot * vyn)
    vxn = 0.5 * (vx0 + vx1)
    w1 = w0 + dt * tq * work.inv_i[i]
    work.vx[i] = vx1
    work.vy[i] = vy1
    work.w[i] = w1
    ddx = dt * vx1
    ddy = dt * vy1
    x1 = work.x[i] + ddx + dgamma * (work.y[i] + 0.5 * ddy)
    y1 = work.y[i] + ddy
    work.x[i] = x1
    work.y[i] = y1
    work.dispx[i] += ddx
    work.dispy[i] += ddy
    b = 8 * i
    pk = work.pk
    pk[b] = x1
    pk[b + 1] = y1
    pk[b + 4] = work.rad[i] * w1
    pk[b + 6] = vx1
    pk[b + 7] = vy1
    return vx0, vy0, w0, vx1, vy1, w1, vxn, vyn


@njit(cache=True, error_model="numpy")
def kick_drift(work, dt, gdot, dgamma):
    """Kick + drift of every particle (SLLOD leapfrog), packing the next step's rows
    (all but the velocity estimate, see :func:`post_kick`).

    Turns the F_t sums of :func:`scatter_pairs` into torques (fk[4i+2] becomes the
    torque) and leaves each particle's kinetic stress and virial terms at t_n in the
    free slots fk[4i+3] and pk[8i+5] for :func:`kinetic_pass`. Elementwise, no
    reduction (no new arrays either, which would stop LLVM from vectorising it):
    strict arithmetic, the same bits for every vector width.
    """
    mass = work.mass
    for i in range(mass.shape[0]):
        m = mass[i]
        _, _, _, _, _, _, vxn, vyn = _kick_one(i, work, dt, gdot, dgamma)
        work.fk[4 * i + 3] = -(m * vxn * vyn)
        work.pk[8 * i + 5] = m * (vxn * vxn + vyn * vyn)


@njit(cache=True, error_model="numpy", fastmath=FAST_FLAGS)
def kick_drift_fast(work, dt, gdot, dgamma, ke_old, kr_old):
    """:func:`kick_drift` + :func:`kinetic_pass` with fast-math sums (opt-in, results
    depend on the CPU). Returns the :class:`KineticSums`."""
    mass = work.mass
    inertia = work.inertia
    sig_k = 0.0
    pkin = 0.0
    ke = 0.0
    kr = 0.0
    for i in range(mass.shape[0]):
        m = mass[i]
        _, _, _, vx1, vy1, w1, vxn, vyn = _kick_one(i, work, dt, gdot, dgamma)
        sig_k -= m * vxn * vyn
        pkin += m * (vxn * vxn + vyn * vyn)
        ke += 0.5 * m * (vx1 * vx1 + vy1 * vy1)
        kr += 0.5 * inertia[i] * w1 * w1
    return KineticSums(sig_k, pkin, ke, ke_old, kr, kr_old)


@njit(cache=True, error_model="numpy")
def kinetic_energies(work):
    """(KE, KE_rot) of the current half-step velocities: terms computed elementwise
    into ``work.part``, summed by :func:`lane_sum`. :func:`kinetic_pass` calls it after
    every kick, :func:`jamshear.engine.integrator.advance` once at the start of a call,
    so the energies at n - 1/2 of a call's first step are bit-identical to those the
    previous step computed (a run cut into calls is one run)."""
    vx = work.vx
    vy = work.vy
    w = work.w
    mass = work.mass
    inertia = work.inertia
    p_ke = work.part[0]
    p_kr = work.part[1]
    for i in range(vx.shape[0]):
        p_ke[i] = 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i])
        p_kr[i] = 0.5 * inertia[i] * w[i] * w[i]
    ke = lane_sum(p_ke)
    kr = lane_sum(p_kr)
    return ke, kr


@njit(cache=True, error_model="numpy")
def kinetic_pass(work, ke_old, kr_old):
    """After the kick: the :class:`KineticSums`, each in the fixed order of
    :func:`lane_sum` -- the stress and virial terms that :func:`kick_drift` left in
    the rows, the energies at n + 1/2 from :func:`kinetic_energies`; ``ke_old`` and
    ``kr_old`` are those at n - 1/2 (the previous step's, or :func:`kinetic_energies`
    at the start of a call: the same function of the same velocities)."""
    sig = lane_sum(work.fk[3::4])
    vir = lane_sum(work.pk[5::8])
    ke, kr = kinetic_energies(work)
    return KineticSums(sig, vir, ke, ke_old, kr, kr_old)


@njit(cache=True, inline="always", error_model="numpy")
def _estimate(v, f, inv_m, half):
    """Velocity estimate at t_n for the dashpots, v(n) = v(n - 1/2) + dt/2 F(n-1)/m.
    Strict arithmetic, one expression for both callers (:func:`pack_rows` at the
    start of a call, from the saved forces; :func:`post_kick` after every kick), so
    that a run cut into several calls is bit-identical to one call."""
    return v + half * f * inv_m


@njit(cache=True, error_model="numpy")
def pack_rows(work):
    """Fill the packed rows ``work.pk`` that :func:`gather_pairs` reads: x, y, the
    velocity estimate at t_n, rad w, d, and the half-step velocity; ``work.fk`` holds
    the forces of the last evaluation."""
    x = work.x
    y = work.y
    vx = work.vx
    vy = work.vy
    w = work.w
    rad = work.rad
    diam = work.diam
    fk = work.fk
    inv_m = work.inv_m
    half = work.half
    pk = work.pk
    for i in range(x.shape[0]):
        b = 8 * i
        pk[b] = x[i]
        pk[b + 1] = y[i]
        pk[b + 2] = _estimate(vx[i], fk[4 * i], inv_m[i], half)
        pk[b + 3] = _estimate(vy[i], fk[4 * i + 1], inv_m[i], half)
        pk[b + 4] = rad[i] * w[i]
        pk[b + 5] = diam[i]
        pk[b + 6] = vx[i]
        pk[b + 7] = vy[i]


@njit(cache=True, error_model="numpy")
def post_kick(work, dt):
    """After the kick: the velocity estimate for the next step (:func:`_estimate`),
    and the checks. Returns (first particle whose last step exceeded its limit or is
    not finite, or -1; the largest squared non-affine displacement since the last
    build)."""
    vx = work.vx
    vy = work.vy
    fk = work.fk
    inv_m = work.inv_m
    half = work.half
    pk = work.pk
    dispx = work.dispx
    dispy = work.dispy
    lim2 = work.lim2
    n = lim2.shape[0]
    err = -1
    dmax2 = 0.0
    for i in range(n):
        vxi = vx[i]
        vyi = vy[i]
        pk[8 * i + 2] = _estimate(vxi, fk[4 * i], inv_m[i], half)
        pk[8 * i + 3] = _estimate(vyi, fk[4 * i + 1], inv_m[i], half)
        step2 = dt * dt * (vxi * vxi + vyi * vyi)
        if not (step2 <= lim2[i]):
            if err < 0:
                err = i
        d2 = dispx[i] * dispx[i] + dispy[i] * dispy[i]
        if d2 > dmax2:
            dmax2 = d2
    return err, dmax2
