"""The pair passes of a kernel step (see :mod:`jamshear.engine.integrator`) and their bundle.

:class:`Pairs` holds the flat pair list of the last neighbour-list build (indices, image
offsets, d_ij, contact codes) and the per-step pair buffers; :func:`make_pairs` builds it.
A step runs :func:`gather_pairs` (with the geometry) -> :func:`contact_pass` ->
:func:`scatter_pairs` on each chunk of :data:`CHUNK` pairs
(:func:`jamshear.engine.integrator.pair_passes`), then the particle pass of
:mod:`jamshear.engine.particle_passes`. The contact pass leaves each pair's terms of
the sums (stress, virial, energy) in ``part``; :func:`contact_sums` takes them in fixed
order (:func:`jamshear.engine.lanes.lane_sum`) as a :class:`ContactSums`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from jamshear.engine import simd
from jamshear.engine.contact import (
    HISTORY_PAPER,
    HISTORY_TRUNCATE,
    NORMAL_HOOKE,
    TANGENTIAL_CONSTANT,
    TANGENTIAL_MINDLIN,
    mindlin_increment,
    normal_energy,
    pair_force,
)
from jamshear.engine.lanes import FAST_FLAGS, lane_sum


class Pairs(NamedTuple):
    """The flat pair list and per-step buffers.

    ``pi, pj``: the two indices (unsigned, so that indexing needs no wrap-around
    test); ``ox = kx L`` and ``oy = ky`` the fixed image offsets (the shift term is
    oy s(t)); ``dij = (d_i + d_j)/2``; ``code`` the contact code (0 open, 1 sticking,
    3 sliding) as float64. Chunk buffers (one column per pair of the chunk, at most
    :data:`CHUNK`): ``g`` (7, .) and ``geo`` (3, .) from :func:`gather_pairs`,
    ``fpair`` (3, .) from :func:`contact_pass`; and ``part`` (3, M), each pair's terms
    of the :class:`ContactSums`.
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


#: pairs per chunk: a step runs gather -> contact law -> scatter on one chunk of the
#: pair list after the other, so that the chunk buffers (``g``, ``geo``, ``fpair``:
#: 13 numbers per pair) stay in the L1/L2 cache instead of streaming through memory
#: between the passes (measured: docs/performance.md). A multiple of 8.
CHUNK = 2048


class ContactSums(NamedTuple):
    """Sums over the pairs of one force evaluation (:func:`contact_pass`)."""

    sigma_c: float  # contact shear stress times L^2: -sum dx F_y
    virial: float  # sum r_ij . F_ij
    u_el: float  # elastic energy (0 unless asked for)
    n_contact: float  # touching pairs
    n_slide_gain: float  # sliding pairs with F_t v_t > 0 (the paper-rule trap)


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
    c = min(m, CHUNK)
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
        np.empty((7, c)),
        np.empty((3, c)),
        np.empty((3, c)),
        np.empty((3, m)),
    )


@njit(cache=True, inline="always", error_model="numpy")
def _geometry(dx, dy, dij):
    """Unit normal and overlap of one pair: (n_x, n_y, xi = d_ij - r); coincident
    centres get a fixed direction. The scalar form of :func:`_geometry4`, lane for lane
    the same IEEE operations."""
    r2 = dx * dx + dy * dy
    nonzero = r2 > 0.0
    r = math.sqrt(r2)
    inv_r = 1.0 / (r if nonzero else 1.0)
    return (dx * inv_r if nonzero else 1.0), dy * inv_r, dij - r


@njit(cache=True, inline="always", error_model="numpy")
def _geometry4(dx, dy, dij):
    """:func:`_geometry` of four pairs in vector lanes."""
    one = simd.splat4(1.0)
    zero = simd.splat4(0.0)
    r2 = simd.vadd(simd.vmul(dx, dx), simd.vmul(dy, dy))
    r = simd.vsqrt(r2)
    inv_r = simd.vdiv(one, simd.select_gt(r2, zero, r, one))
    nx = simd.select_gt(r2, zero, simd.vmul(dx, inv_r), one)
    return nx, simd.vmul(dy, inv_r), simd.vsub(dij, r)


@njit(cache=True, inline="always", error_model="numpy")
def _row_differences(pk, i, j):
    """The packed rows of one pair (offsets i, j into ``pk``) as two vectors: (x, y, vx,
    vy of the estimate) of i minus those of j, and (d_i w_i / 2 + d_j w_j / 2, -, vx, vy
    at n - 1/2 of i minus those of j)."""
    lo = simd.vsub(simd.load4(pk, i), simd.load4(pk, j))
    hi_i = simd.load4(pk, i + 4)
    hi_j = simd.load4(pk, j + 4)
    return lo, simd.blend_first(simd.vadd(hi_i, hi_j), simd.vsub(hi_i, hi_j))


@njit(cache=True, error_model="numpy")
def gather_pairs(pk, pairs, shift, box, k0, k1):
    """Pass 1 (row gathers + geometry): per-pair separations and relative velocities
    into ``pairs.g`` = dx, dy, dvx, dvy (estimate at t_n, without the streaming part),
    dvx, dvy at n - 1/2 and w_roll = (d_i w_i + d_j w_j) / 2; unit normals and overlaps
    into ``pairs.geo`` = (n_x, n_y, xi = d_ij - r).

    Four pairs per iteration (:mod:`jamshear.engine.simd`): each particle's packed row is
    two vector loads, the differences of the rows of i and j are taken lane-wise,
    transposed 4 x 4 into one vector per quantity and stored four pairs at a time, and
    the geometry runs on those vectors before they are stored. The same IEEE operations
    as the scalar form (the tail pairs) in the same order, so the bits of one pair at a
    time (10 vector stores and 16 row loads per 4 pairs instead of 40 scalar stores and
    56 loads).
    """
    # the chunk's views (contiguous 1-d slices), indexed from 0 like the buffers
    pi = pairs.pi[k0:k1]
    pj = pairs.pj[k0:k1]
    ox = pairs.ox[k0:k1]
    oy = pairs.oy[k0:k1]
    dij = pairs.dij[k0:k1]
    g = pairs.g
    geo = pairs.geo
    m = k1 - k0
    gdx = g[0]
    gdy = g[1]
    gvx = g[2]
    gvy = g[3]
    ghx = g[4]
    ghy = g[5]
    gws = g[6]
    gnx = geo[0]
    gny = geo[1]
    gxi = geo[2]
    eight = np.uint32(8)
    vshift = simd.splat4(shift)
    vbox = simd.splat4(box)
    for b in range(m // 4):
        k = 4 * b
        a0, b0 = _row_differences(pk, pi[k] * eight, pj[k] * eight)
        a1, b1 = _row_differences(pk, pi[k + 1] * eight, pj[k + 1] * eight)
        a2, b2 = _row_differences(pk, pi[k + 2] * eight, pj[k + 2] * eight)
        a3, b3 = _row_differences(pk, pi[k + 3] * eight, pj[k + 3] * eight)
        ddx, ddy, dvx, dvy = simd.transpose4(a0, a1, a2, a3)
        ws, _, dhx, dhy = simd.transpose4(b0, b1, b2, b3)
        o = simd.load4(oy, k)
        dx = simd.vadd(simd.vadd(ddx, simd.load4(ox, k)), simd.vmul(o, vshift))
        dy = simd.vadd(ddy, simd.vmul(o, vbox))
        simd.store4(gdx, k, dx)
        simd.store4(gdy, k, dy)
        simd.store4(gvx, k, dvx)
        simd.store4(gvy, k, dvy)
        simd.store4(ghx, k, dhx)
        simd.store4(ghy, k, dhy)
        simd.store4(gws, k, ws)
        nx, ny, xi = _geometry4(dx, dy, simd.load4(dij, k))
        simd.store4(gnx, k, nx)
        simd.store4(gny, k, ny)
        simd.store4(gxi, k, xi)
    for k in range(4 * (m // 4), m):
        i = pi[k] * eight
        j = pj[k] * eight
        o = oy[k]
        dx = pk[i] - pk[j] + ox[k] + o * shift
        dy = pk[i + 1] - pk[j + 1] + o * box
        gdx[k] = dx
        gdy[k] = dy
        gvx[k] = pk[i + 2] - pk[j + 2]
        gvy[k] = pk[i + 3] - pk[j + 3]
        ghx[k] = pk[i + 6] - pk[j + 6]
        ghy[k] = pk[i + 7] - pk[j + 7]
        gws[k] = pk[i + 4] + pk[j + 4]
        gnx[k], gny[k], gxi[k] = _geometry(dx, dy, dij[k])


@njit(cache=True, inline="always", error_model="numpy")
def _law_of_pair(c, pairs, code, delta, law, dt, gdot, gdot_half, history, normal, tangential):
    """The contact law of pair c of a chunk (the chunk buffers of ``pairs`` and the
    chunk's views ``code``, ``delta`` of the contact codes and histories) under the
    history rule ``history`` and the sub-models ``normal``, ``tangential`` (constants
    where the caller inlines them): writes its force, history and code, returns
    (dx, dy, fx, fy, xi, delta used, touching, sliding with F_t v_t > 0)."""
    g = pairs.g
    geo = pairs.geo
    dx = g[0, c]
    dy = g[1, c]
    nx = geo[0, c]
    ny = geo[1, c]
    xi = geo[2, c]
    touch = xi >= 0.0
    ws = g[6, c]
    vt_half = -(g[4, c] + gdot_half * dy) * ny + g[5, c] * nx - ws
    if tangential == TANGENTIAL_MINDLIN:
        # with the overlap at the half step n - 1/2, xi(n) + dt/2 v_n(n - 1/2), for the
        # stiffness of the increment (midpoint rule: second order)
        vn_half = (g[4, c] + gdot_half * dy) * nx + g[5, c] * ny
        inc = mindlin_increment(vt_half, xi + 0.5 * dt * vn_half, dt)
    else:
        inc = dt * vt_half
    d0 = delta[c] + (inc if code[c] == 1.0 else 0.0)
    fx, fy, ft, dnew, pw, sliding = pair_force(
        nx,
        ny,
        xi,
        g[2, c] + gdot * dy,
        g[3, c],
        ws,
        d0,
        law.k_n,
        law.k_t,
        law.eta_n,
        law.eta_t,
        law.mu,
        history,
        normal,
        tangential,
    )
    tf = 1.0 if touch else 0.0
    fx *= tf
    fy *= tf
    pairs.fpair[0, c] = fx
    pairs.fpair[1, c] = fy
    pairs.fpair[2, c] = ft * tf
    delta[c] = dnew * tf
    code[c] = tf * (3.0 if sliding else 1.0)
    return dx, dy, fx, fy, xi, d0, touch, touch and sliding and pw > 0.0


@njit(cache=True, error_model="numpy")
def contact_pass(pairs, delta, law, dt, gdot, gdot_half, want_energy, k0, k1):
    """Pass 3 (vectorised, no gathers): the contact law for pairs k0 ... k1 - 1 (one
    chunk, read from and written to the chunk buffers).

    History leapfrog: a pair that was touching and sticking at the last evaluation
    (code 1) first advances delta += dt v_t(n - 1/2) with the half-step velocities.
    Open pairs (xi < 0) get zero force, delta = 0 and code 0 (masks, no branches).
    Writes ``pairs.fpair`` = (fx, fy, F_t), updates ``delta`` and ``pairs.code``;
    returns the chunk's (touching, slide-gain) counts; each pair's terms of the
    :class:`ContactSums` go to ``pairs.part`` (the elastic energy only if
    ``want_energy``), summed by :func:`contact_sums` after the last chunk.
    Strict IEEE arithmetic: the loop has no floating-point reduction (each pair's
    terms go to ``pairs.part``; the counts are integers), so LLVM vectorises it
    without re-association and every vector width gives the same bits.

    The loop is written once (:func:`_contact_loop`) and instantiated for each history
    rule and energy flag with the flag a constant, so that the vectorised loop of the
    paper rule carries neither the truncation's division nor the energy terms
    (measured: docs/performance.md); every instance does
    the same arithmetic on every pair, so the results are those of one loop.
    These four instances are of the paper's law (hooke + constant, passed as constants,
    so they compile to the harmonic code alone); the other contact laws
    (``law.normal``, ``law.tangential``) share one instance that takes the law, the
    history rule and the energy flag at run time (measured: docs/physics.md).
    """
    if law.normal != NORMAL_HOOKE or law.tangential != TANGENTIAL_CONSTANT:
        nc, ns = _contact_loop(
            pairs,
            delta,
            law,
            dt,
            gdot,
            gdot_half,
            law.history,
            want_energy,
            law.normal,
            law.tangential,
            k0,
            k1,
        )
    elif law.history == HISTORY_TRUNCATE:
        if want_energy:
            nc, ns = _contact_loop(
                pairs,
                delta,
                law,
                dt,
                gdot,
                gdot_half,
                HISTORY_TRUNCATE,
                True,
                NORMAL_HOOKE,
                TANGENTIAL_CONSTANT,
                k0,
                k1,
            )
        else:
            nc, ns = _contact_loop(
                pairs,
                delta,
                law,
                dt,
                gdot,
                gdot_half,
                HISTORY_TRUNCATE,
                False,
                NORMAL_HOOKE,
                TANGENTIAL_CONSTANT,
                k0,
                k1,
            )
    elif want_energy:
        nc, ns = _contact_loop(
            pairs,
            delta,
            law,
            dt,
            gdot,
            gdot_half,
            HISTORY_PAPER,
            True,
            NORMAL_HOOKE,
            TANGENTIAL_CONSTANT,
            k0,
            k1,
        )
    else:
        nc, ns = _contact_loop(
            pairs,
            delta,
            law,
            dt,
            gdot,
            gdot_half,
            HISTORY_PAPER,
            False,
            NORMAL_HOOKE,
            TANGENTIAL_CONSTANT,
            k0,
            k1,
        )
    return nc, ns


@njit(cache=True, error_model="numpy")
def contact_sums(pairs, want_energy, n_contact, n_slide_gain):
    """The :class:`ContactSums` of a force evaluation after :func:`contact_pass` has run
    on every chunk: the per-pair terms summed in the fixed order of :func:`lane_sum`
    (the elastic energy only if ``want_energy``) and the counts."""
    u_el = lane_sum(pairs.part[2]) if want_energy else 0.0
    return ContactSums(
        lane_sum(pairs.part[0]),
        lane_sum(pairs.part[1]),
        u_el,
        float(n_contact),
        float(n_slide_gain),
    )


@njit(cache=True, inline="always", error_model="numpy")
def _contact_loop(
    pairs, delta, law, dt, gdot, gdot_half, history, want_energy, normal, tangential, k0, k1
):
    """The loop of :func:`contact_pass` for one history rule, energy flag and contact law
    (inlined; constants in the harmonic instances). Returns the touching and slide-gain
    counts."""
    k_n = law.k_n
    k_t = law.k_t
    # the chunk's views (1-d slices stay contiguous: every array indexed by one c)
    psig = pairs.part[0][k0:k1]
    pvir = pairs.part[1][k0:k1]
    pu = pairs.part[2][k0:k1]
    code = pairs.code[k0:k1]
    dl = delta[k0:k1]
    ncontact = 0
    nslide = 0
    for c in range(k1 - k0):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            c, pairs, code, dl, law, dt, gdot, gdot_half, history, normal, tangential
        )
        psig[c] = -(dx * fy)
        pvir[c] = dx * fx + dy * fy
        if want_energy:
            tf = 1.0 if touch else 0.0
            # k_t h^2 / 2 is the tangential energy under both stiffness laws
            pu[c] = tf * (normal_energy(xi, k_n, normal) + 0.5 * k_t * d0 * d0)
        ncontact += 1 if touch else 0
        nslide += 1 if gain else 0
    return ncontact, nslide


@njit(cache=True, error_model="numpy", fastmath=FAST_FLAGS)
def contact_pass_fast(pairs, delta, law, dt, gdot, gdot_half, want_energy, k0, k1):
    """:func:`contact_pass` with fast-math sums (opt-in, results depend on the CPU):
    the sums are re-associated into vector registers of the target's width and
    multiplies and adds may be fused. The paper's law only (hooke + constant): the
    kernel runs the other contact laws with the portable :func:`contact_pass`. Returns
    the chunk's sums (the kernel adds the chunks')."""
    k_n = law.k_n
    k_t = law.k_t
    sig_c = 0.0
    pvir = 0.0
    u_el = 0.0
    ncontact = 0
    nslide = 0
    code = pairs.code[k0:k1]
    dl = delta[k0:k1]
    for c in range(k1 - k0):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            c,
            pairs,
            code,
            dl,
            law,
            dt,
            gdot,
            gdot_half,
            law.history,
            NORMAL_HOOKE,
            TANGENTIAL_CONSTANT,
        )
        tf = 1.0 if touch else 0.0
        sig_c -= dx * fy
        pvir += dx * fx + dy * fy
        if want_energy:
            u_el += tf * (0.5 * k_n * xi * xi + 0.5 * k_t * d0 * d0)
        ncontact += 1 if touch else 0
        nslide += 1 if gain else 0
    return ContactSums(sig_c, pvir, u_el, float(ncontact), float(nslide))


@njit(cache=True, inline="always", error_model="numpy")
def _add_row(fk, i, v):
    """fk[i : i + 4] += v (one vector load, add and store)."""
    simd.store4(fk, i, simd.vadd(simd.load4(fk, i), v))


@njit(cache=True, inline="always", error_model="numpy")
def _sub_row(fk, j, v):
    """fk[j : j + 4] -= v."""
    simd.store4(fk, j, simd.vsub(simd.load4(fk, j), v))


@njit(cache=True, error_model="numpy")
def scatter_pairs(pairs, fk, k0, k1):
    """Pass 4 (row scatters): add the pair forces to fk (4 per particle: fx, fy,
    sum of F_t). Every pair of particle i has the lever arm d_i / 2, so its torque is
    -d_i / 2 times that sum (applied in
    :func:`jamshear.engine.particle_passes.kick_drift`).

    Four pairs per iteration: their forces are loaded as vectors and transposed into
    one row (fx, fy, F_t, 0) per pair, and each particle's accumulators take one vector
    read-modify-write: fk_i += (fx, fy, F_t, 0), fk_j -= (fx, fy, -F_t, 0). The pairs in
    list order, each lane the IEEE operation of the scalar form (a - (-b) is a + b
    exactly; the fourth lane, zeroed before the pass, adds +0), so the sums have the
    bits of one pair at a time.
    """
    pi = pairs.pi[k0:k1]
    pj = pairs.pj[k0:k1]
    fpair = pairs.fpair
    m = k1 - k0
    ffx = fpair[0]
    ffy = fpair[1]
    fft = fpair[2]
    four = np.uint32(4)
    zero = simd.splat4(0.0)
    for b in range(m // 4):
        k = 4 * b
        fx = simd.load4(ffx, k)
        fy = simd.load4(ffy, k)
        ft = simd.load4(fft, k)
        r0, r1, r2, r3 = simd.transpose4(fx, fy, ft, zero)
        s0, s1, s2, s3 = simd.transpose4(fx, fy, simd.vneg(ft), zero)
        _add_row(fk, pi[k] * four, r0)
        _sub_row(fk, pj[k] * four, s0)
        _add_row(fk, pi[k + 1] * four, r1)
        _sub_row(fk, pj[k + 1] * four, s1)
        _add_row(fk, pi[k + 2] * four, r2)
        _sub_row(fk, pj[k + 2] * four, s2)
        _add_row(fk, pi[k + 3] * four, r3)
        _sub_row(fk, pj[k + 3] * four, s3)
    for k in range(4 * (m // 4), m):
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
