"""Figures and report on a small SYNTHETIC dataset.

The numbers below are made up (a smooth caricature of the paper's scaling law) only
to exercise the drawing and report code; they are not simulation results.
"""

from __future__ import annotations

import copy
import json
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from jamshear import figures, report  # noqa: E402

GAMMAS = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1]
NOISE = 1e-5

PC_MU = [0.0, 0.01, 0.1, 1.0]
# the layout of config/config.yaml (workflow/schemas/config.schema.yaml)
CONFIG = {
    "system": {"N": 256, "T_th": 1e-8, "dt": 0.05, "phi_init": 0.75, "history": "paper"},
    "seeds": [1, 2],
    "figure_seeds": [1],
    "compression": {"dphi": 1e-3},
    "shear": {"omega": 1e-3, "periods": 2},
    "phi_c": {"gamma0": 1e-7, "omega": None},
    "analysis": {"glin_max_gamma0": 1e-6},
    "figures": {
        "fig01": {"runs": [{"mu": [1e-2, 1e-3, 1e-4, 1e-5, 0.0], "phi": [0.87], "gamma0": GAMMAS}]},
        "fig02": {
            "loops": True,
            "runs": [{"mu": [1e-4, 1e-5, 1e-6, 0.0], "phi": [0.87], "gamma0": [1e-6]}],
        },
        "fig03": {
            "runs": [
                {
                    "mu": [1e-2],
                    "phi": [0.835, 0.841, 0.844, 0.85, 0.86, 0.87],
                    "gamma0": [1e-6, 1e-5, 1e-4, 1e-3],
                }
            ]
        },
        "fig04": {
            "runs": [
                {"mu": [1e-5], "phi": [0.835, 0.841, 0.844, 0.85, 0.86, 0.87], "gamma0": GAMMAS}
            ]
        },
        "fig05": {
            "runs": [
                {
                    "mu": [0.01, 0.1, 1.0],
                    "phi_offset": [1e-4, 1e-3, 1e-2, 3e-2],
                    "gamma0": [1e-6, 1e-5, 1e-4],
                }
            ]
        },
        "fig06": {"phi_c_mu": PC_MU},
        "fig07": {"phi_c_mu": [0.01, 0.1, 1.0]},
        "fig08": {"phi_c_mu": PC_MU},
        "fig09": {"runs": [{"mu": [0.01, 0.1, 1.0], "phi_offset": [1e-3, 1e-2], "gamma0": [1e-7]}]},
        "fig10": {
            "runs": [
                {
                    "mu": [1.0],
                    "phi_offset": [0.03, 0.003, 0.0003],
                    "gamma0": [1e-7],
                    "omega": [1e-4, 1e-3, 1e-2, 1e-1],
                }
            ]
        },
        "fig11": {
            "runs": [
                {
                    "mu": [1.0],
                    "phi_offset": [0.03, 0.003, 0.0003],
                    "gamma0": [1e-7],
                    "omega": [1e-4, 1e-3, 1e-2, 1e-1],
                }
            ]
        },
        "fig12": {
            "runs": [
                {"mu": [0.007, 0.004, 0.001, 1e-4, 1e-5, 0.0], "phi": [0.845], "gamma0": GAMMAS}
            ]
        },
        "fig13": {"runs": [{"mu": [0.001, 0.007], "phi": [0.845], "gamma0": GAMMAS}]},
        "fig14": {"runs": [{"mu": [0.001, 0.004, 0.01], "phi": [0.845, 0.87], "gamma0": GAMMAS}]},
        "fig15": {
            "loops": True,
            "runs": [
                {"mu": [1e-6], "phi": [0.87], "gamma0": [3e-6, 1e-6, 1e-7]},
                {"mu": [0.0], "phi": [0.87], "gamma0": [3e-6]},
            ],
        },
        "fig16": {"phi_c_mu": [0.01], "seeds": [1, 2]},
        "fig17": {"phi_c_mu": PC_MU},
    },
}


def phi_c_model(mu: float, seed: int = 1) -> float:
    return 0.842 - 0.01 * mu / (mu + 0.1) + 1e-4 * (seed - 1)


def g0_model(mu: float) -> float:
    return 0.0 if mu == 0 else 0.2 / (1.0 + 2.0 * mu)


def g_model(mu: float, dphi: float, gamma0: float) -> float:
    """A caricature of Eq. 17/24 (synthetic)."""
    if dphi <= 0:
        return 0.0
    if mu == 0:  # frictionless: continuous, softer, but close to mu > 0 at large gamma0
        lin = 0.3 * dphi**0.5
        return lin if gamma0 < 1e-4 else min(lin, 0.9 * g_model(1e-5, dphi, gamma0))
    glin = g0_model(mu) + 0.5 * dphi**0.5 if mu > 0 else 0.3 * dphi
    scale = max(mu, 1e-7) * dphi**0.9
    x = gamma0 / scale
    return glin / (1.0 + math.exp(-1.13 + 1.13 * math.log(x)))


def _runs():
    rows = {}

    def add(mu, phi, g0, omega, seed=1, off=math.nan):
        key = (mu, round(phi, 10), g0, omega, seed)
        dphi = off if math.isfinite(off) else phi - phi_c_model(mu, seed)
        G = g_model(mu, dphi, g0)
        rows[key] = dict(
            mu=mu,
            phi=phi,
            gamma0=g0,
            omega=omega,
            seed=seed,
            phi_offset=off,
            G=G,
            noise=NOISE,
            Gl=1.0 * omega,
            Gln=1e-3 * omega,
            Z=3.0 + 0.8 / (1 + 3 * mu) if dphi > 0 else 0.5,
        )

    for mu in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.0, 0.007, 0.004]:
        for phi in (0.87, 0.845):
            for g in GAMMAS:
                add(mu, phi, g, 1e-3)
    for mu in (1e-2, 1e-5):
        for phi in (0.835, 0.838, 0.841, 0.844, 0.85, 0.86, 0.87):
            for g in GAMMAS:
                add(mu, phi, g, 1e-3)
    for seed in (1, 2):
        for phi in (0.835, 0.838, 0.841, 0.8415, 0.842, 0.844, 0.85, 0.86):
            add(0.01, phi, 1e-7, 1e-3, seed=seed)
    for mu in (0.01, 0.1, 1.0):
        for off in (1e-4, 1e-3, 1e-2, 3e-2):
            for g in (1e-7, 1e-6, 1e-5, 1e-4):
                add(mu, phi_c_model(mu) + off, g, 1e-3, off=off)
    for off in (0.03, 0.003, 0.0003):
        for om in (1e-4, 1e-3, 1e-2, 1e-1):
            add(1.0, phi_c_model(1.0) + off, 1e-7, om, off=off)
    # the deliberately weak point: mu = 0 at phi = 0.845, gamma0 = 1e-7
    k = (0.0, 0.845, 1e-7, 1e-3, 1)
    rows[k]["G"] = 2.0 * NOISE
    return list(rows.values())


def make_dataset(path):
    runs = _runs()
    n = len(runs)

    def col(k, dtype=float):
        return np.array([r[k] for r in runs], dtype=dtype)

    G = col("G")
    per = np.stack([G * 1.01, G], axis=1)
    ds = xr.Dataset(
        {
            "G_storage": ("run", G),
            "G_loss": ("run", col("Gl")),
            "G_storage_noise": ("run", col("noise")),
            "G_loss_noise": ("run", col("Gln")),
            "G_storage_period": (("run", "period"), per),
            "G_loss_period": (("run", "period"), np.stack([col("Gl")] * 2, axis=1)),
            "pressure": ("run", G * 0.1),
            "Z": ("run", col("Z")),
            "n_slide_gain": ("run", np.zeros(n, dtype=np.int64)),
        },
        coords={
            "mu": ("run", col("mu")),
            "phi": ("run", col("phi")),
            "gamma0": ("run", col("gamma0")),
            "omega": ("run", col("omega")),
            "seed": ("run", col("seed", np.int64)),
            "phi_offset": ("run", col("phi_offset")),
            "N": ("run", np.full(n, 256, dtype=np.int64)),
            "period": [1, 2],
        },
        attrs={
            "title": "SYNTHETIC test dataset",
            "jamshear_version": "0.1.0",
            "git_commit": "synthetic0000",
            "created_utc": "2000-01-01T00:00:00Z",
            "config": "synthetic: true\n",
        },
    )
    ds.to_netcdf(path, engine="h5netcdf")
    return ds


def make_loops(path):
    th = np.linspace(0, 2 * np.pi, 200)
    items = []
    for mu, g0 in [
        (1e-4, 1e-6),
        (1e-5, 1e-6),
        (1e-6, 1e-6),
        (0.0, 1e-6),
        (1e-6, 3e-6),
        (1e-6, 1e-7),
        (0.0, 3e-6),
    ]:
        G = 0.06 if mu == 0 else 0.28
        gam = g0 * (1 - np.cos(th))
        sig = 1e-3 + G * gam + 0.3 * G * g0 * np.sin(th) * (mu > 0)
        items.append((mu, g0, gam, sig))
    ds = xr.Dataset(
        {
            "gamma": (("loop", "sample"), np.array([i[2] for i in items])),
            "sigma": (("loop", "sample"), np.array([i[3] for i in items])),
        },
        coords={
            "mu": ("loop", [i[0] for i in items]),
            "phi": ("loop", [0.87] * len(items)),
            "gamma0": ("loop", [i[1] for i in items]),
            "omega": ("loop", [1e-3] * len(items)),
            "seed": ("loop", np.ones(len(items), dtype=np.int64)),
        },
    )
    ds.to_netcdf(path, engine="h5netcdf")


def paper_like_exponents(**over):
    def ve(v, e):
        return {"value": v, "stderr": e}

    mus = [0.01, 0.1, 1.0]
    ex = {
        "schema": "jamshear.exponents",
        "scaling": {
            "b1": ve(1.01, 0.03),
            "b2": ve(0.88, 0.03),
            "c": ve(1.12, 0.03),
            "A0": ve(-1.0, 0.2),
            "A1": ve(1.12, 0.03),
            "n_points": 40,
            "chi2_red": 1.1,
            "paper": {
                "b1": ve(1.0, 0.02),
                "b2": ve(0.9, 0.02),
                "c": ve(1.13, 0.02),
                "A0": ve(-1.13, 0.22),
                "A1": ve(1.13, 0.02),
            },
        },
        "a": {
            "per_mu": {str(m): ve(0.5 + 0.01 * i, 0.03) for i, m in enumerate(mus)},
            "overall": ve(0.51, 0.01),
            "paper": ve(0.52, 0.1),
        },
        "G0": {str(m): ve(g0_model(m), 0.002) for m in mus} | {"0": ve(0.0, 0.001)},
        "Z0": {str(m): ve(3.0 + 0.8 / (1 + 3 * m) * 0 + 4.0 * g0_model(m), 0.01) for m in mus}
        | {"0": ve(4.0, 0.01)},
        "G0_vs_Z0": {"slope": ve(0.25, 0.01), "Z_iso": 3.0},
        "Q_peak": {
            "0.845": {
                "1e-05": {"value": 0.4},
                "0.0001": {"value": 0.3},
                "0.001": {"value": 0.1},
                "0.007": {"value": -0.2},
            },
            "0.87": {"1e-05": {"value": 0.5}, "0.001": {"value": 0.2}, "0.01": {"value": -0.05}},
        },
        "crossing_mu": {
            "0.845": {"value": 0.0035, "paper": 0.004},
            "0.87": {"value": 0.0085, "paper": 0.009},
        },
        "paper": {"crossing_mu": {"0.845": 0.004, "0.87": 0.009}},
    }
    for k, v in over.items():
        ex[k] = v
    return ex


def make_analysis(d, exps):
    d.mkdir(parents=True, exist_ok=True)
    lines = ["mu,seed,phi_c,phi_c_err"]
    mus = sorted({r["mu"] for r in _runs()})
    for mu in mus:
        for s in (1, 2):
            lines.append(f"{mu!r},{s},{phi_c_model(mu, s)!r},")
    for mu in mus:
        lines.append(f"{mu!r},mean,{(phi_c_model(mu, 1) + phi_c_model(mu, 2)) / 2!r},5e-05")
    (d / "phi_c.csv").write_text("\n".join(lines) + "\n")
    (d / "exponents.json").write_text(json.dumps(exps))
    return d


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("synthetic")
    ds_path = root / "dataset.nc"
    loops_path = root / "loops.nc"
    make_dataset(ds_path)
    make_loops(loops_path)
    an = make_analysis(root / "analysis", paper_like_exponents())
    return {"root": root, "ds": ds_path, "loops": loops_path, "analysis": an}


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
    for n in range(1, 18):
        out = tmp_path / f"fig{n:02d}.png"
        figures.make_figure(n, data["ds"], data["loops"], data["analysis"], CONFIG, out)
        assert out.exists() and out.with_suffix(".pdf").exists()
        assert out.with_suffix(".pdf").read_bytes()[:4] == b"%PDF"
        _assert_image(out)
        assert not list(tmp_path.glob(".*tmp"))  # atomic writes leave nothing behind


@pytest.mark.parametrize("n", [1, 3, 4, 5, 9, 10, 11, 12, 13, 16])
def test_figures_have_data_and_labels(data, n):
    fig = figures.build_figure(n, data["ds"], data["loops"], data["analysis"], CONFIG)
    texts = " ".join(_texts(fig))
    assert "no data" not in texts, texts
    ax = fig.axes[0]
    assert ax.get_xlabel() and ax.get_ylabel()
    assert ax.get_legend() is not None
    assert f"Fig. {n}" in fig._suptitle.get_text()
    assert "N = 256" in texts and "periods = 2" in texts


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
    for n in (1, 5, 9, 14, 16, 17):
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


def test_figure_config_layouts():
    fc = figures.figure_config(CONFIG, 15)
    assert fc["mu"] == [1e-6, 0.0] and fc["gamma0"] == [3e-6, 1e-6, 1e-7]
    assert fc["phi"] == [0.87] and fc["_omega_default"] == 1e-3 and fc["_seeds_default"] == [1]
    assert figures.figure_config(CONFIG, 17)["mu"] == PC_MU
    assert figures.figure_config(CONFIG, 16)["_phi_c_gamma0"] == 1e-7
    flat = figures.figure_config({"figures": {"fig01": {"phi": 0.87, "mu": [0.0]}}}, 1)
    assert flat["phi"] == 0.87 and flat["mu"] == [0.0]
    assert figures.figure_config({}, 3)["_omega_default"] is None


def test_project_config_parses():
    """The project's config/config.yaml (if present) normalises for every figure."""
    import pathlib

    import yaml

    path = pathlib.Path(__file__).resolve().parents[1] / "config" / "config.yaml"
    if not path.exists():
        pytest.skip("config/config.yaml not present")
    cfg = yaml.safe_load(path.read_text())
    for n in range(1, 18):
        fc = figures.figure_config(cfg, n)
        for key in ("mu", "phi", "gamma0", "phi_offset", "omega"):
            if fc.get(key) is not None:
                assert all(isinstance(float(v), float) for v in fc[key]), (n, key)


def test_unconstrained_fit_is_not_a_match():
    """A fitted value with an error larger than itself agrees with anything: not tested."""
    from jamshear.report import compare_value

    verdict, _ = compare_value(7.68, 3.6e5, 1.0, 0.02)
    assert verdict.startswith("not tested")
    assert compare_value(1.01, 0.01, 1.0, 0.02)[0] == "holds"
    assert compare_value(1.5, 0.01, 1.0, 0.02)[0] == "does not hold"
