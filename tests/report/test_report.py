"""The reproduction report on a small SYNTHETIC dataset (tests/synthetic_moduli.py).

``paper_like_exponents`` is in today's exponents.json format (values and fit stderrs, no
``interval`` blocks): the report must render, and no exponent may "hold" on a fit
stderr alone.
"""

from __future__ import annotations

import pytest

from jamshear import figures, report
from jamshear.report.render import summary_line
from synthetic_moduli import CONFIG, make_all

KEYS = (
    "eq16",
    "fig1_narrowing",
    "nonlinear_merge",
    "discontinuity",
    "continuous_onset",
    "scaling_b1",
    "scaling_b2",
    "scaling_c",
    "collapse_one_F",
    "eq23_a",
    "eq22",
    "fig14_crossing_0.845",
    "fig14_crossing_0.87",
    "appD_phi_c",
    "appA_G_omega",
    "appA_loss_slope",
    "appA_gstar_sqrt",
)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return make_all(tmp_path_factory.mktemp("synthetic"))


def _claim(cl, key):
    return next(c for c in cl if c.key == key)


def test_report_renders_from_todays_format(data, tmp_path):
    out = tmp_path / "report.md"
    figdir = tmp_path / "figs"
    figures.make_figure(1, data["ds"], None, data["analysis"], CONFIG, figdir / "fig01.png")
    report.write_report(
        data["ds"], data["analysis"], CONFIG, out, figures_dir=figdir, extra={"wall_time_s": 7200.0}
    )
    text = out.read_text()
    for key in KEYS:
        assert f"### `{key}`" in text, key
    assert "scaling_A0" not in text and "scaling_A1" not in text
    for section in (
        "**Verdict rule.**",
        "| quantity | tolerance | source |",
        "## Summary",
        "| claim | paper | ours (interval, n_samples) | criterion | verdict |",
        "## What would decide the inconclusive ones",
        "## Differences from the paper",
        "## Configuration",
        "## Provenance",
        "## Figures",
        "## Runs",
    ):
        assert section in text, section
    # the table: one row per claim, five cells each
    rows = [
        ln for ln in text.split("## Summary")[1].split("##")[0].splitlines() if ln.startswith("| `")
    ]
    assert len(rows) == len(KEYS)
    assert all(r.replace("\\|", "").count("|") == 6 for r in rows)
    assert "synthetic0000" in text and "2.00 h" in text and "(figs/fig01.png)" in text

    cl = report.claims(data["ds"], data["analysis"], CONFIG)
    assert [c.key for c in cl] == list(KEYS)
    # fit stderrs only and one figure seed: nothing from exponents.json holds
    for key in ("scaling_b1", "scaling_b2", "scaling_c", "eq23_a", "fig14_crossing_0.87"):
        assert _claim(cl, key).verdict in (report.INCONCLUSIVE,) or _claim(
            cl, key
        ).verdict.startswith("not tested"), (key, _claim(cl, key).verdict)
    b1 = _claim(cl, "scaling_b1")
    assert b1.verdict == report.INCONCLUSIVE and "over >= 2 samples" in b1.decide
    # the synthetic eq22 has 3 mu: one degree of freedom too few
    assert _claim(cl, "eq22").verdict.startswith("not tested")
    # the synthetic phi_c scan (mu = 0.01) has two seeds with a jump of G from 0 to ~0.2;
    # mu = 1e-5 has runs on both sides of phi_c for one seed only: undecided
    disc = _claim(cl, "discontinuity")
    assert "mu = 0.01: 2 of 2 tested samples jump" in disc.ours, disc.ours
    assert disc.verdict == report.INCONCLUSIVE and "mu = 1e-5: needs >= 2 samples" in disc.decide
    # the synthetic Fig. 10 runs (the Fig. 18 set: CONFIG has no fig18 block) have
    # Z = 3.2, dZ^2 = 0.04: one omega (0.1) above it, too few for Tighe's slope
    gstar = _claim(cl, "appA_gstar_sqrt")
    assert gstar.verdict.startswith("not tested (fewer than 2 omegas"), gstar.verdict
    assert "dZ^2 = 0.04, largest omega = 0.1" in gstar.verdict
    # every inconclusive claim says what would decide it
    for c in cl:
        if c.verdict == report.INCONCLUSIVE:
            assert c.decide and f"- `{c.key}`: " in text, c.key
    line = summary_line(cl)
    assert line in text and line.startswith(f"Claims: {len(KEYS)}; holds: ")
    n = sum(int(p.split(": ")[-1]) for p in line[:-1].split("; ")[1].split(", "))
    assert n == len(KEYS)


def test_report_without_data(tmp_path):
    out = tmp_path / "r.md"
    report.write_report(None, None, {}, out)
    text = out.read_text()
    assert (
        f"holds: 0, does not hold: 0, inconclusive at this resolution: 0, not tested: {len(KEYS)}."
        in text
    )


def test_the_beyond_summary_adds_its_section(data, tmp_path):
    """With `jamshear beyond`'s summary (here: no study run yet) the report has the
    section "Beyond the paper" after the differences from the paper, one line per
    study, linked to the page; without it, no such section."""
    import json
    from pathlib import Path

    from jamshear.report import beyond

    repo = Path(__file__).resolve().parents[2]
    s = beyond.build_summary(beyond.study_configs(repo), tmp_path)
    s["doc"] = str(tmp_path / "docs" / "beyond.md")
    js = tmp_path / "summary.json"
    js.write_text(json.dumps(s))
    out = tmp_path / "out" / "report.md"
    report.write_report(data["ds"], data["analysis"], CONFIG, out, beyond=js)
    text = out.read_text()
    sec = text.split("## Beyond the paper")[1].split("## Runs")[0]
    assert text.index("## Differences from the paper") < text.index("## Beyond the paper")
    assert "[details](../docs/beyond.md)" in sec
    assert sec.count("not yet run") == 3, sec  # two contact laws, the omega sweep
    report.write_report(data["ds"], data["analysis"], CONFIG, out)
    assert "## Beyond the paper" not in out.read_text()
