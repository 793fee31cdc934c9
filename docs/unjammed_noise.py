"""Is the per-run noise estimate right-sized? A null test on the unjammed states.

    python3 docs/unjammed_noise.py results [other/results ...]

Every phi_c scan state below its own phi_c (phi < phi_c(mu, seed), gamma0 = the scan's
1e-7) is unjammed: its true storage modulus is 0 up to the residual motion, so G /
G_storage_noise should scatter like a standard normal if the noise estimate is right
(|G| > 2 noise in 4.6 % of the states). Prints, per results folder, the number of such
states, the fraction beyond 2 noise and the standard deviation of G / noise. Reads
``analysis/phi_c.csv`` and the scan datasets (``dataset_scan.nc``,
``dataset_scan_fine.nc``); nothing is written.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from jamshear.analysis import read_phi_c_csv
from jamshear.errors import JamshearError, need_file, script_exit
from jamshear.pipeline.dataset import open_dataset

COLUMNS = ("mu", "phi", "seed", "gamma0", "omega", "G_storage", "G_storage_noise", "periods")


def scan_runs(root: Path) -> pd.DataFrame:
    """The phi_c scan runs of ``root`` (coarse and fine datasets, one row per run key) at
    the scan's gamma0 (also used by docs/discontinuity_periods.py)."""
    frames = []
    for name in ("dataset_scan.nc", "dataset_scan_fine.nc"):
        path = root / name
        if path.exists():
            ds = open_dataset(path)
            frames.append(pd.DataFrame({k: ds[k].values for k in COLUMNS}))
    if not frames:
        raise JamshearError(f"{root}: no dataset_scan.nc or dataset_scan_fine.nc")
    # a bisection's rerun of a scan state (phi_c.T_start) replaces the scan's run, as in
    # jamshear.analysis.phi_c_search.refined_table
    df = pd.concat(frames).drop_duplicates(["mu", "phi", "seed", "gamma0", "omega"], keep="last")
    return df[np.isclose(df["gamma0"], df["gamma0"].min())]


def unjammed(root: Path) -> pd.DataFrame:
    """The scan states of ``root`` below their own phi_c, at the scan's gamma0."""
    need_file(root / "analysis" / "phi_c.csv", "phi_c table of a finished run")
    df = scan_runs(root)
    pc = read_phi_c_csv(root / "analysis" / "phi_c.csv")
    keep = []
    for r in pc.itertuples(index=False):
        if not str(r.seed).isdigit() or not math.isfinite(r.phi_c):
            continue  # the per-mu "mean" rows
        m = np.isclose(df["mu"], r.mu) & (df["seed"] == int(r.seed))
        keep.append(df[m & (df["phi"] < r.phi_c - 1e-9)])
    return pd.concat(keep)


def main(argv: list[str]) -> int:
    if not argv:
        raise JamshearError("no results folder given: unjammed_noise.py RESULTS [RESULTS ...]")
    for arg in argv:
        d = unjammed(Path(arg))
        z = (d["G_storage"] / d["G_storage_noise"]).to_numpy()
        z = z[np.isfinite(z)]
        print(
            f"{arg}: {z.size} unjammed states (phi < phi_c, gamma0 = "
            f"{d['gamma0'].min():g}, {int(d['periods'].median())} periods); |G| > 2 noise "
            f"in {np.mean(np.abs(z) > 2):.0%} (4.6 % if right-sized); std of G / noise "
            f"{np.std(z):.2f} (1 if right-sized); median G {np.median(d['G_storage']):.2g}"
        )
    return 0


if __name__ == "__main__":
    script_exit(lambda: main(sys.argv[1:]), "unjammed_noise.py")
