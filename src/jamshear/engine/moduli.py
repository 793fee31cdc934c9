"""Storage and loss moduli from a stress time series (Eqs. 14 and A1).

For strain gamma(t) = gamma0 (1 - cos wt) the moduli of period p (t in [pT, (p+1)T),
T = 2 pi / w) are

    G   = -(w / pi) / gamma0 * int sigma(t) cos(wt) dt     (Eq. 14)
    G'' =  (w / pi) / gamma0 * int sigma(t) sin(wt) dt     (Eq. A1)

evaluated with the rectangle rule on every integration step (spectrally accurate
for a periodic integrand). Check: sigma = s0 + G gamma + eta gdot gives back G and
G'' = eta w.

Noise estimate. The residual r(t) of sigma after a least-squares fit of a constant, a
linear drift and the first ``n_harmonics`` harmonics (the loop of a nonlinear
response has harmonics; those are signal) is what Eq. 14 would see of noise. Its
projection onto cos(wt) is split into ``n_blocks`` consecutive blocks; if the noise
decorrelates within a block, the blocks are independent and the standard error of
G is (w / pi gamma0) sqrt(sum_b c_b^2), c_b the block's contribution. Same for G''
with sin(wt).

Arithmetic (issue 9): everything is numba code in a fixed order -- cosines and sines
from :mod:`jamshear.engine.trig` (not numpy's SIMD variants, nor the C library's,
whose FMA and SSE2 builds differ in the last bit),
the small least-squares problems solved through the normal equations with a Cholesky
factorisation written out here (not LAPACK, whose kernels depend on the CPU), sums in
fixed lanes (:func:`jamshear.engine.lanes.lane_sum`). The columns are orthogonal on
a full period, so the normal equations are well conditioned (condition number ~2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jamshear.engine import trig
from jamshear.engine.lanes import LANES, lane_sum


def period_bounds(n_steps: int, omega: float, dt: float) -> list[tuple[int, int]]:
    """[start, stop) step ranges of each complete period within ``n_steps`` steps."""
    spp = 2.0 * math.pi / (omega * dt)
    bounds = []
    p = 0
    while True:
        a = int(math.ceil(p * spp - 1e-9))
        b = int(math.ceil((p + 1) * spp - 1e-9))
        if b > n_steps:
            break
        bounds.append((a, b))
        p += 1
    return bounds


def steps_for_periods(periods: int, omega: float, dt: float) -> int:
    """Number of steps covering ``periods`` complete periods."""
    spp = 2.0 * math.pi / (omega * dt)
    return int(math.ceil(periods * spp - 1e-9))


def moduli_of_period(
    sigma: np.ndarray,
    step_index: np.ndarray,
    gamma0: float,
    omega: float,
    dt: float,
    n_harmonics: int = 5,
    n_blocks: int = 16,
) -> tuple[float, float, float, float]:
    """(G, G'', noise of G, noise of G'') for one period of per-step stress samples.

    ``step_index`` are the steps since the start of the shear (t = step * dt).

    The integrals of Eqs. 14/A1 are evaluated as the discrete least-squares Fourier
    coefficients of sigma on {1, cos kwt, sin kwt (k <= n_harmonics), t} over the period
    (the linear drift t soaks up a slow relaxation of the stress, which would otherwise
    leak into G'': a drift s gives G'' a bias of -2 s / (w gamma0)).
    On a full period these functions are orthogonal, so the coefficients equal the
    integrals; unlike a plain sum they do not leak the (large) constant stress sigma_0
    through the fractional step at the window's ends, which at gamma0 = 1e-7 would
    swamp G.
    """
    sigma = np.ascontiguousarray(sigma, dtype=np.float64)
    steps = np.ascontiguousarray(step_index, dtype=np.float64)
    nb = max(1, min(n_blocks, sigma.size // 8))
    edges = np.linspace(0, sigma.size, nb + 1).astype(np.int64)
    c1, s1, cb, sb = _fit(sigma, steps, float(omega), float(dt), int(n_harmonics), edges)
    g_storage = -c1 / gamma0
    g_loss = s1 / gamma0
    pref = omega / math.pi / gamma0 * dt
    noise_storage = pref * math.sqrt(cb)
    noise_loss = pref * math.sqrt(sb)
    return g_storage, g_loss, noise_storage, noise_loss


def moduli_per_period(
    sigma: np.ndarray, gamma0: float, omega: float, dt: float, **kw: int
) -> dict[str, np.ndarray]:
    """Moduli of every complete period of a per-step series starting at the shear start."""
    bounds = period_bounds(sigma.shape[0], omega, dt)
    res = {k: np.full(len(bounds), np.nan) for k in ("G_storage", "G_loss")}
    res["G_storage_noise"] = np.full(len(bounds), np.nan)
    res["G_loss_noise"] = np.full(len(bounds), np.nan)
    for p, (a, b) in enumerate(bounds):
        idx = np.arange(a, b)
        g, gl, ng, ngl = moduli_of_period(sigma[a:b], idx, gamma0, omega, dt, **kw)
        res["G_storage"][p] = g
        res["G_loss"][p] = gl
        res["G_storage_noise"][p] = ng
        res["G_loss_noise"][p] = ngl
    res["period"] = np.arange(1, len(bounds) + 1, dtype=np.int64)
    return res


def default_measure_period(periods: int) -> int:
    """The first measured period when none is given: 2 (the first period is the loading
    transient: G of period 1 differs from periods 2-8 by up to 100 %),
    or 1 for a one-period run."""
    return 2 if periods >= 2 else 1


def run_moduli(mod: dict[str, np.ndarray], first: int) -> dict[str, float]:
    """The run's G and G'' from its per-period moduli (:func:`moduli_per_period`):
    the mean over periods ``first`` .. last, with a noise that is the larger of two
    estimates of its standard error:

    * ``*_noise_block``: the within-period block estimate, sqrt(sum_p n_p^2) / M;
    * ``*_spread``: the period-to-period standard error, std(G_p, ddof=1) / sqrt(M)
      (NaN for M = 1). It sees what the block estimate cannot: slow relaxation and
      plastic events (at gamma0 = 0.1 G jumps by +-30 % from period to period), whose
      residual is not white within a period.

    Sums are ``math.fsum`` (correctly rounded: the same on every CPU).
    """
    p = np.asarray(mod["period"])
    sel = p >= first
    m = int(sel.sum())
    if m < 1:
        raise ValueError(f"no period >= {first} among {p.tolist()}")
    out: dict[str, float] = {"n_measured_periods": m}
    for name in ("G_storage", "G_loss"):
        vals = [float(v) for v in np.asarray(mod[name])[sel]]
        noise = [float(v) for v in np.asarray(mod[f"{name}_noise"])[sel]]
        mean = math.fsum(vals) / m
        block = math.sqrt(math.fsum(v * v for v in noise)) / m
        if m >= 2:
            var = math.fsum((v - mean) ** 2 for v in vals) / (m - 1)
            spread = math.sqrt(var / m)
        else:
            spread = float("nan")
        out[name] = mean
        out[f"{name}_noise_block"] = block
        out[f"{name}_spread"] = spread
        out[f"{name}_noise"] = block if not math.isfinite(spread) else max(block, spread)
    return out


@njit(cache=True, error_model="numpy")
def _basis(steps, omega, dt, n_harmonics, drift):
    """Rows {1, cos kwt, sin kwt (k <= n_harmonics)} (+ the linear drift (t - <t>) /
    span as the last column if ``drift``) at t = steps * dt; also returns t."""
    n = steps.shape[0]
    t = np.empty(n)
    for i in range(n):
        t[i] = steps[i] * dt
    ncol = 1 + 2 * n_harmonics + (1 if drift else 0)
    basis = np.empty((n, ncol))
    for i in range(n):
        basis[i, 0] = 1.0
        basis[i, 1] = trig.cos(omega * t[i])
        basis[i, 2] = trig.sin(omega * t[i])
        for k in range(2, n_harmonics + 1):
            kw = k * omega
            basis[i, 2 * k - 1] = trig.cos(kw * t[i])
            basis[i, 2 * k] = trig.sin(kw * t[i])
    if drift:
        t_mean = lane_sum(t) / n
        span = max(t[n - 1] - t[0], dt)
        for i in range(n):
            basis[i, ncol - 1] = (t[i] - t_mean) / span
    return basis, t


@njit(cache=True, error_model="numpy")
def _least_squares(basis, y, k):
    """argmin |basis[:, :k] x - y| from the normal equations (Gram matrix in fixed
    lanes, Cholesky factorisation and substitutions in a fixed order)."""
    n = basis.shape[0]
    gram = np.zeros((k, k, LANES))
    rhs = np.zeros((k, LANES))
    for i in range(n):
        lane = i % LANES
        for a in range(k):
            ba = basis[i, a]
            rhs[a, lane] += ba * y[i]
            for b in range(a + 1):
                gram[a, b, lane] += ba * basis[i, b]
    g = np.empty((k, k))
    r = np.empty(k)
    for a in range(k):
        r[a] = lane_sum(rhs[a])
        for b in range(a + 1):
            g[a, b] = lane_sum(gram[a, b])
    # Cholesky g = L L^T (lower triangle in place)
    for j in range(k):
        d = g[j, j]
        for m in range(j):
            d -= g[j, m] * g[j, m]
        g[j, j] = math.sqrt(d)
        for i in range(j + 1, k):
            v = g[i, j]
            for m in range(j):
                v -= g[i, m] * g[j, m]
            g[i, j] = v / g[j, j]
    x = np.empty(k)
    for i in range(k):  # L z = r
        v = r[i]
        for m in range(i):
            v -= g[i, m] * x[m]
        x[i] = v / g[i, i]
    for i in range(k - 1, -1, -1):  # L^T x = z
        v = x[i]
        for m in range(i + 1, k):
            v -= g[m, i] * x[m]
        x[i] = v / g[i, i]
    return x


@njit(cache=True, error_model="numpy")
def _fit(sigma, steps, omega, dt, n_harmonics, edges):
    """(cos and sin coefficients of the Fourier fit, sum_b c_b^2, sum_b s_b^2) for
    :func:`moduli_of_period`. sigma is centred on its mean first (the constant column
    absorbs it; this only keeps the sums small)."""
    n = sigma.shape[0]
    mean = lane_sum(sigma) / n
    y = np.empty(n)
    for i in range(n):
        y[i] = sigma[i] - mean
    basis_d, _ = _basis(steps, omega, dt, n_harmonics, True)
    k = basis_d.shape[1]
    # with the drift column: on a period a drift s t is orthogonal to cos wt but not to
    # sin wt, and without it a slow relaxation would bias G'' by -2 s / (w gamma0)
    coef_d = _least_squares(basis_d, y, k)
    cb2 = 0.0
    sb2 = 0.0
    for blk in range(edges.shape[0] - 1):
        cb = 0.0
        sb = 0.0
        for i in range(edges[blk], edges[blk + 1]):
            fit = 0.0
            for j in range(k):
                fit += basis_d[i, j] * coef_d[j]
            resid = y[i] - fit
            cb += resid * basis_d[i, 1]
            sb += resid * basis_d[i, 2]
        cb2 += cb * cb
        sb2 += sb * sb
    return coef_d[1], coef_d[2], cb2, sb2
