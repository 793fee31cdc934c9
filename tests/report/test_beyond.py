"""The studies beyond the paper (issue 19; jamshear.report.beyond): the Sec. V
prediction of b2 for each contact law, its verdict by the paper's rule, the summary of
finished and unfinished studies, docs/beyond.md, the report's section and the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from jamshear.pipeline.config import load_config
from jamshear.pipeline.paths import paths
from jamshear.report import beyond
from jamshear.report.verdict import EXPONENT_TOL, FAILS, HOLDS, INCONCLUSIVE

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("normal", "tangential", "b2"),
    [("hooke", "constant", 1.0), ("hertz", "constant", 1.5), ("hertz", "mindlin", 1.0),
     ("hooke", "mindlin", 0.5)],
)  # fmt: skip
def test_predicted_b2_is_alpha_minus_beta(normal, tangential, b2):
    """delta_c = mu F_n / k_t, F_n ~ dphi^alpha, k_t ~ dphi^beta: the paper's model gives
    its b2 = 1 argument, hertz + constant the conjecture 3/2, Mindlin's k_t ~ sqrt(xi)
    takes 1/2 off."""
    assert beyond.predicted_b2(normal, tangential) == b2


def _block(v: float, lo: float, hi: float, n: int = 2) -> dict:
    return {"value": v, "stderr": 0.01, "interval": {"low": lo, "high": hi, "n_samples": n}}


def _exps(e1: dict, mf: dict) -> dict:
    """A minimal exponents.json: both estimates of b1, b2, c, a and phi_c per mu."""
    return {
        "scaling": {"b1": _block(0.8, 0.78, 0.82), "b2": e1, "c": _block(0.7, 0.68, 0.72)},
        "scaling_model_free": {"b1": _block(0.85, 0.8, 0.9), "b2": mf, "c": _block(0.75, 0.7, 0.8)},
        "a": {"overall": _block(0.5, 0.45, 0.55), "per_mu": {"0.01": _block(0.5, 0.4, 0.6)}},
        "G0": {"0.01": _block(0.02, 0.018, 0.022)},
        "phi_c": {"0.01": _block(0.8431, 0.8428, 0.8434)},
    }  # fmt: skip


def test_b2_verdicts_follow_the_rule_of_the_papers_claims():
    """Both estimates inside prediction +- EXPONENT_TOL: holds; both outside: does not
    hold; one straddling the band's edge: inconclusive, with the half-width that would
    decide; the two estimates disagreeing (one in, one out): inconclusive."""
    tol = EXPONENT_TOL
    inside = _block(1.5, 1.5 - tol / 2, 1.5 + tol / 2)
    outside = _block(1.0, 0.95, 1.05)
    straddle = _block(1.5 + 1.5 * tol, 1.5, 1.5 + 3 * tol)
    assert beyond.judge_b2(_exps(inside, inside), 1.5)[0].verdict == HOLDS
    assert beyond.judge_b2(_exps(outside, outside), 1.5)[0].verdict == FAILS
    out = beyond.judge_b2(_exps(inside, straddle), 1.5)[0]
    assert out.verdict == INCONCLUSIVE and "half-width" in out.decide
    assert beyond.judge_b2(_exps(inside, outside), 1.5)[0].verdict == INCONCLUSIVE
    # one sample is never decided
    one = _block(1.5, 1.49, 1.51, n=1)
    assert beyond.judge_b2(_exps(one, one), 1.5)[0].verdict == INCONCLUSIVE


def _studies() -> list:
    return beyond.study_configs(REPO)


def test_unfinished_studies_say_not_yet_run(tmp_path):
    """No results: every study 'not yet run', with its command, and no number."""
    s = beyond.build_summary(_studies(), tmp_path)
    assert [a["status"] for a in s["laws"].values()] == ["not yet run"] * 2
    assert list(s["laws"]) == ["hertz", "hertz-mindlin"]  # the conjecture first
    assert s["omega"]["status"] == "not yet run" and s["reference"] is None
    text = beyond.render_markdown(s)
    assert (
        "not yet run" in text
        and "snakemake --cores 2 --configfile config/beyond/hertz.yaml" in text
    )
    assert "[" not in text.split("## Hertzian")[1].split("## G*")[0].replace("[0", "")


def test_a_finished_arm_gets_its_numbers_and_verdict(tmp_path):
    """An arm whose exponents.json exists: its b2 rows, a, phi_c and the verdict against
    its own prediction (hertz + constant: 3/2) in the summary, the page and the report's
    section; the default's exponents.json is the reference row (prediction 1)."""
    cfg = load_config(REPO / "config/beyond/hertz.yaml")
    ex = tmp_path / paths(cfg)["exponents"]
    ex.parent.mkdir(parents=True)
    ex.write_text(json.dumps(_exps(_block(1.48, 1.47, 1.52), _block(1.51, 1.47, 1.53))))
    ref = tmp_path / "results/analysis/exponents.json"
    ref.parent.mkdir(parents=True)
    ref.write_text(json.dumps(_exps(_block(1.05, 1.0, 1.11), _block(1.02, 0.98, 1.06))))
    s = beyond.build_summary(_studies(), tmp_path, reference="results/analysis/exponents.json")
    arm = s["laws"]["hertz"]
    assert arm["status"] == "done" and arm["b2_predicted"] == 1.5 and arm["verdict"] == HOLDS
    assert arm["phi_c"]["0.01"]["value"] == pytest.approx(0.8431)
    assert s["laws"]["hertz-mindlin"]["status"] == "not yet run"
    assert s["reference"]["b2_predicted"] == 1.0 and s["reference"]["verdict"] == INCONCLUSIVE
    text = beyond.render_markdown(s)
    assert "1.48 [1.47, 1.52] (n = 2)" in text and "mu = 0.01: 0.8431" in text
    # no dataset: no collapse profile, and no table of it
    assert arm["collapse"] is None and "How well Eq. 17 collapses" not in text
    lines = "\n".join(beyond.report_lines(s, "../docs/beyond.md"))
    assert "## Beyond the paper" in lines and f"**{HOLDS}**" in lines
    assert "(../docs/beyond.md)" in lines


def test_collapse_profile_table_lists_every_candidate_b2():
    """The candidates are every alpha - beta (1/2, 1, 3/2); the table gives each held
    b2's chi^2 ratio to the best fit with the refitted b1 and c."""
    assert beyond.candidate_b2() == [0.5, 1.0, 1.5]
    held = [
        {"b2": b, "chi2_red": 0.1 * r, "ratio": r, "b1": 1.0, "c": 0.7}
        for b, r in zip(beyond.candidate_b2(), (1.48, 1.01, 1.27), strict=True)
    ]
    collapse = {"n_points": 185, "best": {"b2": 1.059, "chi2_red": 0.1}, "held": held}
    arm = {"normal": "hertz", "tangential": "constant", "b2_predicted": 1.5, "status": "done",
           "collapse": collapse}  # fmt: skip
    text = "\n".join(beyond._collapse_table({"laws": {"hertz": arm}}))
    assert "| hertz + constant (hertz) | 185 | 1.059, 0.1000 | 1.48 (1.00, 0.70) |" in text
    assert "b2 = 1.5: chi^2 ratio (b1, c)" in text and "1.27 (1.00, 0.70) |" in text


@pytest.mark.slow  # a Snakemake run of seconds: in the full suite, not the fast subset
def test_cli_writes_the_page_and_summary_and_refuses_a_plain_config(tmp_path):
    """`jamshear beyond` writes docs page + summary JSON (strict JSON, schema checked by
    the report's reader); a config that is not a study: one line, exit 2, no file."""
    out, js = tmp_path / "beyond.md", tmp_path / "summary.json"
    cmd = [sys.executable, "-m", "jamshear.cli", "beyond", "--no-archive", "--root", str(tmp_path),
           "--out", str(out), "--json", str(js)]  # fmt: skip
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_text().startswith("# Beyond the paper")
    assert beyond.read_summary(js)["schema"] == "jamshear.beyond"
    assert beyond.read_summary(js)["reference"] is None  # no default run under --root
    # --reference: another exponents.json of the paper's law (e.g. the systematics
    # baseline's) gives the reference row
    ref = tmp_path / "baseline" / "exponents.json"
    ref.parent.mkdir()
    ref.write_text(json.dumps(_exps(_block(1.05, 1.0, 1.11), _block(1.02, 0.98, 1.06))))
    r = subprocess.run([*cmd, "--reference", "baseline/exponents.json"], cwd=REPO,
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = beyond.read_summary(js)
    assert s["reference"]["exponents_json"] == "baseline/exponents.json"
    assert s["reference"]["b2_predicted"] == 1.0 and "default (reference)" in out.read_text()
    # a --reference that does not exist: one line, exit 2, no page or summary written
    out2, js2 = tmp_path / "b2.md", tmp_path / "s2.json"
    r = subprocess.run([*cmd[:-4], "--out", str(out2), "--json", str(js2), "--reference",
                        "nowhere/exponents.json"], cwd=REPO, capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "--reference nowhere/exponents.json" in r.stderr
    assert not out2.exists() and not js2.exists()
    # no --reference and no default run: the systematics baseline's exponents (the
    # default's Eq. 17 runs), here from an archive, give the row
    kept = tmp_path / "archive" / "results" / "systematics" / "baseline" / "analysis"
    kept.mkdir(parents=True)
    (kept / "exponents.json").write_text(ref.read_text())
    r = subprocess.run([*cmd[:4], "--archive", str(tmp_path / "archive"), *cmd[5:]],
                       cwd=REPO, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = beyond.read_summary(js)["reference"]
    assert s["exponents_json"] == "results/systematics/baseline/analysis/exponents.json"
    assert s["config"] == "config/systematics/baseline.yaml"
    assert "| hooke + constant (baseline (reference)) |" in out.read_text()
    # a default run under --root as well: the baseline stays the reference (the studies'
    # run set and seeds; the page must not depend on whether a default run is there)
    dflt = tmp_path / "results" / "analysis" / "exponents.json"
    dflt.parent.mkdir(parents=True)
    dflt.write_text(json.dumps(_exps(_block(0.7, 0.6, 0.8), _block(0.75, 0.7, 0.8))))
    r = subprocess.run([*cmd[:4], "--archive", str(tmp_path / "archive"), *cmd[5:]],
                       cwd=REPO, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = beyond.read_summary(js)["reference"]
    assert s["exponents_json"] == "results/systematics/baseline/analysis/exponents.json"
    assert s["exponents"]["scaling"]["b2"]["value"] == 1.05
    # no baseline anywhere: the default run's exponents
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    s = beyond.read_summary(js)["reference"]
    assert s["exponents_json"] == "results/analysis/exponents.json"
    assert s["config"] == "config/config.yaml" and s["exponents"]["scaling"]["b2"]["value"] == 0.7
    assert "| hooke + constant (default (reference)) |" in out.read_text()
    bad_out = tmp_path / "bad.md"
    r = subprocess.run(
        [*cmd[:4], "--configs", "config/config.yaml", "--root", str(tmp_path), "--out",
         str(bad_out), "--json", str(tmp_path / "bad.json")],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "not a study config" in r.stderr and not bad_out.exists()


def test_a_file_that_is_not_a_summary_is_refused(tmp_path):
    from jamshear.errors import JamshearError

    p = tmp_path / "s.json"
    p.write_text(json.dumps({"schema": "jamshear.systematics", "schema_version": 1}))
    with pytest.raises(JamshearError, match="not a jamshear.beyond summary"):
        beyond.read_summary(p)


@pytest.mark.slow
def test_docs_beyond_md_is_the_commands_output(tmp_path):
    """docs/beyond.md is what `jamshear beyond` writes from the committed archive alone
    (docs/archive, an empty --root), but for its last line (the provenance of whoever
    wrote it). Regenerate with `jamshear beyond --root <empty dir> --out docs/beyond.md`."""
    out = tmp_path / "beyond.md"
    cmd = [sys.executable, "-m", "jamshear.cli", "beyond", "--root", str(tmp_path),
           "--out", str(out), "--json", str(tmp_path / "s.json")]  # fmt: skip
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr

    def body(text: str) -> list[str]:
        return [ln for ln in text.splitlines() if not ln.startswith("Provenance: ")]

    assert body((REPO / "docs" / "beyond.md").read_text()) == body(out.read_text()), (
        "docs/beyond.md is not `jamshear beyond --root <empty dir> --out docs/beyond.md`"
    )
