"""End to end: the whole pipeline on config/smoke.yaml in a temporary directory.

    snakemake --cores 2 reproduce-paper --snakefile workflow/Snakefile
              --configfile config/smoke.yaml --directory <tmp>

made with three SIGKILLs and immediate restarts on the way (tests/pipeline/smoke_kills.py),
then: every documented output exists, the dataset opens with xarray and has the
documented variables and coordinates, the figures are non-empty PNGs (and PDFs), a
second dry run has nothing to do, changing one sweep value reruns only the jobs it
affects, the shear jobs ran in the warm worker, Snakemake's HTML report builds, and the
results reproduce the committed fingerprint ``docs/smoke_fingerprint.json`` bit for bit
(the promise of the README's "Same seed, same numbers on every CPU").
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from jamshear.pipeline import dataset, fingerprint, sweep
from jamshear.pipeline.bisect import bisection_runs
from jamshear.pipeline.config import load_config

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "workflow" / "Snakefile"
SMOKE = REPO / "config" / "smoke.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FINGERPRINT = REPO / "docs" / "smoke_fingerprint.json"

VARS = {
    "G_storage",
    "G_loss",
    "G_storage_noise",
    "G_loss_noise",
    "G_storage_period",
    "G_loss_period",
    "pressure",
    "Z",
    "n_slide_gain",
    "T_start",
    "T_at_start",
}
COORDS = {"mu", "phi", "gamma0", "omega", "seed", "phi_offset", "N", "period"}


def snakemake(args, workdir, timeout=900):
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        *args,
        "--snakefile",
        str(SNAKEFILE),
        "--directory",
        str(workdir),
    ]
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=timeout)


def job_table(text):
    lines = text.splitlines()
    try:
        start = next(i for i, ln in enumerate(lines) if ln.strip() == "Job stats:")
    except StopIteration:
        return {}
    out = {}
    for ln in lines[start + 3 :]:
        parts = ln.split()
        if not parts or parts[0] == "total":
            break
        out[parts[0]] = int(parts[1])
    return out


#: what the smoke run's kills did (filled by the fixture)
KILLS: dict = {}


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    """The one smoke run of this module, made the hard way: SIGKILLed three times and
    restarted at once after each (tests/pipeline/smoke_kills.py), so that every test
    here also checks that kills lose and mix nothing."""
    from smoke_kills import run_with_kills

    work = tmp_path_factory.mktemp("smoke")
    log = work.parent / f"{work.name}-snakemake.log"
    KILLS.update(run_with_kills(work, log), log=log)
    if KILLS["rc"] != 0:
        pytest.fail("smoke pipeline failed:\n" + log.read_text(errors="replace")[-6000:])
    return work


@pytest.mark.slow
def test_kills_then_immediate_restarts_lose_and_mix_nothing(smoke_run):
    """At least two of the three kills found the run going (while the worker ran shear
    jobs, during a phi_c bisection, at a random moment); after the restarts no lock
    file is left and every worker's private folder went with it (the killed runs'
    workers notice their parent has gone). The results equal the committed fingerprint:
    test_smoke_results_reproduce_the_committed_fingerprint."""
    import time

    from jamshear.locks import LOCK_SUFFIX

    assert KILLS["kills"] >= 2, KILLS["log"].read_text(errors="replace")[-4000:]
    assert not list((smoke_run / "results").rglob(f"*{LOCK_SUFFIX}"))
    folders = KILLS["worker_folders"]
    assert len(folders) >= KILLS["kills"] + 1, folders
    deadline = time.monotonic() + 60
    while any(f.exists() for f in folders):
        assert time.monotonic() < deadline, [f for f in folders if f.exists()]
        time.sleep(0.2)


@pytest.mark.slow
def test_every_output_exists(smoke_run):
    r = smoke_run / "results"
    for rel in (
        "dataset.nc",
        "dataset_scan.nc",
        "loops.nc",
        "config.yaml",
        "config_scan.yaml",
        "report.md",
        "analysis/phi_c.csv",
        "analysis/exponents.json",
    ):
        assert (r / rel).is_file() and (r / rel).stat().st_size > 0, rel
    for fig in sweep.FIGURES:
        png = r / "figures" / f"{fig}.png"
        pdf = r / "figures" / f"{fig}.pdf"
        assert png.read_bytes()[:8] == PNG_MAGIC, png
        assert png.stat().st_size > 1000, png
        assert pdf.read_bytes()[:5] == b"%PDF-", pdf
    # a benchmark file for every job that ran
    b = r / "benchmarks"
    for rel in (
        "dataset.tsv",
        "dataset_scan.tsv",
        "analysis/phi_c.tsv",
        "analysis/exponents.tsv",
        "report.tsv",
        "config.tsv",
        "config_scan.tsv",
        *(f"figures/{f}.tsv" for f in sweep.FIGURES),
    ):
        assert (b / rel).is_file(), rel
    cfg = load_config(SMOKE)
    for key in sweep.fixed_runs(cfg):
        run = Path(sweep.run_path(cfg, key)).relative_to("results")
        assert (b / run.with_suffix(".tsv")).is_file(), run
    assert not list(r.rglob("*.tmp"))


@pytest.mark.slow
def test_the_shear_jobs_ran_in_the_warm_worker(smoke_run):
    """Every shear job's log ends with the worker child's CPU line (the run forked from
    the warm worker, jamshear.cli.worker), the worker refused none and stopped with the
    run; the benchmark reader counts that CPU."""
    from jamshear.pipeline.benchmarks import read_benchmark
    from jamshear.pipeline.paths import side_path

    text = (smoke_run / "results" / "logs" / "worker.log").read_text()
    assert "listening on" in text and text.rstrip().endswith("stopped"), text[-2000:]
    assert "fallback" not in text, text
    cfg = load_config(SMOKE)
    for key in sweep.fixed_runs(cfg):
        out = sweep.run_path(cfg, key)
        cost = read_benchmark(smoke_run / side_path("benchmarks", out))
        assert cost is not None and cost.in_worker and cost.cpu_s > 0, out


@pytest.mark.slow
def test_the_report_reads_the_archived_studies_and_states_the_jobs_cost(smoke_run):
    """No live study under this results tree: the report's systematics lines come from
    the archived studies (rule study_summaries over docs/archive) and it says so; its
    total wall and CPU time are those of the benchmark files."""
    text = (smoke_run / "results" / "report.md").read_text()
    m = re.search(
        r"- studies: results/studies/systematics.json: (\d+) finished systematics variants, "
        r"(\d+) read from their archived outputs \(docs/archive\), 0 run under this",
        text,
    )
    assert m and int(m[1]) == int(m[2]) > 0, text[-3000:]
    assert "- systematics: largest shifts of b1" in text
    wall = r"- total wall time of the jobs: [0-9.]+ s = .* \(from \d+ benchmark files"
    assert re.search(wall, text)
    assert re.search(r"- total CPU time of the jobs: [0-9.]+ s = [0-9.]+ core-h", text)
    assert (smoke_run / "results" / "studies" / "beyond.json").is_file()


@pytest.mark.slow
def test_dataset_and_loops(smoke_run):
    r = smoke_run / "results"
    cfg = load_config(SMOKE)
    with xr.open_dataset(r / "dataset.nc", engine="h5netcdf") as raw:
        assert VARS <= set(raw.data_vars)
        assert COORDS <= set(raw.coords)
        for name in list(raw.data_vars) + list(raw.coords):
            assert raw[name].attrs.get("units") and raw[name].attrs.get("long_name"), name
        assert yaml.safe_load(raw.attrs["config"])["system"]["N"] == 64
        assert "git_commit" in raw.attrs
    ds = dataset.open_dataset(r / "dataset.nc")
    assert ds.sizes["run"] >= len(sweep.fixed_runs(cfg))
    # every run file the pipeline made is in the dataset: the runs placed relative to
    # phi_c (after the checkpoint) and those of the phi_c bisections included (a
    # bisection state that is also a sweep run is taken once, from the bisection: with
    # phi_c.T_start its run had the quiet start)
    run_files = sorted((r / "sim").rglob("runs/**/*.h5"))
    fine = [k for _, k in bisection_runs(sorted((r / "sim").rglob("phi_c_fine/seed*/mu*")))]
    sweep_keys = set(sweep.all_runs(cfg, r / "analysis" / "phi_c.csv"))
    assert fine, "phi_c.refine is on in the smoke config: bisection runs expected"
    assert ds.sizes["run"] == len(run_files) + len([k for k in fine if k not in sweep_keys])
    assert cfg["phi_c"]["T_start"] is not None, "the smoke config exercises the quiet start"
    rechecked = [k for k in fine if k in sweep_keys]
    assert rechecked, "the bisections rerun the scan's bracket ends (phi_c.T_start)"
    from_bisection = np.array(["/phi_c_fine/" in f for f in ds.run_file.values.tolist()])
    assert from_bisection.sum() == len(fine)
    assert np.all(ds.T_start.values[from_bisection] == cfg["phi_c"]["T_start"])
    assert np.all(np.isnan(ds.T_start.values[~from_bisection]))  # smoke: shear.T_start null
    # the relaxation ends below T_start or at phi_c.T_start_max_steps (the smoke config's
    # cap is below what its unjammed states need: both ends occur); runs without one: NaN
    T0, cap = cfg["phi_c"]["T_start"], cfg["phi_c"]["T_start_max_steps"]
    t_at = ds.T_at_start.values
    assert np.all(np.isnan(t_at[~from_bisection])) and np.all(np.isfinite(t_at[from_bisection]))
    relax = []  # (T_at_start, relaxation steps) of every bisection run
    for d in sorted((r / "sim").rglob("phi_c_fine/seed*/mu*")):
        summary = json.loads((d / "bisection.json").read_text())
        assert summary["T_start_max_steps"] == cap
        relax += [(run["T_at_start"], run["relax_steps"]) for run in summary["runs"]]
    assert all(0 < n <= cap and (t < T0 or n == cap) for t, n in relax)
    capped = [t for t, n in relax if n == cap]
    assert capped and all(t >= T0 for t in capped) and len(capped) < len(relax)
    assert sorted(t for t, _ in relax) == sorted(t_at[from_bisection].tolist())
    n_relative = len(sweep.resolve_relative(cfg, r / "analysis" / "phi_c.csv"))
    if n_relative:
        assert np.isfinite(ds.phi_offset.values).sum() >= n_relative
    assert ds.sel(mu=0.01, phi=0.87).sizes["run"] >= 1
    assert set(ds.N.values.tolist()) == {64}
    loops = dataset.open_loops(r / "loops.nc")
    assert loops.sizes["loop"] == len(sweep.loop_runs(cfg))
    assert {"gamma", "sigma"} <= set(loops.data_vars)
    scan = dataset.open_dataset(r / "dataset_scan.nc")
    assert scan.sizes["run"] == len(sweep.scan_runs(cfg))


@pytest.mark.slow
def test_relax_cap_script_on_the_smoke_run(smoke_run):
    """docs/relax_cap.py (the cap's effect, state by state) on the smoke run against
    itself: every bisection state in common, none differing, the capped ones counted."""
    r = smoke_run / "results"
    n = sum(
        len(json.loads((d / "bisection.json").read_text())["runs"])
        for d in (r / "sim").rglob("phi_c_fine/seed*/mu*")
    )
    out = subprocess.run(
        [sys.executable, str(REPO / "docs" / "relax_cap.py"), str(r), str(r)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    ds = dataset.open_dataset(r / "dataset.nc")
    n_capped = int(np.sum(ds.T_at_start.values >= ds.T_start.values))
    assert f"{n} states run by both (0 by the reference only, 0 by the capped run only)" in out
    assert f"; {n_capped} capped (started above T_start); threshold verdict differs on 0." in out


@pytest.mark.slow
def test_nothing_to_do_then_only_affected_jobs(smoke_run, tmp_path):
    proc = snakemake(
        ["-n", "--cores", "2", "reproduce-paper", "--configfile", str(SMOKE)], smoke_run
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, proc.stdout[-3000:]
    # one more gamma0 in fig01 (mu = 0.01, 0): two shear jobs (each writes its moduli
    # JSON), no compression, no phi_c step
    cfg = yaml.safe_load(SMOKE.read_text())
    cfg["figures"]["fig01"]["runs"][0]["gamma0"] = [1.0e-6, 1.0e-3, 1.0e-2]
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump(cfg))
    proc = snakemake(
        ["-n", "--cores", "2", "reproduce-paper", "--configfile", str(changed), "--quiet", "rules"],
        smoke_run,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = job_table(proc.stdout + proc.stderr)
    assert jobs.get("shear") == 2 and "moduli" not in jobs, jobs
    for rule in ("compress", "prepare", "phi_c", "phi_c_bisect", "aggregate_scan_fine"):
        assert rule not in jobs, jobs


@pytest.mark.slow
def test_snakemake_html_report(smoke_run):
    proc = snakemake(["--report", "report.html", "--configfile", str(SMOKE)], smoke_run)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (smoke_run / "report.html").stat().st_size > 10_000


@pytest.mark.slow
def test_smoke_results_reproduce_the_committed_fingerprint(smoke_run):
    """Every array of dataset.nc and phi_c.csv identical to the committed run's, the
    numbers of exponents.json within fingerprint.EXPONENTS_RTOL (made on this project's
    Intel Xeon; the engine's arithmetic does not depend on the CPU). After a change that
    is meant to change the results: ``jamshear fingerprint results --out
    docs/smoke_fingerprint.json`` on a fresh smoke run, and say why in the commit."""
    mine = fingerprint.fingerprint(smoke_run / "results")
    diffs = fingerprint.compare(mine, fingerprint.read(FINGERPRINT))
    assert not diffs, "\n".join(diffs)


#: two smoke-sized systematics variants (issue 17) over config/smoke.yaml: the baseline
#: (fig05 + fig09 on both seeds, two more gamma0) and one with another measurement
#: (3 periods, the mean of 2-3: tagged file names)
SMOKE_VARIANTS = {
    "baseline": {"systematics": {"axis": "baseline"}},
    "periods": {
        "systematics": {"axis": "periods", "label": "3 periods"},
        "shear": {"periods": 3, "measure_period": 2},
    },
}


@pytest.mark.slow
def test_systematics_variants_reuse_the_smoke_run_and_fill_the_table(smoke_run, tmp_path):
    """Run last (it adds files to the smoke run): the variants' DAGs reuse the smoke
    run's prepare, compress and phi_c outputs, the tagged variant gets files of its own,
    `jamshear systematics` writes the table and the summary, and the smoke report then
    reruns with its "systematics:" lines."""
    configs = []
    for name, over in SMOKE_VARIANTS.items():
        cfg = {
            "select": {"figures": ["fig05", "fig09"]},
            "figure_seeds": [1, 2],
            "figures": {
                "fig05": {
                    "runs": [
                        {
                            "mu": [0.01, 0.1],
                            "phi_offset": [0.02],
                            "gamma0": [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3],
                        }
                    ]
                }
            },
            **{k: v for k, v in over.items() if k != "systematics"},
            "systematics": {"name": name, "base": "config/smoke.yaml", **over["systematics"]},
        }
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(cfg))
        configs.append(path)
        proc = snakemake(
            ["-n", "--cores", "2", "--configfile", str(path), "--quiet", "rules"], smoke_run
        )
        assert proc.returncode == 0, proc.stderr[-3000:]
        jobs = job_table(proc.stdout + proc.stderr)
        for rule in ("prepare", "compress", "aggregate_scan", "phi_c_bisect", "phi_c"):
            assert rule not in jobs, (name, jobs)
        proc = snakemake(["--cores", "2", "--configfile", str(path)], smoke_run)
        assert proc.returncode == 0, proc.stderr[-3000:]
    r = smoke_run / "results"
    for name in SMOKE_VARIANTS:
        for rel in ("dataset.nc", "analysis/exponents.json", "report.md", "figures/fig05.png"):
            assert (r / "systematics" / name / rel).is_file(), (name, rel)
    tagged = dataset.open_dataset(r / "systematics" / "periods" / "dataset.nc")
    assert all(f.endswith("_p3m2.h5") for f in tagged.run_file.values.tolist())
    assert set(tagged.periods.values.tolist()) == {3}
    plain = dataset.open_dataset(r / "systematics" / "baseline" / "dataset.nc")
    assert set(plain.periods.values.tolist()) == {2}  # smoke's own protocol, its files
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "jamshear.cli",
            "systematics",
            "--configs",
            *map(str, configs),
            "--root",
            str(smoke_run),
            "--out",
            str(tmp_path / "systematics.md"),
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    summary = json.loads((r / "systematics" / "summary.json").read_text())
    status = {v["name"]: v["status"] for v in summary["variants"]}
    assert status == {"baseline": "done", "periods": "done"}
    periods = next(v for v in summary["variants"] if v["name"] == "periods")
    assert periods["paired"] and set(periods["shift"]) == {"E1", "model_free"}
    assert periods["measured"]["jobs"] > 0  # its own jobs' benchmarks
    text = (tmp_path / "systematics.md").read_text()
    assert "### Axis `periods`" in text and "## Conclusion" in text
    # archived (jamshear archive), the same table rebuilds from a root without results:
    # every number as from the live runs, each study marked with the commit it ran at
    arch, empty = tmp_path / "archive", tmp_path / "fresh_checkout"
    empty.mkdir()
    cli = [sys.executable, "-m", "jamshear.cli"]
    a = subprocess.run([*cli, "archive", *map(str, configs), "--root", str(smoke_run),
                        "--archive", str(arch)],
                       cwd=REPO, capture_output=True, text=True)  # fmt: skip
    assert a.returncode == 0, a.stderr
    assert (arch / "results/systematics/periods/dataset.nc").is_file()
    assert (arch / "results/analysis/phi_c.csv").is_file()  # the phi_c the variants used
    js = tmp_path / "from_archive.json"
    b = subprocess.run([*cli, "systematics", "--configs", *map(str, configs), "--root",
                        str(empty), "--archive", str(arch), "--out", str(tmp_path / "a.md"),
                        "--json", str(js)], cwd=REPO, capture_output=True, text=True)  # fmt: skip
    assert b.returncode == 0, b.stderr
    kept = json.loads(js.read_text())
    for live, old in zip(summary["variants"], kept["variants"], strict=True):
        assert old["status"] == "done" and old["archived"]["stale"] == []
        assert old.get("shift") == live.get("shift") and old["measured"] == live["measured"]
    assert kept["baseline"]["exponents"] == summary["baseline"]["exponents"]
    assert "(archived; run at " in (tmp_path / "a.md").read_text()
    # the variants' outputs are new inputs of the smoke run's study summaries: they and
    # the report (only they) rerun
    proc = snakemake(
        ["-n", "--cores", "2", "reproduce-paper", "--configfile", str(SMOKE), "--quiet", "rules"],
        smoke_run,
    )
    want = {"study_summaries": 1, "report": 1, "reproduce-paper": 1}
    assert job_table(proc.stdout + proc.stderr) == want
