"""Synthetic data sets with known answers for the analysis tests.

Every set is generated from the paper's own forms (Eq. 17 + E1, Eq. 24, the App. D
step) with a fixed random seed, so the estimators must return the parameters that
generated them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr

B1, B2, A0, A1 = 1.0, 0.9, -1.13, 1.13
MUS = (1e-2, 1e-3, 1e-4)
DPHIS = (1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 1e-2, 3e-2)


def eq17_F(gamma0, mu, dphi, b1=B1, b2=B2, a0=A0, a1=A1):
    """F(gamma0 / (mu^b1 dphi^b2)) of Eqs. 17 and E1."""
    x = np.asarray(gamma0) / (np.asarray(mu) ** b1 * np.asarray(dphi) ** b2)
    return 1.0 / (1.0 + np.exp(a0 + a1 * np.log(x)))


def scaling_grid(noise=0.02, seed=1):
    """G on the (mu, dphi, gamma0) grid of the brief, with multiplicative noise."""
    g0 = np.logspace(-9, -1, 33)
    mu, dphi, gam = (a.ravel() for a in np.meshgrid(MUS, DPHIS, g0, indexing="ij"))
    G_lin = 0.2 + np.sqrt(dphi)
    rng = np.random.default_rng(seed)
    G = G_lin * eq17_F(gam, mu, dphi) * (1.0 + noise * rng.standard_normal(gam.size))
    return gam, mu, dphi, G, G_lin


def phi_grid():
    # round() is correctly rounded, so 0.8415 is the same double as the literal
    return np.array([round(0.84 + 1e-4 * k, 10) for k in range(31)])


def step_G(phi, rng, noise=2e-4):
    return np.where(phi >= 0.8415, 0.2, 0.0) + noise * rng.standard_normal(phi.size)


def make_dataset(rng=None, multiindex=False, noise=0.01):
    """A small section-5 dataset: phi scans at gamma0 = 1e-7 plus runs relative to phi_c.

    Two seeds (phi_c = 0.84 and 0.8405, i.e. the first jammed scan point), two mu;
    G = G_lin F(x) (Eq. 17) with G_lin = G0(mu) + sqrt(dphi) (Eq. 24, a = 1/2) and
    ``noise`` (1 %) multiplicative noise; Z = 3 + 2 G0 + sqrt(dphi).
    """
    rng = rng or np.random.default_rng(7)
    phi_c_true = {0: 0.84, 1: 0.8405}
    mus = (1e-1, 1e-2)
    offsets = (1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 5e-3, 1e-2, 3e-2)
    gammas = [float(f"{g:.3g}") for g in 10.0 ** np.arange(-8.0, -0.9, 0.5)]
    runs: dict[tuple, dict] = {}

    def add(mu, seed, phi, gamma0, dphi, offset):
        G0 = 0.2 - 0.5 * mu
        if dphi < 0:
            G = 2e-4 * rng.standard_normal()
            Z = 2.5
        elif dphi == 0:
            G = G0 * (1 + noise * rng.standard_normal())
            Z = 3 + 2 * G0
        else:
            G = (G0 + np.sqrt(dphi)) * eq17_F(gamma0, mu, dphi)
            G *= 1 + noise * rng.standard_normal()
            Z = 3 + 2 * G0 + np.sqrt(dphi)
        key = (mu, seed, phi, gamma0)
        old = runs.get(key)
        runs[key] = {
            "mu": mu,
            "seed": seed,
            "phi": phi,
            "gamma0": gamma0,
            "omega": 1e-3,
            "phi_offset": offset if offset is not None else (old or {}).get("phi_offset", np.nan),
            "G_storage": G,
            "G_storage_noise": 3e-4,
            "Z": Z,
        }

    for mu in mus:
        for seed, pc in phi_c_true.items():
            for k in range(-5, 6):
                phi = round(pc + 1e-4 * k, 10)
                add(mu, seed, phi, 1e-7, round(phi - pc, 10), None)
            for off in offsets:
                phi = round(pc + off, 10)
                for g in gammas:
                    add(mu, seed, phi, g, off, off)
    # a duplicate point at a larger omega must be ignored (smallest omega wins)
    runs[("dup",)] = dict(runs[(1e-2, 0, 0.84, 1e-7)], omega=1e-2, G_storage=0.0)
    df = pd.DataFrame(list(runs.values()))
    coords = {
        c: ("run", df[c].to_numpy()) for c in ("mu", "phi", "gamma0", "omega", "seed", "phi_offset")
    }
    coords["N"] = ("run", np.full(len(df), 1000))
    ds = xr.Dataset(
        {v: ("run", df[v].to_numpy()) for v in ("G_storage", "G_storage_noise", "Z")},
        coords=coords,
    )
    if multiindex:
        ds = ds.set_index(run=["mu", "phi", "gamma0", "omega", "seed"])
    return ds, phi_c_true


def scaling_runs(
    n_seeds=4, noise=0.02, seed=5, phi_c_err=1e-4, b1=B1, b2=B2, a0=A0, a1=A1, seed_noise=0.0
):
    """Eq. 17 runs of several seeds laid out as issue 10 asks (runs frame, not a dataset).

    mu in {1e-3, 1e-2, 1e-1}, dphi (phi_offset) from 5e-4 to 3e-2, gamma0 on a 1-2-5 grid
    from 1e-10 to 5e-3 (G_lin from gamma0 <= 1e-9, where 1 - F < 2e-4); G = G_lin F(x)
    (1 + noise n), noise estimate 0.3 % of G (every point reliable); every run's phi_c
    known to ``phi_c_err``. The exponents (b1, b2, a0, a1 = c) are the paper's unless
    given; ``seed_noise`` > 0 gives each sample its own log-normal factor on gamma_c
    (sample-to-sample spread, drawn first: the same for every exponent at one ``seed``,
    so two sets made with the same ``seed`` are the same samples). Returns (runs frame,
    analysis settings).
    """
    from jamshear.analysis import analysis_settings

    rng = np.random.default_rng(seed)
    shift = np.exp(seed_noise * rng.standard_normal(n_seeds)) if seed_noise else np.ones(n_seeds)
    g0s = [m * 10.0**e for e in range(-10, -2) for m in (1, 2, 5)]
    rows = []
    for s in range(1, n_seeds + 1):
        for mu in (1e-3, 1e-2, 1e-1):
            for dp in (5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 3e-2):
                for g in g0s:
                    G = (0.2 + np.sqrt(dp)) * eq17_F(g / shift[s - 1], mu, dp, b1, b2, a0, a1)
                    G *= 1 + noise * rng.standard_normal()
                    rows.append(
                        dict(
                            mu=mu,
                            phi=0.84 + dp,
                            gamma0=g,
                            omega=1e-3,
                            seed=s,
                            phi_offset=dp,
                            G_storage=G,
                            G_storage_noise=0.003 * G,
                            Z=4.0,
                            pressure=1.0,
                            dphi=dp,
                            phi_c_err=phi_c_err,
                        )
                    )
    st = analysis_settings({"analysis": {"glin_max_gamma0": 1e-9}})
    return pd.DataFrame(rows), st
