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
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contact import pair_force
from .neighbours import build_list, carry_history, wrap_positions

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
    The elastic energy column is computed only if ``want_energy`` (it costs ~10 %).
    If ``T_th > 0`` the call stops after the first step n >= relax_min_steps (counted
    from ``step_start``) whose temperature T(n + 1/2) < T_th.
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
    # packed per-particle data gathered by the pair loop (64 bytes, one cache line):
    # x, y, vx and vy estimated at t_n, w(n - 1/2), d, vx and vy at n - 1/2
    pk = np.empty((n, 8))
    fk = np.zeros((n, 4))  # packed accumulators: fx, fy, torque
    half = 0.5 * dt if velocity_mode == 2 else 0.0
    status[ST_STEPS] = 0
    status[ST_RELAXED] = 0
    # pack once; afterwards the drift loop writes the next step's row for each particle
    for i in range(n):
        pk[i, 0] = pos[i, 0]
        pk[i, 1] = pos[i, 1]
        pk[i, 2] = vel[i, 0] + half * fprev[i, 0] * inv_m[i]
        pk[i, 3] = vel[i, 1] + half * fprev[i, 1] * inv_m[i]
        pk[i, 4] = angvel[i]
        pk[i, 5] = diam[i]
        pk[i, 6] = vel[i, 0]
        pk[i, 7] = vel[i, 1]
        fk[i, 0] = 0.0
        fk[i, 1] = 0.0
        fk[i, 2] = 0.0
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
        # velocity estimate at t_n for the dashpots
        sig_c = 0.0
        pvir = 0.0
        u_el = 0.0
        ncontact = 0
        nslide = 0
        for i in range(n):
            xi_ = pk[i, 0]
            yi_ = pk[i, 1]
            vxi = pk[i, 2]
            vyi = pk[i, 3]
            wi = pk[i, 4]
            di = pk[i, 5]
            vhxi = pk[i, 6]
            vhyi = pk[i, 7]
            fxi = 0.0
            fyi = 0.0
            ti = 0.0
            for k in range(start[i], start[i + 1]):
                j = nbr_j[k]
                kyk = ky[k]
                dx = xi_ - pk[j, 0] + kx[k] * box + kyk * shift
                dy = yi_ - pk[j, 1] + kyk * box
                dj = pk[j, 5]
                dij = 0.5 * (di + dj)
                r2 = dx * dx + dy * dy
                if r2 > dij * dij:
                    delta[k] = 0.0
                    inc[k] = 0
                    continue
                r = math.sqrt(r2)
                inv_r = 1.0 / r if r > 0.0 else 0.0
                nx = dx * inv_r if r > 0.0 else 1.0
                ny = dy * inv_r
                d0 = delta[k]
                if inc[k] == 1:  # touching and sticking at the last evaluation: leapfrog step
                    dvhx = vhxi - pk[j, 6] + gdot_half * dy
                    dvhy = vhyi - pk[j, 7]
                    d0 += dt * (-dvhx * ny + dvhy * nx - 0.5 * (di * wi + dj * pk[j, 4]))
                xi = dij - r
                fx, fy, t_i, t_j, dnew, pw, sliding = pair_force(
                    nx,
                    ny,
                    xi,
                    vxi - pk[j, 2] + gdot * dy,
                    vyi - pk[j, 3],
                    wi,
                    pk[j, 4],
                    di,
                    dj,
                    d0,
                    k_n,
                    k_t,
                    eta_n,
                    eta_t,
                    mu,
                    history,
                )
                delta[k] = dnew
                inc[k] = 3 if sliding else 1
                ncontact += 1
                nslide += 1 if (sliding and pw > 0.0) else 0
                fxi += fx
                fyi += fy
                ti += t_i
                fk[j, 0] -= fx
                fk[j, 1] -= fy
                fk[j, 2] += t_j
                sig_c -= dx * fy
                pvir += dx * fx + dy * fy
                if want_energy:
                    u_el += 0.5 * k_n * xi * xi + 0.5 * k_t * d0 * d0
            fk[i, 0] += fxi
            fk[i, 1] += fyi
            fk[i, 2] += ti
        status[ST_SLIDE_GAIN] += nslide
        # kick + drift
        dgamma = gamma_np1 - gamma_n
        sig_k = 0.0
        pkin = 0.0
        ke = 0.0
        ke_old = 0.0
        kr = 0.0
        kr_old = 0.0
        dmax2 = 0.0
        err = -1
        for i in range(n):
            m = mass[i]
            vx0 = vel[i, 0]
            vy0 = vel[i, 1]
            vy1 = vy0 + dt * fk[i, 1] * inv_m[i]
            vyn = 0.5 * (vy0 + vy1)
            vx1 = vx0 + dt * (fk[i, 0] * inv_m[i] - gdot * vyn)
            vxn = 0.5 * (vx0 + vx1)
            w0 = angvel[i]
            w1 = w0 + dt * fk[i, 2] * inv_i[i]
            vel[i, 0] = vx1
            vel[i, 1] = vy1
            angvel[i] = w1
            sig_k -= m * vxn * vyn
            pkin += m * (vxn * vxn + vyn * vyn)
            ke += 0.5 * m * (vx1 * vx1 + vy1 * vy1)
            ke_old += 0.5 * m * (vx0 * vx0 + vy0 * vy0)
            kr += 0.5 * inertia[i] * w1 * w1
            kr_old += 0.5 * inertia[i] * w0 * w0
            ddx = dt * vx1
            ddy = dt * vy1
            step2 = ddx * ddx + ddy * ddy
            lim = maxdisp_frac * diam[i]
            if not (step2 <= lim * lim):
                if err < 0:
                    err = i
            pos[i, 0] += ddx + dgamma * (pos[i, 1] + 0.5 * ddy)
            pos[i, 1] += ddy
            disp[i, 0] += ddx
            disp[i, 1] += ddy
            d2 = disp[i, 0] * disp[i, 0] + disp[i, 1] * disp[i, 1]
            if d2 > dmax2:
                dmax2 = d2
            fprev[i, 0] = fk[i, 0]
            fprev[i, 1] = fk[i, 1]
            tprev[i] = fk[i, 2]
            # next step's packed row (velocity estimate for t_{n+1})
            pk[i, 0] = pos[i, 0]
            pk[i, 1] = pos[i, 1]
            pk[i, 2] = vx1 + half * fk[i, 0] * inv_m[i]
            pk[i, 3] = vy1 + half * fk[i, 1] * inv_m[i]
            pk[i, 4] = w1
            pk[i, 6] = vx1
            pk[i, 7] = vy1
            fk[i, 0] = 0.0
            fk[i, 1] = 0.0
            fk[i, 2] = 0.0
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
            return start, nbr_j, kx, ky, delta, inc
        # neighbour list maintenance
        dmx = math.sqrt(dmax2)
        if 2.0 * dmx + sc[SC_TV] * (dmax + 2.0 * dmx) >= skin:
            shift1 = gamma_np1 * box
            wrap_positions(pos, box, shift1)
            for i in range(n):
                pk[i, 0] = pos[i, 0]
                pk[i, 1] = pos[i, 1]
            start_n, nbr_n, kx_n, ky_n = build_list(pos, diam, box, shift1, skin)
            delta, inc = carry_history(start, nbr_j, delta, inc, start_n, nbr_n)
            start = start_n
            nbr_j = nbr_n
            kx = kx_n
            ky = ky_n
            for i in range(n):
                disp[i, 0] = 0.0
                disp[i, 1] = 0.0
            sc[SC_TV] = 0.0
            status[ST_REBUILDS] += 1
        if T_th > 0.0 and s + 1 >= relax_min_steps and temp < T_th:
            status[ST_RELAXED] = 1
            return start, nbr_j, kx, ky, delta, inc
    return start, nbr_j, kx, ky, delta, inc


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
