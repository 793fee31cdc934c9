"""The particle pass of a kernel step (see :mod:`jamshear.engine.integrator`) and its
bundle.

:class:`Work` holds structure-of-arrays working copies of the particle data, the packed
rows that :func:`jamshear.engine.pair_passes.gather_pairs` reads, the force accumulators
and per-particle constants; :func:`make_work` sets it up. After the pair passes a step
runs :func:`kick_drift` (SLLOD kick + drift, the dashpot velocity estimate, the kinetic
sums and the checks; four particles per vector, :mod:`jamshear.engine.simd`). The
kinetic sums come back as a :class:`KineticSums`, in the fixed order of
:func:`jamshear.engine.lanes.lane_sum`. The opt-in fast-math path runs
:func:`kick_drift_fast` and :func:`post_kick` instead.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from jamshear.engine import simd
from jamshear.engine.lanes import FAST_FLAGS, lane_sum


class Work(NamedTuple):
    """Particle data of a kernel call (arrays updated in place by the passes).

    ``pk`` holds 8 numbers per particle, one 64-byte row gathered by the pair pass:
    x, y, vx and vy estimated at t_n, d w(n - 1/2) / 2, d, vx and vy at n - 1/2.
    ``fk`` holds 4 numbers per particle, one 32-byte row: fx, fy, sum of F_t (the
    torque after :func:`kick_drift`) and a zero (the row is read and written as one
    vector); ``pk[8i+5]`` (d at the start of a call) is not read by the gather, and
    the kick leaves scratch there; ``part`` (2, N) the kinetic energy terms of
    :func:`kinetic_energies` (at the start of a call). ``half`` is dt/2 for the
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
    """Sums over the particles of one kick (:func:`kick_drift`)."""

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
    """Kick + drift of particle i (SLLOD leapfrog); packs its next row (with the velocity
    estimate, :func:`_estimate`) and turns its F_t sum into the torque. Returns (vx, vy,
    w) at n - 1/2 and n + 1/2 and p_x(n), p_y(n) / m (means of the half steps). The
    scalar form of :func:`_kick4`."""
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
    pk[b + 2] = _estimate(vx1, fk[a], work.inv_m[i], work.half)
    pk[b + 3] = _estimate(vy1, fk[a + 1], work.inv_m[i], work.half)
    pk[b + 4] = work.rad[i] * w1
    pk[b + 6] = vx1
    pk[b + 7] = vy1
    return vx0, vy0, w0, vx1, vy1, w1, vxn, vyn


@njit(cache=True, inline="always", error_model="numpy")
def _kick4(i, work, vdt, vgdot, vdgamma, vhalf, half_, zero, vdt2):
    """:func:`_kick_one` of particles i ... i + 3 in vector lanes (the same expressions,
    lane by lane). The force rows are loaded and transposed (fx, fy, F_t of four
    particles), the next rows packed by two transposes and stored as two vectors per
    particle. Returns their terms of the kinetic sums (:func:`_kinetic_terms`) and of
    the checks (:func:`_check_one`): (KE, KE_rot, -m vx vy, m |v|^2, |disp|^2, whether
    any step exceeded its limit)."""
    fk = work.fk
    pk = work.pk
    a = 4 * i
    fx, fy, ft, _ = simd.transpose4(
        simd.load4(fk, a), simd.load4(fk, a + 4), simd.load4(fk, a + 8), simd.load4(fk, a + 12)
    )
    inv_m = simd.load4(work.inv_m, i)
    rad = simd.load4(work.rad, i)
    vx0 = simd.load4(work.vx, i)
    vy0 = simd.load4(work.vy, i)
    w0 = simd.load4(work.w, i)
    ax = simd.vmul(fx, inv_m)
    ay = simd.vmul(fy, inv_m)
    tq = simd.vmul(simd.vneg(rad), ft)
    vy1 = simd.vadd(vy0, simd.vmul(vdt, ay))
    vyn = simd.vmul(half_, simd.vadd(vy0, vy1))
    vx1 = simd.vadd(vx0, simd.vmul(vdt, simd.vsub(ax, simd.vmul(vgdot, vyn))))
    vxn = simd.vmul(half_, simd.vadd(vx0, vx1))
    w1 = simd.vadd(w0, simd.vmul(simd.vmul(vdt, tq), simd.load4(work.inv_i, i)))
    simd.store4(work.vx, i, vx1)
    simd.store4(work.vy, i, vy1)
    simd.store4(work.w, i, w1)
    ddx = simd.vmul(vdt, vx1)
    ddy = simd.vmul(vdt, vy1)
    y0 = simd.load4(work.y, i)
    x1 = simd.vadd(
        simd.vadd(simd.load4(work.x, i), ddx),
        simd.vmul(vdgamma, simd.vadd(y0, simd.vmul(half_, ddy))),
    )
    y1 = simd.vadd(y0, ddy)
    simd.store4(work.x, i, x1)
    simd.store4(work.y, i, y1)
    dispx = simd.vadd(simd.load4(work.dispx, i), ddx)
    dispy = simd.vadd(simd.load4(work.dispy, i), ddy)
    simd.store4(work.dispx, i, dispx)
    simd.store4(work.dispy, i, dispy)
    ex = simd.vadd(vx1, simd.vmul(simd.vmul(vhalf, fx), inv_m))
    ey = simd.vadd(vy1, simd.vmul(simd.vmul(vhalf, fy), inv_m))
    rw = simd.vmul(rad, w1)
    m = simd.load4(work.mass, i)
    v1sq = simd.vadd(simd.vmul(vx1, vx1), simd.vmul(vy1, vy1))
    ke = simd.vmul(simd.vmul(half_, m), v1sq)
    kr = simd.vmul(simd.vmul(simd.vmul(half_, simd.load4(work.inertia, i)), w1), w1)
    sg = simd.vneg(simd.vmul(simd.vmul(m, vxn), vyn))
    kv = simd.vmul(m, simd.vadd(simd.vmul(vxn, vxn), simd.vmul(vyn, vyn)))
    d2 = simd.vadd(simd.vmul(dispx, dispx), simd.vmul(dispy, dispy))
    bad = simd.any_not_le(simd.vmul(vdt2, v1sq), simd.load4(work.lim2, i))
    f0, f1, f2, f3 = simd.transpose4(fx, fy, tq, zero)
    simd.store4(fk, a, f0)
    simd.store4(fk, a + 4, f1)
    simd.store4(fk, a + 8, f2)
    simd.store4(fk, a + 12, f3)
    b = 8 * i
    r0, r1, r2, r3 = simd.transpose4(x1, y1, ex, ey)
    q0, q1, q2, q3 = simd.transpose4(rw, kv, vx1, vy1)
    simd.store4(pk, b, r0)
    simd.store4(pk, b + 4, q0)
    simd.store4(pk, b + 8, r1)
    simd.store4(pk, b + 12, q1)
    simd.store4(pk, b + 16, r2)
    simd.store4(pk, b + 20, q2)
    simd.store4(pk, b + 24, r3)
    simd.store4(pk, b + 28, q3)
    return ke, kr, sg, kv, d2, bad


@njit(cache=True, inline="always", error_model="numpy")
def _kinetic_terms(i, work, vxn, vyn):
    """Particle i's terms of the kinetic sums: KE(n + 1/2), KE_rot(n + 1/2) (the
    expressions of :func:`kinetic_energies`), -m vx vy and m |v|^2 at t_n."""
    m = work.mass[i]
    vx = work.vx[i]
    vy = work.vy[i]
    w = work.w[i]
    return (
        0.5 * m * (vx * vx + vy * vy),
        0.5 * work.inertia[i] * w * w,
        -(m * vxn * vyn),
        m * (vxn * vxn + vyn * vyn),
    )


@njit(cache=True, inline="always", error_model="numpy")
def _check_one(i, work, dt):
    """Particle i's checks after its kick: (whether its last step exceeded its limit or
    is not finite, its squared non-affine displacement since the last build)."""
    vxi = work.vx[i]
    vyi = work.vy[i]
    step2 = dt * dt * (vxi * vxi + vyi * vyi)
    d2 = work.dispx[i] * work.dispx[i] + work.dispy[i] * work.dispy[i]
    return not (step2 <= work.lim2[i]), d2


@njit(cache=True, inline="always", error_model="numpy")
def _combine(lo, hi):
    """The fixed combination of :func:`jamshear.engine.lanes.lane_sum`'s eight lanes
    (lanes 0-3 in ``lo``, 4-7 in ``hi``)."""
    return ((simd.lane(lo, 0) + simd.lane(lo, 1)) + (simd.lane(lo, 2) + simd.lane(lo, 3))) + (
        (simd.lane(hi, 0) + simd.lane(hi, 1)) + (simd.lane(hi, 2) + simd.lane(hi, 3))
    )


@njit(cache=True, error_model="numpy")
def kick_drift(work, dt, gdot, dgamma, ke_old, kr_old):
    """Kick + drift of every particle (SLLOD leapfrog), packing the next step's rows
    with the velocity estimate for the dashpots (:func:`_estimate`), with the kinetic
    sums and the checks. Returns (:class:`KineticSums`, the first particle whose step
    exceeded its limit or is not finite or -1, the largest squared non-affine
    displacement since the last build).

    Turns the F_t sums of :func:`scatter_pairs` into torques (fk[4i+2] becomes the
    torque). Eight particles per iteration, two vectors of four (:func:`_kick4`), whose
    kinetic terms go to eight lane accumulators: particle i to lane i % 8, combined as
    :func:`jamshear.engine.lanes.lane_sum` combines them, then the last n % 8 particles
    one at a time in order -- the bits of ``lane_sum`` over the terms. The largest
    displacement is a maximum (the same whatever the order). Strict arithmetic.
    ``ke_old``, ``kr_old``: the energies at n - 1/2 (the previous step's, or
    :func:`kinetic_energies` at the start of a call: the same expressions of the same
    velocities).
    """
    n = work.mass.shape[0]
    vdt = simd.splat4(dt)
    vgdot = simd.splat4(gdot)
    vdgamma = simd.splat4(dgamma)
    vhalf = simd.splat4(work.half)
    half_ = simd.splat4(0.5)
    zero = simd.splat4(0.0)
    vdt2 = simd.splat4(dt * dt)
    ke_lo = zero
    ke_hi = zero
    kr_lo = zero
    kr_hi = zero
    sg_lo = zero
    sg_hi = zero
    kv_lo = zero
    kv_hi = zero
    dmax = zero
    err = -1
    for b in range(n // 8):
        i = 8 * b
        ke, kr, sg, kv, d2, bad = _kick4(i, work, vdt, vgdot, vdgamma, vhalf, half_, zero, vdt2)
        ke_lo = simd.vadd(ke_lo, ke)
        kr_lo = simd.vadd(kr_lo, kr)
        sg_lo = simd.vadd(sg_lo, sg)
        kv_lo = simd.vadd(kv_lo, kv)
        dmax = simd.select_gt(d2, dmax, d2, dmax)
        if bad and err < 0:
            err = _first_bad(work, dt, i)
        ke, kr, sg, kv, d2, bad = _kick4(i + 4, work, vdt, vgdot, vdgamma, vhalf, half_, zero, vdt2)
        ke_hi = simd.vadd(ke_hi, ke)
        kr_hi = simd.vadd(kr_hi, kr)
        sg_hi = simd.vadd(sg_hi, sg)
        kv_hi = simd.vadd(kv_hi, kv)
        dmax = simd.select_gt(d2, dmax, d2, dmax)
        if bad and err < 0:
            err = _first_bad(work, dt, i + 4)
    ke_s = _combine(ke_lo, ke_hi)
    kr_s = _combine(kr_lo, kr_hi)
    sg_s = _combine(sg_lo, sg_hi)
    kv_s = _combine(kv_lo, kv_hi)
    dmax2 = 0.0
    for lane_d2 in (simd.lane(dmax, 0), simd.lane(dmax, 1), simd.lane(dmax, 2), simd.lane(dmax, 3)):
        if lane_d2 > dmax2:
            dmax2 = lane_d2
    for i in range(8 * (n // 8), n):
        _, _, _, _, _, _, vxn, vyn = _kick_one(i, work, dt, gdot, dgamma)
        ke, kr, sg, kv = _kinetic_terms(i, work, vxn, vyn)
        ke_s += ke
        kr_s += kr
        sg_s += sg
        kv_s += kv
        bad1, d2 = _check_one(i, work, dt)
        if bad1 and err < 0:
            err = i
        if d2 > dmax2:
            dmax2 = d2
    return KineticSums(sg_s, kv_s, ke_s, ke_old, kr_s, kr_old), err, dmax2


@njit(cache=True, error_model="numpy")
def _first_bad(work, dt, i):
    """The first of particles i ... i + 3 whose step exceeded its limit (one exists)."""
    for k in range(i, i + 4):
        bad, _ = _check_one(k, work, dt)
        if bad:
            return k
    return i


@njit(cache=True, error_model="numpy", fastmath=FAST_FLAGS)
def kick_drift_fast(work, dt, gdot, dgamma, ke_old, kr_old):
    """:func:`kick_drift`'s kick and sums with fast-math sums (opt-in, results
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
    into ``work.part``, summed by :func:`lane_sum`. :func:`jamshear.engine.integrator.advance`
    calls it once at the start of a call; after every kick :func:`kick_drift` computes
    the same terms with the same expressions, so the energies at n - 1/2 of a call's
    first step are bit-identical to those the previous step computed (a run cut into
    calls is one run)."""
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
    """The checks after :func:`kick_drift_fast` (the portable :func:`kick_drift` makes
    them itself). Returns (first particle whose last step exceeded its limit or is not
    finite, or -1; the largest squared non-affine displacement since the last build)."""
    err = -1
    dmax2 = 0.0
    for i in range(work.lim2.shape[0]):
        bad, d2 = _check_one(i, work, dt)
        if bad and err < 0:
            err = i
        if d2 > dmax2:
            dmax2 = d2
    return err, dmax2
