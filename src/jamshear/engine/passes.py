"""The per-step passes of the kernel (see :mod:`jamshear.engine.integrator`), and the two
bundles they work on.

* :class:`Work` -- structure-of-arrays working copies of the particle data, the packed
  rows that the pair gather reads, the force accumulators and per-particle constants;
* :class:`Pairs` -- the flat pair list of the last neighbour-list build and the
  per-step pair buffers.

A step runs :func:`gather_pairs` -> :func:`geometry_pass` -> :func:`contact_pass` ->
:func:`scatter_pairs` -> :func:`kick_drift` -> :func:`post_kick`. The sums a pass takes
(stress, virial, energies, counts) come back as named tuples (:class:`ContactSums`,
:class:`KineticSums`). :func:`make_work` and :func:`make_pairs` set the bundles up, for
:func:`jamshear.engine.integrator.advance` and for the benchmark alike.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from jamshear.engine.contact import pair_force

#: Lanes of the fixed-order sums (:func:`lane_sum`).
LANES = 8
#: fast-math flags of the opt-in fast passes (``JAMSHEAR_FASTMATH=1``): re-association,
#: FMA contraction, no signed zeros; never "no NaNs" (the blow-up check needs NaN).
FAST_FLAGS = {"reassoc", "contract", "nsz"}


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


class Pairs(NamedTuple):
    """The flat pair list and per-step buffers.

    ``pi, pj``: the two indices (unsigned, so that indexing needs no wrap-around
    test); ``ox = kx L`` and ``oy = ky`` the fixed image offsets (the shift term is
    oy s(t)); ``dij = (d_i + d_j)/2``; ``code`` the contact code (0 open, 1 sticking,
    3 sliding) as float64. Buffers: ``g`` (7, M) from :func:`gather_pairs`, ``geo``
    (3, M) from :func:`geometry_pass`, ``fpair`` (3, M) from :func:`contact_pass` and
    ``part`` (3, M), each pair's terms of the :class:`ContactSums`.
    """

    pi: np.ndarray
    pj: np.ndarray
    ox: np.ndarray
    oy: np.ndarray
    dij: np.ndarray
    code: np.ndarray
    g: np.ndarray
    geo: np.ndarray
    fpair: np.ndarray
    part: np.ndarray


class ContactSums(NamedTuple):
    """Sums over the pairs of one force evaluation (:func:`contact_pass`)."""

    sigma_c: float  # contact shear stress times L^2: -sum dx F_y
    virial: float  # sum r_ij . F_ij
    u_el: float  # elastic energy (0 unless asked for)
    n_contact: float  # touching pairs
    n_slide_gain: float  # sliding pairs with F_t v_t > 0 (the paper-rule trap)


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


@njit(cache=True)
def make_pairs(start, nbr_j, kx, ky, inc, diam, box):
    """The :class:`Pairs` of a neighbour list (CSR ``start``/``nbr_j``, images kx, ky,
    contact flags ``inc``), done at every rebuild."""
    n = start.shape[0] - 1
    m = nbr_j.shape[0]
    pi = np.empty(m, dtype=np.uint32)
    pj = np.empty(m, dtype=np.uint32)
    ox = np.empty(m)
    oy = np.empty(m)
    dij = np.empty(m)
    code = np.empty(m)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = nbr_j[k]
            pi[k] = i
            pj[k] = j
            ox[k] = kx[k] * box
            oy[k] = ky[k]
            dij[k] = 0.5 * (diam[i] + diam[j])
            code[k] = inc[k]
    return Pairs(
        pi,
        pj,
        ox,
        oy,
        dij,
        code,
        np.empty((7, m)),
        np.empty((3, m)),
        np.empty((3, m)),
        np.empty((3, m)),
    )


@njit(cache=True, error_model="numpy")
def lane_sum(a):
    """Sum of a 1-d array in an order fixed by its length alone.

    Eight partial sums s_l = a[l] + a[l + 8] + a[l + 16] + ... (each a sequential IEEE
    sum), combined as ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)), then the last
    len % 8 elements in sequence. The eight chains are independent, so LLVM may keep
    them in vector registers of any width (or none) without changing a bit, which a
    re-associated (fast-math) sum would not guarantee.
    """
    n = a.shape[0]
    nb = n // LANES
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    s4 = 0.0
    s5 = 0.0
    s6 = 0.0
    s7 = 0.0
    for b in range(nb):
        k = LANES * b
        s0 += a[k]
        s1 += a[k + 1]
        s2 += a[k + 2]
        s3 += a[k + 3]
        s4 += a[k + 4]
        s5 += a[k + 5]
        s6 += a[k + 6]
        s7 += a[k + 7]
    s = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))
    for k in range(LANES * nb, n):
        s += a[k]
    return s


@njit(cache=True, error_model="numpy")
def gather_pairs(pk, pairs, shift, box):
    """Pass 1 (scalar gathers): per-pair separations and relative velocities into
    ``pairs.g`` = dx, dy, dvx, dvy (estimate at t_n, without the streaming part),
    dvx, dvy at n - 1/2 and w_roll = (d_i w_i + d_j w_j) / 2."""
    pi = pairs.pi
    pj = pairs.pj
    ox = pairs.ox
    oy = pairs.oy
    g = pairs.g
    m = pi.shape[0]
    gdx = g[0]
    gdy = g[1]
    gvx = g[2]
    gvy = g[3]
    ghx = g[4]
    ghy = g[5]
    gws = g[6]
    eight = np.uint32(8)
    for k in range(m):
        i = pi[k] * eight
        j = pj[k] * eight
        o = oy[k]
        gdx[k] = pk[i] - pk[j] + ox[k] + o * shift
        gdy[k] = pk[i + 1] - pk[j + 1] + o * box
        gvx[k] = pk[i + 2] - pk[j + 2]
        gvy[k] = pk[i + 3] - pk[j + 3]
        ghx[k] = pk[i + 6] - pk[j + 6]
        ghy[k] = pk[i + 7] - pk[j + 7]
        gws[k] = pk[i + 4] + pk[j + 4]


@njit(cache=True, error_model="numpy")
def geometry_pass(pairs):
    """Pass 2 (vectorised): unit normal and overlap of every pair, ``pairs.geo`` =
    (n_x, n_y, xi = d_ij - r). Kept apart from the contact law so that the long
    sqrt -> division chain overlaps across pairs (a fused loop is ~15 % slower)."""
    g = pairs.g
    dij = pairs.dij
    geo = pairs.geo
    m = dij.shape[0]
    gdx = g[0]
    gdy = g[1]
    gnx = geo[0]
    gny = geo[1]
    gxi = geo[2]
    for k in range(m):
        dx = gdx[k]
        dy = gdy[k]
        r2 = dx * dx + dy * dy
        nonzero = r2 > 0.0
        r = math.sqrt(r2)
        inv_r = 1.0 / (r if nonzero else 1.0)
        gnx[k] = dx * inv_r if nonzero else 1.0  # coincident centres: a fixed direction
        gny[k] = dy * inv_r
        gxi[k] = dij[k] - r


@njit(cache=True, inline="always", error_model="numpy")
def _law_of_pair(k, pairs, delta, law, dt, gdot, gdot_half):
    """The contact law of pair k: writes its force, history and code, returns
    (dx, dy, fx, fy, xi, delta used, touching, sliding with F_t v_t > 0)."""
    g = pairs.g
    geo = pairs.geo
    dx = g[0, k]
    dy = g[1, k]
    nx = geo[0, k]
    ny = geo[1, k]
    xi = geo[2, k]
    touch = xi >= 0.0
    ws = g[6, k]
    vt_half = -(g[4, k] + gdot_half * dy) * ny + g[5, k] * nx - ws
    d0 = delta[k] + (dt * vt_half if pairs.code[k] == 1.0 else 0.0)
    fx, fy, ft, dnew, pw, sliding = pair_force(
        nx,
        ny,
        xi,
        g[2, k] + gdot * dy,
        g[3, k],
        ws,
        d0,
        law.k_n,
        law.k_t,
        law.eta_n,
        law.eta_t,
        law.mu,
        law.history,
    )
    tf = 1.0 if touch else 0.0
    fx *= tf
    fy *= tf
    pairs.fpair[0, k] = fx
    pairs.fpair[1, k] = fy
    pairs.fpair[2, k] = ft * tf
    delta[k] = dnew * tf
    pairs.code[k] = tf * (3.0 if sliding else 1.0)
    return dx, dy, fx, fy, xi, d0, touch, touch and sliding and pw > 0.0


@njit(cache=True, error_model="numpy")
def contact_pass(pairs, delta, law, dt, gdot, gdot_half, want_energy):
    """Pass 3 (vectorised, no gathers): the contact law for every listed pair.

    History leapfrog: a pair that was touching and sticking at the last evaluation
    (code 1) first advances delta += dt v_t(n - 1/2) with the half-step velocities.
    Open pairs (xi < 0) get zero force, delta = 0 and code 0 (masks, no branches).
    Writes ``pairs.fpair`` = (fx, fy, F_t), updates ``delta`` and ``pairs.code``;
    returns the :class:`ContactSums` (the elastic energy only if ``want_energy``).
    Strict IEEE arithmetic: the loop has no floating-point reduction (each pair's
    terms go to ``pairs.part``; the counts are integers), so LLVM vectorises it
    without re-association and every vector width gives the same bits.
    """
    k_n = law.k_n
    k_t = law.k_t
    psig = pairs.part[0]
    pvir = pairs.part[1]
    pu = pairs.part[2]
    ncontact = 0
    nslide = 0
    for k in range(delta.shape[0]):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            k, pairs, delta, law, dt, gdot, gdot_half
        )
        tf = 1.0 if touch else 0.0
        psig[k] = -(dx * fy)
        pvir[k] = dx * fx + dy * fy
        pu[k] = tf * (0.5 * k_n * xi * xi + 0.5 * k_t * d0 * d0) if want_energy else 0.0
        ncontact += 1 if touch else 0
        nslide += 1 if gain else 0
    u_el = lane_sum(pu) if want_energy else 0.0
    return ContactSums(lane_sum(psig), lane_sum(pvir), u_el, float(ncontact), float(nslide))


@njit(cache=True, error_model="numpy", fastmath=FAST_FLAGS)
def contact_pass_fast(pairs, delta, law, dt, gdot, gdot_half, want_energy):
    """:func:`contact_pass` with fast-math sums (opt-in, results depend on the CPU):
    the sums are re-associated into vector registers of the target's width and
    multiplies and adds may be fused."""
    k_n = law.k_n
    k_t = law.k_t
    sig_c = 0.0
    pvir = 0.0
    u_el = 0.0
    ncontact = 0
    nslide = 0
    for k in range(delta.shape[0]):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            k, pairs, delta, law, dt, gdot, gdot_half
        )
        tf = 1.0 if touch else 0.0
        sig_c -= dx * fy
        pvir += dx * fx + dy * fy
        if want_energy:
            u_el += tf * (0.5 * k_n * xi * xi + 0.5 * k_t * d0 * d0)
        ncontact += 1 if touch else 0
        nslide += 1 if gain else 0
    return ContactSums(sig_c, pvir, u_el, float(ncontact), float(nslide))


@njit(cache=True, error_model="numpy")
def scatter_pairs(pairs, fk):
    """Pass 4 (scalar scatters): add the pair forces to fk (4 per particle: fx, fy,
    sum of F_t). Every pair of particle i has the lever arm d_i / 2, so its torque is
    -d_i / 2 times that sum (applied in :func:`kick_drift`)."""
    pi = pairs.pi
    pj = pairs.pj
    fpair = pairs.fpair
    m = pi.shape[0]
    ffx = fpair[0]
    ffy = fpair[1]
    fft = fpair[2]
    four = np.uint32(4)
    for k in range(m):
        i = pi[k] * four
        j = pj[k] * four
        fx = ffx[k]
        fy = ffy[k]
        ft = fft[k]
        fk[i] += fx
        fk[i + 1] += fy
        fk[i + 2] += ft
        fk[j] -= fx
        fk[j + 1] -= fy
        fk[j + 2] += ft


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
