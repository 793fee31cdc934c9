"""b1 at each level of G/G_lin on the archived systematics variants (issue 31).

    python3 docs/by_level_systematics.py

For each variant of config/systematics/ whose dataset is archived (docs/archive), the
runs at mu = 0.01 and 0.1 (the two mu of the study at the paper's conditions) and
:func:`jamshear.analysis.tails.scaling_by_level`: the model-free b1 at the crossings of
G/G_lin = 1/2, 0.3, 0.2, 0.1 and its shift from the crossover's, paired over the
variant's samples. Prints a Markdown table (docs/reproduction.md quotes it): on one F
every shift is 0, so a shift that is not says the nonlinear branch scales with mu
unlike the crossover under that protocol.
"""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MU = [0.01, 0.1]


def _cell(e: dict) -> str:
    if e.get("value") is None:
        return "-"
    if e.get("low") is None:
        return f"{e['value']:+.2f}"
    return f"{e['value']:+.2f} [{e['low']:+.2f}, {e['high']:+.2f}]"


def main() -> None:
    from jamshear.analysis import analysis_settings
    from jamshear.analysis.tails import LEVELS, scaling_by_level
    from jamshear.pipeline.archive import default_archive, load_sample
    from jamshear.pipeline.config import load_config

    archive = default_archive()
    head = " | ".join(f"b1 shift at {lv:g}" for lv in LEVELS[1:])
    print(f"| variant | samples | b1 at 1/2 | {head} |")
    print("|---|---|---|" + "---|" * (len(LEVELS) - 1))
    for path in sorted((REPO / "config" / "systematics").glob("*.yaml")):
        cfg = load_config(path)
        sample = load_sample(cfg, REPO, archive)
        if sample is None:
            continue
        sample.runs = sample.runs[sample.runs["mu"].isin(MU)]
        if sample.runs["mu"].nunique() < 2:
            continue
        st = {**analysis_settings(cfg), "scaling_mu": MU}
        rows = scaling_by_level(sample, st)
        b1 = rows[0]["b1"]["value"]
        cells = " | ".join(f"{_cell(r['b1_shift'])} ({r['n_curves']} curves)" for r in rows[1:])
        first = f"{b1:.2f}" if b1 is not None else "-"
        print(f"| `{path.stem}` | {len(sample.seeds)} | {first} | {cells} |")


if __name__ == "__main__":
    main()
