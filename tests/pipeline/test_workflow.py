"""The Snakemake workflow, its configuration and cost (jamshear.pipeline.config, sweep, cost).

Config validation goes through jamshear.pipeline.config.load_config, the function the
Snakefile calls; dry runs use the snakemake CLI with --directory in a temporary folder
and compare the job table with jamshear.pipeline.cost.job_counts.
"""

from __future__ import annotations

import copy
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from jamshear.cli import main as cli_main
from jamshear.errors import JamshearError
from jamshear.naming import CANON_FLOAT_RE, canon, is_canon
from jamshear.pipeline import cost, schema_doc, sweep
from jamshear.pipeline.config import load_config, scan_config
from jamshear.pipeline.paths import OUTPUT_SUFFIXES, side_path
from jamshear.pipeline.periods import PROTOCOL_TAG_RE

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "workflow" / "Snakefile"
CONFIGS = {
    name: REPO / "config" / f"{name}.yaml" for name in ("smoke", "config", "paper", "paper-fast")
}


def raw(name: str = "smoke") -> dict:
    with open(CONFIGS[name]) as fh:
        return yaml.safe_load(fh)


# ----------------------------------------------------------------------------- configs


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_shipped_configs_are_valid(name):
    cfg = load_config(CONFIGS[name])
    assert cfg["system"]["N"] % 2 == 0
    assert set(cfg["figures"]) == set(sweep.FIGURES)
    # defaults are filled
    assert cfg["shear"]["measure_period"] is None or cfg["shear"]["measure_period"] >= 1
    assert cfg["analysis"]["gamma0_phi_c"] == cfg["phi_c"]["gamma0"]
    assert "ns_per_particle_step" in cfg["cost"]
    # the resolved config (results/config.yaml) validates again to the same thing
    again = load_config(yaml.safe_load(yaml.safe_dump(cfg)))
    assert again == cfg


def test_paper_fast_is_paper_with_per_run_periods_within_48_core_hours():
    """config/paper-fast.yaml: the paper's system and grids, omega and periods per run
    (issue 10, item 7), the whole study in <= 48 core-hours at the measured speed."""
    fast, paper = load_config(CONFIGS["paper-fast"]), load_config(CONFIGS["paper"])
    for key in ("system", "seeds", "figure_seeds", "compression", "phi_c", "figures"):
        assert fast[key] == paper[key], key
    assert fast["shear"]["omega"] == 1e-3 and fast["shear"]["periods"] == 3
    assert fast["shear"]["same_averaging_time"] and fast["shear"]["yield_gamma0"] == 1e-2
    est = cost.estimate(fast, 45.0)
    assert est["total"] <= 48.0
    assert cost.estimate(paper, 45.0)["total"] > 3 * est["total"]


def test_paper_config_has_the_papers_parameters():
    cfg = load_config(CONFIGS["paper"])
    assert cfg["system"]["N"] == 4000
    assert cfg["shear"]["omega"] == 1e-4
    assert cfg["compression"]["dphi"] == 1e-4
    assert cfg["system"]["T_th"] == 1e-8
    assert cfg["system"]["dt"] == 0.05
    assert cfg["system"]["phi_init"] == 0.75
    assert cfg["phi_c"]["gamma0"] == 1e-7
    assert cfg["analysis"]["G_th"] == 1e-3
    f = cfg["figures"]
    assert f["fig01"]["runs"][0]["mu"] == [0.01, 0.001, 1e-4, 1e-5, 0.0]
    assert f["fig01"]["runs"][0]["phi"] == [0.87]
    assert f["fig05"]["runs"][0]["phi_offset"] == [1e-4, 2e-4, 5e-4, 1e-3, 1e-2, 3e-2]
    assert f["fig07"]["phi_c_mu"] == [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
    assert f["fig10"]["runs"][0]["phi_offset"] == [3e-4, 3e-3, 3e-2]
    assert min(f["fig10"]["runs"][0]["omega"]) == 1e-4
    assert max(f["fig10"]["runs"][0]["omega"]) == 1e-1
    assert f["fig12"]["runs"][0]["mu"] == [0.007, 0.004, 0.001, 1e-4, 1e-5, 0.0]
    assert f["fig15"]["runs"][0]["gamma0"] == [3e-6, 1e-6, 1e-7]
    assert f["fig16"]["seeds"] == [1, 2]


def test_default_config_sizes_and_budget():
    cfg = load_config(CONFIGS["config"])
    assert cfg["system"]["N"] == 1000
    assert cfg["shear"]["omega"] == 2e-3  # App. A allows it; 1e-3 does not fit 60 min
    # period 1 dropped, two measured (their spread checks the noise estimate)
    assert cfg["shear"]["periods"] == 3 and cfg["shear"]["measure_period"] is None
    assert cfg["compression"]["dphi"] == 1e-3
    assert len(cfg["seeds"]) == 4
    # every scanned sample also runs the figures, so that their numbers get an interval
    # over 4 seeds (issue 31: the claims whose verdict waited on the sample count)
    assert cfg["figure_seeds"] == cfg["seeds"]
    # the whole run (relative runs counted unresolved: an upper bound) within 70 min on
    # 2 cores (issue 31's budget) at the engine speed measured on this project's machine
    # (cost.ns_per_particle_step: jamshear bench gives 13 ns at N = 1000 on the Zen 5
    # EPYC; README "Run time")
    est = cost.estimate(cfg, cfg["cost"]["ns_per_particle_step"])
    assert cfg["cost"]["ns_per_particle_step"] >= 13
    # the quiet start's cap leaves every jammed state of runs A and B its full
    # relaxation to 1e-11 (the slowest took 116,337 steps; docs/discontinuity_periods.md)
    assert cfg["phi_c"]["T_start"] == 1e-11 and cfg["phi_c"]["T_start_max_steps"] >= 116_337
    assert est["total"] / 2 <= 70 / 60


def _mutate(cfg: dict, path: str, value):
    """Set ``value`` at a dotted path with [i] indices (creating nothing)."""
    parts = re.findall(r"[^.\[\]]+|\[\d+\]", path)
    obj = cfg
    for p in parts[:-1]:
        obj = obj[int(p[1:-1])] if p.startswith("[") else obj[p]
    last = parts[-1]
    if value is _DELETE:
        del obj[last]
    elif last.startswith("["):
        obj[int(last[1:-1])] = value
    else:
        obj[last] = value


_DELETE = object()

BAD = [
    # (path, value, expected key path in the message, expected words)
    ("bogus", 1, "bogus", "unknown key"),
    ("system.Nn", 64, "system.Nn", "unknown key"),
    ("figures.fig01.runs[0].extra", 1, "figures.fig01.runs[0].extra", "unknown key"),
    ("figures.fig01.runs[0].mu[0]", -0.01, "figures.fig01.runs[0].mu[0]", ">= 0"),
    ("system.N", 63, "system.N", "multiple of 2"),
    ("system.N", 0, "system.N", ">= 2"),
    ("figures.fig01.runs[0].gamma0", [], "figures.fig01.runs[0].gamma0", "empty list"),
    ("seeds", [], "seeds", "empty list"),
    ("figures.fig01.runs[0].phi", [1.2], "figures.fig01.runs[0].phi[0]", "< 1"),
    ("figures.fig01.runs[0].phi", [0.0], "figures.fig01.runs[0].phi[0]", "> 0"),
    ("figures.fig01.runs[0].gamma0", [0.0], "figures.fig01.runs[0].gamma0[0]", "> 0"),
    ("figures.fig01.runs[0].gamma0", [-1e-6], "figures.fig01.runs[0].gamma0[0]", "> 0"),
    ("shear.omega", 0.0, "shear.omega", "> 0"),
    ("shear.omega", -0.1, "shear.omega", "> 0"),
    ("figures.fig10.runs[0].omega", [0.0], "figures.fig10.runs[0].omega[0]", "> 0"),
    ("compression.dphi", 0.0, "compression.dphi", "> 0"),
    ("system.history", "sticky", "system.history", "not one of"),
    ("shear.periods", 0, "shear.periods", ">= 1"),
    ("system.N", "many", "system.N", "not of type"),
    ("system", _DELETE, "system", "required"),
    # cross checks beyond the schema
    ("figures.fig01.runs[0].phi", [0.8333], "figures.fig01.runs[0].phi[0]", "not a saved"),
    ("figures.fig05.runs[0].phi", [0.84], "figures.fig05.runs[0]", "exactly one of phi"),
    ("shear.measure_period", 5, "shear.measure_period", "<= shear.periods"),
    ("figures.fig01.runs[0].seeds", [9], "figures.fig01.runs[0].seeds[0]", "not listed"),
    ("figures.fig01.runs[0].seeds", "last", "figures.fig01.runs[0].seeds", "none of the"),
    ("compression.save_range.step", 0.015, "compression.save_range.step", "multiple of"),
    ("compression.save_phi", [0.8555], "compression.save_phi[0]", "compression grid"),
    ("phi_c.scan.stop", 0.96, "phi_c.scan", "not a saved"),
    ("phi_c.scan.stop", 0.95, "phi_c.scan", "not an integer"),
    ("figures.fig05.runs[0].phi_offset", [0.2], "figures.fig05.runs[0].phi_offset[0]", "beyond"),
]


@pytest.mark.parametrize(("path", "value", "key", "words"), BAD, ids=[b[0] for b in BAD])
def test_bad_config_is_rejected_with_one_clear_line(path, value, key, words):
    cfg = raw("smoke")
    if path.startswith("phi_c.scan"):
        # smoke's compression.fine saves every state of its scan windows, whatever they are
        cfg["compression"]["fine"] = None
        cfg["phi_c"]["refine"] = False
    _mutate(cfg, path, value)
    with pytest.raises(JamshearError) as exc:
        load_config(cfg)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"config error: {key}:"), msg
    assert words in msg, msg


def test_string_numbers_are_numbers():
    # PyYAML reads 1e-3 as a string; snakemake --config passes nested values as strings
    cfg = raw("smoke")
    cfg["shear"]["omega"] = "1e-1"
    cfg["select"] = {"mu": ["0.01"]}
    out = load_config(cfg)
    assert out["shear"]["omega"] == 0.1
    assert out["select"]["mu"] == [0.01]


def test_display_blocks_follow_the_first_figure_seed():
    # `seeds: first` is resolved once, at load: a second run on other samples
    # (--config seeds=[5,6,7,8] figure_seeds=[6,5]) draws its display figures from seed 6
    cfg = raw("config")
    shown = load_config(cfg)
    firsts = [
        (f, i)
        for f, fig in cfg["figures"].items()
        for i, b in enumerate(fig.get("runs", []))
        if b.get("seeds") == "first"
    ]
    assert {f for f, _ in firsts} == {"fig02", "fig03", "fig04", "fig12", "fig15"}
    assert all(shown["figures"][f]["runs"][i]["seeds"] == [1] for f, i in firsts)
    cfg["seeds"], cfg["figure_seeds"] = [5, 6, 7, 8], [6, 5]
    other = load_config(cfg)
    assert all(other["figures"][f]["runs"][i]["seeds"] == [6] for f, i in firsts)
    # the two runs share no sample
    assert not set(sweep.phi_c_seeds(shown)) & set(sweep.phi_c_seeds(other))
    figure_keys = sweep.absolute_runs(other) + sweep.relative_runs(other)
    assert {k.seed for k in figure_keys} == {5, 6}


def test_unreadable_config(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("system: [unclosed\n")
    with pytest.raises(JamshearError, match="not valid YAML"):
        load_config(bad)
    with pytest.raises(JamshearError, match="cannot read"):
        load_config(tmp_path / "missing.yaml")


# ----------------------------------------------------------------------------- sweep


def test_runs_are_canonical_deduplicated_and_sorted():
    cfg = load_config(CONFIGS["config"])
    runs = sweep.fixed_runs(cfg)
    assert len(runs) == len(set(runs))
    assert runs == sorted(runs, key=sweep.RunKey.sort_key)
    for k in runs:
        for x in (k.mu, k.phi, k.gamma0, k.omega):
            assert float(canon(x)) == x
    # fig13's runs at mu = 1e-3 are fig14's; fig11 repeats fig10: no extra runs
    f14 = set(sweep.absolute_runs(cfg, "fig14"))
    assert {k for k in sweep.absolute_runs(cfg, "fig13") if k.mu == 0.001} <= f14
    assert sweep.relative_runs(cfg, "fig11") == sweep.relative_runs(cfg, "fig10")
    # the scan covers every phi_c mu at every seed
    scan = sweep.scan_runs(cfg)
    assert {k.seed for k in scan} == set(cfg["seeds"])
    assert {k.mu for k in scan} == set(sweep.phi_c_mus(cfg))
    assert {k.gamma0 for k in scan} == {1e-7}


def test_paths_encode_every_parameter_canonically():
    cfg = load_config(CONFIGS["config"])
    k = sweep.RunKey(1, 1e-5, 0.87, 3e-6, 1e-3)
    p = sweep.run_path(cfg, k)
    assert p.startswith("results/sim/N1000_Tth1e-08_paper/dphi0.001/runs/")
    assert p.endswith("seed1/mu1e-05/phi0.87/g3e-06_w0.001.h5")
    pattern = sweep.paths(cfg)["run"]
    rx = re.escape(pattern)
    for name in ("mu", "phi", "gamma0", "omega"):
        rx = rx.replace(re.escape("{" + name + "}"), f"(?P<{name}>{CANON_FLOAT_RE})")
    rx = rx.replace(re.escape("{seed}"), r"(?P<seed>\d+)")
    rx = rx.replace(re.escape("{proto}"), f"(?P<proto>{PROTOCOL_TAG_RE})")
    for key in sweep.fixed_runs(cfg):
        m = re.fullmatch(rx, sweep.run_path(cfg, key))
        assert m, sweep.run_path(cfg, key)
        assert all(is_canon(m.group(n)) for n in ("mu", "phi", "gamma0", "omega"))
        assert m.group("proto") == ""  # the default protocol: no tag (issue 17)


def test_side_path_strips_only_a_real_extension():
    """Logs and benchmarks sit at the output's path less its extension; a directory
    output with a dotted name (the phi_c bisection's mu0.1) keeps it, so mu0.1 and
    mu0.12 do not share mu0.log (Path.with_suffix would cut both to mu0)."""
    fine = "results/sim/N64/dphi0.01/phi_c_fine/seed1"
    assert (
        side_path("logs", f"{fine}/mu0.1")
        == "results/logs/sim/N64/dphi0.01/phi_c_fine/seed1/mu0.1.log"
    )
    assert side_path("benchmarks", f"{fine}/mu0.12").endswith("/seed1/mu0.12.tsv")
    assert (
        side_path("logs", "results/a/runs/g1e-05_w0.0001.h5")
        == "results/logs/a/runs/g1e-05_w0.0001.log"
    )
    assert (
        side_path("benchmarks", "results/figures/fig05.png")
        == "results/benchmarks/figures/fig05.tsv"
    )
    # a pattern: the wildcards stay, the extension goes
    assert side_path("logs", "results/x/mu{mu}/phi{phi}.h5") == "results/logs/x/mu{mu}/phi{phi}.log"
    # every output's extension is one side_path strips (a new format must join the set)
    suffixes = {Path(p).suffix for p in sweep.paths(load_config(CONFIGS["config"])).values()}
    assert suffixes - {""} <= OUTPUT_SUFFIXES, suffixes - OUTPUT_SUFFIXES


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_dry_run_logs_each_bisection_under_its_own_name(tmp_path):
    """The smoke config's dry run lists the jobs the sweep counts, and its phi_c
    bisections (directory outputs .../mu<mu>) log to .../mu<mu>.log: one file per job,
    the names the default run's logs already have."""
    proc = snakemake(
        ["reproduce-paper", "-n", "-p", "--cores", "2", "--configfile", str(CONFIGS["smoke"])],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = proc.stdout + proc.stderr
    smoke = load_config(CONFIGS["smoke"])
    assert job_table(text) == cost.job_counts(smoke, pre_checkpoint=True)
    logs = set(re.findall(r"results/logs/\S*/phi_c_fine/seed\d+/mu[^/\s]+\.log", text))
    assert len(logs) == job_table(text)["phi_c_bisect"] > 1, logs  # one log per job
    assert any(ln.endswith("/mu0.1.log") for ln in logs), logs


def test_compressions_depend_only_on_the_saved_set():
    cfg = raw("config")
    cfg["figure_seeds"] = [1]  # one sample: each new grid value is one new run
    base = load_config(cfg)
    cfg2 = copy.deepcopy(cfg)
    f1 = cfg2["figures"]["fig01"]["runs"][0]
    f1["gamma0"] = [*f1["gamma0"], 5.0e-4]  # new lists: the YAML anchors stay untouched
    f3 = cfg2["figures"]["fig03"]["runs"][0]
    f3["phi"] = [*f3["phi"], 0.855]
    changed = load_config(cfg2)
    assert len(sweep.fixed_runs(changed)) == len(sweep.fixed_runs(base)) + 5 + 4
    assert sweep.compressions(changed) == sweep.compressions(base)
    for mu in (0.0, 0.01, 1.0):
        assert sweep.compression_spec(changed, mu) == sweep.compression_spec(base, mu)
    # the paths of the untouched runs do not change
    old = {sweep.run_path(base, k) for k in sweep.fixed_runs(base)}
    new = {sweep.run_path(changed, k) for k in sweep.fixed_runs(changed)}
    assert old < new and len(new - old) == 9


def test_compression_overrides_per_mu():
    cfg = load_config(CONFIGS["paper"])
    spec = sweep.compression_spec(cfg, 1.0)
    assert spec["save_range"] == (0.81, 0.855, 0.0001)
    assert spec["phi_stop"] == 0.855
    other = sweep.compression_spec(cfg, 1e-5)
    assert other["save_range"] == (0.835, 0.9, 0.0025)
    assert 0.87 in sweep.saved_phis(cfg, 1e-5)


def test_snap_and_resolve_relative_runs():
    # saved grid 0.78 ... 0.9 step 0.001, and every 1e-4 in the phi_c scan window of
    # mu = 0.01 (0.836 ... 0.85, compression.fine)
    cfg = load_config(CONFIGS["config"])
    assert sweep.snap_phi(cfg, 0.01, 0.842, 0.01) == 0.852
    assert sweep.snap_phi(cfg, 0.01, 0.842, 0.0004) == 0.8424  # a fine state
    assert sweep.snap_phi(cfg, 0.01, 0.842, 0.00004) == 0.8421  # never at or below phi_c
    assert sweep.snap_phi(cfg, 0.01, 0.849, 0.0016) == 0.851  # above the window: 1e-3
    with pytest.raises(JamshearError, match="beyond the last saved state"):
        sweep.snap_phi(cfg, 0.01, 0.89, 0.03)
    table = {(mu, s): 0.842 for mu in sweep.phi_c_mus(cfg) for s in cfg["seeds"]}
    table[(1.0, 1)] = 0.8
    runs = sweep.resolve_relative(cfg, table)
    assert runs and all(k.phi in sweep.saved_phis(cfg, k.mu) for k in runs)
    # fig09 at the default omega: phi_c + 5e-4 (a fine state), 2e-3, 0.01, 0.03
    mu1 = {k.phi for k in runs if k.mu == 1.0 and k.gamma0 == 1e-7 and k.omega == 2e-3}
    assert {0.8005, 0.802, 0.81, 0.83} <= mu1
    # the omega sweep of figs. 10-11 (omega = 1e-3 among others): phi_c + 0.003, 0.03
    sweep_w = {k.phi for k in runs if k.mu == 1.0 and k.gamma0 == 1e-7 and k.omega == 1e-3}
    assert {0.803, 0.83} <= sweep_w
    n_all = len(sweep.all_runs(cfg, table))
    assert n_all <= len(sweep.fixed_runs(cfg)) + len(sweep.relative_runs(cfg))
    counts = cost.job_counts(cfg, table)
    assert counts["shear"] == n_all


def test_missing_phi_c_error_or_skip():
    raw_cfg = raw("config")
    raw_cfg["figure_seeds"] = [1]  # one sample: the missing phi_c removes all mu = 0.1 runs
    cfg = load_config(raw_cfg)
    table = {(mu, s): 0.842 for mu in sweep.phi_c_mus(cfg) for s in cfg["seeds"]}
    table[(0.1, 1)] = math.nan
    with pytest.raises(JamshearError, match=r"phi_c\(mu=0.1, seed=1\) is missing"):
        sweep.resolve_relative(cfg, table)
    warnings = []
    runs = sweep.resolve_relative(cfg, table, on_missing="skip", warn=warnings.append)
    assert runs and not any(k.mu == 0.1 for k in runs) and len(warnings) == 1


def test_read_phi_c_csv(tmp_path):
    p = tmp_path / "phi_c.csv"
    p.write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.842,\n0.01,2,,\n0.01,mean,0.842,0.001\n")
    t = sweep.phi_c_table(p)
    assert t[(0.01, 1)] == 0.842
    assert math.isnan(t[(0.01, 2)])
    assert len(t) == 2


def test_select_restricts_the_sweep():
    cfg = raw("config")
    cfg["select"] = {"figures": ["fig03"]}
    c = load_config(cfg)
    assert sweep.selected_figures(c) == ["fig03"]
    assert sweep.scan_runs(c) == []
    assert sweep.fixed_runs(c) == sweep.absolute_runs(c, "fig03")
    cfg["select"] = {"mu": [0.01]}
    c = load_config(cfg)
    assert {k.mu for k in sweep.fixed_runs(c)} == {0.01}


def test_estimate_and_cost():
    cfg = load_config(CONFIGS["paper"])
    per_rule = cost.cost(cfg)
    n_shear = per_rule["shear"]["jobs"]
    assert n_shear == cost.job_counts(cfg)["shear"]
    # every paper run is N = 4000 x 2 periods x 2 pi / (omega dt) steps
    assert per_rule["shear"]["particle_steps"] >= n_shear * 4000 * 2 * 2 * math.pi / (0.1 * 0.05)
    est = cost.estimate(CONFIGS["paper"], 40.0)
    assert est["total"] == pytest.approx(sum(v for k, v in est.items() if k != "total"))
    assert est["shear"] > 100  # paper scale: hundreds of core-hours
    assert cost.estimate(cfg, 80.0)["shear"] > 1.9 * est["shear"] * 0.99
    default = load_config(CONFIGS["config"])
    one = cost.shear_steps(default, 1e-3, 1e-4)  # below the base omega: shear.periods
    # half the base omega: one measured period lasts as long as the two at the base
    assert one == math.ceil(2 * 2 * math.pi / (1e-3 * 0.05))
    assert "core-h" in cost.format_estimate(cfg, 40.0)


def test_cost_main_prints_estimate(capsys):
    assert cli_main(["cost", str(CONFIGS["smoke"]), "--cores", "2"]) == 0
    out = capsys.readouterr().out
    assert "shear" in out and "core-h" in out
    assert cli_main(["cost", str(CONFIGS["smoke"]), "--runs"]) == 0
    assert "phi_c+" in capsys.readouterr().out


# ----------------------------------------------------------------------------- snakemake


def snakemake(args, tmp_path, timeout=300):
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        *args,
        "--snakefile",
        str(SNAKEFILE),
        "--directory",
        str(tmp_path),
    ]
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=timeout)


def job_table(text: str) -> dict[str, int]:
    """The first 'Job stats' table of a snakemake dry run."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.strip() == "Job stats:")
    out = {}
    for ln in lines[start + 3 :]:
        parts = ln.split()
        if not parts or parts[0] == "total":
            break
        out[parts[0]] = int(parts[1])
    return out


def dry_run(config_path, tmp_path, target="reproduce-paper", extra=()):
    proc = snakemake(
        [
            *([target] if target else []),
            "-n",
            "--cores",
            "2",
            "--configfile",
            str(config_path),
            *extra,
            "--quiet",
            "rules",
        ],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:] + proc.stdout[-3000:]
    return job_table(proc.stdout + proc.stderr)


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_dry_run_counts_match_sweep(tmp_path):
    # the smoke config's counts: test_dry_run_logs_each_bisection_under_its_own_name
    cfg = load_config(CONFIGS["config"])
    assert dry_run(CONFIGS["config"], tmp_path) == cost.job_counts(cfg, pre_checkpoint=True)


@pytest.mark.slow
def test_dry_run_paper_lists_every_pre_checkpoint_job(tmp_path):
    # ~15 s: Snakemake needs ~4 ms per job for the ~2000 pre-checkpoint jobs of the paper
    # config (its phi_c scans are coarse, refined after the checkpoints: phi_c.refine)
    cfg = load_config(CONFIGS["paper"])
    counts = dry_run(CONFIGS["paper"], tmp_path)
    expected = cost.job_counts(cfg, pre_checkpoint=True)
    assert counts == expected
    assert counts["shear"] == len(sweep.fixed_runs(cfg)) > 900
    assert counts["compress"] == len(sweep.compressions(cfg))


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_default_target_is_reproduce_paper_and_one_figure(tmp_path):
    cfg = load_config(CONFIGS["smoke"])
    counts = dry_run(CONFIGS["smoke"], tmp_path, target=None)
    expected = cost.job_counts(cfg, pre_checkpoint=True)
    assert counts == expected and counts["reproduce-paper"] == 1
    # one rule for the target: the former alias reproduce_paper is gone
    proc = snakemake(["reproduce_paper", "-n", "--configfile", str(CONFIGS["smoke"])], tmp_path)
    assert proc.returncode != 0
    # one figure: only that figure's rule (on the full dataset)
    fig = dry_run(CONFIGS["smoke"], tmp_path, target="fig03")
    assert "fig03" in fig and "fig04" not in fig and "report" not in fig
    assert fig["shear"] == expected["shear"]


def test_select_one_figure_from_the_command_line(tmp_path):
    proc = snakemake(
        [
            "fig03",
            "-n",
            "--cores",
            "2",
            "--configfile",
            str(CONFIGS["config"]),
            "--config",
            "select={figures: [fig03]}",
            "--quiet",
            "rules",
        ],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    counts = job_table(proc.stdout + proc.stderr)
    cfg = raw("config")
    cfg["select"] = {"figures": ["fig03"]}
    c = load_config(cfg)
    # sample 1 (a display figure): 6 phi x 4 gamma0
    assert counts["shear"] == len(sweep.absolute_runs(c, "fig03")) == 24
    assert "phi_c" not in counts and "aggregate_scan" not in counts


def test_snakemake_rejects_a_bad_config_before_any_job(tmp_path):
    cfg = raw("smoke")
    cfg["system"]["N"] = 63
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    proc = snakemake(["reproduce-paper", "-n", "--configfile", str(bad)], tmp_path)
    assert proc.returncode != 0
    err = proc.stderr.strip().splitlines()
    assert err[-1].startswith("config error: system.N: 63 is not allowed"), proc.stderr[-2000:]
    assert "Job stats" not in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_lint_is_clean(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint", "--snakefile", str(SNAKEFILE)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Congratulations, your workflow is in a good condition" in proc.stdout + proc.stderr


@pytest.mark.skipif(shutil.which("snakefmt") is None, reason="snakefmt not installed")
def test_snakefmt_is_clean():
    files = [str(SNAKEFILE), *map(str, sorted((REPO / "workflow" / "rules").glob("*.smk")))]
    proc = subprocess.run(
        ["snakefmt", "--check", *files], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_scan_config_is_valid_and_ignores_figure_edits():
    cfg = load_config(CONFIGS["config"])
    sc = load_config(scan_config(cfg))
    assert sweep.scan_runs(sc) == sweep.scan_runs(cfg)
    assert sweep.phi_c_mus(sc) == sweep.phi_c_mus(cfg)
    assert sc["analysis"] == cfg["analysis"]
    edited = raw("config")
    edited["figures"]["fig01"]["runs"][0]["gamma0"] = [1.0e-7, 1.0e-3]
    edited["figures"]["fig12"]["runs"][0]["mu"] = [0.0]
    e = load_config(edited)
    assert yaml.safe_dump(scan_config(e)) == yaml.safe_dump(scan_config(cfg))


# ----------------------------------------------------------------------------- config/README.md


def _schema() -> dict:
    with open(REPO / "workflow" / "schemas" / "config.schema.yaml") as fh:
        return yaml.safe_load(fh)


def test_config_readme_describes_every_schema_key():
    text = (REPO / "config" / "README.md").read_text()
    keys = schema_doc.schema_keys(_schema())
    assert {"N", "dphi", "phi_offset", "runtime_factor", "fig17"} <= keys  # the walk is deep
    # each key is the last part of a key path in the table, a section or a figure name
    missing = [
        k
        for k in sorted(keys)
        if not re.search(rf"[`.]{re.escape(k)}` \|", text)
        and f"## `{k}`" not in text
        and f"`{k}`:" not in text
    ]
    assert not missing, f"config/README.md lacks {missing}"


def test_config_readme_is_generated_from_the_schema():
    text = (REPO / "config" / "README.md").read_text()
    assert text == schema_doc.markdown(_schema()), (
        "config/README.md is stale: python3 -m jamshear.pipeline.schema_doc > config/README.md"
    )
    rows = {r[0]: r for r in schema_doc.rows(_schema())}
    assert rows["system.dt"][2:4] == ("tau", "0.05")
    assert rows["shear.omega"][2] == "1/tau" and "**required**" in rows["shear.omega"][4]
    assert "> 0, < 1" in rows["system.phi_init"][4]
