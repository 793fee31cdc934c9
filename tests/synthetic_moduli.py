"""A small SYNTHETIC dataset, loops file and analysis outputs for the figure and report tests.

The numbers are made up (a smooth caricature of the paper's scaling law) only to exercise
the drawing and report code; they are not simulation results.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

GAMMAS = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1]
NOISE = 1e-5

PC_MU = [0.0, 0.01, 0.1, 1.0]
# the layout of config/config.yaml (workflow/schemas/config.schema.yaml)
CONFIG = {
    "system": {"N": 256, "T_th": 1e-8, "dt": 0.05, "phi_init": 0.75, "history": "paper"},
    "seeds": [1, 2],
    "figure_seeds": [1],
    "compression": {"dphi": 1e-3},
    "shear": {"omega": 1e-3, "periods": 2},
    "phi_c": {"gamma0": 1e-7, "omega": None},
    "analysis": {"glin_max_gamma0": 1e-6},
    "figures": {
        "fig01": {"runs": [{"mu": [1e-2, 1e-3, 1e-4, 1e-5, 0.0], "phi": [0.87], "gamma0": GAMMAS}]},
        "fig02": {
            "loops": True,
            "runs": [{"mu": [1e-4, 1e-5, 1e-6, 0.0], "phi": [0.87], "gamma0": [1e-6]}],
        },
        "fig03": {
            "runs": [
                {
                    "mu": [1e-2],
                    "phi": [0.835, 0.841, 0.844, 0.85, 0.86, 0.87],
                    "gamma0": [1e-6, 1e-5, 1e-4, 1e-3],
                }
            ]
        },
        "fig04": {
            "runs": [
                {"mu": [1e-5], "phi": [0.835, 0.841, 0.844, 0.85, 0.86, 0.87], "gamma0": GAMMAS}
            ]
        },
        "fig05": {
            "runs": [
                {
                    "mu": [0.01, 0.1, 1.0],
                    "phi_offset": [1e-4, 1e-3, 1e-2, 3e-2],
                    "gamma0": [1e-6, 1e-5, 1e-4],
                }
            ]
        },
        "fig06": {"phi_c_mu": PC_MU},
        "fig07": {"phi_c_mu": [0.01, 0.1, 1.0]},
        "fig08": {"phi_c_mu": PC_MU},
        "fig09": {"runs": [{"mu": [0.01, 0.1, 1.0], "phi_offset": [1e-3, 1e-2], "gamma0": [1e-7]}]},
        "fig10": {
            "runs": [
                {
                    "mu": [1.0],
                    "phi_offset": [0.03, 0.003, 0.0003],
                    "gamma0": [1e-7],
                    "omega": [1e-4, 1e-3, 1e-2, 1e-1],
                }
            ]
        },
        "fig11": {
            "runs": [
                {
                    "mu": [1.0],
                    "phi_offset": [0.03, 0.003, 0.0003],
                    "gamma0": [1e-7],
                    "omega": [1e-4, 1e-3, 1e-2, 1e-1],
                }
            ]
        },
        "fig12": {
            "runs": [
                {"mu": [0.007, 0.004, 0.001, 1e-4, 1e-5, 0.0], "phi": [0.845], "gamma0": GAMMAS}
            ]
        },
        "fig13": {"runs": [{"mu": [0.001, 0.007], "phi": [0.845], "gamma0": GAMMAS}]},
        "fig14": {"runs": [{"mu": [0.001, 0.004, 0.01], "phi": [0.845, 0.87], "gamma0": GAMMAS}]},
        "fig15": {
            "loops": True,
            "runs": [
                {"mu": [1e-6], "phi": [0.87], "gamma0": [3e-6, 1e-6, 1e-7]},
                {"mu": [0.0], "phi": [0.87], "gamma0": [3e-6]},
            ],
        },
        "fig16": {"phi_c_mu": [0.01], "seeds": [1, 2]},
        "fig17": {"phi_c_mu": PC_MU},
    },
}


def phi_c_model(mu: float, seed: int = 1) -> float:
    return 0.842 - 0.01 * mu / (mu + 0.1) + 1e-4 * (seed - 1)


def g0_model(mu: float) -> float:
    return 0.0 if mu == 0 else 0.2 / (1.0 + 2.0 * mu)


def g_model(mu: float, dphi: float, gamma0: float) -> float:
    """A caricature of Eq. 17/24 (synthetic)."""
    if dphi <= 0:
        return 0.0
    if mu == 0:  # frictionless: continuous, softer, but close to mu > 0 at large gamma0
        lin = 0.3 * dphi**0.5
        return lin if gamma0 < 1e-4 else min(lin, 0.9 * g_model(1e-5, dphi, gamma0))
    glin = g0_model(mu) + 0.5 * dphi**0.5 if mu > 0 else 0.3 * dphi
    scale = max(mu, 1e-7) * dphi**0.9
    x = gamma0 / scale
    return glin / (1.0 + math.exp(-1.13 + 1.13 * math.log(x)))


def _runs():
    rows = {}

    def add(mu, phi, g0, omega, seed=1, off=math.nan):
        key = (mu, round(phi, 10), g0, omega, seed)
        dphi = off if math.isfinite(off) else phi - phi_c_model(mu, seed)
        G = g_model(mu, dphi, g0)
        rows[key] = dict(
            mu=mu,
            phi=phi,
            gamma0=g0,
            omega=omega,
            seed=seed,
            phi_offset=off,
            G=G,
            noise=NOISE,
            Gl=1.0 * omega,
            Gln=1e-3 * omega,
            Z=3.0 + 0.8 / (1 + 3 * mu) if dphi > 0 else 0.5,
        )

    for mu in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.0, 0.007, 0.004]:
        for phi in (0.87, 0.845):
            for g in GAMMAS:
                add(mu, phi, g, 1e-3)
    for mu in (1e-2, 1e-5):
        for phi in (0.835, 0.838, 0.841, 0.844, 0.85, 0.86, 0.87):
            for g in GAMMAS:
                add(mu, phi, g, 1e-3)
    for seed in (1, 2):
        for phi in (0.835, 0.838, 0.841, 0.8415, 0.842, 0.844, 0.85, 0.86):
            add(0.01, phi, 1e-7, 1e-3, seed=seed)
    for mu in (0.01, 0.1, 1.0):
        for off in (1e-4, 1e-3, 1e-2, 3e-2):
            for g in (1e-7, 1e-6, 1e-5, 1e-4):
                add(mu, phi_c_model(mu) + off, g, 1e-3, off=off)
    for off in (0.03, 0.003, 0.0003):
        for om in (1e-4, 1e-3, 1e-2, 1e-1):
            add(1.0, phi_c_model(1.0) + off, 1e-7, om, off=off)
    # the deliberately weak point: mu = 0 at phi = 0.845, gamma0 = 1e-7
    k = (0.0, 0.845, 1e-7, 1e-3, 1)
    rows[k]["G"] = 2.0 * NOISE
    return list(rows.values())


def make_dataset(path):
    runs = _runs()
    n = len(runs)

    def col(k, dtype=float):
        return np.array([r[k] for r in runs], dtype=dtype)

    G = col("G")
    per = np.stack([G * 1.01, G], axis=1)
    ds = xr.Dataset(
        {
            "G_storage": ("run", G),
            "G_loss": ("run", col("Gl")),
            "G_storage_noise": ("run", col("noise")),
            "G_loss_noise": ("run", col("Gln")),
            "G_storage_period": (("run", "period"), per),
            "G_loss_period": (("run", "period"), np.stack([col("Gl")] * 2, axis=1)),
            "pressure": ("run", G * 0.1),
            "Z": ("run", col("Z")),
            "n_slide_gain": ("run", np.zeros(n, dtype=np.int64)),
        },
        coords={
            "mu": ("run", col("mu")),
            "phi": ("run", col("phi")),
            "gamma0": ("run", col("gamma0")),
            "omega": ("run", col("omega")),
            "seed": ("run", col("seed", np.int64)),
            "phi_offset": ("run", col("phi_offset")),
            "N": ("run", np.full(n, 256, dtype=np.int64)),
            "period": [1, 2],
        },
        attrs={
            "title": "SYNTHETIC test dataset",
            "jamshear_version": "0.1.0",
            "git_commit": "synthetic0000",
            "created_utc": "2000-01-01T00:00:00Z",
            "config": "synthetic: true\n",
        },
    )
    ds.to_netcdf(path, engine="h5netcdf")
    return ds


#: the omegas of :func:`omega_sweep`: two a decade, omega tau = 1e-4 ... 1
SWEEP_OMEGAS = tuple(float(w) for w in np.logspace(-4, 0, 9))


def omega_sweep(
    law: str = "sqrt",
    dz: float = 0.03,
    omegas: tuple[float, ...] = SWEEP_OMEGAS,
    offsets=(1e-3, 1e-2),
    seeds=(1, 2),
    mu: float = 1.0,
) -> xr.Dataset:
    """A SYNTHETIC omega sweep for App. A's open question (Tighe): runs at mu, gamma0 =
    1e-7, the given phi - phi_c and omegas, every seed, with measured Z = 3 + dz.

    ``law = "sqrt"``: |G*| = G0 max(1, (omega / dZ^2)^(1/2)), flat below dZ^2 and
    |G*| ~ omega^(1/2) above, phase angle 45 deg above dZ^2 (G'' = G) and small below;
    ``law = "flat"``: |G*| = G0 at every omega (phase as for "sqrt"). Seed k's |G*| carries
    a factor omega^(0.01 (-1)^k), so that the slopes of two seeds differ by 0.02 (an
    interval over seeds of non-zero width); every G has a noise estimate of 1e-3 of it.
    """
    rows = []
    for off in offsets:
        g0 = 0.5 * off**0.5
        for k, seed in enumerate(seeds):
            for om in omegas:
                r = max(1.0, math.sqrt(om / dz**2)) if law == "sqrt" else 1.0
                mod = g0 * r * om ** (0.01 * (-1) ** k)
                delta = math.radians(45.0) * min(1.0, om / dz**2)
                rows.append((off, seed, om, mod * math.cos(delta), mod * math.sin(delta)))
    off, seed, om, G, Gl = (np.array(c) for c in zip(*rows, strict=True))
    n = len(rows)
    return xr.Dataset(
        {
            "G_storage": ("run", G),
            "G_loss": ("run", Gl),
            "G_storage_noise": ("run", 1e-3 * G),
            "G_loss_noise": ("run", 1e-3 * Gl),
            "Z": ("run", np.full(n, 3.0 + dz)),
        },
        coords={
            "mu": ("run", np.full(n, mu)),
            "phi": ("run", 0.8 + off),
            "gamma0": ("run", np.full(n, 1e-7)),
            "omega": ("run", om),
            "seed": ("run", seed.astype(np.int64)),
            "phi_offset": ("run", off),
            "N": ("run", np.full(n, 256, dtype=np.int64)),
        },
        attrs={"title": "SYNTHETIC omega sweep"},
    )


def make_loops(path):
    th = np.linspace(0, 2 * np.pi, 200)
    items = []
    for mu, g0 in [
        (1e-4, 1e-6),
        (1e-5, 1e-6),
        (1e-6, 1e-6),
        (0.0, 1e-6),
        (1e-6, 3e-6),
        (1e-6, 1e-7),
        (0.0, 3e-6),
    ]:
        G = 0.06 if mu == 0 else 0.28
        gam = g0 * (1 - np.cos(th))
        sig = 1e-3 + G * gam + 0.3 * G * g0 * np.sin(th) * (mu > 0)
        items.append((mu, g0, gam, sig))
    ds = xr.Dataset(
        {
            "gamma": (("loop", "sample"), np.array([i[2] for i in items])),
            "sigma": (("loop", "sample"), np.array([i[3] for i in items])),
        },
        coords={
            "mu": ("loop", [i[0] for i in items]),
            "phi": ("loop", [0.87] * len(items)),
            "gamma0": ("loop", [i[1] for i in items]),
            "omega": ("loop", [1e-3] * len(items)),
            "seed": ("loop", np.ones(len(items), dtype=np.int64)),
        },
    )
    ds.to_netcdf(path, engine="h5netcdf")


def paper_like_exponents(**over):
    def ve(v, e):
        return {"value": v, "stderr": e}

    mus = [0.01, 0.1, 1.0]
    ex = {
        "schema": "jamshear.exponents",
        "scaling": {
            "b1": ve(1.01, 0.03),
            "b2": ve(0.88, 0.03),
            "c": ve(1.12, 0.03),
            "A0": ve(-1.0, 0.2),
            "A1": ve(1.12, 0.03),
            "n_points": 40,
            "chi2_red": 1.1,
            "paper": {
                "b1": ve(1.0, 0.02),
                "b2": ve(0.9, 0.02),
                "c": ve(1.13, 0.02),
                "A0": ve(-1.13, 0.22),
                "A1": ve(1.13, 0.02),
            },
        },
        "a": {
            "per_mu": {str(m): ve(0.5 + 0.01 * i, 0.03) for i, m in enumerate(mus)},
            "overall": ve(0.51, 0.01),
            "paper": ve(0.52, 0.1),
        },
        "G0": {str(m): ve(g0_model(m), 0.002) for m in mus} | {"0": ve(0.0, 0.001)},
        "Z0": {str(m): ve(3.0 + 0.8 / (1 + 3 * m) * 0 + 4.0 * g0_model(m), 0.01) for m in mus}
        | {"0": ve(4.0, 0.01)},
        "G0_vs_Z0": {"slope": ve(0.25, 0.01), "Z_iso": 3.0},
        "Q_peak": {
            "0.845": {
                "1e-05": {"value": 0.4},
                "0.0001": {"value": 0.3},
                "0.001": {"value": 0.1},
                "0.007": {"value": -0.2},
            },
            "0.87": {"1e-05": {"value": 0.5}, "0.001": {"value": 0.2}, "0.01": {"value": -0.05}},
        },
        "crossing_mu": {
            "0.845": {"value": 0.0035, "paper": 0.004},
            "0.87": {"value": 0.0085, "paper": 0.009},
        },
        "paper": {"crossing_mu": {"0.845": 0.004, "0.87": 0.009}},
    }
    for k, v in over.items():
        ex[k] = v
    return ex


def make_analysis(d, exps):
    d.mkdir(parents=True, exist_ok=True)
    lines = ["mu,seed,phi_c,phi_c_err"]
    mus = sorted({r["mu"] for r in _runs()})
    for mu in mus:
        for s in (1, 2):
            lines.append(f"{mu!r},{s},{phi_c_model(mu, s)!r},")
    for mu in mus:
        lines.append(f"{mu!r},mean,{(phi_c_model(mu, 1) + phi_c_model(mu, 2)) / 2!r},5e-05")
    (d / "phi_c.csv").write_text("\n".join(lines) + "\n")
    (d / "exponents.json").write_text(json.dumps(exps))
    return d


def make_all(root: Path) -> dict:
    """dataset.nc, loops.nc and analysis/ (paper-like exponents) under ``root``."""
    ds_path = root / "dataset.nc"
    loops_path = root / "loops.nc"
    make_dataset(ds_path)
    make_loops(loops_path)
    an = make_analysis(root / "analysis", paper_like_exponents())
    return {"root": root, "ds": ds_path, "loops": loops_path, "analysis": an}
