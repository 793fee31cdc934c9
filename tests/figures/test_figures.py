"""Figures on a small SYNTHETIC dataset (tests/synthetic_moduli.py), the FigureSpec registry,
the generated report captions (workflow/report/*.rst) and the project's figure blocks.

Figs. 1-17 are the paper's, Fig. 18 goes beyond it (App. A's open question: |G*| and the
phase angle against omega with dZ^2 marked)."""

from __future__ import annotations

import copy
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from jamshear import figures  # noqa: E402
from jamshear.figures.captions import rst_caption  # noqa: E402
from jamshear.figures.select import sel  # noqa: E402
from synthetic_moduli import CONFIG, PC_MU, make_all, omega_sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: every figure number: the paper's 1..17 and 18 beyond it
ALL = list(range(1, 19))


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return make_all(tmp_path_factory.mktemp("synthetic"))


def _texts(fig):
    out = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        out += [t.get_text() for t in ax.texts]
        for child in ax.child_axes:
            out += [t.get_text() for t in child.texts]
    return out


def _assert_image(png):
    img = mpimg.imread(png)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    flat = img.reshape(-1, img.shape[2])
    assert np.ptp(flat, axis=0).max() > 0.1  # not a single colour


def test_all_figures_written(data, tmp_path):
    for n in ALL:
        out = tmp_path / f"fig{n:02d}.png"
        figures.make_figure(n, data["ds"], data["loops"], data["analysis"], CONFIG, out)
        assert out.exists() and out.with_suffix(".pdf").exists()
        assert out.with_suffix(".pdf").read_bytes()[:4] == b"%PDF"
        _assert_image(out)
        assert not list(tmp_path.glob(".*tmp"))  # atomic writes leave nothing behind


@pytest.mark.parametrize("n", [1, 3, 4, 5, 9, 10, 11, 12, 13, 16, 18])
def test_figures_have_data_and_labels(data, n):
    fig = figures.build_figure(n, data["ds"], data["loops"], data["analysis"], CONFIG)
    texts = " ".join(_texts(fig))
    assert "no data" not in texts, texts
    ax = fig.axes[0]
    assert (ax.get_xlabel() or fig.axes[-1].get_xlabel()) and ax.get_ylabel()
    assert ax.get_legend() is not None
    assert f"Fig. {n}" in fig._suptitle.get_text()
    assert "N = 256" in texts and "periods = 2" in texts


def _guide(ax):
    """The black solid guide line of a panel (:func:`jamshear.figures.plot.power_guide`)."""
    return next(ln for ln in ax.lines if ln.get_color() == "k" and ln.get_linestyle() == "-")


def test_fig18_gstar_and_phase_with_dz2(data):
    """Fig. 18 (beyond the paper) on the synthetic Fig. 10 runs (CONFIG has no fig18 block):
    |G*| on top, the phase angle below, dZ^2 = (3.2 - 3)^2 = 0.04 marked on both."""
    fig = figures.build_figure(18, data["ds"], None, data["analysis"], CONFIG)
    top, bottom = fig.axes
    assert "beyond Otsuki & Hayakawa" in fig._suptitle.get_text()
    assert top.get_yscale() == "log" and top.get_xscale() == bottom.get_xscale() == "log"
    assert "G^*" in top.get_ylabel() and "arctan" in bottom.get_ylabel()
    assert len([h for h in top.get_legend().legend_handles if "phi" in h.get_label()]) == 3
    for ax in (top, bottom):
        dz2 = [ln.get_xdata()[0] for ln in ax.lines if ln.get_gid() == "dz2"]
        assert dz2 == pytest.approx([0.04] * 3)
    assert any(ln.get_gid() == "phase45" for ln in bottom.lines)
    # G = |G*| cos(delta): the synthetic G'' = omega against G ~ 0.05 .. 0.2
    phase = [ln for ln in bottom.lines if ln.get_gid() == "filled"]
    assert phase and all(0 <= y < 90 for ln in phase for y in ln.get_ydata())
    # one omega (0.1) above dZ^2 spans no slope: the guide goes through every point
    assert _guide(top).get_xdata().min() == pytest.approx(1e-4)
    texts = " ".join(_texts(fig))
    assert "runs of Fig. 10" in texts and "mu = 1, gamma0 = 1e-7" in texts


def test_fig18_guide_through_the_window_above_dz2():
    """On an omega sweep with dZ^2 = 0.01 the omega^(1/2) guide runs over omega > dZ^2."""
    ds = omega_sweep("sqrt", dz=0.1)
    fig10 = {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [1e-3, 1e-2]}
    cfg = figures.figure_config({"figures": {"fig10": fig10}}, 18)
    fig = figures.FIGURES[18](ds, None, figures.AnalysisData(), cfg)
    top, bottom = fig.axes
    x = _guide(top).get_xdata()
    assert x.min() == pytest.approx(10**-1.5) and x.max() == pytest.approx(1.0)
    assert [ln.get_xdata()[0] for ln in top.lines if ln.get_gid() == "dz2"] == pytest.approx(
        [0.01, 0.01]
    )
    # the phase angle reaches 45 deg (G'' = G) above dZ^2
    ys = np.concatenate([ln.get_ydata() for ln in bottom.lines if ln.get_gid() == "filled"])
    assert ys.max() == pytest.approx(45.0)


def test_weak_point_drawn_open(data):
    fig = figures.build_figure(12, data["ds"], data["loops"], data["analysis"], CONFIG)
    ax = fig.axes[0]
    opened = [ln for ln in ax.lines if ln.get_gid() == "open"]
    assert opened
    assert all(ln.get_markerfacecolor() == "none" for ln in opened)
    xs = np.concatenate([np.asarray(ln.get_xdata(), float) for ln in opened])
    assert np.any(np.isclose(xs, 1e-7))
    filled = [ln for ln in ax.lines if ln.get_gid() == "filled"]
    assert filled and all(ln.get_markerfacecolor() != "none" for ln in filled)
    assert "Open symbols" in fig._jamshear_caption
    # the same point would be filled if its noise were ignored: it is the noise rule
    assert not any(
        "Open symbols" in t
        for t in _texts(figures.build_figure(7, data["ds"], None, data["analysis"], CONFIG))
    )


def test_mu_zero_shown_on_log_axis(data):
    fig = figures.build_figure(6, data["ds"], None, data["analysis"], CONFIG)
    ax = fig.axes[0]
    assert any(ln.get_gid() == "mu0" for ln in ax.lines)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert "0" in labels
    fig17 = figures.build_figure(17, data["ds"], None, data["analysis"], CONFIG)
    assert "0" in [t.get_text() for t in fig17.axes[0].get_xticklabels()]


def test_missing_data_note(data, tmp_path, caplog):
    out = tmp_path / "fig02.png"
    with caplog.at_level("WARNING", logger="jamshear.figures"):
        figures.make_figure(2, data["ds"], tmp_path / "absent.nc", data["analysis"], CONFIG, out)
    assert out.exists() and out.with_suffix(".pdf").exists()
    _assert_image(out)
    fig = figures.build_figure(2, data["ds"], tmp_path / "absent.nc", data["analysis"], CONFIG)
    assert any("no data" in t for t in _texts(fig))
    assert any("no data" in r.getMessage() for r in caplog.records)
    # a requested mu the dataset lacks: the figure still draws the rest, and says so
    cfg = copy.deepcopy(CONFIG)
    cfg["figures"]["fig01"]["mu"] = [1e-2, 0.5]  # a flat key overrides the run blocks
    fig = figures.build_figure(1, data["ds"], None, data["analysis"], cfg)
    assert any("no data for mu = 0.5" in t for t in _texts(fig))
    # nothing at all: no dataset, no analysis dir
    for n in (1, 5, 9, 14, 16, 17, 18):
        out = tmp_path / f"empty{n:02d}.png"
        figures.make_figure(n, None, None, None, {}, out)
        assert out.exists() and out.with_suffix(".pdf").exists()


def test_config_silent_falls_back(data):
    """Without a figures: section the paper's values present in the data are used."""
    fig = figures.build_figure(1, data["ds"], None, data["analysis"], {})
    texts = " ".join(_texts(fig))
    assert "phi = 0.87" in texts
    labels = [h.get_label() for h in fig.axes[0].get_legend().legend_handles]
    assert len([lb for lb in labels if "mu" in lb]) == 5


def test_figure_config_layouts():
    fc = figures.figure_config(CONFIG, 15)
    assert fc["mu"] == [1e-6, 0.0] and fc["gamma0"] == [3e-6, 1e-6, 1e-7]
    assert fc["phi"] == [0.87] and fc["_omega_default"] == 1e-3 and fc["_seeds_default"] == [1]
    assert figures.figure_config(CONFIG, 17)["mu"] == PC_MU
    assert figures.figure_config(CONFIG, 16)["_phi_c_gamma0"] == 1e-7
    flat = figures.figure_config({"figures": {"fig01": {"phi": 0.87, "mu": [0.0]}}}, 1)
    assert flat["phi"] == 0.87 and flat["mu"] == [0.0]
    assert figures.figure_config({}, 3)["_omega_default"] is None


def test_registry_covers_every_figure():
    """Every figure 1..18 has one drawer: a FigureSpec or a special function, not both."""
    assert sorted(figures.FIGURES) == ALL
    assert not set(figures.SPECS) & set(figures.SPECIAL)
    assert set(figures.SPECS) | set(figures.SPECIAL) == set(ALL)
    assert sorted(figures.CAPTIONS) == sorted(figures.TITLES) == ALL
    from jamshear.pipeline.sweep import FIGURES

    assert FIGURES == tuple(f"fig{n:02d}" for n in ALL)
    for n, spec in figures.SPECS.items():
        assert spec.num == n and spec.caption == figures.CAPTIONS[n]
        assert spec.fixed and spec.x not in spec.fixed and spec.group not in spec.fixed


def test_sel_missing_coordinate_matches_nothing(data):
    """The figures' selection: a constrained coordinate the data lack gives no rows."""
    import xarray as xr

    ds = xr.open_dataset(data["ds"], engine="h5netcdf").load()
    n = ds.sizes["run"]
    assert sel(ds, mu=None).sizes["run"] == n
    assert sel(ds, no_such_coordinate=1.0).sizes["run"] == 0
    assert sel(ds, no_such_coordinate=None).sizes["run"] == n
    assert sel(None, mu=0.1) is None
    # 0.01 written as 0.1 * 0.1 (round-off 1.7e-18) selects the same runs as 0.01
    assert sel(ds, mu=0.1 * 0.1).sizes["run"] == sel(ds, mu=0.01).sizes["run"] > 0


def test_report_captions_up_to_date():
    """workflow/report/figNN.rst are generated from CAPTIONS (`jamshear captions`)."""
    for n in ALL:
        path = ROOT / "workflow" / "report" / f"fig{n:02d}.rst"
        assert path.exists(), f"{path} missing: run `jamshear captions --out workflow/report`"
        assert path.read_text() == rst_caption(n), (
            f"{path} is stale: run `jamshear captions --out workflow/report`"
        )


def test_captions_cli_writes_every_figure(tmp_path):
    """`jamshear captions --out DIR` writes the 18 captions the workflow's report uses."""
    from jamshear.cli import main

    assert main(["captions", "--out", str(tmp_path)]) == 0
    written = sorted(p.name for p in tmp_path.glob("fig*.rst"))
    assert written == [f"fig{n:02d}.rst" for n in ALL]
    assert (tmp_path / "fig13.rst").read_text() == (
        ROOT / "workflow" / "report" / "fig13.rst"
    ).read_text()


#: the keys a figure block may hold (workflow/schemas/config.schema.yaml, $defs/figure),
#: and the physical range of every parameter value a figure selects by
FIGURE_KEYS = {"description", "runs", "phi_c_mu", "seeds", "loops"}
RANGES = {
    "mu": (0.0, 1.0),  # friction coefficient; the paper's largest is 1
    "phi": (0.75, 0.95),  # above phi_init, below the crystal
    "phi_offset": (1e-6, 0.1),  # phi - phi_c > 0: the jammed side
    "gamma0": (1e-9, 1.0),  # strain amplitude
    "omega": (1e-6, 0.1),  # omega tau <= 0.1 (App. A's largest)
}


@pytest.mark.parametrize("name", ["config.yaml", "smoke.yaml", "paper.yaml"])
def test_project_config_figure_blocks(name):
    """Each project config validates, names only known figure keys, and every value a
    figure selects by is in its physical range (seeds: among the config's samples)."""
    import yaml

    from jamshear.pipeline.config import load_config

    path = ROOT / "config" / name
    cfg = load_config(
        yaml.safe_load(path.read_text()),
        schema=str(ROOT / "workflow" / "schemas" / "config.schema.yaml"),
    )
    blocks = cfg["figures"]
    assert set(blocks) <= {f"fig{n:02d}" for n in ALL}, sorted(blocks)
    for n in ALL:
        raw = blocks.get(f"fig{n:02d}") or {}
        assert set(raw) <= FIGURE_KEYS, (name, n, sorted(set(raw) - FIGURE_KEYS))
        fc = figures.figure_config(cfg, n)
        for key, (lo, hi) in RANGES.items():
            for v in fc.get(key) or []:
                assert lo <= float(v) <= hi, (name, n, key, v)
        for s in fc.get("seeds") or []:
            assert s in cfg["seeds"], (name, n, "seeds", s)
        if raw.get("runs"):
            # a figure with runs of its own selects a non-empty set of each of them
            assert fc.get("gamma0"), (name, n)
            assert fc.get("phi") or fc.get("phi_offset"), (name, n)


def test_snapped_offset_runs_are_found_again():
    # a phi_offset run's phi is the saved state nearest phi_c + offset: off the 1e-4
    # states of the phi_c windows that is up to half the 1e-3 step away (phi_c(mu = 1)
    # + 0.03 -> phi - phi_c = 0.0305 in the default run); exact matching dropped those
    # runs from Figs. 5, 10, 11 and the App. A claims
    from jamshear.analysis.offsets import offset_match, offset_match_any
    from jamshear.figures.derived import offset_tolerance
    from jamshear.figures.inputs import figure_config
    from jamshear.pipeline.config import load_config
    from jamshear.pipeline.sweep import snap_phi, snap_tolerance

    cfg = load_config(Path(__file__).parents[2] / "config" / "config.yaml")
    assert snap_tolerance(cfg, 1.0) == pytest.approx(5e-4, rel=1e-9)
    for pc in (0.81184, 0.8105, 0.80848):
        for off in (5e-4, 3e-3, 3e-2):
            assert abs(snap_phi(cfg, 1.0, pc, off) - pc - off) <= snap_tolerance(cfg, 1.0) + 1e-12
    assert offset_tolerance(figure_config(cfg, 10), 1.0) == snap_tolerance(cfg, 1.0)
    assert offset_tolerance({}, 1.0) == 0.0  # no loaded config: exact matches only
    # two seeds; seed 1 also has phi_c scan states 1e-4 apart near +5e-4
    o = np.array([0.0305, 0.0305, 0.0299, 0.0004, 0.0005, 0.0006, 0.0298, 0.0005])
    seed = np.array([1, 1, 1, 1, 1, 1, 2, 2])
    np.testing.assert_array_equal(
        offset_match(o, 0.03, seed, 5e-4), [0, 0, 1, 0, 0, 0, 1, 0]
    )  # per seed the nearest (0.0299, 0.0298), never all within the tolerance
    np.testing.assert_array_equal(offset_match(o, 5e-4, seed, 5e-4), [0, 0, 0, 0, 1, 0, 0, 1])
    assert not offset_match(o, 0.03).any()  # exact: none
    assert not offset_match(o, 0.1, seed, 5e-4).any()  # nothing within the tolerance
    np.testing.assert_array_equal(  # a figure's phi_offset list: the union
        offset_match_any(o, [5e-4, 0.03], seed, 5e-4), [0, 0, 1, 0, 1, 0, 1, 1]
    )


def test_error_bars_are_the_sample_interval_where_there_is_one():
    # Figs. 6, 8, 14 draw what the report judges: the interval over samples (here
    # [-0.29, 0.25] around -0.023), not the noise-propagated stderr (0.05)
    from jamshear.figures.select import val

    block = {"value": -0.023, "stderr": 0.05, "interval": {"low": -0.294, "high": 0.249}}
    assert val(block) == pytest.approx((-0.023, 0.272))
    assert val({"value": 0.3, "stderr": 0.01, "interval": None}) == (0.3, 0.01)
    assert val(0.5)[0] == 0.5 and np.isnan(val(None)[1])
