"""Measure what the per-run period rules (jamshear.pipeline.periods) rest on: G of every
period of 8-period runs, with the block noise estimate and the period-to-period spread.

    python3 docs/periods_measure.py results/ > docs/periods_table.md

Starts from the default run's compressions (N = 1000, seed 1): mu = 1e-3 and 0.1, at
phi = 0.87 and close above phi_c (0.848 for mu = 1e-3, 0.835 for mu = 0.1, both about
phi_c + 2e-3 in the last default run), gamma0 = 1e-6, 1e-4, 1e-2, 0.1, omega = 2e-3.
Prints a Markdown table: G of periods 1-8, the mean of periods 2-3 (what the default
config reports) with its block noise and its period-to-period standard error, and the
largest deviation of periods 4-8 from that mean in units of the reported noise.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from jamshear.engine import io
from jamshear.engine.moduli import run_moduli
from jamshear.engine.protocols import shear
from jamshear.errors import need_file, script_exit
from jamshear.naming import canon
from jamshear.pipeline.paths import paths

CASES = [(0.001, 0.87), (0.001, 0.848), (0.1, 0.87), (0.1, 0.835)]
GAMMA0 = [1e-6, 1e-4, 1e-2, 1e-1]
OMEGA, PERIODS = 2e-3, 8


def main(results: Path) -> None:
    from jamshear.pipeline.config import load_config

    cfg = load_config(need_file(results / "config.yaml", "config.yaml of a finished run"))
    pattern = paths(cfg)["compress"]
    print(
        "| mu | phi | gamma0 | G, periods 1-8 | mean 2-3 | block | spread | max dev 4-8 / noise |"
    )
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for mu, phi in CASES:
            comp = Path(pattern.format(seed=1, mu=canon(mu)))
            state = io.load_state(comp, phi=phi)
            for g0 in GAMMA0:
                out = Path(tmp) / "run.h5"
                shear(state, out, g0, OMEGA, PERIODS, quiet=True)
                mod = io.read_run(out)["moduli"]
                two = run_moduli({k: v[:3] for k, v in mod.items()}, 2)
                later = mod["G_storage"][3:]
                dev = max(abs(g - two["G_storage"]) for g in later) / two["G_storage_noise"]
                gs = ", ".join(f"{g:.4g}" for g in mod["G_storage"])
                print(
                    f"| {mu:g} | {phi:g} | {g0:g} | {gs} | {two['G_storage']:.4g} | "
                    f"{two['G_storage_noise_block']:.2g} | {two['G_storage_spread']:.2g} | "
                    f"{dev:.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    script_exit(
        lambda: main(Path(sys.argv[1] if len(sys.argv) > 1 else "results")), "periods_measure.py"
    )
