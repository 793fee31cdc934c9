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

Layout of a step (chosen by measurement, see README "Run time"): the half Verlet
list is flattened into pair arrays (i, j, image offsets, d_ij) at every rebuild,
then

* :func:`gather_pairs` (scalar gathers of packed 64-byte particle rows) writes the
  separations and relative velocities of all pairs into contiguous arrays;
* :func:`geometry_pass` (vectorised) turns them into unit normals and overlaps;
* :func:`contact_pass` applies the contact law (:func:`jamshear.engine.contact.pair_force`)
  to all pairs with masks instead of branches, so that LLVM vectorises it -- a fused
  gather + law loop is latency-bound (the sqrt -> division -> Coulomb test chain
  does not overlap across pairs) and was 1.7x slower;
* :func:`scatter_pairs` adds the pair forces to the particles (Newton's third law);
* :func:`kick_drift` (vectorised) works on structure-of-arrays copies of the
  particle data and packs the rows for the next gather;
* :func:`post_kick` writes the dashpot velocity estimate and runs the checks.

The three vectorised passes use the fast-math flags in ``_FASTMATH`` (re-association,
FMA contraction, no signed zeros; never "no NaNs"): their sums (stress, virial,
energies) are taken in a vector order instead of the sequential one. A compiled pass
is a fixed function of its inputs, so runs (and restarts, and runs cut into calls)
stay bit-identical on a machine; on a machine with another vector width the last
bits may differ. Measured at N = 4000 (README "Run time"): 55 ns per particle-step,
against 101 for the fused scalar loop this replaced.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jamshear.engine.contact import pair_force
from jamshear.engine.neighbours import build_list, carry_history, wrap_positions

# indices into the scalar array ``sc``
SC_BOX = 0
SC_STRAIN = 1
SC_TV = 2  # total variation of strain since the last build
SC_SKIN = 3
SC_SIZE = 4

# indices into the parameter array ``cp``
CP_KN, CP_KT, CP_ETAN, CP_ETAT, CP_MU, CP_DT, CP_MAXDISP = range(7)
CP_SIZE = 7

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


@njit(cache=True)
def strain_at(step: int, gamma_base: float, gamma0: float, omega: float, step0: int, dt: float):
    """gamma(t) = gamma_base + gamma0 (1 - cos(omega t)), t = (step - step0) dt."""
    t = (step - step0) * dt
    return gamma_base + gamma0 * (1.0 - math.cos(omega * t))


# fast-math flags for the vectorised passes: re-association (so that the sums over
# pairs and particles vectorise), FMA contraction and no signed zeros. Never "nnan" or
# "ninf": the blow-up check relies on NaN comparing false. The result of a pass is a
# fixed function of its inputs and the compiled code, so runs stay bit-identical.
_FASTMATH = {"reassoc", "contract", "nsz"}


@njit(cache=True)
def flat_pairs(start, nbr_j, kx, ky, inc, diam, box):
    """Flat pair arrays for the passes, from the CSR list (done at every rebuild).

    Returns ``(pi, pj, ox, oy, dij, code)``: the two indices (unsigned, so that
    indexing needs no wrap-around test), the fixed image offsets ox = kx L and
    oy = ky (the shift term is oy s(t)), d_ij = (d_i + d_j)/2, and the contact code
    (0 open, 1 sticking, 3 sliding) as float64.
    """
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
    return pi, pj, ox, oy, dij, code


@njit(cache=True, error_model="numpy")
def gather_pairs(pk, pi, pj, ox, oy, shift, box, g):
    """Pass 1 (scalar gathers): per-pair separations and relative velocities.

    ``pk`` holds 8 numbers per particle (x, y, vx(n), vy(n), d w / 2, -,
    vx(n-1/2), vy(n-1/2)); ``g`` (7, M) receives dx, dy, dvx, dvy (estimate at t_n,
    without the streaming part), dvx, dvy at n - 1/2 and
    w_roll = (d_i w_i + d_j w_j) / 2.
    """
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


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def geometry_pass(g, dij, geo):
    """Pass 2 (vectorised): unit normal and overlap of every pair, geo (3, M) =
    (n_x, n_y, xi = d_ij - r). Kept apart from the contact law so that the long
    sqrt -> division chain overlaps across pairs (a fused loop is ~15 % slower)."""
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


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def contact_pass(
    g,
    geo,
    delta,
    code,
    fpair,
    gdot,
    gdot_half,
    dt,
    k_n,
    k_t,
    eta_n,
    eta_t,
    mu,
    history,
    want_energy,
    red,
):
    """Pass 3 (vectorised, no gathers): the contact law for every listed pair.

    History leapfrog: a pair that was touching and sticking at the last evaluation
    (code 1) first advances delta += dt v_t(n - 1/2) with the half-step velocities.
    Open pairs (xi < 0) get zero force, delta = 0 and code 0 (masks, no branches).
    Writes fpair (3, M) = (fx, fy, F_t) and the sums ``red`` = (sigma_c L^2, virial,
    U_el, contacts, sliding with F_t v_t > 0).
    """
    m = delta.shape[0]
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
    ffx = fpair[0]
    ffy = fpair[1]
    fft = fpair[2]
    sig_c = 0.0
    pvir = 0.0
    u_el = 0.0
    ncontact = 0.0
    nslide = 0.0
    for k in range(m):
        dx = gdx[k]
        dy = gdy[k]
        nx = gnx[k]
        ny = gny[k]
        xi = gxi[k]
        touch = xi >= 0.0
        ws = gws[k]
        vt_half = -(ghx[k] + gdot_half * dy) * ny + ghy[k] * nx - ws
        d0 = delta[k] + (dt * vt_half if code[k] == 1.0 else 0.0)
        fx, fy, ft, dnew, pw, sliding = pair_force(
            nx, ny, xi, gvx[k] + gdot * dy, gvy[k], ws, d0, k_n, k_t, eta_n, eta_t, mu, history
        )
        tf = 1.0 if touch else 0.0
        fx *= tf
        fy *= tf
        ffx[k] = fx
        ffy[k] = fy
        fft[k] = ft * tf
        delta[k] = dnew * tf
        code[k] = tf * (3.0 if sliding else 1.0)
        sig_c -= dx * fy
        pvir += dx * fx + dy * fy
        if want_energy:
            u_el += tf * (0.5 * k_n * xi * xi + 0.5 * k_t * d0 * d0)
        ncontact += tf
        nslide += tf if (sliding and pw > 0.0) else 0.0
    red[0] = sig_c
    red[1] = pvir
    red[2] = u_el
    red[3] = ncontact
    red[4] = nslide


@njit(cache=True, error_model="numpy")
def scatter_pairs(fpair, pi, pj, fk):
    """Pass 4 (scalar scatters): add the pair forces to fk (4 per particle: fx, fy,
    sum of F_t). Every pair of particle i has the lever arm d_i / 2, so its torque is
    -d_i / 2 times that sum (applied in :func:`kick_drift`)."""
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


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def kick_drift(
    x,
    y,
    vx,
    vy,
    w,
    dispx,
    dispy,
    fk,
    inv_m,
    inv_i,
    mass,
    inertia,
    rad,
    pk,
    dt,
    half,
    gdot,
    dgamma,
    red,
):
    """Kick + drift of every particle (SLLOD leapfrog), packing the next step's rows
    (all but the velocity estimate, see :func:`post_kick`).

    Turns the F_t sums of :func:`scatter_pairs` into torques (fk[4i+2] becomes the
    torque). Writes the kinetic sums ``red`` = (sigma_k L^2, kinetic virial,
    KE(n+1/2), KE(n-1/2), KE_rot(n+1/2), KE_rot(n-1/2)).
    """
    n = mass.shape[0]
    sig_k = 0.0
    pkin = 0.0
    ke = 0.0
    ke_old = 0.0
    kr = 0.0
    kr_old = 0.0
    for i in range(n):
        m = mass[i]
        a = 4 * i
        vx0 = vx[i]
        vy0 = vy[i]
        ax = fk[a] * inv_m[i]
        ay = fk[a + 1] * inv_m[i]
        tq = -rad[i] * fk[a + 2]
        fk[a + 2] = tq
        vy1 = vy0 + dt * ay
        vyn = 0.5 * (vy0 + vy1)
        vx1 = vx0 + dt * (ax - gdot * vyn)
        vxn = 0.5 * (vx0 + vx1)
        w0 = w[i]
        w1 = w0 + dt * tq * inv_i[i]
        vx[i] = vx1
        vy[i] = vy1
        w[i] = w1
        sig_k -= m * vxn * vyn
        pkin += m * (vxn * vxn + vyn * vyn)
        ke += 0.5 * m * (vx1 * vx1 + vy1 * vy1)
        ke_old += 0.5 * m * (vx0 * vx0 + vy0 * vy0)
        kr += 0.5 * inertia[i] * w1 * w1
        kr_old += 0.5 * inertia[i] * w0 * w0
        ddx = dt * vx1
        ddy = dt * vy1
        x1 = x[i] + ddx + dgamma * (y[i] + 0.5 * ddy)
        y1 = y[i] + ddy
        x[i] = x1
        y[i] = y1
        dispx[i] += ddx
        dispy[i] += ddy
        b = 8 * i
        pk[b] = x1
        pk[b + 1] = y1
        pk[b + 4] = rad[i] * w1
        pk[b + 6] = vx1
        pk[b + 7] = vy1
    red[0] = sig_k
    red[1] = pkin
    red[2] = ke
    red[3] = ke_old
    red[4] = kr
    red[5] = kr_old


@njit(cache=True, inline="always", error_model="numpy")
def _estimate(v, f, inv_m, half):
    """Velocity estimate at t_n for the dashpots, v(n) = v(n - 1/2) + dt/2 F(n-1)/m.
    Strict arithmetic, one expression for both callers (:func:`pack_rows` at the
    start of a call, from the saved forces; :func:`post_kick` after every kick), so
    that a run cut into several calls is bit-identical to one call."""
    return v + half * f * inv_m


@njit(cache=True, error_model="numpy")
def pack_rows(x, y, vx, vy, w, rad, diam, fk, inv_m, half, pk):
    """Fill the packed rows (8 per particle) that :func:`gather_pairs` reads:
    x, y, the velocity estimate at t_n, rad w, d, and the half-step velocity; ``fk``
    holds the forces of the last evaluation (4 per particle)."""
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


@njit(cache=True)
def pair_workspace(m):
    """Per-step buffers of the passes for M pairs: ``(g, geo, fpair)``, shapes
    (7, M), (3, M), (3, M) (see :func:`gather_pairs`, :func:`geometry_pass`,
    :func:`contact_pass`)."""
    return np.empty((7, m)), np.empty((3, m)), np.empty((3, m))


@njit(cache=True, error_model="numpy")
def post_kick(vx, vy, fk, inv_m, half, pk, dispx, dispy, lim2, dt):
    """After the kick: the velocity estimate for the next step (:func:`_estimate`),
    and the checks. Returns (first particle whose last step
    exceeded its limit or is not finite, or -1; the largest squared non-affine
    displacement since the last build)."""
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


@njit(cache=True, error_model="numpy")
def advance(
    pos,
    vel,
    angvel,
    diam,
    mass,
    inertia,
    fprev,
    tprev,
    disp,
    start,
    nbr_j,
    kx,
    ky,
    delta,
    inc,
    sc,
    cp,
    history,
    velocity_mode,
    step_start,
    nsteps,
    shear_on,
    gamma_base,
    gamma0,
    omega,
    shear_step0,
    relax_min_steps,
    T_th,
    want_energy,
    out,
    status,
):
    """Advance the system by up to ``nsteps`` steps (see module docstring).

    Arrays are updated in place; the neighbour arrays are returned because a
    rebuild replaces them: ``(start, nbr_j, kx, ky, delta, inc)``. ``out`` has shape
    (nsteps, OUT_SIZE) and receives the observables at t_n of every step done.
    The elastic energy column is computed only if ``want_energy``.
    If ``T_th > 0`` the call stops after the first step n >= relax_min_steps (counted
    from ``step_start``) whose temperature T(n + 1/2) < T_th.

    Each step runs the passes gather -> geometry -> contact law -> scatter over a flat
    pair list (so that geometry and contact law vectorise), then kick + drift on
    structure-of-arrays copies of the particle data, the velocity estimate and checks
    and, when the skin criterion trips, a rebuild.
    """
    n = pos.shape[0]
    box = sc[SC_BOX]
    skin = sc[SC_SKIN]
    k_n = cp[CP_KN]
    k_t = cp[CP_KT]
    eta_n = cp[CP_ETAN]
    eta_t = cp[CP_ETAT]
    mu = cp[CP_MU]
    dt = cp[CP_DT]
    maxdisp_frac = cp[CP_MAXDISP]
    area = box * box
    dmax = 0.0
    for i in range(n):
        if diam[i] > dmax:
            dmax = diam[i]
    inv_m = 1.0 / mass
    inv_i = 1.0 / inertia
    rad = 0.5 * diam
    lim2 = (maxdisp_frac * diam) ** 2
    # structure-of-arrays working copies, written back before returning
    x = pos[:, 0].copy()
    y = pos[:, 1].copy()
    vx = vel[:, 0].copy()
    vy = vel[:, 1].copy()
    w = angvel.copy()
    dispx = disp[:, 0].copy()
    dispy = disp[:, 1].copy()
    # packed per-particle rows gathered by the pair pass (64 bytes, one cache line):
    # x, y, vx and vy estimated at t_n, d w(n - 1/2) / 2, d, vx and vy at n - 1/2
    pk = np.empty(8 * n)
    fk = np.zeros(4 * n)  # packed accumulators: fx, fy, torque, -
    red = np.zeros(8)
    half = 0.5 * dt if velocity_mode == 2 else 0.0
    status[ST_STEPS] = 0
    status[ST_RELAXED] = 0
    for i in range(n):
        fk[4 * i] = fprev[i, 0]
        fk[4 * i + 1] = fprev[i, 1]
    pack_rows(x, y, vx, vy, w, rad, diam, fk, inv_m, half, pk)
    pi, pj, ox, oy, dij, code = flat_pairs(start, nbr_j, kx, ky, inc, diam, box)
    g, geo, fpair = pair_workspace(nbr_j.shape[0])
    for s in range(nsteps):
        step = step_start + s
        if shear_on:
            gamma_n = strain_at(step, gamma_base, gamma0, omega, shear_step0, dt)
            gamma_np1 = strain_at(step + 1, gamma_base, gamma0, omega, shear_step0, dt)
            gdot = gamma0 * omega * math.sin(omega * (step - shear_step0) * dt)
        else:
            gamma_n = sc[SC_STRAIN]
            gamma_np1 = gamma_n
            gdot = 0.0
        shift = gamma_n * box
        # streaming rate at the previous half step, for the history increment
        if shear_on and step > shear_step0:
            gdot_half = (
                gamma_n - strain_at(step - 1, gamma_base, gamma0, omega, shear_step0, dt)
            ) / dt
        else:
            gdot_half = 0.0
        # forces at t_n
        gather_pairs(pk, pi, pj, ox, oy, shift, box, g)
        geometry_pass(g, dij, geo)
        contact_pass(
            g,
            geo,
            delta,
            code,
            fpair,
            gdot,
            gdot_half,
            dt,
            k_n,
            k_t,
            eta_n,
            eta_t,
            mu,
            history,
            want_energy,
            red,
        )
        sig_c = red[0]
        pvir = red[1]
        u_el = red[2]
        ncontact = red[3]
        status[ST_SLIDE_GAIN] += int(red[4])
        fk[:] = 0.0
        scatter_pairs(fpair, pi, pj, fk)
        # kick + drift
        dgamma = gamma_np1 - gamma_n
        kick_drift(
            x,
            y,
            vx,
            vy,
            w,
            dispx,
            dispy,
            fk,
            inv_m,
            inv_i,
            mass,
            inertia,
            rad,
            pk,
            dt,
            half,
            gdot,
            dgamma,
            red,
        )
        sig_k = red[0]
        pkin = red[1]
        ke = red[2]
        ke_old = red[3]
        kr = red[4]
        kr_old = red[5]
        err, dmax2 = post_kick(vx, vy, fk, inv_m, half, pk, dispx, dispy, lim2, dt)
        sc[SC_STRAIN] = gamma_np1
        sc[SC_TV] += abs(dgamma)
        temp = ke / n
        out[s, OUT_SIGMA_C] = sig_c / area
        out[s, OUT_SIGMA_K] = sig_k / area
        out[s, OUT_PRESSURE] = 0.5 * (pvir + pkin) / area
        out[s, OUT_T] = temp
        out[s, OUT_U] = u_el
        out[s, OUT_KE] = 0.5 * (ke + ke_old)
        out[s, OUT_KR] = 0.5 * (kr + kr_old)
        out[s, OUT_NCONTACT] = ncontact
        status[ST_STEPS] = s + 1
        if err >= 0:
            status[ST_ERROR] = 1
            status[ST_ERR_PARTICLE] = err
            status[ST_ERR_STEP] = step
            break
        # neighbour list maintenance
        dmx = math.sqrt(dmax2)
        if 2.0 * dmx + sc[SC_TV] * (dmax + 2.0 * dmx) >= skin:
            _codes_to_inc(code, inc)
            for i in range(n):
                pos[i, 0] = x[i]
                pos[i, 1] = y[i]
            shift1 = gamma_np1 * box
            wrap_positions(pos, box, shift1)
            for i in range(n):
                x[i] = pos[i, 0]
                y[i] = pos[i, 1]
                pk[8 * i] = x[i]
                pk[8 * i + 1] = y[i]
                dispx[i] = 0.0
                dispy[i] = 0.0
            start_n, nbr_n, kx_n, ky_n = build_list(pos, diam, box, shift1, skin)
            delta, inc = carry_history(start, nbr_j, delta, inc, start_n, nbr_n)
            start = start_n
            nbr_j = nbr_n
            kx = kx_n
            ky = ky_n
            pi, pj, ox, oy, dij, code = flat_pairs(start, nbr_j, kx, ky, inc, diam, box)
            g, geo, fpair = pair_workspace(nbr_j.shape[0])
            sc[SC_TV] = 0.0
            status[ST_REBUILDS] += 1
        if T_th > 0.0 and s + 1 >= relax_min_steps and temp < T_th:
            status[ST_RELAXED] = 1
            break
    # write back; the forces of the last evaluation feed the next call's estimate
    for i in range(n):
        pos[i, 0] = x[i]
        pos[i, 1] = y[i]
        vel[i, 0] = vx[i]
        vel[i, 1] = vy[i]
        angvel[i] = w[i]
        disp[i, 0] = dispx[i]
        disp[i, 1] = dispy[i]
    if status[ST_STEPS] > 0:
        for i in range(n):
            fprev[i, 0] = fk[4 * i]
            fprev[i, 1] = fk[4 * i + 1]
            tprev[i] = fk[4 * i + 2]
    _codes_to_inc(code, inc)
    return start, nbr_j, kx, ky, delta, inc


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
