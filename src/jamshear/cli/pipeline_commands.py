"""Pipeline subcommands: aggregate, phi-c, analyze, figures, captions, report,
systematics, beyond, archive, estimate, fingerprint.

Heavy modules (xarray, matplotlib) are imported lazily inside each command.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path

from jamshear.cli.args import check_out
from jamshear.errors import JamshearError


def cmd_aggregate(a: argparse.Namespace) -> None:
    from jamshear.pipeline import sweep
    from jamshear.pipeline.dataset import aggregate

    loop_keys = a.loop_keys
    keys: list = []
    if not (a.runs or a.runs_list or a.runs_of_config or a.fine_dirs):
        raise JamshearError("give the runs: --runs, --runs-list, --runs-of-config or --fine-dirs")
    runs: list[str] = []
    if a.runs_of_config:
        if a.config is None:
            raise JamshearError("--runs-of-config needs --config (the pipeline config)")
        if a.loop_keys is not None:
            raise JamshearError("--loop-keys is not allowed with --runs-of-config")
        cfg = _config(a.config)
        keys = sweep.all_runs(cfg, a.phi_c)
        runs = [sweep.run_path(cfg, k) for k in keys]
        loop_keys = [k._asdict() for k in sweep.loop_runs(cfg)]
    elif a.runs_list is not None:
        runs = [ln.strip() for ln in Path(a.runs_list).read_text().splitlines() if ln.strip()]
    elif a.runs:
        runs = [str(p) for p in a.runs]
    if a.fine_dirs:
        from jamshear.pipeline.bisect import bisection_runs

        # a state run by a bisection and by the sweep (same key) is taken once, from the
        # bisection: its run is the phi_c measurement (with phi_c.T_start a quieter
        # start than the sweep's; without it the same protocol and the same numbers)
        fine = bisection_runs(a.fine_dirs)
        redone = {k for _, k in fine}
        if a.runs_of_config:
            runs = [p for p, k in zip(runs, keys, strict=True) if k not in redone]
        runs = runs + [p for p, _ in fine]
    config_text = Path(a.config).read_text() if a.config else None
    aggregate(runs, a.out, a.loops_out, loop_keys, config_text, a.phi_c)
    print(f"aggregated {len(runs)} runs into {a.out}")


def _config(path: Path) -> dict:
    from jamshear.pipeline.config import load_config

    return load_config(path)


def cmd_phi_c(a: argparse.Namespace) -> None:
    import xarray as xr

    from jamshear.analysis import analysis_settings, phi_c_table_from_settings, write_phi_c_csv

    cfg = _config(a.config)
    settings = analysis_settings(cfg)
    with xr.open_dataset(a.dataset, engine="h5netcdf") as ds:
        ds.load()
        if a.fine_dataset is None:
            df = phi_c_table_from_settings(ds, settings)
        else:
            from jamshear.analysis.phi_c_search import refined_table
            from jamshear.pipeline.sweep import fine_step

            with xr.open_dataset(a.fine_dataset, engine="h5netcdf") as fine:
                fine.load()
                df = refined_table(
                    ds,
                    fine,
                    fine_step(cfg),
                    gamma0=settings["gamma0_phi_c"],
                    G_th=settings["G_th"],
                    noise_factor=settings["noise_factor"],
                    persist=int(settings["persist"]),
                )
    write_phi_c_csv(df, a.out)


def cmd_phi_c_bisect(a: argparse.Namespace) -> None:
    import xarray as xr

    from jamshear.pipeline.bisect import run_bisection

    cfg = _config(a.config)
    if not cfg["phi_c"]["refine"]:
        raise JamshearError(f"{a.config}: phi_c.refine is off: there is no fine pass to run")
    with xr.open_dataset(a.dataset, engine="h5netcdf") as ds:
        ds.load()
    summary = run_bisection(cfg, ds, a.inp, a.mu, a.seed, a.out_dir, quiet=a.quiet)
    print(
        f"phi-c-bisect mu={a.mu:g} seed={a.seed}: {len(summary['runs'])} runs"
        + (", ambiguous" if summary["ambiguous"] else "")
        + (f" ({summary['note']})" if summary["note"] else "")
    )


def cmd_analyze(a: argparse.Namespace) -> None:
    import xarray as xr

    from jamshear.analysis import run_analysis

    cfg = _config(a.config)
    with xr.open_dataset(a.dataset, engine="h5netcdf") as ds:
        ds.load()
        run_analysis(ds, cfg, a.out_dir, phi_c=a.phi_c)


def cmd_figures(a: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from jamshear.figures import make_figure

    cfg = _config(a.config)
    make_figure(a.fig, a.dataset, a.loops, a.analysis_dir, cfg, a.out)


def cmd_captions(a: argparse.Namespace) -> None:
    from jamshear.figures import write_rst

    for path in write_rst(a.out):
        print(path)


def cmd_report(a: argparse.Namespace) -> None:
    from jamshear.report import write_report

    cfg = _config(a.config)
    extra = {}
    if a.benchmarks_dir:
        extra["benchmarks_dir"] = a.benchmarks_dir
    write_report(
        a.dataset,
        a.analysis_dir,
        cfg,
        a.out,
        figures_dir=a.figures_dir,
        extra=extra,
        systematics=a.systematics,
        beyond=a.beyond,
        paper_conditions=a.paper_conditions,
    )


def cmd_systematics(a: argparse.Namespace) -> None:
    from jamshear.pipeline.paths import SYSTEMATICS_SUMMARY
    from jamshear.pipeline.systematics import build_summary, variant_configs
    from jamshear.report.systematics import render_markdown

    js = Path(a.json) if a.json else Path(a.root) / SYSTEMATICS_SUMMARY
    check_out(a.out)  # both outputs checked before any work
    check_out(str(js), "--json")
    variants = variant_configs(a.configs)
    summary = build_summary(variants, a.root, a.ns, a.cores, _archive(a))
    _write_page(a.out, summary, render_markdown)
    if (summary["baseline"].get("exponents") is None) and a.json is None:
        print(f"no {js}: the baseline has not run")
        return
    _write_summary(js, summary)


def _write_page(out_arg: str, summary: dict, render: Callable[[dict], str]) -> None:
    """The Markdown page of a summary (atomic); ``summary["doc"]`` records where it is,
    for the report's link to it."""
    from jamshear.provenance import atomic_path

    out = check_out(out_arg)
    summary["doc"] = str(out.resolve())
    with atomic_path(out) as tmp:
        Path(tmp).write_text(render(summary), encoding="utf-8")
    print(f"wrote {out}")


def _write_summary(js: Path, summary: dict) -> None:
    """A summary as strict JSON (NaN as null), atomically."""
    from jamshear.analysis.common import jsonable
    from jamshear.provenance import atomic_path

    js.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(js) as tmp:
        Path(tmp).write_text(
            json.dumps(jsonable(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8"
        )
    print(f"wrote {js}")


def _archive(a: argparse.Namespace) -> Path | None:
    """The archive a summary command reads (``--archive``, else the repository's
    docs/archive; None with ``--no-archive``)."""
    from jamshear.pipeline.archive import default_archive

    if a.no_archive:
        return None
    return Path(a.archive) if a.archive else default_archive()


def _check_studies(studies: list[tuple[Path, dict]]) -> list[tuple[Path, dict]]:
    """``studies`` unchanged; a config without a ``systematics`` block is one error."""
    for path, cfg in studies:
        if not cfg.get("systematics"):
            raise JamshearError(f"{path}: not a study config (no systematics block)")
    return studies


def cmd_archive(a: argparse.Namespace) -> None:
    from jamshear.pipeline.archive import archive_study, default_archive
    from jamshear.pipeline.config import load_config
    from jamshear.pipeline.systematics import measured

    studies = _check_studies([(Path(c), load_config(c)) for c in a.configs])
    dest = Path(a.archive) if a.archive else default_archive()
    for path, cfg in studies:
        cost = measured(cfg, a.root, archive=None)  # its jobs' benchmarks under --root
        written = archive_study(cfg, a.root, dest, cost)
        print(f"archived {cfg['systematics']['name']} ({path}): {len(written)} files in {dest}")


def _default_reference(root: str | Path, archive: Path | None) -> tuple[str, str]:
    """The reference row of `jamshear beyond` without --reference: the systematics
    baseline's exponents.json (the default's Eq. 17 runs at seeds 1, 2: the run set and
    samples every study of the page has, and kept in the archive, so that a fresh
    checkout has the same row), else the default run's (all its samples and runs) --
    the first of the two under ``root`` or in ``archive``, the baseline's where neither
    is (the row is then left out). Baseline first, so that the page does not depend on
    whether a default run happens to be under ``root``. Returns the exponents.json and
    the config that made it."""
    from jamshear.pipeline.archive import resolve
    from jamshear.pipeline.config import load_config
    from jamshear.pipeline.paths import paths
    from jamshear.pipeline.repo import rel_path, repo_root
    from jamshear.pipeline.systematics import variant_configs

    path, baseline = variant_configs()[0]  # the baseline comes first
    base = str(baseline["systematics"]["base"])
    default = load_config(repo_root() / base)
    refs = [(paths(baseline)["exponents"], rel_path(path)), (paths(default)["exponents"], base)]
    return next((r for r in refs if resolve(root, r[0], archive).is_file()), refs[0])


def cmd_beyond(a: argparse.Namespace) -> None:
    from jamshear.pipeline.archive import resolve
    from jamshear.pipeline.paths import BEYOND_SUMMARY
    from jamshear.pipeline.repo import repo_root
    from jamshear.pipeline.studies import group_configs
    from jamshear.report.beyond import build_summary, render_markdown, study_configs

    js = Path(a.json) if a.json else Path(a.root) / BEYOND_SUMMARY
    check_out(a.out)  # both outputs checked before any work
    check_out(str(js), "--json")
    if a.configs:
        studies = group_configs("beyond", a.configs)
    else:
        studies = study_configs(repo_root())
    archive = _archive(a)
    reference, ref_config = (
        (a.reference, None) if a.reference else _default_reference(a.root, archive)
    )
    if a.reference is not None and not resolve(a.root, reference, archive).is_file():
        raise JamshearError(
            f"--reference {a.reference}: no such file under --root {a.root} or in the archive "
            "(an exponents.json of the paper's law, e.g. results/analysis/exponents.json)"
        )
    summary = build_summary(
        studies, a.root, reference=reference, archive=archive, reference_config=ref_config
    )
    _write_page(a.out, summary, render_markdown)
    _write_summary(js, summary)


def cmd_paper_conditions(a: argparse.Namespace) -> None:
    from jamshear.pipeline.paper_conditions import pieces
    from jamshear.pipeline.paths import PAPER_CONDITIONS
    from jamshear.report.paper_conditions import TAILS_FIGURE, build_summary, render_markdown

    js = Path(a.json) if a.json else Path(a.root) / PAPER_CONDITIONS / "summary.json"
    check_out(a.out)  # both outputs checked before any work
    check_out(str(js), "--json")
    fig = Path(a.out).parent / TAILS_FIGURE
    check_out(str(fig), "the page's figure")
    found = pieces(a.root, _archive(a), a.configs)
    summary = build_summary(found, a.root, _archive(a), a.ns)
    if summary.get("collapse"):  # first: the likeliest to fail, before the page exists
        from jamshear.figures.tails import write_tails_figure

        write_tails_figure(fig, summary["collapse"], summary.get("tail_collapse") or [])
        print(f"wrote {fig}")
    _write_page(a.out, summary, render_markdown)
    _write_summary(js, summary)


def cmd_estimate(a: argparse.Namespace) -> None:
    from jamshear.pipeline.cost import format_estimate

    cfg = _config(a.config)
    ns = a.ns
    if ns is None:
        from jamshear.engine.bench import run_benchmark

        ns = run_benchmark(1000, 0.87, 0.01, 500, 2, passes=False)["ns_per_particle_step"]
    print(format_estimate(cfg, ns))


def cmd_fingerprint(a: argparse.Namespace) -> None:
    from jamshear.pipeline import fingerprint as fp

    mine = fp.fingerprint(a.results)
    if a.out:
        fp.write(mine, check_out(a.out))
    if a.against is None:
        if not a.out:
            print(json.dumps(mine, indent=1, sort_keys=True))
        return
    rtol = fp.EXPONENTS_RTOL if a.rtol is None else a.rtol
    if not (rtol >= 0.0 and math.isfinite(rtol)):
        raise JamshearError(f"--rtol {a.rtol!r} is not allowed: must be >= 0")
    diffs = fp.compare(mine, fp.read(a.against), rtol=rtol)
    if not diffs:
        n = len(mine["dataset"]) + 1 + len(mine["exponents"])
        print(f"match: {n} arrays, tables and numbers identical to {a.against}")
        return
    for line in diffs:
        print(f"differs: {line}")
    raise JamshearError(f"{len(diffs)} difference(s) from {a.against}")
