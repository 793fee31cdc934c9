"""The Cundall-Strack contact law of the paper (Eqs. 1-8, with the sign fix of docs/physics.md).

Split in the spirit of LAMMPS's granular sub-models:

* normal elastic:   F_n^el = k_n xi            (``hooke``, the paper's Eq. 2, default) or
                    F_n^el = k_n xi^(3/2)      (``hertz``, units d0 = 1)
* normal damping:   -eta_n v_n                 (unclipped dashpot, Eq. 3, for both)
* tangential:       F~_t = -k_t delta_t - eta_t v_t   (Eq. 5 with the sign corrected;
                    ``constant`` stiffness, default) or the stiffness k_t sqrt(xi)
                    (``mindlin``, see below)
* friction cap:     |F_t| <= mu F_n^el         (Eq. 4, elastic normal force only)
* history rule:     "paper" (delta_t frozen while sliding, Eq. 7) or
                    "coulomb-truncate" (k_t |delta_t| = mu F_n^el while sliding)

The sub-models are integer codes (``NORMAL_*``, ``TANGENTIAL_*``, ``HISTORY_*``) passed
as arguments; the kernel passes compile-time constants for the default law, so its
instance is exactly the harmonic code (no per-pair test of the law).

Mindlin's stiffness k_t(xi) = k_t sqrt(xi) changes with the overlap. With the history
delta held fixed, F_t = -k_t(xi) delta would change the stored energy k_t(xi) delta^2 / 2
when only xi changes, which no force accounts for (the normal force does not depend on
delta): a loop that loads the contact at large delta and unloads it at small delta would
create energy. The rule used here rescales delta whenever the stiffness changes so that
the stored energy stays the same, delta -> delta sqrt(k_t(xi_old) / k_t(xi_new)). It is
kept without any further per-pair state by storing h = xi^(1/4) delta instead of delta:
F_t^el = -k_t xi^(1/4) h = -k_t sqrt(xi) delta, U_t = k_t h^2 / 2 whatever xi does, and a
sticking contact advances dh = xi^(1/4) v_t dt (incremental stiffness k_t sqrt(xi)).
This makes the sticking tangential spring exactly conservative (docs/physics.md).

:func:`contact_force` is the whole law for one pair (the tests call it directly);
the kernel computes the pair geometry once and calls the same :func:`pair_force`.
Time integration of the history (Eq. 7) is leapfrog, like the positions: the force
at t_n uses delta(t_n); if the contact sticks, the kernel then advances
delta(t_{n+1}) = delta(t_n) + dt v_t(t_{n+1/2}) with the half-step velocities, at
the start of the next force evaluation (under mindlin h advances by
dt xi^(1/4) v_t(t_{n+1/2}) with the overlap at the half step,
:func:`mindlin_increment`). A history updated with the velocity at t_n instead is not
symplectic and pumps energy into the tangential springs.
"""

from __future__ import annotations

import math

from numba import njit

from jamshear.engine import laws

HISTORY_PAPER = 0
HISTORY_TRUNCATE = 1
#: normal elastic laws: k_n xi (the paper's) or k_n xi^(3/2) (codes of the registry
#: jamshear.engine.laws; module-level ints, so numba compiles them in as constants)
NORMAL_HOOKE = laws.code("normal", "hooke")
NORMAL_HERTZ = laws.code("normal", "hertz")
#: tangential stiffness: k_t (the paper's) or k_t sqrt(xi)
TANGENTIAL_CONSTANT = laws.code("tangential", "constant")
TANGENTIAL_MINDLIN = laws.code("tangential", "mindlin")


@njit(cache=True, inline="always", error_model="numpy")
def normal_force(
    xi: float, vn: float, k_n: float, eta_n: float, normal: int
) -> tuple[float, float]:
    """Return (F_n^el, F_n): elastic and total normal force (positive = repulsive).

    ``normal``: NORMAL_HOOKE (k_n xi) or NORMAL_HERTZ (k_n xi^(3/2), with xi clamped at 0
    so that the masked open pairs of the kernel stay finite). The dashpot is the same.
    """
    if normal == NORMAL_HERTZ:
        # a select, not max(): numba's max() keeps LLVM from vectorising the pair loop
        xp = xi if xi > 0.0 else 0.0
        f_el = k_n * xp * math.sqrt(xp)
    else:
        f_el = k_n * xi
    return f_el, f_el - eta_n * vn


@njit(cache=True, inline="always", error_model="numpy")
def normal_energy(xi: float, k_n: float, normal: int) -> float:
    """Elastic energy of the normal spring at overlap xi >= 0: k_n xi^2 / 2 (hooke) or
    2 k_n xi^(5/2) / 5 (hertz), the integrals of :func:`normal_force`'s F_n^el."""
    if normal == NORMAL_HERTZ:
        xp = xi if xi > 0.0 else 0.0
        return 0.4 * k_n * xp * xp * math.sqrt(xp)
    return 0.5 * k_n * xi * xi


@njit(cache=True, inline="always", error_model="numpy")
def mindlin_increment(vt: float, xi_mid: float, dt: float) -> float:
    """The change of the stored history h = xi^(1/4) delta of a sticking mindlin contact
    over one step with relative tangential velocity ``vt`` and overlap ``xi_mid`` at the
    middle of the step: dt xi^(1/4) v_t, so that the incremental stiffness
    dF_t / d(v_t dt) is k_t sqrt(xi). (Under the constant stiffness it is dt v_t.)"""
    xp = xi_mid if xi_mid > 0.0 else 0.0
    return dt * vt * math.sqrt(math.sqrt(xp))


@njit(cache=True, inline="always", error_model="numpy")
def tangential_force(
    delta: float,
    vt: float,
    f_el: float,
    k_t: float,
    eta_t: float,
    mu: float,
    history: int,
    xi: float,
    tangential: int,
) -> tuple[float, float, bool]:
    """Coulomb-capped tangential spring-dashpot, F~_t = -k_t^h delta - eta_t v_t.

    ``delta`` is the stored history h and k_t^h its stiffness: k_t (TANGENTIAL_CONSTANT,
    h = delta) or k_t xi^(1/4) (TANGENTIAL_MINDLIN, h = xi^(1/4) delta, so that
    F~_t^el = -k_t sqrt(xi) delta and the stored energy is k_t h^2 / 2 whatever xi does;
    xi is clamped at 0). Returns (F_t, delta_kept, sliding). ``F_t`` is the component
    along t_ij of the force on particle i. ``delta_kept`` is the history to keep:
    ``delta`` itself when sticking (the integrator adds the increment at the next half
    step, :func:`mindlin_increment`) or under the paper rule, the Coulomb-truncated value
    (k_t^h |h| = mu F_n^el) under "coulomb-truncate".
    """
    if tangential == TANGENTIAL_MINDLIN:
        xp = xi if xi > 0.0 else 0.0
        k_t = k_t * math.sqrt(math.sqrt(xp))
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
    normal: int = NORMAL_HOOKE,
    tangential: int = TANGENTIAL_CONSTANT,
) -> tuple[bool, float, float, float, float, float, float, float, bool]:
    """Force of particle j on particle i for one pair.

    ``(dx, dy) = r_i - r_j`` (minimum image), ``(dvx, dvy) = v_i - v_j`` including the
    streaming velocity, ``wi, wj`` angular velocities, ``di, dj`` diameters, ``delta``
    the tangential history (under mindlin the stored h = xi^(1/4) delta), ``normal`` and
    ``tangential`` the sub-models (NORMAL_*, TANGENTIAL_*; default: the paper's law).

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
        nx, ny, xi, dvx, dvy, w_roll, delta, k_n, k_t, eta_n, eta_t, mu, history, normal, tangential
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
    normal: int,
    tangential: int,
) -> tuple[float, float, float, float, float, bool]:
    """The contact law for a touching pair with unit normal (nx, ny) and overlap xi >= 0,
    under the sub-models ``history``, ``normal`` and ``tangential`` (constants in the
    kernel's default instance, so that it compiles to the harmonic law alone).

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
    f_el, fn = normal_force(xi, vn, k_n, eta_n, normal)
    ft, delta_new, sliding = tangential_force(
        delta, vt, f_el, k_t, eta_t, mu, history, xi, tangential
    )
    fx = fn * nx + ft * tx
    fy = fn * ny + ft * ty
    return fx, fy, ft, delta_new, ft * vt, sliding
