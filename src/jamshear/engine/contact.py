"""The Cundall-Strack contact law of the paper (Eqs. 1-8, with PHYSICS.md's sign fix).

Split in the spirit of LAMMPS's granular sub-models:

* normal elastic:   F_n^el = k_n xi            (harmonic, Eq. 2)
* normal damping:   -eta_n v_n                 (unclipped dashpot, Eq. 3)
* tangential:       F~_t = -k_t delta_t - eta_t v_t   (Eq. 5 with the sign corrected)
* friction cap:     |F_t| <= mu F_n^el         (Eq. 4, elastic normal force only)
* history rule:     "paper" (delta_t frozen while sliding, Eq. 7) or
                    "coulomb-truncate" (k_t |delta_t| = mu F_n^el while sliding)

:func:`contact_force` is the whole law for one pair (the tests call it directly);
the kernel computes the pair geometry once and calls the same :func:`pair_force`.
Time integration of the history (Eq. 7) is leapfrog, like the positions: the force
at t_n uses delta(t_n); if the contact sticks, the kernel then advances
delta(t_{n+1}) = delta(t_n) + dt v_t(t_{n+1/2}) with the half-step velocities, at
the start of the next force evaluation. A history updated with the velocity at t_n
instead is not symplectic and pumps energy into the tangential springs.
"""

from __future__ import annotations

import math

from numba import njit

HISTORY_PAPER = 0
HISTORY_TRUNCATE = 1


@njit(cache=True, inline="always", error_model="numpy")
def normal_force(xi: float, vn: float, k_n: float, eta_n: float) -> tuple[float, float]:
    """Return (F_n^el, F_n): elastic and total normal force (positive = repulsive)."""
    f_el = k_n * xi
    return f_el, f_el - eta_n * vn


@njit(cache=True, inline="always", error_model="numpy")
def tangential_force(
    delta: float,
    vt: float,
    f_el: float,
    k_t: float,
    eta_t: float,
    mu: float,
    history: int,
) -> tuple[float, float, bool]:
    """Coulomb-capped tangential spring-dashpot.

    Returns (F_t, delta_kept, sliding). ``F_t`` is the component along t_ij of the
    force on particle i. ``delta_kept`` is the history to keep: ``delta`` itself when
    sticking (the integrator adds dt v_t at the next half step) or under the paper rule,
    the Coulomb-truncated value under "coulomb-truncate".
    """
    ft_trial = -k_t * delta - eta_t * vt
    cap = mu * f_el
    # written without branches (selects): stick/slide flips unpredictably in a packing
    stick = abs(ft_trial) < cap
    ft_slide = math.copysign(cap, ft_trial)
    ft = ft_trial if stick else ft_slide
    d_slide = -ft_slide / k_t if (history == HISTORY_TRUNCATE and k_t > 0.0) else delta
    delta_kept = delta if stick else d_slide
    return ft, delta_kept, not stick


@njit(cache=True, inline="always", error_model="numpy")
def contact_force(
    dx: float,
    dy: float,
    dvx: float,
    dvy: float,
    wi: float,
    wj: float,
    di: float,
    dj: float,
    delta: float,
    k_n: float,
    k_t: float,
    eta_n: float,
    eta_t: float,
    mu: float,
    history: int,
) -> tuple[bool, float, float, float, float, float, float, float, bool]:
    """Force of particle j on particle i for one pair.

    ``(dx, dy) = r_i - r_j`` (minimum image), ``(dvx, dvy) = v_i - v_j`` including the
    streaming velocity, ``wi, wj`` angular velocities, ``di, dj`` diameters, ``delta``
    the tangential history.

    Returns ``(touching, fx, fy, torque_i, torque_j, delta_kept, xi, ft_times_vt, sliding)``.
    When the disks do not touch (xi < 0) every force is 0 and ``delta_kept = 0``
    (the history is reset when a contact opens). While sticking, the caller advances
    the history by dt v_t at the half step (see the module docstring).
    ``ft_times_vt`` is the power of the tangential force on the relative sliding
    motion (> 0 flags the paper-rule trap).
    """
    r2 = dx * dx + dy * dy
    dij = 0.5 * (di + dj)
    if r2 > dij * dij:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, dij - math.sqrt(r2), 0.0, False
    r = math.sqrt(r2)
    if r > 0.0:
        inv_r = 1.0 / r
        nx = dx * inv_r
        ny = dy * inv_r
    else:  # coincident centres: any direction; keep it deterministic
        nx = 1.0
        ny = 0.0
    xi = dij - r
    w_roll = 0.5 * (di * wi + dj * wj)
    fx, fy, ft, delta_new, power, sliding = pair_force(
        nx, ny, xi, dvx, dvy, w_roll, delta, k_n, k_t, eta_n, eta_t, mu, history
    )
    return True, fx, fy, -0.5 * di * ft, -0.5 * dj * ft, delta_new, xi, power, sliding


@njit(cache=True, inline="always", error_model="numpy")
def pair_force(
    nx: float,
    ny: float,
    xi: float,
    dvx: float,
    dvy: float,
    w_roll: float,
    delta: float,
    k_n: float,
    k_t: float,
    eta_n: float,
    eta_t: float,
    mu: float,
    history: int,
) -> tuple[float, float, float, float, float, bool]:
    """The contact law for a touching pair with unit normal (nx, ny) and overlap xi >= 0.

    ``(dvx, dvy)`` is v_i - v_j (streaming part included) and
    ``w_roll = (d_i w_i + d_j w_j) / 2`` the rotational part of the tangential
    relative velocity, v_t = (v_i - v_j) . t_ij - w_roll with t_ij = (-n_y, n_x).
    Shared by :func:`contact_force` and the kernel (which computes the geometry once
    per pair and vectorises this call over the pair list, so it is branch-free).
    Returns ``(fx, fy, F_t, delta_kept, F_t v_t, sliding)``; the torques are
    ``-d_i F_t / 2`` on i and ``-d_j F_t / 2`` on j.
    """
    tx = -ny
    ty = nx
    vn = dvx * nx + dvy * ny
    vt = dvx * tx + dvy * ty - w_roll
    f_el, fn = normal_force(xi, vn, k_n, eta_n)
    ft, delta_new, sliding = tangential_force(delta, vt, f_el, k_t, eta_t, mu, history)
    fx = fn * nx + ft * tx
    fy = fn * ny + ft * ty
    return fx, fy, ft, delta_new, ft * vt, sliding
