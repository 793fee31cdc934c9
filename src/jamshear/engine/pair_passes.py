"""The pair passes of a kernel step (see :mod:`jamshear.engine.integrator`) and their bundle.

:class:`Pairs` holds the flat pair list of the last neighbour-list build (indices, image
offsets, d_ij, contact codes) and the per-step pair buffers; :func:`make_pairs` builds it.
A step runs :func:`gather_pairs` -> :func:`geometry_pass` -> :func:`contact_pass` ->
:func:`scatter_pairs`, then the particle passes of
:mod:`jamshear.engine.particle_passes`. The contact pass returns its sums (stress,
virial, energy, counts) as a :class:`ContactSums`, taken in fixed order
(:func:`jamshear.engine.lanes.lane_sum`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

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
def _law_of_pair(k, pairs, delta, law, dt, gdot, gdot_half, history, normal, tangential):
    """The contact law of pair k under the history rule ``history`` and the sub-models
    ``normal``, ``tangential`` (constants where the caller inlines them): writes its
    force, history and code, returns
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
    if tangential == TANGENTIAL_MINDLIN:
        # with the overlap at the half step n - 1/2, xi(n) + dt/2 v_n(n - 1/2), for the
        # stiffness of the increment (midpoint rule: second order)
        vn_half = (g[4, k] + gdot_half * dy) * nx + g[5, k] * ny
        inc = mindlin_increment(vt_half, xi + 0.5 * dt * vn_half, dt)
    else:
        inc = dt * vt_half
    d0 = delta[k] + (inc if pairs.code[k] == 1.0 else 0.0)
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
        history,
        normal,
        tangential,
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
        )
    u_el = lane_sum(pairs.part[2]) if want_energy else 0.0
    return ContactSums(lane_sum(pairs.part[0]), lane_sum(pairs.part[1]), u_el, float(nc), float(ns))


@njit(cache=True, inline="always", error_model="numpy")
def _contact_loop(pairs, delta, law, dt, gdot, gdot_half, history, want_energy, normal, tangential):
    """The loop of :func:`contact_pass` for one history rule, energy flag and contact law
    (inlined; constants in the harmonic instances). Returns the touching and slide-gain
    counts."""
    k_n = law.k_n
    k_t = law.k_t
    psig = pairs.part[0]
    pvir = pairs.part[1]
    pu = pairs.part[2]
    ncontact = 0
    nslide = 0
    for k in range(delta.shape[0]):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            k, pairs, delta, law, dt, gdot, gdot_half, history, normal, tangential
        )
        psig[k] = -(dx * fy)
        pvir[k] = dx * fx + dy * fy
        if want_energy:
            tf = 1.0 if touch else 0.0
            # k_t h^2 / 2 is the tangential energy under both stiffness laws
            pu[k] = tf * (normal_energy(xi, k_n, normal) + 0.5 * k_t * d0 * d0)
        ncontact += 1 if touch else 0
        nslide += 1 if gain else 0
    return ncontact, nslide


@njit(cache=True, error_model="numpy", fastmath=FAST_FLAGS)
def contact_pass_fast(pairs, delta, law, dt, gdot, gdot_half, want_energy):
    """:func:`contact_pass` with fast-math sums (opt-in, results depend on the CPU):
    the sums are re-associated into vector registers of the target's width and
    multiplies and adds may be fused. The paper's law only (hooke + constant): the
    kernel runs the other contact laws with the portable :func:`contact_pass`."""
    k_n = law.k_n
    k_t = law.k_t
    sig_c = 0.0
    pvir = 0.0
    u_el = 0.0
    ncontact = 0
    nslide = 0
    for k in range(delta.shape[0]):
        dx, dy, fx, fy, xi, d0, touch, gain = _law_of_pair(
            k,
            pairs,
            delta,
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


@njit(cache=True, error_model="numpy")
def scatter_pairs(pairs, fk):
    """Pass 4 (scalar scatters): add the pair forces to fk (4 per particle: fx, fy,
    sum of F_t). Every pair of particle i has the lever arm d_i / 2, so its torque is
    -d_i / 2 times that sum (applied in
    :func:`jamshear.engine.particle_passes.kick_drift`)."""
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
