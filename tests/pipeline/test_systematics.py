"""The systematics variants of issue 17 as pipeline configs (config/systematics/*.yaml).

Every variant is its base config with one axis changed (jamshear.pipeline.config merges
it over ``systematics.base``); its outputs go under results/systematics/<name>/, its
simulation files stay in the shared tree, and a run measured or started another way has
a protocol tag in its file name -- while every shipped plain config keeps its paths. The
cost model's estimate of each variant beyond the default's finished run is within the
issue's budget, and each config's dry run builds a DAG with the jobs the cost model
counts.
"""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from jamshear.cli import main as cli_main
from jamshear.cli import studies
from jamshear.errors import JamshearError
from jamshear.pipeline import cost, sweep
from jamshear.pipeline import systematics as psy
from jamshear.pipeline.config import base_config, load_config, merge_over
from jamshear.pipeline.periods import Protocol, path_protocol, protocol_tag, run_protocol

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "workflow" / "Snakefile"
VARIANTS = sorted((REPO / "config" / "systematics").glob("*.yaml"))
DEFAULT = REPO / "config" / "config.yaml"
#: issue 17: each variant within about 60 minutes on 2 cores; the paper's N = 4000 and
#: omega = 1e-4 subsets (which may run in the background) within 2.5 hours
LONG = {"N4000", "omega1e-4"}


def _load(name: str) -> dict:
    return load_config(REPO / "config" / "systematics" / f"{name}.yaml")


def test_every_variant_is_its_base_with_one_axis_changed():
    names = {p.stem for p in VARIANTS}
    assert {"baseline", "N2000", "N4000", "omega5e-4", "omega1e-4", "periods8"} <= names
    assert {"offsets", "history", "quiet_start"} <= names
    default = load_config(DEFAULT)
    for path in VARIANTS:
        cfg = load_config(path)
        sy = cfg["systematics"]
        assert sy["name"] == path.stem and sy["base"] == "config/config.yaml"
        assert base_config(cfg) == default
        # the Eq. 17 set: fig05 and fig09 only
        assert cfg["select"]["figures"] == ["fig05", "fig09"], path
        # the keys a variant leaves alone are the default's
        for key in ("compression", "cost"):
            assert cfg[key] == default[key], (path, key)
        # every variant on the samples the studies ran on (3 scanned, 2 figure samples;
        # the default has 4 of each since issue 31), all of them the default's
        assert cfg["seeds"] == [1, 2, 3] and cfg["figure_seeds"] == [1, 2], path
        assert set(cfg["seeds"]) <= set(default["seeds"])
        assert cfg["analysis"] == default["analysis"], path
        # the resolved variant (results/systematics/<name>/config.yaml) loads to itself
        assert load_config(yaml.safe_load(yaml.safe_dump(cfg))) == cfg
    base = _load("baseline")
    # the baseline is the default restricted to its Eq. 17 set: same figures, same runs
    assert base["figures"] == default["figures"] and base["shear"] == default["shear"]


def test_merge_over_replaces_lists_and_merges_mappings():
    b = {"a": {"x": 1, "y": [1, 2]}, "l": [1], "k": 3}
    o = {"a": {"y": [3]}, "l": [2, 3]}
    m = merge_over(b, o)
    assert m == {"a": {"x": 1, "y": [3]}, "l": [2, 3], "k": 3}
    assert merge_over(b, m) == m and b["a"]["y"] == [1, 2]  # idempotent, base untouched


def test_variant_costs_are_within_the_issues_budget(capsys):
    rows = psy.cost_rows(psy.variant_configs(), cores=2)
    with capsys.disabled():
        print("\n" + psy.format_costs(rows, 2))
    assert {r["name"] for r in rows} == {p.stem for p in VARIANTS}
    for r in rows:
        limit = 2.5 if r["name"] in LONG else 1.1  # "about 60 minutes"
        assert r["budget_h"] <= limit, r["name"]
        assert r["within"] and r["wall_h"] <= r["budget_h"], (r["name"], r["wall_h"])
    assert not psy.budget_check(rows)
    by = {r["name"]: r for r in rows}
    # every run of the baseline is a run of the default: it adds no run at all
    assert by["baseline"]["runs"] == 0 and by["baseline"]["wall_h"] < 0.01
    # the variants that reuse the default's phi_c add no compression nor initial state
    for name in ("omega5e-4", "periods8", "quiet_start", "offsets", "omega1e-4"):
        b = cost.beyond_base(_load(name))
        assert set(b["rules"]) & {"prepare", "compress", "phi_c_bisect"} == set(), name
        assert b["base_phi_c_core_h"] > 0
    # the ones with a particle system of their own have their own prepare ... phi_c
    for name in ("N2000", "N4000", "history"):
        b = cost.beyond_base(_load(name))
        assert {"prepare", "compress", "phi_c_bisect"} <= set(b["rules"]), name


def test_cost_commands_print_the_variants(capsys):
    two = [str(REPO / f"config/systematics/{n}.yaml") for n in ("baseline", "periods8")]
    assert cli_main(["studies", "cost", "--cores", "2", *two]) == 0
    out = capsys.readouterr().out
    assert "baseline" in out and "periods8" in out and "budget h" in out
    assert cli_main(["cost", str(REPO / "config/systematics/periods8.yaml"), "--cores", "2"]) == 0
    out = capsys.readouterr().out
    assert "systematics variant periods8" in out and "beyond its base" in out


def test_paths_of_plain_configs_are_unchanged_and_variants_get_their_own():
    default = load_config(DEFAULT)
    k = sweep.RunKey(1, 0.01, 0.8425, 1e-6, 2e-3)
    plain = sweep.run_path(default, k)
    assert plain.endswith("runs/seed1/mu0.01/phi0.8425/g1e-06_w0.002.h5")
    for name in ("config", "smoke", "paper", "paper-fast"):
        cfg = load_config(REPO / "config" / f"{name}.yaml")
        assert protocol_tag(cfg, 1e-6, cfg["shear"]["omega"]) == ""
        assert sweep.paths(cfg)["dataset"] == "results/dataset.nc"
    base = _load("baseline")
    assert sweep.run_path(base, k) == plain  # the default's file
    p8, qs = _load("periods8"), _load("quiet_start")
    assert sweep.run_path(p8, k) == plain.replace(".h5", "_p8m4.h5")
    assert sweep.run_path(qs, k) == plain.replace(".h5", "_T1e-11.h5")
    assert sweep.run_path(qs, k, "moduli").endswith("g1e-06_w0.002_T1e-11.json")
    n2 = _load("N2000")
    assert "/sim/N2000_Tth1e-08_paper/" in sweep.run_path(n2, k)
    # outputs: under results/systematics/<name>/; phi_c the default's or the variant's own
    for cfg, pc in (
        (base, "results/analysis/phi_c.csv"),
        (p8, "results/analysis/phi_c.csv"),
        (n2, "results/systematics/N2000/analysis/phi_c.csv"),
    ):
        P = sweep.paths(cfg)
        name = cfg["systematics"]["name"]
        assert P["phi_c"] == pc
        for key in ("dataset", "config", "exponents", "report"):
            assert P[key].startswith(f"results/systematics/{name}/"), key
        assert P["logs"] == "results/logs"
    # a variant with phi_c: base has no scan of its own: the default's is reused
    assert sweep.scan_runs(base) == [] and sweep.scan_runs(n2)


def test_baseline_runs_are_the_defaults_runs():
    """With any phi_c table, every run of the baseline variant is a file of the default
    run (Snakemake reuses it), and every run of periods8 is a file of its own."""
    default, base, p8 = load_config(DEFAULT), _load("baseline"), _load("periods8")
    table = {(mu, s): 0.8423 for mu in sweep.phi_c_mus(default) for s in default["seeds"]}
    mine = {sweep.run_path(base, k) for k in sweep.all_runs(base, table)}
    theirs = {sweep.run_path(default, k) for k in sweep.all_runs(default, table)}
    assert mine and mine <= theirs
    p8_runs = {sweep.run_path(p8, k) for k in sweep.all_runs(p8, table)}
    assert len(p8_runs) == len(mine) and not p8_runs & theirs


def test_protocol_round_trip():
    cfg = _load("periods8")
    p = run_protocol(cfg, 1e-6, 2e-3)
    assert p == Protocol(8, 4, None)
    assert path_protocol(load_config(DEFAULT), 1e-6, 2e-3, protocol_tag(cfg, 1e-6, 2e-3)) == p
    default = load_config(DEFAULT)
    # an untagged name: the default's periods (3; 5 at a yielding amplitude)
    assert path_protocol(default, 1e-6, 2e-3, "") == Protocol(3)
    assert path_protocol(default, 0.1, 2e-3, "") == Protocol(5)
    assert path_protocol(default, 1e-6, 2e-3, "_T1e-11") == Protocol(3, None, 1e-11)
    assert Protocol(3, None, 1e-11).shear_args() == "--T-start 1e-11"
    assert Protocol(8, 4).shear_args() == "--measure-period 4" and Protocol(3).shear_args() == ""
    with pytest.raises(ValueError):
        path_protocol(default, 1e-6, 2e-3, "_x")


def _variant(**over) -> dict:
    raw = yaml.safe_load((REPO / "config/systematics/baseline.yaml").read_text())
    raw["systematics"]["name"] = "t"
    return merge_over(raw, over)


BAD_VARIANTS = [
    ({"shear": {"omega": 5e-4}}, "shear.omega", "differs from the base"),
    ({"shear": {"periods": 8}}, "shear.periods", "set shear.measure_period too"),
    ({"system": {"dt": 0.04}}, "system", "same system block"),
    ({"system": {"N": 2000}}, "systematics.phi_c", "give phi_c: own"),
    ({"phi_c": {"seeds": [1, 2]}}, "phi_c", "differs from the base's"),
    ({"systematics": {"compare": {"bogus": 1}}}, "systematics.compare.bogus", "unknown key"),
    ({"systematics": {"base": "config/systematics/periods8.yaml"}}, "systematics.base", "itself"),
]


@pytest.mark.parametrize(("over", "key", "words"), BAD_VARIANTS, ids=[b[1] for b in BAD_VARIANTS])
def test_a_variant_that_would_share_files_inconsistently_is_rejected(over, key, words):
    with pytest.raises(JamshearError) as exc:
        load_config(_variant(**copy.deepcopy(over)))
    msg = str(exc.value)
    assert msg.startswith(f"config error: {key}:") and words in msg, msg


def test_variant_configs_needs_one_baseline():
    with pytest.raises(JamshearError, match="exactly one baseline"):
        psy.variant_configs([REPO / "config/systematics/periods8.yaml"])
    with pytest.raises(JamshearError, match="not a study config"):
        psy.variant_configs([DEFAULT])
    names = [c["systematics"]["name"] for _, c in psy.variant_configs()]
    assert names[0] == "baseline"


def test_a_config_of_another_group_is_refused_in_one_line(tmp_path: Path):
    """The studies of one group are found by one function (jamshear.pipeline.studies),
    which checks each config's group: a beyond or paper-conditions config given as a
    systematics variant is one error line naming the file and both groups, exit 2."""
    from jamshear.pipeline.studies import KINDS, group_configs

    wrong = REPO / "config/beyond/omega.yaml"
    with pytest.raises(JamshearError, match="of group 'beyond', not 'systematics'"):
        psy.variant_configs([REPO / "config/systematics/baseline.yaml", wrong])
    for group in KINDS:  # every shipped config sits in its group's folder
        for path, cfg in group_configs(group):
            assert (cfg["systematics"].get("group") or "systematics") == group, path
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "studies", "cost", str(wrong)],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "of group 'beyond', not 'systematics'" in lines[0], r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- dry runs


def _dry_run(config: Path, tmp_path: Path) -> tuple[dict[str, int], str, dict[str, str]]:
    """A fresh dry run: its job table, its whole output, and each job's shell command by
    its first output (paths relative to the working directory)."""
    cmd = [
        sys.executable, "-m", "snakemake", "-n", "-p", "--cores", "2", "--configfile",
        str(config), "--snakefile", str(SNAKEFILE), "--directory", str(tmp_path),
    ]  # fmt: skip
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:] + proc.stdout[-3000:]
    text = proc.stdout + proc.stderr
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.strip() == "Job stats:")
    jobs = {}
    for ln in lines[start + 3 :]:
        parts = ln.split()
        if not parts or parts[0] == "total":
            break
        jobs[parts[0]] = int(parts[1])
    cmds, cur = {}, None
    for ln in proc.stdout.splitlines():
        m = re.match(r"\s+output: (.*)", ln)
        if m:
            cur = m.group(1).split(", ")[0]
        elif cur and "jamshear " in ln:
            cmds[cur] = ln.strip().replace(str(tmp_path), "")
            cur = None
    return jobs, text, cmds


@pytest.fixture(scope="module")
def default_commands(tmp_path_factory) -> dict[str, str]:
    return _dry_run(DEFAULT, tmp_path_factory.mktemp("default"))[2]


def _same_commands(name: str, tmp_path: Path, default: dict[str, str]) -> None:
    """The variant's DAG is the default's wherever they write the same file: the same
    command (so the same params), and the default's jobs are those the cost model counts."""
    jobs, _, cmds = _dry_run(REPO / "config/systematics" / f"{name}.yaml", tmp_path)
    assert jobs == cost.job_counts(_load(name), pre_checkpoint=True)
    common = set(cmds) & set(default)
    assert common, name
    differ = sorted(k for k in common if cmds[k] != default[k])
    assert not differ, (name, differ[:3])


def test_dry_run_of_a_tagged_variant_runs_the_defaults_phi_c(tmp_path):
    """A fresh periods8 DAG, before the checkpoint, holds the default's phi_c half with
    the default's files: its scan runs (untagged, aggregate_scan's inputs), config_scan
    and phi_c.csv, so a finished default run is reused; its own runs (all at phi_c +
    offset, tagged) come after the checkpoint. The jobs are those the cost model counts."""
    jobs, text, _ = _dry_run(REPO / "config/systematics/periods8.yaml", tmp_path)
    assert jobs == cost.job_counts(_load("periods8"), pre_checkpoint=True)
    assert "rule aggregate_scan:" in text and "_p8m4" not in text
    assert "results/config_scan.yaml" in text and "results/analysis/phi_c.csv" in text
    assert "results/systematics/periods8/dataset.nc" in text


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_a_variant_that_changes_the_figures_keeps_the_defaults_commands(tmp_path, default_commands):
    """omega1e-4 asks phi_c for two mu only; the default's scan (in its DAG) compresses
    mu = 1e-3 with the default's fine window all the same: every file the two DAGs share
    has the same command, so a finished default run is reused, not redone."""
    _same_commands("omega1e-4", tmp_path, default_commands)


SHARED = sorted(
    p.stem for p in VARIANTS if p.stem not in ("omega1e-4", "N2000", "N4000", "history")
)


@pytest.mark.slow
@pytest.mark.parametrize("name", SHARED)
def test_every_shared_tree_variant_keeps_the_defaults_commands(name, tmp_path, default_commands):
    _same_commands(name, tmp_path, default_commands)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["N2000", "N4000", "history"])
def test_dry_run_of_a_variant_with_its_own_system(name, tmp_path):
    """Another N or history: its own tree, prepare, compressions and phi_c; the DAG
    the cost model counts."""
    jobs, text, _ = _dry_run(REPO / "config/systematics" / f"{name}.yaml", tmp_path)
    assert jobs == cost.job_counts(_load(name), pre_checkpoint=True)
    assert f"results/systematics/{name}/analysis/phi_c.csv" in text
    assert "N1000_Tth1e-08_paper/" not in text


# ------------------------------------------------------- the studies beyond the paper

#: issue 19's contact-law arms and omega sweep (config/beyond/, results/beyond/<name>/)
BEYOND = sorted((REPO / "config" / "beyond").glob("*.yaml"))


@pytest.mark.parametrize("path", BEYOND, ids=[p.stem for p in BEYOND])
def test_beyond_studies_write_under_results_beyond(path):
    """Each study is a variant of the default in the group beyond: its outputs (and its
    own phi_c, for another law) under results/beyond/<name>/, never the default's."""
    cfg = load_config(path)
    sy = cfg["systematics"]
    assert sy["group"] == "beyond" and sy["base"] == "config/config.yaml"
    p = sweep.paths(cfg)
    assert p["dataset"] == f"results/beyond/{sy['name']}/dataset.nc"
    if sy["axis"] == "law":
        assert sy["phi_c"] == "own" and p["phi_c"].startswith(f"results/beyond/{sy['name']}/")
        assert sweep.system_tag(cfg) != sweep.system_tag(load_config(DEFAULT))


def test_beyond_law_arms_are_laid_out_around_their_predicted_crossover():
    """The Eq. 17 window of each arm uses its own predicted b2 (x = gamma0 / (mu
    dphi^b2), jamshear.report.beyond.predicted_b2): 3/2 for hertz + constant, 1 for
    hertz + mindlin; the linear anchors are below x = 0.1 at every (mu, dphi) of every
    windowed block."""
    from jamshear.report.beyond import predicted_b2

    arms = [load_config(p) for p in BEYOND if load_config(p)["systematics"]["axis"] == "law"]
    assert {(c["system"]["normal"], c["system"]["tangential"]) for c in arms} == {
        ("hertz", "constant"),
        ("hertz", "mindlin"),
    }
    for cfg in arms:
        b2 = predicted_b2(cfg["system"]["normal"], cfg["system"]["tangential"])
        blocks = [b for b in cfg["figures"]["fig05"]["runs"] if "x_window" in b]
        assert blocks
        g_lin = cfg["analysis"]["glin_max_gamma0"]
        for block in blocks:
            assert block["x_window"]["b2"] == b2
            for mu in block["mu"]:
                for off in block["phi_offset"]:
                    assert g_lin / (mu * off**b2) < 0.1, (mu, off)


def test_beyond_law_arms_measure_above_the_hertzian_noise_floor():
    """Next to phi_c a Hertzian packing at T_th = 1e-8 has a stress noise of 1e2-1e4
    times G gamma0 at gamma0 = 1e-9 (the first version of these configs, whose phi_c
    scan found nothing): every run starts quiet (T < 1e-11), no amplitude is below
    5e-8, and phi_c uses the paper's App. D amplitude."""
    from jamshear.paper import PHI_C_GAMMA0

    for p in BEYOND:
        cfg = load_config(p)
        if cfg["systematics"]["axis"] != "law":
            continue
        assert cfg["shear"]["T_start"] <= 1e-11
        assert cfg["phi_c"]["gamma0"] == PHI_C_GAMMA0
        amplitudes = [
            g
            for fig in ("fig05", "fig09")
            for b in cfg["figures"][fig]["runs"]
            for g in b["gamma0"]
        ]
        assert min(amplitudes) >= 5e-8 and cfg["analysis"]["glin_max_gamma0"] >= 5e-8


def test_both_law_arms_together_fit_90_minutes_on_2_cores():
    """Issue 19: the default cost of both arms within 90 min on 2 cores (cost model at
    each arm's own ns per particle-step, perfect packing, relative runs unresolved)."""
    arms = [load_config(p) for p in BEYOND if load_config(p)["systematics"]["axis"] == "law"]
    hours = [cost.beyond_base(c)["core_h"] / 2 for c in arms]
    assert all(h <= c["systematics"]["budget_h"] for h, c in zip(hours, arms, strict=True))
    assert sum(hours) <= 1.5, hours  # 90 minutes


@pytest.mark.slow
def test_dry_run_of_the_hertz_arm(tmp_path):
    """Its own tree (the _hertz law tag), prepare, compressions and phi_c; the DAG the
    cost model counts; nothing written into the default's tree."""
    path = REPO / "config" / "beyond" / "hertz.yaml"
    jobs, text, cmds = _dry_run(path, tmp_path)
    assert jobs == cost.job_counts(load_config(path), pre_checkpoint=True)
    assert "results/beyond/hertz/analysis/phi_c.csv" in text
    assert "N1000_Tth1e-08_paper/" not in text and "N1000_Tth1e-08_paper_hertz/" in text
    assert any("--normal hertz" in c for c in cmds.values())


def test_driver_keeps_a_finished_variants_wall_time(tmp_path, monkeypatch):
    # `run NAME` also runs the baseline first; once the baseline has finished that call
    # has nothing to do, and its few seconds must not overwrite the baseline's measured
    # wall clock -- while a variant with work to do is run and timed.
    path, cfg = next((p, c) for p, c in psy.variant_configs() if p.stem == "baseline")
    wall = tmp_path / "results" / "systematics" / "baseline" / psy.WALL_TIME_FILE
    wall.parent.mkdir(parents=True)
    wall.write_text('{"wall_s": 1286.0}\n', encoding="utf-8")
    calls: list[list[str]] = []
    nothing = "Building DAG of jobs...\nNothing to be done (all requested files are present)."

    def fake_run(cmd, **kw):
        calls.append(["dry", *cmd])
        return subprocess.CompletedProcess(cmd, 0, stdout="", stderr=state["dry"])

    def fake_call(cmd, **kw):
        calls.append(["real", *cmd])
        return 0

    state = {"dry": nothing}
    monkeypatch.setattr(studies.subprocess, "run", fake_run)
    monkeypatch.setattr(studies.subprocess, "call", fake_call)
    assert studies.run_variant(path, cfg, 2, [], tmp_path) == 0
    assert [c[0] for c in calls] == ["dry"] and "--dry-run" in calls[0]
    assert '"wall_s": 1286.0' in wall.read_text(encoding="utf-8")
    # work to do: the real call runs and its wall clock replaces the old one
    state["dry"] = "Job stats:\nshear 3\n"
    calls.clear()
    assert studies.run_variant(path, cfg, 2, [], tmp_path) == 0
    assert [c[0] for c in calls] == ["dry", "real"]
    assert "1286.0" not in wall.read_text(encoding="utf-8")


def test_compare_restricts_both_sides_and_the_whole_set_drops_it():
    """systematics.compare is the subset the shift is taken on, for the variant as for
    the baseline; ``own_compare=False`` gives the variant's whole set (N4000: the paper's
    offsets 1e-4, 2e-4 are in it, not in the compared subset)."""
    cfg, base = _load("N4000"), _load("baseline")
    cmp = cfg["systematics"]["compare"]
    assert psy._settings(cfg)["scaling_dphi_min"] == cmp["scaling_dphi_min"]
    assert psy._settings(base, cmp)["scaling_mu"] == cmp["scaling_mu"]
    assert psy._settings(base)["scaling_mu"] == [0.001, 0.01, 0.1]
    assert psy._settings(cfg, own_compare=False)["scaling_dphi_min"] is None
