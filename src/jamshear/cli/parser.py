"""The argument parser of the ``jamshear`` command (every subcommand and option)."""

from __future__ import annotations

import argparse

from jamshear import __version__
from jamshear.cli.args import (
    NONNEG,
    PHI,
    POS,
    Parser,
    add_contact_args,
    add_law_check_args,
    existing_dir,
    existing_file,
    float_type,
    int_type,
)
from jamshear.engine.params import NORMAL_LAWS, TANGENTIAL_LAWS

#: the command's one-line description (``jamshear --help``)
DESCRIPTION = "The ``jamshear`` command line."
#: commands with an argument parser of their own (name -> module, function(argv, main)),
#: dispatched by :func:`jamshear.cli.main` before this parser: the cost model, the study
#: driver and the warm worker
OWN_PARSERS = {
    "cost": ("jamshear.cli.studies", "cost_main"),
    "steady": ("jamshear.cli.steady", "main"),
    "studies": ("jamshear.cli.studies", "main"),
    "worker": ("jamshear.cli.worker", "main"),
}


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="jamshear", description=DESCRIPTION)
    ap.add_argument("--version", action="version", version=f"jamshear {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser)
    _state_commands(sub)
    _run_commands(sub)
    _data_commands(sub)
    _output_commands(sub)
    _study_commands(sub)
    _check_commands(sub)
    # the list in the usage line: these commands, then those with a parser of their own
    sub.metavar = "{" + ",".join([*sub.choices, *OWN_PARSERS]) + "}"
    return ap


def _state_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands prepare and compress: the initial state and its compression."""
    p = sub.add_parser("prepare", help="random packing at phi_init, relaxed to T < T_th")
    p.add_argument("--n", type=int_type("n", 2, even=True), required=True, help="even N >= 2")
    p.add_argument("--phi", type=PHI, default=0.75, help="initial packing fraction (0.75)")
    p.add_argument("--seed", type=int_type("seed", 0), required=True, help="integer seed >= 0")
    p.add_argument("--dt", type=float_type("dt", 0.0, 1.0), default=0.05, help="time step (0.05)")
    p.add_argument("--T-th", type=POS, default=1e-8, help="relaxation threshold (1e-8)")
    p.add_argument("--relax-min-steps", type=int_type("steps", 1), default=100)
    p.add_argument("--max-steps", type=int_type("steps", 1), default=20_000_000)
    add_contact_args(p)
    p.add_argument("--out", required=True, help="state file to write")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("compress", help="compress in steps of dphi, saving states")
    p.add_argument("--in", dest="inp", type=existing_file, required=True, help="state file")
    p.add_argument("--mu", type=NONNEG, required=True, help="friction coefficient mu >= 0")
    p.add_argument("--phi-stop", type=PHI, required=True, help="final packing fraction")
    p.add_argument("--dphi", type=POS, required=True, help="compression increment")
    p.add_argument("--T-th", type=POS, default=1e-8, help="relaxation threshold (1e-8)")
    p.add_argument("--save-phi", default="", help="comma-separated phi values to save")
    p.add_argument("--save-range", default=None, help="START:STOP:STEP phi values to save")
    p.add_argument(
        "--fine",
        default=None,
        help="START:STOP:STEP: compress in steps of STEP inside START..STOP and save each state",
    )
    p.add_argument("--relax-min-steps", type=int_type("steps", 1), default=100)
    p.add_argument("--max-relax-steps", type=int_type("steps", 1), default=2_000_000)
    add_law_check_args(p)
    p.add_argument("--out", required=True, help="compression file to write")
    p.add_argument("--quiet", action="store_true")


def _run_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands shear, run, moduli, bench: runs of a saved state and the kernel's speed."""
    p = sub.add_parser("shear", help="oscillatory shear gamma0 (1 - cos wt); writes a run file")
    p.add_argument(
        "--in",
        dest="inp",
        type=existing_file,
        required=True,
        help="compression file (with --phi) or state file",
    )
    p.add_argument("--phi", type=PHI, default=None, help="which saved state of a compression file")
    p.add_argument("--gamma0", type=POS, required=True, help="strain amplitude > 0")
    p.add_argument("--omega", type=POS, required=True, help="angular frequency > 0")
    p.add_argument("--periods", type=int_type("periods", 1), default=2)
    p.add_argument(
        "--measure-period",
        type=int_type("period", 1),
        default=None,
        help="first measured period: G, G'' are the means from it to the last, their noise "
        "the larger of the block and period-to-period errors (default: 2, i.e. the first "
        "period, the loading transient, is dropped; 1 with --periods 1)",
    )
    p.add_argument("--samples-per-period", type=int_type("samples", 4), default=500)
    p.add_argument(
        "--moduli-out",
        default=None,
        help="also write the moduli summary (as jamshear moduli --out: .json or .csv)",
    )
    p.add_argument(
        "--T-start",
        type=POS,
        default=None,
        help="relax further to T < T_start before shearing (quieter start)",
    )
    p.add_argument(
        "--T-start-max-steps",
        type=int_type("steps", 1),
        default=200_000,
        help="at most this many relaxation steps for --T-start (200000)",
    )
    p.add_argument("--mu", type=NONNEG, default=None, help="must match the state's mu if given")
    p.add_argument(
        "--seed",
        type=int_type("seed", 0),
        default=None,
        help="must match the state's seed if given",
    )
    p.add_argument(
        "--restart-every",
        type=int_type("steps", 1),
        default=None,
        help="write <out>.restart.h5 every K steps (default: ~10 min of work)",
    )
    p.add_argument("--no-restart", action="store_true", help="never write restart files")
    add_law_check_args(p)
    p.add_argument("--out", required=True, help="run file to write")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("run", help="advance a state a fixed number of steps")
    p.add_argument("--in", dest="inp", type=existing_file, required=True)
    p.add_argument("--phi", type=PHI, default=None)
    p.add_argument("--steps", type=int_type("steps", 1), required=True)
    p.add_argument("--gamma0", type=POS, default=None)
    p.add_argument("--omega", type=POS, default=None)
    add_law_check_args(p)
    p.add_argument("--out", required=True)
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("moduli", help="G and G'' per period of a run file")
    p.add_argument("--in", dest="inp", type=existing_file, required=True)
    p.add_argument("--period", type=int_type("period", 1), default=None)
    p.add_argument("--out", default=None, help=".json or .csv (default: print)")

    p = sub.add_parser("bench", help="ns per particle-step of the shear kernel")
    p.add_argument("--n", type=int_type("n", 2, even=True), default=4000)
    p.add_argument("--phi", type=PHI, default=0.87)
    p.add_argument("--mu", type=NONNEG, default=0.01)
    p.add_argument("--steps", type=int_type("steps", 10), default=2000)
    p.add_argument("--repeats", type=int_type("repeats", 1), default=3)
    p.add_argument(
        "--normal", choices=NORMAL_LAWS, default="hooke", help="normal elastic law (hooke)"
    )
    p.add_argument(
        "--tangential",
        choices=TANGENTIAL_LAWS,
        default="constant",
        help="tangential stiffness (constant)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")


def _data_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands aggregate, phi-c-bisect, phi-c, analyze: run files to fits."""
    p = sub.add_parser("aggregate", help="run files -> xarray dataset (h5netcdf)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--runs", nargs="+", type=existing_file)
    g.add_argument("--runs-list", type=existing_file, help="file with one run path per line")
    g.add_argument(
        "--runs-of-config",
        action="store_true",
        help="the run files of --config's sweep (with --phi-c also the runs placed relative "
        "to phi_c) and, for --loops-out, the loops its figures draw",
    )
    p.add_argument("--out", required=True)
    p.add_argument("--loops-out", default=None)
    p.add_argument("--loop-keys", default=None, help="file listing the runs whose loops to keep")
    p.add_argument("--config", type=existing_file, default=None, help="pipeline config (stored)")
    p.add_argument("--phi-c", type=existing_file, default=None)
    p.add_argument(
        "--fine-dirs",
        nargs="+",
        type=existing_dir,
        default=None,
        help="add the runs of these phi_c bisection folders (jamshear phi-c-bisect)",
    )

    p = sub.add_parser(
        "phi-c-bisect",
        help="the fine phi_c pass of one (mu, seed): bisection of the coarse bracket",
    )
    p.add_argument("--in", dest="inp", type=existing_file, required=True, help="compression file")
    p.add_argument("--dataset", type=existing_file, required=True, help="the coarse scan")
    p.add_argument("--config", type=existing_file, required=True, help="pipeline config")
    p.add_argument("--mu", type=NONNEG, required=True)
    p.add_argument("--seed", type=int_type("seed", 0), required=True)
    p.add_argument("--out-dir", required=True, help="folder of the runs and bisection.json")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("phi-c", help="jamming points phi_c(mu, seed) from a scan dataset")
    p.add_argument("--dataset", type=existing_file, required=True)
    p.add_argument(
        "--fine-dataset",
        type=existing_file,
        default=None,
        help="the fine scan (phi_c.refine): phi_c by the coarse-to-fine search",
    )
    p.add_argument("--config", type=existing_file, required=True)
    p.add_argument("--out", required=True)

    p = sub.add_parser("analyze", help="fits and exponents (exponents.json)")
    p.add_argument("--dataset", type=existing_file, required=True)
    p.add_argument("--config", type=existing_file, required=True)
    p.add_argument("--phi-c", type=existing_file, default=None)
    p.add_argument("--out-dir", required=True)


def _output_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands figures, captions, report: what a run shows."""
    p = sub.add_parser("figures", help="draw one figure (the paper's 1..17, 18 beyond it)")
    p.add_argument("--dataset", type=existing_file, required=True)
    p.add_argument("--loops", type=existing_file, default=None)
    p.add_argument("--analysis-dir", required=True)
    p.add_argument("--config", type=existing_file, required=True)
    p.add_argument(
        "--fig", type=int_type("fig", 1), required=True, choices=range(1, 19), metavar="1..18"
    )
    p.add_argument("--out", required=True, help="PNG path (a PDF is written beside it)")

    p = sub.add_parser(
        "captions", help="write the figure captions of `snakemake --report` (figNN.rst)"
    )
    p.add_argument("--out", required=True, help="directory, e.g. workflow/report")

    p = sub.add_parser("report", help="the reproduction report (Markdown)")
    p.add_argument("--dataset", type=existing_file, required=True)
    p.add_argument("--analysis-dir", required=True)
    p.add_argument("--config", type=existing_file, required=True)
    p.add_argument("--figures-dir", default=None)
    p.add_argument("--benchmarks-dir", default=None)
    p.add_argument(
        "--systematics",
        type=existing_file,
        default=None,
        help="the systematics summary (jamshear systematics --json): a 'systematics:' line "
        "per scaling claim",
    )
    p.add_argument(
        "--beyond",
        type=existing_file,
        default=None,
        help="the summary of the studies beyond the paper (jamshear beyond): a section "
        "'Beyond the paper' with their verdicts",
    )
    p.add_argument(
        "--paper-conditions",
        type=existing_file,
        default=None,
        help="the summary of the study at the paper's conditions (jamshear paper-conditions "
        "--json): its column of the results table",
    )
    p.add_argument("--out", required=True)


def _study_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands systematics, beyond, paper-conditions, archive: the studies' pages
    and their archive."""
    p = sub.add_parser(
        "systematics",
        help="the systematics table (docs/systematics.md) from the finished variant runs",
    )
    _summary_args(
        p,
        "variant configs (default: config/systematics/*.yaml)",
        "docs/systematics.md",
        "default results/systematics/summary.json under --root, once the baseline has run",
    )
    p.add_argument("--cores", type=int_type("cores", 1), default=2)
    p.add_argument("--ns", type=POS, default=None, help="ns per particle-step (cost model)")

    p = sub.add_parser(
        "beyond",
        help="the studies beyond the paper (docs/beyond.md): Hertzian contacts "
        "(b2 = 3/2 or 1), G* ~ omega^(1/2), from their finished runs",
    )
    _summary_args(
        p,
        "study configs (default: config/beyond/*.yaml)",
        "docs/beyond.md",
        "default results/beyond/summary.json under --root",
    )
    p.add_argument(
        "--reference",
        default=None,
        help="exponents.json of the paper's law (hooke + constant) for the reference row, "
        "relative to --root (else in the archive); must exist (default: the systematics "
        "baseline's, results/systematics/baseline/analysis/exponents.json, the studies' "
        "own run set and seeds; else the default run's results/analysis/exponents.json; "
        "skipped where neither is)",
    )

    p = sub.add_parser(
        "paper-conditions",
        help="b1, b2, c and the collapse at the paper's own conditions (docs/paper_conditions.md) "
        "from the finished pieces of config/paper-conditions/, live or archived",
    )
    _summary_args(
        p,
        "piece configs (default: config/paper-conditions/*.yaml)",
        "docs/paper_conditions.md",
        "default results/paper-conditions/summary.json under --root",
    )
    p.add_argument("--ns", type=POS, default=None, help="ns per particle-step (cost model)")

    p = sub.add_parser(
        "archive",
        help="keep finished studies' dataset, phi_c, exponents, config and measured cost in "
        "docs/archive, so that docs/systematics.md and docs/beyond.md can be rebuilt later",
    )
    p.add_argument("configs", nargs="+", type=existing_file, help="the studies' configs")
    p.add_argument("--root", type=existing_dir, default=".", help="folder holding results/")
    p.add_argument("--archive", default=None, help="archive folder (default: docs/archive)")


def _check_commands(sub: argparse._SubParsersAction) -> None:
    """The subcommands estimate, fingerprint: a config's cost and a run's checksums."""
    p = sub.add_parser("estimate", help="job counts and core-hours of a config")
    p.add_argument("--config", type=existing_file, required=True)
    p.add_argument("--ns", type=POS, default=None, help="ns per particle-step (default: bench)")

    p = sub.add_parser(
        "fingerprint",
        help="sha256 of a results folder's dataset, phi_c table and exponents; "
        "compare with a reference",
    )
    p.add_argument("results", type=existing_dir, help="the results/ folder of a pipeline run")
    p.add_argument("--against", type=existing_file, default=None, help="reference fingerprint JSON")
    p.add_argument("--out", default=None, help="write this folder's fingerprint here")
    p.add_argument(
        "--rtol",
        type=float,
        default=None,
        help="relative tolerance on the numbers of exponents.json (default 1e-6; 0: identical)",
    )


def _summary_args(p: argparse.ArgumentParser, configs: str, out: str, json_default: str) -> None:
    """The options of a command that builds a summary page from finished variant runs
    (``systematics``, ``beyond``): its configs, the results root, the page, the JSON."""
    p.add_argument("--configs", nargs="+", type=existing_file, default=None, help=configs)
    p.add_argument("--root", type=existing_dir, default=".", help="folder holding results/")
    p.add_argument("--out", default=out, help="Markdown to write")
    p.add_argument("--json", default=None, help=f"summary JSON to write ({json_default})")
    p.add_argument(
        "--archive",
        type=existing_dir,
        default=None,
        help="finished studies kept in the repository, read where a study has not run under "
        "--root (default: the repository's docs/archive; jamshear archive)",
    )
    p.add_argument("--no-archive", action="store_true", help="read nothing from the archive")
