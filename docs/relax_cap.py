"""What does the cap on the quiet start's relaxation change? Two runs, state by state.

    python3 docs/relax_cap.py REFERENCE/results CAPPED/results

Both folders are finished runs of the same config and seeds, the first with the phi_c
bisection's relaxation to T < phi_c.T_start run to the end (no phi_c.T_start_max_steps,
or one it never reached), the second with the cap. Their saved states are bit-identical
(same seeds, same compression), so every difference between them is the cap's. For
every phi_c bisection run that both made (same mu, seed, phi) it prints the
relaxation steps and the temperature the shear started at, G +- noise, and whether the
state passes phi_c's threshold test (:func:`jamshear.analysis.phi_c_search.passes` with
the run's own analysis settings) in each; then the count of states whose verdict
differs, and phi_c per (mu, seed) from both ``analysis/phi_c.csv``. Reads the
bisection folders (``bisection.json`` and the run files, through
:func:`jamshear.pipeline.bisect.bisection_runs` and :func:`jamshear.engine.io.read_run`);
nothing is written.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import yaml

from jamshear.analysis import analysis_settings, read_phi_c_csv
from jamshear.analysis.phi_c_search import passes
from jamshear.engine.io import read_run
from jamshear.errors import JamshearError, need_file, script_exit
from jamshear.pipeline.bisect import bisection_runs


def bisection_table(root: Path) -> dict[tuple[float, int, float], dict]:
    """(mu, seed, phi) -> the attributes of that bisection run of ``root``."""
    dirs = sorted(root.glob("sim/*/*/phi_c_fine/seed*/mu*"))
    if not dirs:
        raise JamshearError(f"{root}: no phi_c bisection folders (sim/*/*/phi_c_fine/...)")
    out = {}
    for path, key in bisection_runs(dirs):
        a = read_run(path)["attrs"]
        out[(float(key.mu), int(key.seed), float(key.phi))] = a
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        raise JamshearError("need two results folders: relax_cap.py REFERENCE CAPPED")
    roots = [Path(a) for a in argv]
    for r in roots:
        need_file(r / "config.yaml", "resolved config of a finished run")
        need_file(r / "analysis" / "phi_c.csv", "phi_c table of a finished run")
    st = analysis_settings(yaml.safe_load((roots[1] / "config.yaml").read_text()))
    tabs = [bisection_table(r) for r in roots]
    common = sorted(set(tabs[0]) & set(tabs[1]))
    print("| mu | seed | phi | steps ref | T ref | G ref | steps cap | T cap | G cap | pass |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    differ = capped = 0
    for k in common:
        a, b = tabs[0][k], tabs[1][k]
        ok = [
            bool(passes([k[2]], [x["G_storage"]], [x["G_storage_noise"]], st["G_th"],
                        st["noise_factor"])[0])
            for x in (a, b)
        ]  # fmt: skip
        differ += ok[0] != ok[1]
        capped += b["T_at_start"] >= b["T_start"]
        print(
            f"| {k[0]:g} | {k[1]} | {k[2]:.4f} | {a['relax_steps_before_shear']} | "
            f"{a['T_at_start']:.2g} | {a['G_storage']:.3g} +- {a['G_storage_noise']:.2g} | "
            f"{b['relax_steps_before_shear']} | {b['T_at_start']:.2g} | "
            f"{b['G_storage']:.3g} +- {b['G_storage_noise']:.2g} | "
            f"{'same' if ok[0] == ok[1] else 'DIFFERS'} ({'yes' if ok[1] else 'no'}) |"
        )
    only = [len(set(t) - set(common)) for t in tabs]
    print(
        f"\n{len(common)} states run by both ({only[0]} by the reference only, {only[1]} by "
        f"the capped run only); {capped} capped (started above T_start); threshold "
        f"verdict differs on {differ}."
    )
    pcs = [read_phi_c_csv(r / "analysis" / "phi_c.csv") for r in roots]
    print("\n| mu | seed | phi_c ref | phi_c capped |\n|---|---|---|---|")
    for r in pcs[0].itertuples(index=False):
        if not str(r.seed).isdigit():
            continue
        m = np.isclose(pcs[1]["mu"], r.mu) & (pcs[1]["seed"].astype(str) == str(r.seed))
        other = pcs[1][m]["phi_c"].to_numpy()
        o = float(other[0]) if other.size else math.nan
        print(f"| {r.mu:g} | {r.seed} | {r.phi_c:.4f} | {o:.4f} |")
    return 0


if __name__ == "__main__":
    script_exit(lambda: main(sys.argv[1:]), "relax_cap.py")
