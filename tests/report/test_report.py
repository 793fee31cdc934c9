"""The reproduction report on a small SYNTHETIC dataset (tests/synthetic_moduli.py)."""

from __future__ import annotations

import pytest

from jamshear import figures, report
from synthetic_moduli import CONFIG, make_all, make_analysis, paper_like_exponents


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return make_all(tmp_path_factory.mktemp("synthetic"))


def _claim(cl, key):
    return next(c for c in cl if c.key == key)


def test_report_holds_and_fails(data, tmp_path):
    out = tmp_path / "report.md"
    figdir = tmp_path / "figs"
    figures.make_figure(1, data["ds"], None, data["analysis"], CONFIG, figdir / "fig01.png")
    report.write_report(
        data["ds"], data["analysis"], CONFIG, out, figures_dir=figdir, extra={"wall_time_s": 7200.0}
    )
    text = out.read_text()
    for key in (
        "abstract_discontinuous",
        "abstract_continuous",
        "eq16",
        "abstract_nonlinear",
        "scaling_b1",
        "scaling_b2",
        "scaling_c",
        "scaling_A0",
        "scaling_A1",
        "eq23_a",
        "fig14_crossing_0.845",
        "fig14_crossing_0.87",
        "appA_G_omega",
        "appA_loss_slope",
        "eq22",
        "appD_phi_c",
    ):
        assert f"### `{key}`" in text, key
    for section in (
        "## Summary",
        "## Differences from the paper",
        "## Configuration",
        "## Provenance",
        "## Figures",
        "## Runs",
    ):
        assert section in text
    assert "synthetic0000" in text and "runs in the dataset" in text
    assert "2.00 h" in text and "(figs/fig01.png)" in text
    cl = report.claims(data["ds"], data["analysis"], CONFIG)
    for key in (
        "scaling_b1",
        "scaling_b2",
        "eq23_a",
        "fig14_crossing_0.845",
        "abstract_discontinuous",
        "eq16",
        "appA_G_omega",
        "appA_loss_slope",
        "abstract_continuous",
        "appD_phi_c",
        "eq22",
    ):
        assert _claim(cl, key).verdict == "holds", (key, _claim(cl, key))

    # a case built to fail: b1 far off, a far off, no sign change of Q_peak at 0.845
    bad = paper_like_exponents(
        scaling={
            "b1": {"value": 2.0, "stderr": 0.01},
            "b2": {"value": 0.9, "stderr": 0.01},
            "paper": {"b1": {"value": 1.0, "stderr": 0.02}},
        },
        a={"overall": {"value": 1.5, "stderr": 0.05}, "per_mu": {}},
        Q_peak={"0.845": {"0.001": {"value": 0.3}, "0.01": {"value": 0.2}}},
        crossing_mu={"0.845": {"value": None}},
        G0={"0.01": {"value": 0.001, "stderr": 0.01}},
    )
    an_bad = make_analysis(tmp_path / "bad", bad)
    cl = report.claims(data["ds"], an_bad, CONFIG)
    assert _claim(cl, "scaling_b1").verdict == "does not hold"
    assert _claim(cl, "scaling_b2").verdict == "holds"
    assert _claim(cl, "scaling_c").verdict.startswith("not tested")
    assert _claim(cl, "eq23_a").verdict == "does not hold"
    assert _claim(cl, "fig14_crossing_0.845").verdict == "does not hold"
    assert _claim(cl, "fig14_crossing_0.87").verdict.startswith("not tested")
    assert _claim(cl, "abstract_discontinuous").verdict == "does not hold"
    out2 = tmp_path / "report_bad.md"
    report.write_report(data["ds"], an_bad, CONFIG, out2)
    diff = out2.read_text().split("## Differences from the paper")[1].split("## Runs")[0]
    assert "scaling_b1" in diff and "eq23_a" in diff


def test_compare_value():
    assert report.compare_value(1.03, 0.02, 1.0, 0.02)[0] == "holds"
    assert report.compare_value(1.2, 0.02, 1.0, 0.02)[0] == "does not hold"
    assert report.compare_value(float("nan"), 0.1, 1.0, 0.02)[0].startswith("not tested")


def test_report_without_data(tmp_path):
    out = tmp_path / "r.md"
    report.write_report(None, None, {}, out)
    text = out.read_text()
    assert text.count("not tested") >= 10


def test_unconstrained_fit_is_not_a_match():
    """A fitted value with an error larger than itself agrees with anything: not tested."""
    from jamshear.report import compare_value

    verdict, _ = compare_value(7.68, 3.6e5, 1.0, 0.02)
    assert verdict.startswith("not tested")
    assert compare_value(1.01, 0.01, 1.0, 0.02)[0] == "holds"
    assert compare_value(1.5, 0.01, 1.0, 0.02)[0] == "does not hold"
