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
"""

from __future__ import annotations

import math

import numpy as np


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
    coefficients of sigma on {1, cos kwt, sin kwt (k <= n_harmonics)} over the period.
    On a full period these functions are orthogonal, so the coefficients equal the
    integrals; unlike a plain sum they do not leak the (large) constant stress sigma_0
    through the fractional step at the window's ends, which at gamma0 = 1e-7 would
    swamp G.
    """
    t = step_index.astype(np.float64) * dt
    c = np.cos(omega * t)
    s = np.sin(omega * t)
    cols = [np.ones_like(t), c, s]
    for k in range(2, n_harmonics + 1):
        cols.append(np.cos(k * omega * t))
        cols.append(np.sin(k * omega * t))
    basis = np.stack(cols, axis=1)
    coef, *_ = np.linalg.lstsq(basis, sigma, rcond=None)
    g_storage = -float(coef[1]) / gamma0
    g_loss = float(coef[2]) / gamma0
    # noise: residual after also removing a linear drift
    span = max(float(t[-1] - t[0]), dt)
    basis_d = np.concatenate([basis, ((t - t.mean()) / span)[:, None]], axis=1)
    coef_d, *_ = np.linalg.lstsq(basis_d, sigma, rcond=None)
    resid = sigma - basis_d @ coef_d
    pref = omega / math.pi / gamma0 * dt
    nb = max(1, min(n_blocks, resid.size // 8))
    edges = np.linspace(0, resid.size, nb + 1).astype(int)
    pairs = list(zip(edges[:-1], edges[1:], strict=True))
    cb = np.array([np.dot(resid[a:b], c[a:b]) for a, b in pairs])
    sb = np.array([np.dot(resid[a:b], s[a:b]) for a, b in pairs])
    noise_storage = pref * float(np.sqrt(np.sum(cb**2)))
    noise_loss = pref * float(np.sqrt(np.sum(sb**2)))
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
