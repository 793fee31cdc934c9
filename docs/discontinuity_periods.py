"""Would more measured periods decide the discontinuity? Rerun the states next to phi_c.

    python3 docs/discontinuity_periods.py results/ > docs/discontinuity_periods.md
    python3 docs/discontinuity_periods.py results/ 1e-12   # relax to T < 1e-12 first

For every (mu > 0, seed) of ``analysis/phi_c.csv``: the two phi_c scan states the
report's ``discontinuity`` claim judges (the last phi below phi_c and the first at or
above it, gamma0 and omega of the scan), sheared again from the same saved states for
8 periods instead of the scan's 3. Periods 1-3 repeat the scan run bit for bit (checked:
column "= scan"); then the claim's own test (:func:`jamshear.report.claims_phi_c.
jump_outcome`, unchanged) is applied to the scan's 2 measured periods (2-3) and to 7
(2-8). Prints a Markdown table and a count per mu. Nothing under ``results/`` is
written (the runs go to a temporary folder). Two worker processes. An optional second
argument T_start relaxes each saved state further to T < T_start before the shear
(``jamshear shear --T-start``; a quieter start instead of, or besides, more periods).
"""

from __future__ import annotations

import math
import sys
import tempfile
from multiprocessing import Pool
from pathlib import Path

import numpy as np
from unjammed_noise import scan_runs  # docs/: the scan datasets' one reader here

from jamshear.analysis import read_phi_c_csv
from jamshear.errors import JamshearError, need_file, script_exit

PERIODS = 8


def cases(root: Path) -> list[dict]:
    """The (mu, seed, side, phi, scan G) the discontinuity claim judges."""
    from jamshear.naming import close

    df = scan_runs(root)
    pc = read_phi_c_csv(need_file(root / "analysis" / "phi_c.csv", "phi_c table of a run"))
    out = []
    for r in pc.itertuples(index=False):
        if not str(r.seed).isdigit() or not math.isfinite(r.phi_c) or r.mu <= 0:
            continue
        sub = df[np.isclose(df["mu"], r.mu) & (df["seed"] == int(r.seed))]
        at = [p for p in sub["phi"] if p > r.phi_c or close(p, r.phi_c)]
        below = [p for p in sub["phi"] if p < r.phi_c and not close(p, r.phi_c)]
        if not at or not below:
            continue
        for side, phi in (("below", max(below)), ("above", min(at))):
            row = sub[np.isclose(sub["phi"], phi)].iloc[0]
            out.append(
                {
                    "mu": float(r.mu),
                    "seed": int(r.seed),
                    "side": side,
                    "phi": float(phi),
                    "gamma0": float(row["gamma0"]),
                    "omega": float(row["omega"]),
                    "G_scan": float(row["G_storage"]),
                    "noise_scan": float(row["G_storage_noise"]),
                }
            )
    return out


def rerun(args: tuple[dict, str, str, float | None]) -> dict:
    """Shear one case for PERIODS periods; G +- noise of periods 2-3 and 2-PERIODS."""
    from jamshear.engine import io
    from jamshear.engine.moduli import run_moduli
    from jamshear.engine.protocols import shear

    case, comp, tmp, T_start = args
    state = io.load_state(Path(comp), phi=case["phi"])
    out = Path(tmp) / f"mu{case['mu']:g}_s{case['seed']}_{case['side']}.h5"
    shear(
        state,
        out,
        case["gamma0"],
        case["omega"],
        PERIODS,
        T_start=T_start,
        quiet=True,
        restart_every=0,
    )
    mod = io.read_run(out)["moduli"]
    two = run_moduli({k: v[:3] for k, v in mod.items()}, 2)
    seven = run_moduli(mod, 2)
    return {
        **case,
        "G_periods": [float(g) for g in mod["G_storage"]],
        "G2": two["G_storage"],
        "n2": two["G_storage_noise"],
        "G7": seven["G_storage"],
        "n7": seven["G_storage_noise"],
    }


def _T_start(text: str) -> float:
    """The optional T_start argument: a number > 0."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not v > 0:
        raise JamshearError(f"T_start {text!r}: must be a number > 0 (e.g. 1e-12)")
    return v


def main(results: Path, T_start: float | None = None) -> int:
    from jamshear.figures.inputs import figure_config, g_th
    from jamshear.naming import canon
    from jamshear.pipeline.config import load_config
    from jamshear.pipeline.paths import paths
    from jamshear.report.claims_phi_c import jump_outcome

    cfg = load_config(need_file(results / "config.yaml", "config.yaml of a finished run"))
    G_th = g_th(figure_config(cfg, 16))  # the claim's own threshold
    pattern = paths(cfg)["compress"]
    todo = cases(results)
    with tempfile.TemporaryDirectory() as tmp, Pool(2) as pool:
        jobs = [(c, pattern.format(seed=c["seed"], mu=canon(c["mu"])), tmp, T_start) for c in todo]
        done = pool.map(rerun, jobs)
    print(
        "| mu | seed | phi below -> phi_c+ | G below, periods 1-8 | G above, periods 1-8 "
        "| 2 periods: below; above | verdict | 7 periods: below; above | verdict | = scan |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    count: dict[float, list[int]] = {}
    for b, a in zip(done[::2], done[1::2], strict=True):
        v2 = jump_outcome(b["G2"], b["n2"], a["G2"], a["n2"], G_th).verdict
        v7 = jump_outcome(b["G7"], b["n7"], a["G7"], a["n7"], G_th).verdict
        same = T_start is None and all(
            x["G2"] == x["G_scan"] and x["n2"] == x["noise_scan"] for x in (b, a)
        )
        c = count.setdefault(b["mu"], [0, 0, 0])
        c[0] += 1
        c[1] += v2 == "holds"
        c[2] += v7 == "holds"

        def gp(x: dict) -> str:
            return ", ".join(f"{g:.3g}" for g in x["G_periods"])

        print(
            f"| {b['mu']:g} | {b['seed']} | {b['phi']:.5g} -> {a['phi']:.5g} | {gp(b)} | {gp(a)} "
            f"| {b['G2']:.3g} ± {b['n2']:.2g}; {a['G2']:.3g} ± {a['n2']:.2g} | {v2} "
            f"| {b['G7']:.3g} ± {b['n7']:.2g}; {a['G7']:.3g} ± {a['n7']:.2g} | {v7} "
            f"| {'yes' if same else ('-' if T_start is not None else '**no**')} |"
        )
    print()
    for mu, (n, j2, j7) in sorted(count.items()):
        print(f"- mu = {mu:g}: {j2} of {n} samples jump with 2 measured periods, {j7} with 7")
    return 0


if __name__ == "__main__":
    script_exit(
        lambda: main(
            Path(sys.argv[1] if len(sys.argv) > 1 else "results"),
            _T_start(sys.argv[2]) if len(sys.argv) > 2 else None,
        ),
        "discontinuity_periods.py",
    )
