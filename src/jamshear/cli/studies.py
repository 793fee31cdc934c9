"""``jamshear cost`` and ``jamshear studies``: the cost model and the study driver.

* ``jamshear cost CONFIG [--ns-per-particle-step X] [--cores C] [--runs]`` -- validate a
  config and print its jobs and estimated cost per rule (for a study variant also what
  it adds to its base) and the budget per figure, or its run keys
  (:mod:`jamshear.pipeline.cost`);
* ``jamshear studies cost [--cores 2] [CONFIG...]`` -- every systematics variant's
  estimate beyond its base, against its budget;
* ``jamshear studies run [--cores 2] [NAME...] [--snakemake-args '...']`` -- run the
  baseline and the named variants (default: all) one after another in the repository
  root, timing each (results/systematics/<name>/wall_time.json), then the table
  (``jamshear systematics``: docs/systematics.md and results/systematics/summary.json);
* ``jamshear studies table`` and ``jamshear studies archive CONFIG...`` -- the same as
  ``jamshear systematics`` and ``jamshear archive`` (their options pass through).

These drive Snakemake and the other subcommands, so they live in the command-line
layer; the pipeline modules they call (cost, systematics) import nothing above them.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from jamshear.cli.args import Entry, Parser
from jamshear.errors import JamshearError


def cost_main(argv: list[str], entry: Entry | None = None) -> int:
    """``jamshear cost CONFIG ...``: the config's jobs and cost, or its run keys."""
    from jamshear.naming import canon
    from jamshear.pipeline.config import load_config
    from jamshear.pipeline.cost import format_beyond_base, format_estimate, format_figure_budget
    from jamshear.pipeline.sweep import fixed_runs, relative_runs

    ap = Parser(
        prog="jamshear cost",
        description="Validate a pipeline config; print its jobs and estimated cost.",
    )
    ap.add_argument("config", help="config YAML (e.g. config/paper.yaml)")
    ap.add_argument("--ns-per-particle-step", "--ns", type=float, default=None)
    ap.add_argument("--cores", type=int, default=1)
    ap.add_argument("--runs", action="store_true", help="list the run keys known pre-checkpoint")
    args = ap.parse_args(argv)
    try:
        cfg = load_config(args.config)
    except JamshearError as exc:
        print(f"jamshear cost: error: {exc}", file=sys.stderr)
        return 2
    if args.runs:
        for k in fixed_runs(cfg):
            print(k.seed, canon(k.mu), canon(k.phi), canon(k.gamma0), canon(k.omega))
        for r in relative_runs(cfg):
            print(
                r.seed, canon(r.mu), f"phi_c+{canon(r.phi_offset)}", canon(r.gamma0), canon(r.omega)
            )
        return 0
    print(format_estimate(cfg, args.ns_per_particle_step, args.cores))
    extra = format_beyond_base(cfg, args.ns_per_particle_step, args.cores)
    if extra:
        print()
        print(extra)
    print()
    print("budget per figure (shear runs; 'new' = not run for the scan or an earlier figure):")
    print(format_figure_budget(cfg, args.ns_per_particle_step))
    return 0


def _up_to_date(cmd: Sequence[str], root: Path) -> bool:
    """Whether the Snakemake call ``cmd`` has nothing to do (its dry run says so)."""
    dry = subprocess.run(
        [*cmd, "--dry-run", "--quiet", "rules"], cwd=root, capture_output=True, text=True
    )
    return dry.returncode == 0 and "Nothing to be done" in dry.stdout + dry.stderr


def run_variant(
    path: Path, cfg: dict[str, Any], cores: int, extra: Sequence[str], root: Path | None = None
) -> int:
    """``snakemake --cores C --configfile PATH`` in the repository root ``root``; its
    wall clock goes to results/systematics/<name>/wall_time.json, unless the variant had
    finished before (then the call is skipped and the wall time it measured then is
    kept)."""
    from jamshear.pipeline.paths import output_root
    from jamshear.pipeline.repo import repo_root
    from jamshear.pipeline.systematics import WALL_TIME_FILE

    root = repo_root() if root is None else root
    cmd = [sys.executable, "-m", "snakemake", "--cores", str(cores)]
    cmd += ["--configfile", str(Path(path).resolve()), *extra]
    wall_file = root / output_root(cfg) / WALL_TIME_FILE
    if wall_file.is_file() and _up_to_date(cmd, root):
        # a finished variant run again (the baseline before every variant): its measured
        # wall clock stays; a no-op call's seconds are not its cost
        print(f"{cfg['systematics']['name']}: up to date, measured wall time kept", flush=True)
        return 0
    print("+ " + " ".join(cmd), flush=True)
    t0 = time.time()
    rc = subprocess.call(cmd, cwd=root)
    wall = time.time() - t0
    if rc == 0:
        out = root / output_root(cfg)
        out.mkdir(parents=True, exist_ok=True)
        doc = {"wall_s": wall, "cores": cores, "config": str(path), "finished": time.time()}
        (out / WALL_TIME_FILE).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        print(f"{cfg['systematics']['name']}: {wall / 3600:.2f} h on {cores} cores", flush=True)
    return rc


def _parser() -> Parser:
    ap = Parser(
        prog="jamshear studies",
        description="The systematics variants (docs/systematics.md): cost, run, table, archive.",
    )
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser)
    c = sub.add_parser("cost", help="each variant's cost-model estimate beyond its base")
    c.add_argument("configs", nargs="*", help="variant configs (default config/systematics/)")
    c.add_argument("--cores", type=int, default=2)
    c.add_argument("--ns-per-particle-step", "--ns", type=float, default=None)
    r = sub.add_parser("run", help="run the baseline and the variants, then the table")
    r.add_argument("names", nargs="*", help="variant names (default: all)")
    r.add_argument("--cores", type=int, default=2)
    r.add_argument("--no-table", action="store_true", help="skip jamshear systematics")
    r.add_argument(
        "--snakemake-args",
        default="",
        help="more snakemake options, one string (e.g. '--keep-going --rerun-triggers "
        "mtime'); a single option needs the '=' form: --snakemake-args=--keep-going",
    )
    sub.add_parser("table", help="= jamshear systematics (its options)", add_help=False)
    sub.add_parser("archive", help="= jamshear archive (its options)", add_help=False)
    return ap


def main(argv: list[str], entry: Entry) -> int:
    """``jamshear studies {cost,run,table,archive} ...`` (module docstring)."""
    if argv[:1] in (["table"], ["archive"]):  # the subcommands of the same name
        return entry(["systematics" if argv[0] == "table" else "archive", *argv[1:]])
    a = _parser().parse_args(argv)
    from jamshear.pipeline.repo import repo_root
    from jamshear.pipeline.systematics import cost_rows, format_costs, variant_configs

    try:
        if a.cmd == "cost":
            rows = cost_rows(variant_configs(a.configs), a.ns_per_particle_step, a.cores)
            print(format_costs(rows, a.cores))
            return 0
        variants = variant_configs()
        names = {c["systematics"]["name"] for _, c in variants}
        unknown = sorted(set(a.names) - names)
        if unknown:
            raise JamshearError(f"no variant named {unknown[0]} (have {sorted(names)})")
        chosen = [
            (p, c)
            for p, c in variants
            if not a.names
            or c["systematics"]["name"] in a.names
            or c["systematics"]["axis"] == "baseline"
        ]
        extra = shlex.split(a.snakemake_args)
        root = repo_root()
        for path, cfg in chosen:
            rc = run_variant(path, cfg, a.cores, extra, root)
            if rc:
                print(f"jamshear studies run: {path}: snakemake exited {rc}", file=sys.stderr)
                return rc
        if a.no_table:
            return 0
        return entry(
            ["systematics", "--root", str(root), "--out", str(root / "docs" / "systematics.md")]
        )
    except JamshearError as exc:
        print(f"jamshear studies: error: {exc}", file=sys.stderr)
        return 2
