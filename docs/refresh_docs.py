"""Refresh docs/ from a finished default run: the command that made the committed copies.

    python3 docs/refresh_docs.py results/ [DOCS]   # after `snakemake --cores 2 reproduce-paper`

Copies results/report.md -> docs/default_report.md, results/analysis/phi_c.csv ->
docs/default_phi_c.csv, writes 640-pixel-wide copies of the 17 figures to docs/gallery/,
the run's fingerprint to docs/default_fingerprint.json, and prints the per-rule table of
the Snakemake benchmark files (jobs, wall s sum and mean, CPU s sum) for the README.
"""

from __future__ import annotations

import shutil
import sys
from collections import defaultdict
from pathlib import Path

import pandas as pd
from PIL import Image

from jamshear.errors import need_file, script_exit
from jamshear.pipeline import fingerprint

DOCS = Path(__file__).resolve().parent


def rule_of(path: Path, root: Path) -> str:
    """The rule a benchmark file belongs to, from its place under results/benchmarks/
    (the layout of workflow/rules/*.smk: sim/<system>/<compression>/{runs,phi_c_fine,
    compress,initial}/..., figures/figKK.tsv, analysis/*.tsv, and one file per
    aggregation or config rule at the top)."""
    parts = path.relative_to(root).parts
    if parts[0] == "sim":
        for key, rule in (
            ("runs", "shear"),
            ("phi_c_fine", "phi_c_bisect"),
            ("compress", "compress"),
        ):
            if key in parts:
                return rule
        return "prepare"
    if parts[0] == "figures":
        return "fig01 ... fig17"
    return "aggregate, phi_c, analyze, report, configs"


def main(results: str, docs: Path = DOCS) -> None:
    res = Path(results)
    out = Path(docs)
    for name in ("report.md", "analysis/phi_c.csv"):
        need_file(res / name, "output of a finished `snakemake reproduce-paper`")
    shutil.copyfile(res / "report.md", out / "default_report.md")
    shutil.copyfile(res / "analysis" / "phi_c.csv", out / "default_phi_c.csv")
    gallery = out / "gallery"
    gallery.mkdir(exist_ok=True)
    for png in sorted((res / "figures").glob("fig??.png")):
        im = Image.open(png)
        w = 640
        im.resize((w, round(im.height * w / im.width)), Image.LANCZOS).save(gallery / png.name)
    fingerprint.write(fingerprint.fingerprint(res), out / "default_fingerprint.json")
    bench = res / "benchmarks"
    rows: dict[str, list[tuple[float, float]]] = defaultdict(list)
    for tsv in bench.rglob("*.tsv"):
        df = pd.read_csv(tsv, sep="\t")
        cpu = float(df["cpu_time"].iloc[0]) if "cpu_time" in df else float("nan")
        rows[rule_of(tsv, bench)].append((float(df["s"].iloc[0]), cpu))
    print("| rule | jobs | wall s (sum) | wall s (mean) | CPU s (sum) |")
    print("|---|---|---|---|---|")
    for rule, v in sorted(rows.items(), key=lambda kv: -sum(s for s, _ in kv[1])):
        walls = [s for s, _ in v]
        cpus = [c for _, c in v]
        print(
            f"| {rule} | {len(v)} | {sum(walls):.0f} | {sum(walls) / len(v):.1f} "
            f"| {sum(cpus):.0f} |"
        )


if __name__ == "__main__":
    script_exit(
        lambda: main(sys.argv[1] if len(sys.argv) > 1 else "results", *sys.argv[2:3]),
        "refresh_docs.py",
    )
