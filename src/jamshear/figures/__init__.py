"""Figures 1-17 of Otsuki & Hayakawa, PRE 95, 062902 (2017), drawn from our data.

Public API
----------
``make_figure(fig, dataset_path, loops_path, analysis_dir, config, out_png)``
    draws figure ``fig`` (1..17) and writes ``out_png`` and ``out_png`` with the
    suffix ``.pdf``, each atomically (:func:`jamshear.provenance.atomic_path`).
``build_figure(fig, dataset_path, loops_path, analysis_dir, config)``
    the same without writing; returns the :class:`matplotlib.figure.Figure`.
``fig01(ds, loops, analysis, cfg)`` ... ``fig17(...)``
    one function per figure; ``ds``/``loops`` are :class:`xarray.Dataset` (or
    ``None``), ``analysis`` an :class:`AnalysisData`, ``cfg`` the figure's block
    of the config's ``figures:`` section (``phi``, ``mu``, ``gamma0``,
    ``omega``, ``phi_offset``, ``seeds``; every key optional).
``CAPTIONS``
    the base caption of every figure (the report lists them).

Selection rule: a figure selects runs by the values in its config block; a key
that is absent falls back to the paper's value if the dataset holds it, else to
what the dataset holds (the figure's parameter line and caption then say so).
Requested values without data are named in a visible "no data for ..." note and
logged as a warning; a figure without any data is still drawn (with the note).

Noise rule: a point whose value is below three times its noise estimate
(``G < 3 G_storage_noise``; for fitted quantities, value < 3 x stderr), or that
is <= 0 on a logarithmic axis, is drawn with an open symbol; non-positive values
on a log axis are drawn at the lower edge with an open down-triangle.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot,
no global backend switch), i.e. rendered by Agg.
"""

from __future__ import annotations

import json
import logging
import math
import textwrap
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from jamshear.naming import canon
from jamshear.provenance import atomic_path

log = logging.getLogger("jamshear.figures")

#: paper's parameter sets (used where a figure's config block is silent)
PAPER: dict[int, dict[str, Any]] = {
    1: {"phi": 0.87, "mu": [1e-2, 1e-3, 1e-4, 1e-5, 0.0], "omega": 1e-4},
    2: {"phi": 0.87, "mu": [1e-4, 1e-5, 1e-6, 0.0], "gamma0": [1e-6], "omega": 1e-4},
    3: {"mu": [1e-2], "gamma0": [1e-6, 1e-5, 1e-4, 1e-3], "omega": 1e-4},
    4: {
        "mu": [1e-5],
        "gamma0": [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1],
        "omega": 1e-4,
    },
    5: {"phi_offset": [1e-4, 2e-4, 5e-4, 1e-3, 1e-2, 3e-2], "omega": 1e-4},
    6: {},
    7: {"mu": [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]},
    8: {},
    9: {"mu": [0.01, 0.05, 0.1, 0.5, 1.0], "omega": 1e-4},
    10: {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [0.03, 0.003, 0.0003]},
    11: {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [0.03, 0.003, 0.0003]},
    12: {"phi": 0.845, "mu": [0.007, 0.004, 0.001, 1e-4, 1e-5, 0.0], "omega": 1e-4},
    13: {"phi": 0.845, "mu": [0.001, 0.007], "omega": 1e-4},
    14: {"phi": [0.845, 0.870]},
    15: {"phi": 0.87, "mu": [1e-6, 0.0], "gamma0": [3e-6, 1e-6, 1e-7], "omega": 1e-4},
    16: {"mu": [0.01], "gamma0": [1e-7], "omega": 1e-4},
    17: {},
}

#: the paper's threshold of App. D (a definition, not a result)
G_TH_PAPER = 1e-3
#: open-symbol rule: value < NOISE_FACTOR * noise
NOISE_FACTOR = 3.0

OPEN_NOTE = (
    "Open symbols: value below 3x its noise estimate (G < 3 G_noise) or <= 0 on a log axis "
    "(the latter drawn at the lower edge as open down-triangles)."
)

CAPTIONS: dict[int, str] = {
    1: "Storage modulus G against strain amplitude gamma0 for several mu at fixed phi "
    "(paper: mu = 1e-2, 1e-3, 1e-4, 1e-5, 0 at phi = 0.87).",
    2: "Intrinsic shear stress sigma(gamma) - sigma(0) against gamma over the measured "
    "period (paper: mu = 1e-4, 1e-5, 1e-6, 0 at gamma0 = 1e-6, phi = 0.87).",
    3: "Storage modulus G against phi for several gamma0 (paper: gamma0 = 1e-6 ... 1e-3 at "
    "mu = 1e-2); dotted vertical line: phi_c(mu) from phi_c.csv.",
    4: "Storage modulus G against phi for several gamma0 (paper: gamma0 = 1e-8 ... 1e-1 at "
    "mu = 1e-5), log G axis; dotted vertical line: phi_c(mu).",
    5: "Scaling plot of Eq. (17): G/G_lin against gamma0/(mu^b1 (phi - phi_c)^b2) with the "
    "fitted exponents of exponents.json; solid line: scaling function F(x) of Eq. (E1) with "
    "the fitted A0, A1. Symbols: (gamma0, mu).",
    6: "G0(mu) = G_lin at phi -> phi_c+ against mu (exponents.json); mu = 0 (frictionless) "
    "(if present) shown separately at the left edge of the log axis, open circle.",
    7: "G0(mu) against Z0(mu) - Z_iso (Z_iso = 3), mu > 0; solid line: Eq. (22), a "
    "least-squares line through the origin.",
    8: "Coordination number Z0 at phi_c against mu (exponents.json); mu = 0 shown separately "
    "(if present) at the left edge of the log axis.",
    9: "G_lin(mu, phi) - G0(mu) against phi - phi_c(mu) for every phi > phi_c with a G_lin "
    "(figure runs and phi_c scan); solid line: Eq. (23) with a = 1/2. Inset: fitted exponent a "
    "against mu (exponents.json), line a = 1/2.",
    10: "Storage modulus G against omega for several phi - phi_c (paper: 0.03, 0.003, 0.0003 "
    "at mu = 1, gamma0 = 1e-7).",
    11: "Loss modulus G'' against omega for several phi - phi_c (paper: mu = 1, gamma0 = "
    "1e-7); solid line: G'' ~ omega.",
    12: "Storage modulus G against gamma0 for several mu at fixed phi (paper: mu = 0.007, "
    "0.004, 0.001, 1e-4, 1e-5, 0 at phi = 0.845).",
    13: "Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1) against gamma0 (paper: mu = 0.001, 0.007 at "
    "phi = 0.845). A Q point is open if any G it uses is below 3x its noise.",
    14: "Q_peak against mu, every mu with a Q_peak in exponents.json (paper: phi = 0.845 and "
    "0.870); horizontal line: Q_peak = 0. "
    "A mu = 0 entry, if any, is shown separately at the left edge.",
    15: "Intrinsic shear stress sigma(gamma) - sigma(0) against gamma for several gamma0 "
    "(paper: 3e-6, 1e-6, 1e-7 at mu = 1e-6, phi = 0.87); dotted: mu = 0 at the largest "
    "gamma0.",
    16: "Storage modulus G against phi for individual samples (seeds) (paper: mu = 0.01, "
    "gamma0 = 1e-7); error bars: G_storage_noise; dashed line: G_th; symlog G axis.",
    17: "Jamming point phi_c against mu: mean over seeds +- standard error (phi_c.csv), "
    "small grey points: individual seeds; mu = 0 (if present) shown separately at the left edge.",
}

TITLES: dict[int, str] = {
    1: "G vs gamma0",
    2: "stress-strain loops",
    3: "G vs phi (mu = 1e-2 in the paper)",
    4: "G vs phi (mu = 1e-5 in the paper)",
    5: "scaling collapse, Eq. (17)",
    6: "G0 vs mu",
    7: "G0 vs Z0 - Z_iso",
    8: "Z0 vs mu",
    9: "G_lin - G0 vs phi - phi_c",
    10: "G vs omega",
    11: "G'' vs omega",
    12: "G vs gamma0 (second plateau)",
    13: "Q vs gamma0",
    14: "Q_peak vs mu",
    15: "loops for several gamma0",
    16: "G vs phi per sample",
    17: "phi_c vs mu",
}

MARKERS = ["o", "s", "^", "D", "<", ">", "p", "h", "*", "X", "P", "d"]  # "v": floor
_G_LABEL = r"$G\ [k_n]$"


# --------------------------------------------------------------------------- inputs


@dataclass
class AnalysisData:
    """What figures and the report read from the analysis directory."""

    dir: Path | None = None
    #: per-seed rows: list of (mu, seed, phi_c)
    phi_c_rows: list[tuple[float, int, float]] = field(default_factory=list)
    #: mean rows: mu -> (phi_c, phi_c_err)
    phi_c_mean: dict[float, tuple[float, float]] = field(default_factory=dict)
    #: the phi_c.csv table as read by ``analysis.read_phi_c_csv`` (None if absent)
    phi_c_df: Any = None
    exponents: dict[str, Any] = field(default_factory=dict)
    _glin_cache: dict = field(default_factory=dict, repr=False)

    def phi_c(self, mu: float, seed: int | None = None) -> float:
        """phi_c for (mu, seed) if that row exists, else the mean over seeds, else NaN."""
        if seed is not None:
            for m, s, p in self.phi_c_rows:
                if _close(m, mu) and s == seed:
                    return p
        for m, (p, _e) in self.phi_c_mean.items():
            if _close(m, mu):
                return p
        return math.nan


def _analysis_module():
    """The analysis module if importable (it is written in parallel), else None."""
    try:
        from jamshear import analysis  # noqa: PLC0415
    except Exception:  # pragma: no cover - depends on the other module's state
        return None
    return analysis


def _read_phi_c(csv: Path):
    am = _analysis_module()
    if am is not None and hasattr(am, "read_phi_c_csv"):
        return am.read_phi_c_csv(csv)
    import pandas as pd  # private fallback: same columns, seed as str

    df = pd.read_csv(csv, dtype={"seed": str})
    df["seed"] = df["seed"].fillna("").astype(str).str.strip()
    return df


def load_analysis(analysis_dir: str | Path | None) -> AnalysisData:
    """Read phi_c.csv and exponents.json (each optional) from ``analysis_dir``."""
    out = AnalysisData(dir=Path(analysis_dir) if analysis_dir else None)
    if out.dir is None:
        return out
    csv = out.dir / "phi_c.csv"
    if csv.exists():
        try:
            df = _read_phi_c(csv)
            out.phi_c_df = df
            for _, r in df.iterrows():
                seed = str(r["seed"]).strip()
                if seed == "mean":
                    err = float(r["phi_c_err"]) if "phi_c_err" in df.columns else math.nan
                    out.phi_c_mean[float(r["mu"])] = (float(r["phi_c"]), err)
                else:
                    try:
                        out.phi_c_rows.append((float(r["mu"]), int(float(seed)), float(r["phi_c"])))
                    except ValueError:
                        log.warning("phi_c.csv: unreadable seed %r skipped", seed)
        except Exception as exc:  # a malformed file must not kill every figure
            log.warning("cannot read %s: %s", csv, exc)
    else:
        log.warning("no phi_c.csv in %s", out.dir)
    ej = out.dir / "exponents.json"
    if ej.exists():
        try:
            out.exponents = json.loads(ej.read_text())
        except Exception as exc:
            log.warning("cannot read %s: %s", ej, exc)
    else:
        log.warning("no exponents.json in %s", out.dir)
    return out


def _open_xr(path: str | Path | None, what: str):
    if path is None or not Path(path).exists():
        if path is not None:
            log.warning("%s %s does not exist", what, path)
        return None
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    if "run" in ds.indexes and hasattr(ds.indexes["run"], "levels"):
        ds = ds.reset_index("run")
    if "loop" in ds.indexes and hasattr(ds.indexes["loop"], "levels"):
        ds = ds.reset_index("loop")
    return ds


# --------------------------------------------------------------------------- helpers


def _close(a: float, b: float, rtol: float = 1e-6) -> bool:
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return False
    return abs(a - b) <= rtol * max(abs(a), abs(b)) + 1e-15


def _isclose_arr(arr: np.ndarray, v: float, rtol: float = 1e-6) -> np.ndarray:
    arr = np.asarray(arr, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.abs(arr - float(v)) <= rtol * np.maximum(np.abs(arr), abs(float(v))) + 1e-15


def _as_list(v: Any) -> list | None:
    if v is None:
        return None
    if isinstance(v, (list, tuple, np.ndarray)):
        return list(v)
    return [v]


def _dim(obj) -> str:
    return "run" if "run" in obj.dims else ("loop" if "loop" in obj.dims else next(iter(obj.dims)))


def _sel(obj, **coords):
    """Rows of ``obj`` (dims run or loop) matching every given coordinate (float tolerance).

    A value may be a scalar or a list (any of); ``None`` means "no constraint".
    A coordinate the object lacks matches nothing (unless the value is None).
    """
    if obj is None:
        return None
    dim = _dim(obj)
    mask = np.ones(obj.sizes[dim], dtype=bool)
    for key, val in coords.items():
        if val is None:
            continue
        if key not in obj.variables:
            mask[:] = False
            continue
        arr = np.asarray(obj[key].values)
        m = np.zeros_like(mask)
        for v in _as_list(val):
            if key == "seed":
                m |= arr.astype(np.int64) == int(v)
            else:
                m |= _isclose_arr(arr, float(v))
        mask &= m
    return obj.isel({dim: np.flatnonzero(mask)})


def _n(obj) -> int:
    return 0 if obj is None else int(obj.sizes[_dim(obj)])


def _values(obj, key: str) -> list[float]:
    if obj is None or key not in obj.variables or _n(obj) == 0:
        return []
    arr = np.asarray(obj[key].values, dtype=float)
    arr = arr[np.isfinite(arr)]
    out: list[float] = []
    for v in sorted(arr):
        if not out or not _close(out[-1], v):
            out.append(float(v))
    return out


def _pick_scalar(obj, key: str, cfg_val: Any, paper_val: Any, notes: list[str]) -> float | None:
    """A single value for ``key``: config, else paper if present, else the most common."""
    if cfg_val is not None:
        v = _as_list(cfg_val)
        return float(v[0]) if v else None
    vals = _values(obj, key)
    if not vals:
        return float(paper_val) if paper_val is not None else None
    if paper_val is not None:
        for v in vals:
            if _close(v, paper_val):
                return v
    arr = np.asarray(obj[key].values, dtype=float)
    counts = [int(_isclose_arr(arr, v).sum()) for v in vals]
    best = vals[int(np.argmax(counts))]
    if paper_val is not None:
        notes.append(f"{key} = {fmt(best)} (config silent, paper's {fmt(paper_val)} not in data)")
    return best


def _pick_list(
    obj, key: str, cfg_val: Any, paper_val: Sequence | None, notes: list[str]
) -> list[float]:
    """Values for ``key``: config, else paper's values present in data, else all in data."""
    if cfg_val is not None:
        return [float(v) for v in _as_list(cfg_val)]
    vals = _values(obj, key)
    if paper_val is not None:
        hit = [float(p) for p in paper_val if any(_close(p, v) for v in vals)]
        if hit:
            return hit
        if vals:
            notes.append(f"{key}: none of the paper's values in data; all available shown")
    return vals


def fmt(x: float | None, tex: bool = False) -> str:
    """Short human form of a parameter value: 0, 0.87, 1e-05 (or $10^{-5}$ with tex)."""
    if x is None:
        return "?"
    x = float(x)
    if math.isnan(x):
        return "nan"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e3:
        return f"{x:.4g}"
    m, e = f"{x:.2e}".split("e")
    mant = float(m)
    ex = int(e)
    if not tex:
        return f"{mant:g}e{ex:d}"
    if _close(mant, 1.0):
        return rf"$10^{{{ex}}}$"
    return rf"${mant:g}\times10^{{{ex}}}$"


@dataclass
class Series:
    """One curve: x, y, the noise of y (NaN if unknown) and an optional error bar."""

    label: str
    x: np.ndarray
    y: np.ndarray
    noise: np.ndarray
    err: np.ndarray | None = None
    weak: np.ndarray | None = None  # optional explicit open-symbol mask


def _aggregate(
    sub,
    xkey: str,
    var: str = "G_storage",
    noise_var: str | None = "G_storage_noise",
    label: str = "",
    xvals: np.ndarray | None = None,
) -> Series:
    """Mean of ``var`` over runs (seeds) sharing ``xkey``; noise of the mean; seed std err."""
    if sub is None or _n(sub) == 0 or var not in sub.variables:
        e = np.array([])
        return Series(label, e, e, e)
    x = np.asarray(sub[xkey].values, dtype=float) if xvals is None else np.asarray(xvals, float)
    y = np.asarray(sub[var].values, dtype=float)
    nz = (
        np.asarray(sub[noise_var].values, dtype=float)
        if noise_var and noise_var in sub.variables
        else np.full_like(y, np.nan)
    )
    xs: list[float] = []
    for v in sorted(x[np.isfinite(x)]):
        if not xs or not _close(xs[-1], v):
            xs.append(float(v))
    ym, nm, em = [], [], []
    for v in xs:
        m = _isclose_arr(x, v) & np.isfinite(y)
        if not m.any():
            ym.append(np.nan), nm.append(np.nan), em.append(np.nan)
            continue
        k = int(m.sum())
        ym.append(float(np.mean(y[m])))
        nn = nz[m]
        nm.append(float(np.sqrt(np.nansum(nn**2)) / k) if np.isfinite(nn).any() else np.nan)
        em.append(float(np.std(y[m], ddof=1) / math.sqrt(k)) if k > 1 else np.nan)
    err = np.asarray(em)
    return Series(
        label,
        np.asarray(xs),
        np.asarray(ym),
        np.asarray(nm),
        err if np.isfinite(err).any() else None,
    )


def _weak_mask(s: Series, log_y: bool) -> np.ndarray:
    w = np.zeros(len(s.y), dtype=bool)
    with np.errstate(invalid="ignore"):
        fin = np.isfinite(s.noise)
        w[fin] = s.y[fin] < NOISE_FACTOR * s.noise[fin]
        if log_y:
            w |= s.y <= 0
    if s.weak is not None:
        w |= np.asarray(s.weak, dtype=bool)
    return w


class _Plot:
    """A figure under construction: axes, legend handles, notes, caption."""

    def __init__(self, num: int, figsize: tuple[float, float] = (6.4, 5.6)):
        from matplotlib.figure import Figure

        self.num = num
        self.fig = Figure(figsize=figsize, dpi=100)
        self.fig.subplots_adjust(left=0.14, right=0.96, top=0.86, bottom=0.21)
        self.ax = self.fig.add_subplot(1, 1, 1)
        self.notes: list[str] = []
        self.missing: list[str] = []
        self.params: list[str] = []
        self.handles: list = []
        self.open_used = False
        self.floor_used = False

    # -- drawing -------------------------------------------------------------
    def series(
        self,
        ax,
        series: list[Series],
        *,
        log_y: bool = False,
        linestyle: str = "-",
        errorbars: bool = True,
        colors: list | None = None,
        markers: list | None = None,
        floor: float | None = None,
    ) -> None:
        """Draw curves: a line through all points, filled/open markers, error bars."""
        from matplotlib.lines import Line2D

        if log_y and floor is None:
            pos = [s.y[(s.y > 0) & np.isfinite(s.y)] for s in series]
            pos = np.concatenate(pos) if pos else np.array([])
            floor = float(pos.min() / 3.0) if pos.size else 1e-12
        cyc = colors or [f"C{i % 10}" for i in range(len(series))]
        mk = markers or [MARKERS[i % len(MARKERS)] for i in range(len(series))]
        for i, s in enumerate(series):
            ok = np.isfinite(s.y) & np.isfinite(s.x)
            if not ok.any():
                continue
            x, y = s.x[ok], s.y[ok].copy()
            weak = _weak_mask(s, log_y)[ok]
            below = np.zeros_like(weak)
            if log_y:
                below = y <= 0
                y[below] = floor
                if below.any():
                    self.floor_used = True
            c, m = cyc[i], mk[i]
            ax.plot(x, y, linestyle=linestyle, color=c, marker=None, lw=1.0, gid="line")
            strong = ~weak
            if strong.any():
                ax.plot(
                    x[strong],
                    y[strong],
                    linestyle="none",
                    marker=m,
                    color=c,
                    markerfacecolor=c,
                    ms=5,
                    gid="filled",
                )
            openm = weak & ~below
            if openm.any():
                ax.plot(
                    x[openm],
                    y[openm],
                    linestyle="none",
                    marker=m,
                    color=c,
                    markerfacecolor="none",
                    ms=5,
                    gid="open",
                )
                self.open_used = True
            if below.any():
                ax.plot(
                    x[below],
                    y[below],
                    linestyle="none",
                    marker="v",
                    color=c,
                    markerfacecolor="none",
                    ms=6,
                    gid="open",
                )
                self.open_used = True
            if errorbars and s.err is not None:
                e = s.err[ok]
                fin = np.isfinite(e) & ~below
                if fin.any():
                    ax.errorbar(
                        x[fin], y[fin], yerr=e[fin], fmt="none", ecolor=c, elinewidth=0.7, capsize=2
                    )
            self.handles.append(
                Line2D([], [], color=c, marker=m, linestyle=linestyle, label=s.label)
            )

    def no_data(self, ax, what: str) -> None:
        """A visible note for absent data, and a warning on stderr."""
        ax.text(
            0.5,
            0.5,
            f"no data for {what}",
            transform=ax.transAxes,
            ha="center",
            va="center",
            color="red",
            fontsize=9,
            wrap=True,
            gid="no_data",
        )
        log.warning("Fig. %d: no data for %s", self.num, what)
        self.notes.append(f"No data for {what}.")

    def missing_note(self, what: str) -> None:
        self.missing.append(what)
        log.warning("Fig. %d: no data for %s", self.num, what)

    def param_line(self, *subs, extra: Iterable[str] = ()) -> None:
        """N, omega, periods of the runs actually used, plus figure-specific items."""
        parts = list(extra)
        ns, ws, ps = set(), set(), set()
        for sub in subs:
            if sub is None or _n(sub) == 0:
                continue
            for key, bag in (("N", ns), ("n", ns), ("omega", ws)):
                if key in sub.variables:
                    for v in _values(sub, key):
                        bag.add(fmt(v) if key == "omega" else str(int(v)))
            if "G_storage_period" in sub.variables:
                arr = np.asarray(sub["G_storage_period"].values, dtype=float)
                if arr.ndim == 2:
                    for k in np.unique(np.isfinite(arr).sum(axis=1)):
                        ps.add(str(int(k)))
            elif "periods" in sub.variables:
                for v in _values(sub, "periods"):
                    ps.add(str(int(v)))
        parts.append("N = " + (", ".join(sorted(ns, key=int)) if ns else "?"))
        parts.append("omega = " + (", ".join(sorted(ws, key=float)) if ws else "?") + " 1/tau")
        parts.append("periods = " + (", ".join(sorted(ps, key=int)) if ps else "?"))
        self.params = parts

    # -- finishing -----------------------------------------------------------
    def caption(self) -> str:
        text = f"Fig. {self.num}. " + CAPTIONS[self.num]
        if self.open_used:
            text += " " + OPEN_NOTE
        if self.missing:
            text += " No data for " + "; ".join(self.missing) + "."
        for n in self.notes:
            text += " " + n
        return text

    def finish(self, ax=None, legend: bool = True, legend_kw: dict | None = None):
        from matplotlib.lines import Line2D

        ax = ax or self.ax
        if self.missing:
            ax.text(
                0.02,
                0.02,
                "no data for " + "; ".join(self.missing),
                transform=ax.transAxes,
                color="red",
                fontsize=7,
                va="bottom",
                gid="no_data",
            )
        if legend:
            handles = list(self.handles)
            if self.open_used:
                handles.append(
                    Line2D(
                        [],
                        [],
                        color="k",
                        marker="o",
                        markerfacecolor="none",
                        linestyle="none",
                        label="open: < 3x noise",
                    )
                )
            if handles:
                kw = {"fontsize": 7, "frameon": False}
                kw.update(legend_kw or {})
                ax.legend(handles=handles, **kw)
        self.fig.suptitle(
            f"Fig. {self.num} (Otsuki & Hayakawa 2017): {TITLES[self.num]}", fontsize=10, y=0.985
        )
        self.fig.text(0.5, 0.935, "; ".join(self.params), ha="center", fontsize=7, gid="params")
        cap = self.caption()
        self.fig.text(
            0.02, 0.01, textwrap.fill(cap, 125), ha="left", va="bottom", fontsize=6, gid="caption"
        )
        self.fig._jamshear_caption = cap  # type: ignore[attr-defined]
        return self.fig


def _mu_log_axis(ax, mus: Sequence[float]) -> float | None:
    """Log x axis for mu; mu = 0 gets its own labelled slot at the left edge.

    Returns the x position used for mu = 0 (None if no mu = 0 is shown).
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogFormatterSciNotation
    from matplotlib.transforms import blended_transform_factory

    ax.set_xscale("log")
    pos = [float(m) for m in mus if m > 0 and math.isfinite(m)]
    has0 = any(m == 0 for m in mus)
    if not has0:
        return None
    lo = min(pos) if pos else 1e-2
    hi = max(pos) if pos else 1e-2
    x0 = lo / 10**1.3
    ax.set_xlim(x0 / 2.0, hi * 2.0)
    dec = [10.0**k for k in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)]
    dec = [d for d in dec if lo / 1.5 <= d <= hi * 2.0]
    ticks = [x0] + dec
    minor = [
        k * 10.0**e
        for e in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1)
        for k in range(2, 10)
        if lo / 1.5 <= k * 10.0**e <= hi * 2.0
    ]
    base = LogFormatterSciNotation()

    def _f(x, _pos):
        return "0" if _close(x, x0) else base(x)

    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_minor_locator(FixedLocator(minor))
    ax.xaxis.set_major_formatter(FuncFormatter(_f))
    xb = math.sqrt(x0 * lo)
    tr = blended_transform_factory(ax.transData, ax.transAxes)
    ax.text(
        xb,
        0.0,
        "//",
        transform=tr,
        ha="center",
        va="center",
        fontsize=9,
        backgroundcolor="white",
        gid="axis_break",
    )
    ax.axvline(xb, color="0.8", lw=0.6, ls=":")
    return x0


def _val(entry: Any) -> tuple[float, float]:
    """(value, stderr) from a {"value","stderr"} dict or a bare number."""
    if entry is None:
        return math.nan, math.nan
    if isinstance(entry, dict):
        v = entry.get("value", math.nan)
        e = entry.get("stderr", entry.get("err", math.nan))
        return (float(v) if v is not None else math.nan, float(e) if e is not None else math.nan)
    try:
        return float(entry), math.nan
    except (TypeError, ValueError):
        return math.nan, math.nan


def _mu_table(d: Any) -> dict[float, tuple[float, float]]:
    """{mu_string: entry} -> {mu: (value, stderr)}, skipping unparsable keys."""
    out: dict[float, tuple[float, float]] = {}
    if not isinstance(d, dict):
        return out
    for k, v in d.items():
        try:
            out[float(k)] = _val(v)
        except (TypeError, ValueError):
            continue
    return dict(sorted(out.items()))


def _restrict(table: dict[float, Any], mus: list | None) -> dict[float, Any]:
    if mus is None:
        return table
    return {m: v for m, v in table.items() if any(_close(m, w) for w in mus)}


def _offsets(sub, analysis: AnalysisData) -> np.ndarray:
    """phi - phi_c per run: the run's phi_offset if finite, else phi - phi_c(mu, seed)."""
    if sub is None or _n(sub) == 0:
        return np.array([])
    n = _n(sub)
    off = (
        np.asarray(sub["phi_offset"].values, dtype=float)
        if "phi_offset" in sub.variables
        else np.full(n, np.nan)
    )
    mu = np.asarray(sub["mu"].values, dtype=float)
    phi = np.asarray(sub["phi"].values, dtype=float)
    seed = np.asarray(sub["seed"].values) if "seed" in sub.variables else np.full(n, -1)
    out = off.copy()
    for i in range(n):
        if not np.isfinite(out[i]):
            out[i] = phi[i] - analysis.phi_c(mu[i], int(seed[i]))
    return out


def _sel_offset(sub, analysis: AnalysisData, off: float):
    """Runs of ``sub`` whose phi - phi_c is ``off`` (tolerance 1e-6 relative, 1e-9 abs)."""
    o = _offsets(sub, analysis)
    if o.size == 0:
        return sub
    m = np.abs(o - off) <= 1e-6 * abs(off) + 1e-9
    return sub.isel({_dim(sub): np.flatnonzero(m)})


def _analysis_settings(cfg: dict) -> dict[str, Any]:
    """config['analysis'] over analysis.ANALYSIS_DEFAULTS (only the keys figures use)."""
    am = _analysis_module()
    st: dict[str, Any] = dict(getattr(am, "ANALYSIS_DEFAULTS", {}) or {})
    st.setdefault("glin_max_gamma0", 1e-6)
    st.setdefault("glin_rtol", 0.05)
    st.setdefault("noise_factor", NOISE_FACTOR)
    st.setdefault("Q_gamma0_min", 1e-4)
    st.setdefault("Q_smooth", 0)
    glob = cfg.get("_global", {}) or {}
    blk = glob.get("analysis") if isinstance(glob, dict) else None
    if isinstance(blk, dict):
        st.update({k: v for k, v in blk.items() if v is not None})
    return st


def _glin_lookup(ds, analysis: AnalysisData, cfg: dict) -> dict[tuple[str, str, int], tuple]:
    """G_lin per (canon(mu), canon(phi), seed) -> (G_lin, G_lin_err, dphi, Z).

    Uses ``analysis.g_lin_table`` (the same rule as the analysis step, settings from
    ``config['analysis']``); private minimal fallback if that module is missing: G at
    the smallest gamma0 <= glin_max_gamma0 whose G is above 3x its noise.
    """
    if ds is None or _n(ds) == 0:
        return {}
    st = _analysis_settings(cfg)
    key = (id(ds), repr(sorted((k, repr(v)) for k, v in st.items())))
    if key in analysis._glin_cache:
        return analysis._glin_cache[key]
    out: dict[tuple[str, str, int], tuple] = {}
    am = _analysis_module()
    if am is not None and hasattr(am, "g_lin_table"):
        tab = am.g_lin_table(
            ds,
            analysis.phi_c_df,
            max_gamma0=st["glin_max_gamma0"],
            noise_factor=st["noise_factor"],
            rtol=st["glin_rtol"],
        )
        for r in tab.itertuples(index=False):
            out[(canon(r.mu), canon(r.phi), int(r.seed))] = (
                float(r.G_lin),
                float(r.G_lin_err),
                float(r.dphi),
                float(r.Z),
            )
    else:  # pragma: no cover - only while analysis.py is absent
        off = _offsets(ds, analysis)
        for i in range(_n(ds)):
            mu, phi = float(ds["mu"].values[i]), float(ds["phi"].values[i])
            sd = int(ds["seed"].values[i])
            k = (canon(mu), canon(phi), sd)
            if k in out:
                continue
            sub = _sel(ds, mu=mu, phi=phi, seed=sd)
            g0 = np.asarray(sub["gamma0"].values, dtype=float)
            G = np.asarray(sub["G_storage"].values, dtype=float)
            nz = np.asarray(sub["G_storage_noise"].values, dtype=float)
            with np.errstate(invalid="ignore"):
                ok = (
                    np.isfinite(G)
                    & (G > NOISE_FACTOR * np.nan_to_num(nz))
                    & (g0 <= st["glin_max_gamma0"] * (1 + 1e-9))
                )
            if ok.any():
                j = np.flatnonzero(ok)[np.argmin(g0[ok])]
                z = float(sub["Z"].values[j]) if "Z" in sub.variables else math.nan
                out[k] = (float(G[j]), float(nz[j]), float(off[i]), z)
            else:
                out[k] = (math.nan, math.nan, float(off[i]), math.nan)
    analysis._glin_cache[key] = out
    return out


def _q_curve(gamma0: np.ndarray, G: np.ndarray, cfg: dict | None = None) -> np.ndarray:
    """Q = d^2 ln G / d (ln gamma0)^2 (Eq. B1) on the grid ``gamma0`` (NaN at the ends).

    Uses ``analysis.Q_curve`` (interior points, mapped back onto the grid); private
    fallback: the same three-point non-uniform stencil.
    """
    gamma0 = np.asarray(gamma0, dtype=float)
    G = np.asarray(G, dtype=float)
    q = np.full(gamma0.shape, np.nan)
    am = _analysis_module()
    if am is not None and hasattr(am, "Q_curve"):
        smooth = int(_analysis_settings(cfg or {}).get("Q_smooth", 0) or 0)
        xq, qq = am.Q_curve(gamma0, G, smooth=smooth)
        for xv, qv in zip(np.asarray(xq), np.asarray(qq), strict=True):
            m = _isclose_arr(gamma0, xv)
            q[m] = qv
        return q
    x = np.log(gamma0)  # pragma: no cover - only while analysis.py is absent
    with np.errstate(invalid="ignore", divide="ignore"):
        y = np.where(G > 0, np.log(G), np.nan)
    for i in range(1, len(x) - 1):
        h1, h2 = x[i] - x[i - 1], x[i + 1] - x[i]
        if h1 > 0 and h2 > 0:
            q[i] = 2 * (h1 * y[i + 1] - (h1 + h2) * y[i] + h2 * y[i - 1]) / (h1 * h2 * (h1 + h2))
    return q


def _g_th(cfg: dict) -> float:
    g = cfg.get("G_th")
    if g is None:
        glob = cfg.get("_global", {}) or {}
        for sect in ("analysis", "phi_c"):
            if isinstance(glob.get(sect), dict) and glob[sect].get("G_th") is not None:
                g = glob[sect]["G_th"]
                break
    return float(g) if g is not None else G_TH_PAPER


# --------------------------------------------------------------------------- figure bodies


def _g_vs_gamma0(num: int, ds, analysis: AnalysisData, cfg: dict):
    p = _Plot(num)
    ax = p.ax
    paper = PAPER[num]
    notes: list[str] = []
    phi = _pick_scalar(ds, "phi", cfg.get("phi"), paper.get("phi"), notes)
    at_phi = _sel(ds, phi=phi)
    omega = _pick_scalar(at_phi, "omega", _cfg_omega(cfg), paper.get("omega"), notes)
    base = _sel(at_phi, omega=omega, seed=_cfg_seeds(cfg))
    mus = _pick_list(base, "mu", cfg.get("mu"), paper.get("mu"), notes)
    series, subs = [], []
    for mu in mus:
        sub = _sel(base, mu=mu, gamma0=cfg.get("gamma0"))
        s = _aggregate(sub, "gamma0", label=rf"$\mu$ = {fmt(mu, True)}")
        if s.x.size == 0:
            p.missing_note(f"mu = {fmt(mu)}")
            continue
        series.append(s)
        subs.append(sub)
    p.notes += notes
    ax.set_xscale("log")
    ax.set_yscale("log")
    if series:
        p.series(ax, series, log_y=True)
    else:
        p.no_data(ax, f"phi = {fmt(phi)}, omega = {fmt(omega)}, mu = {[fmt(m) for m in mus]}")
    ax.set_xlabel(r"$\gamma_0$")
    ax.set_ylabel(_G_LABEL)
    p.param_line(*subs, extra=[f"phi = {fmt(phi)}"])
    return p.finish()


def _loops_plot(num: int, loops, cfg: dict, frictionless_dotted: bool, ds=None):
    p = _Plot(num)
    ax = p.ax
    paper = PAPER[num]
    notes: list[str] = []
    if loops is None:
        p.no_data(ax, "stress-strain loops (no loops file)")
        p.param_line(extra=[])
        ax.set_xlabel(r"$\gamma$")
        ax.set_ylabel(r"$\sigma(\gamma)-\sigma(0)\ [k_n]$")
        return p.finish()
    phi = _pick_scalar(loops, "phi", cfg.get("phi"), paper.get("phi"), notes)
    at_phi = _sel(loops, phi=phi)
    omega = _pick_scalar(at_phi, "omega", _cfg_omega(cfg), paper.get("omega"), notes)
    base = _sel(at_phi, omega=omega, seed=_cfg_seeds(cfg))
    mus = _pick_list(base, "mu", cfg.get("mu"), paper.get("mu"), notes)
    g0s = _pick_list(base, "gamma0", cfg.get("gamma0"), paper.get("gamma0"), notes)
    if not g0s:
        g0s = list(paper.get("gamma0", []))
    curves: list[tuple[str, Any, str, str]] = []  # (label, selection, linestyle, color)
    ci = 0
    if frictionless_dotted:
        g_ref = float(cfg.get("gamma0_mu0", max(g0s))) if g0s else None
        for mu in [m for m in mus if m != 0]:
            for g in g0s:
                curves.append(
                    (
                        rf"$\mu$ = {fmt(mu, True)}, $\gamma_0$ = {fmt(g, True)}",
                        _sel(base, mu=mu, gamma0=g),
                        "-",
                        f"C{ci}",
                    )
                )
                ci += 1
        if any(m == 0 for m in mus) and g_ref is not None:
            curves.append(
                (
                    rf"$\mu$ = 0, $\gamma_0$ = {fmt(g_ref, True)} (dotted)",
                    _sel(base, mu=0.0, gamma0=g_ref),
                    ":",
                    "k",
                )
            )
    else:
        for mu in mus:
            for g in g0s:
                ls, c = ("--", "k") if mu == 0 else ("-", f"C{ci}")
                curves.append(
                    (
                        rf"$\mu$ = {fmt(mu, True)}, $\gamma_0$ = {fmt(g, True)}",
                        _sel(base, mu=mu, gamma0=g),
                        ls,
                        c,
                    )
                )
                ci += 1
    from matplotlib.lines import Line2D

    used = []
    for label, sub, ls, c in curves:
        if _n(sub) == 0:
            p.missing_note(
                label.replace("$", "")
                .replace("\\", "")
                .replace("{", "")
                .replace("}", "")
                .replace("times10^", "e")
                .replace("10^", "1e")
            )
            continue
        seeds = _values(sub, "seed")
        one = _sel(sub, seed=int(seeds[0])) if seeds else sub
        g = np.asarray(one["gamma"].values, dtype=float)[0]
        s = np.asarray(one["sigma"].values, dtype=float)[0]
        ok = np.isfinite(g) & np.isfinite(s)
        g, s = g[ok], s[ok]
        if g.size == 0:
            p.missing_note(f"{label} (empty loop)")
            continue
        s0 = s[int(np.argmin(g))]
        ax.plot(g, s - s0, ls, color=c, lw=1.2 if ls != ":" else 1.8)
        p.handles.append(
            Line2D(
                [],
                [],
                color=c,
                linestyle=ls,
                label=label + (f" (seed {int(seeds[0])})" if len(seeds) > 1 else ""),
            )
        )
        used.append(sub)
    p.notes += notes
    if not used:
        p.no_data(ax, "the requested loops")
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\sigma(\gamma)-\sigma(0)\ [k_n]$")
    ax.ticklabel_format(style="sci", scilimits=(-2, 2))
    runs = (
        [
            _sel(
                ds,
                mu=float(u["mu"].values[0]),
                phi=float(u["phi"].values[0]),
                gamma0=float(u["gamma0"].values[0]),
                omega=float(u["omega"].values[0]),
            )
            for u in used
        ]
        if ds is not None
        else []
    )
    p.param_line(*used, *runs, extra=[f"phi = {fmt(phi)}"])
    return p.finish()


def _g_vs_phi(num: int, ds, analysis: AnalysisData, cfg: dict, log_y: bool):
    p = _Plot(num)
    ax = p.ax
    paper = PAPER[num]
    notes: list[str] = []
    mu = _pick_scalar(ds, "mu", cfg.get("mu"), paper["mu"][0], notes)
    at_mu = _sel(ds, mu=mu)
    omega = _pick_scalar(at_mu, "omega", _cfg_omega(cfg), paper.get("omega"), notes)
    base = _sel(at_mu, omega=omega, seed=_cfg_seeds(cfg), phi=cfg.get("phi"))
    if cfg.get("phi_offset") is not None and _n(base):
        keep = np.zeros(_n(base), dtype=bool)
        o = _offsets(base, analysis)
        for off in _as_list(cfg["phi_offset"]):
            keep |= np.abs(o - float(off)) <= 1e-6 * abs(float(off)) + 1e-9
        base = base.isel(run=np.flatnonzero(keep))
    g0s = _pick_list(base, "gamma0", cfg.get("gamma0"), paper.get("gamma0"), notes)
    series, subs = [], []
    for g in g0s:
        sub = _sel(base, gamma0=g)
        s = _aggregate(sub, "phi", label=rf"$\gamma_0$ = {fmt(g, True)}")
        if s.x.size == 0:
            p.missing_note(f"gamma0 = {fmt(g)}")
            continue
        series.append(s)
        subs.append(sub)
    p.notes += notes
    if log_y:
        ax.set_yscale("log")
    if series:
        p.series(ax, series, log_y=log_y)
    else:
        p.no_data(ax, f"mu = {fmt(mu)}, omega = {fmt(omega)}")
    pc = analysis.phi_c(mu) if mu is not None else math.nan
    if math.isfinite(pc):
        ax.axvline(pc, color="0.5", ls=":", lw=1)
        from matplotlib.lines import Line2D

        p.handles.append(Line2D([], [], color="0.5", ls=":", label=rf"$\phi_c$ = {pc:.4f}"))
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(_G_LABEL)
    p.param_line(*subs, extra=[f"mu = {fmt(mu)}"])
    return p.finish()


def _scaling_exponents(analysis: AnalysisData, notes: list[str]) -> dict[str, float]:
    sc = analysis.exponents.get("scaling", {}) if analysis.exponents else {}
    out = {}
    for k in ("b1", "b2", "A0", "A1"):
        out[k] = _val(sc.get(k))[0]
    if not all(math.isfinite(v) for v in out.values()):
        paper = sc.get("paper", {}) if isinstance(sc, dict) else {}
        fallback = {"b1": 1.00, "b2": 0.90, "A0": -1.13, "A1": 1.13}
        for k, v in out.items():
            if not math.isfinite(v):
                pv = _val(paper.get(k))[0]
                out[k] = pv if math.isfinite(pv) else fallback[k]
        notes.append(
            "Fitted scaling exponents missing in exponents.json: the paper's "
            "values (Eq. 20, E1) are used for the axes and the line."
        )
    return out


def _scaling_function(x: np.ndarray, A0: float, A1: float) -> np.ndarray:
    am = _analysis_module()
    if am is not None and hasattr(am, "scaling_function"):
        return np.asarray(am.scaling_function(x, A0, A1), dtype=float)
    with np.errstate(over="ignore", divide="ignore"):  # pragma: no cover
        return 1.0 / (1.0 + np.exp(A0 + A1 * np.log(x)))


def fig05(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(5, figsize=(6.8, 6.0))
    ax = p.ax
    notes: list[str] = []
    ex = _scaling_exponents(analysis, notes)
    omega = _pick_scalar(ds, "omega", _cfg_omega(cfg), PAPER[5].get("omega"), notes)
    base = _sel(ds, omega=omega, seed=_cfg_seeds(cfg), phi=cfg.get("phi"))
    if _n(base):
        mu_all = np.asarray(base["mu"].values, dtype=float)
        base = base.isel(run=np.flatnonzero(mu_all > 0))
    mus = _pick_list(base, "mu", cfg.get("mu"), None, notes)
    g0s = _pick_list(base, "gamma0", cfg.get("gamma0"), None, notes)
    offs = _as_list(cfg.get("phi_offset"))
    glin = _glin_lookup(ds, analysis, cfg)
    series, subs = [], []
    for mu in mus:
        for g in g0s:
            sub = _sel(base, mu=mu, gamma0=g)
            if _n(sub) == 0:
                continue
            o = _offsets(sub, analysis)
            keep = np.isfinite(o) & (o > 0)
            if offs is not None:
                km = np.zeros_like(keep)
                for off in offs:
                    km |= np.abs(o - float(off)) <= 1e-6 * abs(float(off)) + 1e-9
                keep &= km
            if not keep.any():
                continue
            sub = sub.isel(run=np.flatnonzero(keep))
            o = o[keep]
            G = np.asarray(sub["G_storage"].values, dtype=float)
            nz = np.asarray(sub["G_storage_noise"].values, dtype=float)
            gl = np.array(
                [
                    glin.get((canon(mu), canon(float(ph)), int(sd)), (math.nan,))[0]
                    for ph, sd in zip(sub["phi"].values, sub["seed"].values, strict=True)
                ]
            )
            with np.errstate(invalid="ignore", divide="ignore"):
                x = g / (mu ** ex["b1"] * o ** ex["b2"])
                y = G / gl
                ny = nz / gl
            order = np.argsort(x)
            series.append(
                Series(rf"({fmt(g, True)}, {fmt(mu, True)})", x[order], y[order], ny[order])
            )
            subs.append(sub)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if series:
        p.series(ax, series, log_y=True, linestyle="none")
        xs = np.concatenate([s.x[np.isfinite(s.x) & (s.x > 0)] for s in series])
        if xs.size:
            xx = np.logspace(math.log10(xs.min()) - 0.3, math.log10(xs.max()) + 0.3, 200)
            ax.plot(xx, _scaling_function(xx, ex["A0"], ex["A1"]), "k-", lw=1.3, gid="F")
            from matplotlib.lines import Line2D

            p.handles.append(Line2D([], [], color="k", label=r"$\mathcal{F}(x)$, Eq. (E1)"))
    else:
        p.no_data(ax, "runs with mu > 0 at phi > phi_c (phi_offset or phi_c.csv needed)")
    p.notes += notes
    ax.set_xlabel(
        r"$\gamma_0/\{\mu^{b_1}(\phi-\phi_c)^{b_2}\}$"
        + f"  (b1 = {ex['b1']:.3g}, b2 = {ex['b2']:.3g})"
    )
    ax.set_ylabel(r"$G/G^{(\mathrm{lin})}$")
    p.param_line(*subs, extra=[f"A0 = {ex['A0']:.3g}, A1 = {ex['A1']:.3g}"])
    return p.finish(legend_kw={"ncol": 2, "fontsize": 5.5})


def _mu_plot(
    num: int,
    table: dict[float, tuple[float, float]],
    ylabel: str,
    what: str,
    zero_line: bool = False,
    ref_lines: Sequence[tuple[float, str]] = (),
):
    p = _Plot(num)
    ax = p.ax
    mus = list(table)
    x0 = _mu_log_axis(ax, mus)
    if not table:
        p.no_data(ax, what)
    else:
        x = np.array([x0 if m == 0 else m for m in mus], dtype=float)
        y = np.array([table[m][0] for m in mus])
        e = np.array([table[m][1] for m in mus])
        zero = np.array([m == 0 for m in mus])
        pos = ~zero
        if pos.any():
            p.series(ax, [Series(what, x[pos], y[pos], e[pos], e[pos])], errorbars=True)
        if zero.any():
            ax.plot(x[zero], y[zero], "o", color="C0", markerfacecolor="none", ms=8, gid="mu0")
            from matplotlib.lines import Line2D

            p.handles.append(
                Line2D(
                    [],
                    [],
                    color="C0",
                    marker="o",
                    markerfacecolor="none",
                    ls="none",
                    ms=8,
                    label=r"$\mu$ = 0 (frictionless)",
                )
            )
    if zero_line:
        ax.axhline(0.0, color="k", lw=0.8)
    for yv, lab in ref_lines:
        ax.axhline(yv, color="0.6", lw=0.8, ls="--")
        ax.text(
            1.0,
            yv,
            " " + lab,
            transform=ax.get_yaxis_transform(),
            fontsize=6,
            va="center",
            ha="left",
        )
    ax.set_xlabel(r"$\mu$")
    ax.set_ylabel(ylabel)
    return p, ax, x0


def _frictionless_closest(ds, analysis: AnalysisData, cfg: dict, idx: int) -> tuple | None:
    """mu = 0 value at phi_c+ (the analysis reports G0/Z0 for mu > 0 only).

    Private, minimal: for each seed the G_lin table row (idx 0: G_lin, 3: Z) at the
    smallest phi - phi_c > 0; mean over seeds, stderr std/sqrt(n) (NaN for one seed).
    """
    rows: dict[int, tuple[float, float]] = {}
    for (m, _ph, sd), r in _glin_lookup(ds, analysis, cfg).items():
        if float(m) != 0 or not (math.isfinite(r[2]) and r[2] > 0 and math.isfinite(r[idx])):
            continue
        if sd not in rows or r[2] < rows[sd][0]:
            rows[sd] = (r[2], r[idx])
    if not rows:
        return None
    v = np.array([x[1] for x in rows.values()])
    e = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return float(v.mean()), e


def _with_mu0(p_notes: list[str], table: dict, ds, analysis, cfg, idx: int, what: str) -> dict:
    mus = _as_list(cfg.get("mu"))
    wants0 = mus is None or any(float(m) == 0 for m in mus)
    if any(m == 0 for m in table) or not wants0:
        return table
    v = _frictionless_closest(ds, analysis, cfg, idx)
    if v is None:
        p_notes.append(
            f"No mu = 0 {what} (neither in exponents.json nor computable from the "
            "dataset): the frictionless point is absent."
        )
        return table
    p_notes.append(
        f"mu = 0: {what} at the smallest phi - phi_c > 0 of the G_lin table "
        "(computed here; exponents.json covers mu > 0)."
    )
    return {0.0: v, **table}


def fig06(ds, loops, analysis: AnalysisData, cfg: dict):
    notes: list[str] = []
    table = _restrict(_mu_table(analysis.exponents.get("G0")), _as_list(cfg.get("mu")))
    table = _with_mu0(notes, table, ds, analysis, cfg, 0, "G_lin")
    p, ax, _x0 = _mu_plot(6, table, r"$G_0\ [k_n]$", "G0(mu) in exponents.json")
    p.notes += notes
    p.param_line(ds, extra=["from exponents.json; dataset-wide"])
    return p.finish()


def fig07(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(7)
    ax = p.ax
    G0 = _mu_table(analysis.exponents.get("G0"))
    Z0 = _mu_table(analysis.exponents.get("Z0"))
    mus = _as_list(cfg.get("mu"))
    common = [m for m in G0 if m > 0 and any(_close(m, z) for z in Z0)]
    if mus is not None:
        for m in mus:
            if not any(_close(m, c) for c in common):
                p.missing_note(f"mu = {fmt(m)}")
        common = [m for m in common if any(_close(m, w) for w in mus)]
    if common:
        zk = {m: next(v for z, v in Z0.items() if _close(z, m)) for m in common}
        x = np.array([zk[m][0] - 3.0 for m in common])
        xe = np.array([zk[m][1] for m in common])
        y = np.array([G0[m][0] for m in common])
        ye = np.array([G0[m][1] for m in common])
        order = np.argsort(x)
        s = Series(
            r"$\mu$ > 0 (values from exponents.json)", x[order], y[order], ye[order], ye[order]
        )
        p.series(ax, [s], linestyle="none")
        if np.isfinite(xe).any():
            ax.errorbar(
                x, y, xerr=np.where(np.isfinite(xe), xe, 0), fmt="none", ecolor="C0", elinewidth=0.7
            )
        for xi, yi, m in zip(x, y, common, strict=True):
            ax.annotate(fmt(m), (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points")
        ok = np.isfinite(x) & np.isfinite(y)
        slope = (analysis.exponents.get("G0_vs_Z0") or {}).get("slope")
        k = _val(slope)[0]
        if not math.isfinite(k) and ok.sum() >= 1 and np.sum(x[ok] ** 2) > 0:
            # private fallback (analysis writes G0_vs_Z0.slope): LSQ through the origin
            k = float(np.sum(x[ok] * y[ok]) / np.sum(x[ok] ** 2))
        if math.isfinite(k) and ok.any():
            xx = np.linspace(0, max(float(x[ok].max()), 0) * 1.1, 50)
            ax.plot(xx, k * xx, "k-", lw=1.0)
            from matplotlib.lines import Line2D

            p.handles.append(
                Line2D([], [], color="k", label=rf"Eq. (22): $G_0$ = {k:.3g} $(Z_0-3)$")
            )
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
    else:
        p.no_data(ax, "G0 and Z0 (mu > 0) in exponents.json")
    ax.set_xlabel(r"$Z_0(\mu) - Z_{\mathrm{iso}}$  ($Z_{\mathrm{iso}}$ = 3)")
    ax.set_ylabel(r"$G_0\ [k_n]$")
    p.param_line(ds, extra=["from exponents.json; dataset-wide"])
    return p.finish()


def fig08(ds, loops, analysis: AnalysisData, cfg: dict):
    notes: list[str] = []
    table = _restrict(_mu_table(analysis.exponents.get("Z0")), _as_list(cfg.get("mu")))
    table = _with_mu0(notes, table, ds, analysis, cfg, 3, "Z")
    p, ax, _x0 = _mu_plot(
        8,
        table,
        r"$Z_0$ (contacts per particle, rattlers removed)",
        "Z0(mu) in exponents.json",
        ref_lines=[(3.0, "3"), (4.0, "4")],
    )
    p.notes += notes
    p.param_line(ds, extra=["from exponents.json; dataset-wide"])
    return p.finish()


def fig09(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(9, figsize=(6.6, 5.8))
    ax = p.ax
    notes: list[str] = []
    G0 = _mu_table(analysis.exponents.get("G0"))
    omega = _pick_scalar(ds, "omega", _cfg_omega(cfg), PAPER[9].get("omega"), notes)
    base = _sel(ds, omega=omega, seed=cfg.get("seeds"))
    if _n(base):
        base = base.isel(run=np.flatnonzero(np.asarray(base["mu"].values, float) > 0))
    mus = _pick_list(base, "mu", cfg.get("mu"), PAPER[9].get("mu"), notes)
    offs = None  # every phi > phi_c with a G_lin: the fig09 runs and the phi_c scan
    glin = _glin_lookup(ds, analysis, cfg)
    series, subs = [], []
    for mu in mus:
        g0 = next((v for m, v in G0.items() if _close(m, mu)), None)
        sub = _sel(base, mu=mu)
        if _n(sub) == 0 or g0 is None:
            p.missing_note(f"mu = {fmt(mu)}" + (" (G0 missing)" if g0 is None else ""))
            continue
        o = _offsets(sub, analysis)
        # one point per (phi, seed): G_lin
        pts: dict[tuple[str, int], tuple[float, float, float]] = {}
        for ph, sd, oo in zip(sub["phi"].values, sub["seed"].values, o, strict=True):
            if not (np.isfinite(oo) and oo > 0):
                continue
            if offs is not None and not any(abs(oo - f) <= 1e-6 * f + 1e-9 for f in offs):
                continue
            key = (canon(float(ph)), int(sd))
            if key not in pts:
                gl, nz = glin.get((canon(mu), key[0], key[1]), (math.nan,) * 4)[:2]
                pts[key] = (float(oo), gl, nz)
        if not pts:
            p.missing_note(f"mu = {fmt(mu)} (no phi > phi_c)")
            continue
        arr = np.array(list(pts.values()))
        # average seeds at equal offset
        xs = []
        for v in sorted(arr[:, 0]):
            if not xs or not _close(xs[-1], v, 1e-6):
                xs.append(v)
        y, nz = [], []
        for v in xs:
            m = _isclose_arr(arr[:, 0], v) & np.isfinite(arr[:, 1])
            y.append(np.mean(arr[m, 1]) - g0[0] if m.any() else np.nan)
            nz.append(
                math.sqrt(
                    np.nansum(arr[m, 2] ** 2) / max(m.sum(), 1) ** 2
                    + (g0[1] if math.isfinite(g0[1]) else 0.0) ** 2
                )
            )
        s = Series(rf"$\mu$ = {fmt(mu, True)}", np.array(xs), np.array(y), np.array(nz))
        series.append(s)
        subs.append(sub)
    ax.set_xscale("log")
    ax.set_yscale("log")
    p.notes += notes
    if series:
        p.series(ax, series, log_y=True)
        allx = np.concatenate([s.x for s in series])
        ally = np.concatenate([s.y for s in series])
        ok = np.isfinite(allx) & np.isfinite(ally) & (allx > 0) & (ally > 0)
        if ok.any():
            C = float(np.exp(np.mean(np.log(ally[ok]) - 0.5 * np.log(allx[ok]))))
            xx = np.logspace(math.log10(allx[ok].min()), math.log10(allx[ok].max()), 50)
            ax.plot(xx, C * xx**0.5, "k-", lw=1.2)
            from matplotlib.lines import Line2D

            p.handles.append(Line2D([], [], color="k", label=r"$\propto(\phi-\phi_c)^{1/2}$"))
    else:
        p.no_data(ax, "G_lin at phi > phi_c and G0 (exponents.json)")
    ax.set_xlabel(r"$\phi - \phi_c(\mu)$")
    ax.set_ylabel(r"$G^{(\mathrm{lin})} - G_0\ [k_n]$")
    # inset: a(mu)
    ain = _mu_table((analysis.exponents.get("a") or {}).get("per_mu"))
    ins = ax.inset_axes([0.62, 0.1, 0.34, 0.3])
    x0 = _mu_log_axis(ins, list(ain))
    if ain:
        mm = list(ain)
        xv = np.array([x0 if m == 0 else m for m in mm], dtype=float)
        yv = np.array([ain[m][0] for m in mm])
        ev = np.array([ain[m][1] for m in mm])
        ins.errorbar(
            xv,
            yv,
            yerr=np.where(np.isfinite(ev), ev, 0),
            fmt="o",
            ms=3,
            color="C3",
            capsize=1.5,
            elinewidth=0.7,
        )
        ins.axhline(0.5, color="k", lw=0.8)
        ov = _val((analysis.exponents.get("a") or {}).get("overall"))
        if math.isfinite(ov[0]):
            ins.set_title(f"a = {ov[0]:.3g} +- {ov[1]:.2g}", fontsize=6)
    else:
        ins.text(
            0.5,
            0.5,
            "no data for a(mu)",
            transform=ins.transAxes,
            color="red",
            fontsize=6,
            ha="center",
            va="center",
            gid="no_data",
        )
        log.warning("Fig. 9: no data for a(mu) (exponents.json)")
    ins.set_xlabel(r"$\mu$", fontsize=6, labelpad=1)
    ins.set_ylabel(r"$a$", fontsize=6, labelpad=1)
    ins.tick_params(labelsize=5)
    p.param_line(*subs, extra=[])
    return p.finish(legend_kw={"loc": "upper left"})


def _vs_omega(num: int, ds, analysis: AnalysisData, cfg: dict, loss: bool):
    p = _Plot(num)
    ax = p.ax
    paper = PAPER[num]
    notes: list[str] = []
    mu = _pick_scalar(ds, "mu", cfg.get("mu"), paper["mu"][0], notes)
    at_mu = _sel(ds, mu=mu)
    g0 = _pick_scalar(at_mu, "gamma0", cfg.get("gamma0"), paper["gamma0"][0], notes)
    base = _sel(at_mu, gamma0=g0, seed=_cfg_seeds(cfg), omega=cfg.get("omega"))
    offs = _as_list(cfg.get("phi_offset")) or paper["phi_offset"]
    var, nvar = ("G_loss", "G_loss_noise") if loss else ("G_storage", "G_storage_noise")
    series, subs = [], []
    for off in offs:
        sub = _sel_offset(base, analysis, float(off))
        s = _aggregate(
            sub, "omega", var=var, noise_var=nvar, label=rf"$\phi-\phi_c$ = {fmt(off, True)}"
        )
        if s.x.size == 0:
            p.missing_note(f"phi - phi_c = {fmt(off)}")
            continue
        series.append(s)
        subs.append(sub)
    p.notes += notes
    ax.set_xscale("log")
    if loss:
        ax.set_yscale("log")
    if series:
        p.series(ax, series, log_y=loss)
        if loss:
            allx = np.concatenate([s.x for s in series])
            ally = np.concatenate([s.y for s in series])
            ok = np.isfinite(ally) & (ally > 0)
            if ok.any():
                C = float(np.exp(np.mean(np.log(ally[ok]) - np.log(allx[ok]))))
                xx = np.logspace(math.log10(allx[ok].min()), math.log10(allx[ok].max()), 20)
                ax.plot(xx, C * xx, "k-", lw=1.2)
                from matplotlib.lines import Line2D

                p.handles.append(Line2D([], [], color="k", label=r"$G''\propto\omega$"))
    else:
        p.no_data(ax, f"mu = {fmt(mu)}, gamma0 = {fmt(g0)}, phi - phi_c = {offs}")
    ax.set_xlabel(r"$\omega\ [\tau^{-1}]$")
    ax.set_ylabel(r"$G''\ [k_n]$" if loss else _G_LABEL)
    p.param_line(*subs, extra=[f"mu = {fmt(mu)}, gamma0 = {fmt(g0)}"])
    return p.finish()


def fig13(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(13)
    ax = p.ax
    paper = PAPER[13]
    notes: list[str] = []
    phi = _pick_scalar(ds, "phi", cfg.get("phi"), paper["phi"], notes)
    at_phi = _sel(ds, phi=phi)
    omega = _pick_scalar(at_phi, "omega", _cfg_omega(cfg), paper.get("omega"), notes)
    base = _sel(at_phi, omega=omega, seed=_cfg_seeds(cfg))
    mus = _pick_list(base, "mu", cfg.get("mu"), paper["mu"], notes)
    series, subs = [], []
    for mu in mus:
        sub = _sel(base, mu=mu, gamma0=cfg.get("gamma0"))
        s = _aggregate(sub, "gamma0")
        if s.x.size < 3:
            p.missing_note(f"mu = {fmt(mu)} (needs >= 3 gamma0)")
            continue
        q = _q_curve(s.x, s.y, cfg)
        wk = _weak_mask(s, True)
        wq = wk.copy()
        wq[1:] |= wk[:-1]
        wq[:-1] |= wk[1:]
        series.append(Series(rf"$\mu$ = {fmt(mu, True)}", s.x, q, np.full_like(q, np.nan), weak=wq))
        subs.append(sub)
    p.notes += notes
    ax.set_xscale("log")
    ax.axhline(0.0, color="k", lw=0.8)
    if series:
        p.series(ax, series)
    else:
        p.no_data(ax, f"phi = {fmt(phi)}, mu = {[fmt(m) for m in mus]}")
    ax.set_xlabel(r"$\gamma_0$")
    ax.set_ylabel(r"$Q = d^2\ln(G/k_n)/d(\ln\gamma_0)^2$")
    p.param_line(*subs, extra=[f"phi = {fmt(phi)}"])
    return p.finish()


def _q_peak_from_ds(ds, phi: float, cfg: dict) -> dict[float, tuple[float, float]]:
    """Fallback when exponents.json lacks Q_peak: ``analysis.Q_peak`` of the mean curve.

    Only points with G above 3x noise are used (as in the analysis step).
    """
    out: dict[float, tuple[float, float]] = {}
    st = _analysis_settings(cfg)
    am = _analysis_module()
    at = _sel(ds, phi=phi, seed=_cfg_seeds(cfg), omega=_cfg_omega(cfg))
    for mu in _values(at, "mu"):
        s = _aggregate(_sel(at, mu=mu), "gamma0")
        keep = ~_weak_mask(s, True) & np.isfinite(s.y)
        x, y = s.x[keep], s.y[keep]
        if x.size < 3:
            continue
        if am is not None and hasattr(am, "Q_peak"):
            q, _g = am.Q_peak(
                x, y, gamma0_min=st.get("Q_gamma0_min"), smooth=int(st.get("Q_smooth", 0) or 0)
            )
        else:  # pragma: no cover
            qq = _q_curve(x, y, cfg)
            q = float(np.nanmax(qq)) if np.isfinite(qq).any() else math.nan
        if math.isfinite(q):
            out[mu] = (float(q), math.nan)
    return out


def fig14(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(14)
    ax = p.ax
    qp = analysis.exponents.get("Q_peak") if analysis.exponents else None
    tables: dict[float, dict[float, tuple[float, float]]] = {}
    if isinstance(qp, dict):
        for k, v in qp.items():
            try:
                tables[float(k)] = _mu_table(v)
            except ValueError:
                continue
    phis = [float(v) for v in (_as_list(cfg.get("phi")) or PAPER[14]["phi"])]
    mus = None  # every mu with a Q_peak at that phi (the analysis uses all of them)
    chosen: list[tuple[float, dict]] = []
    for ph in phis:
        t = next((v for k, v in tables.items() if _close(k, ph)), None)
        if t is None and ds is not None:
            t = _q_peak_from_ds(ds, ph, cfg)
            if t:
                p.notes.append(
                    f"Q_peak at phi = {fmt(ph)} computed here from the dataset "
                    "(not in exponents.json)."
                )
        if not t:
            p.missing_note(f"phi = {fmt(ph)}")
            continue
        chosen.append((ph, _restrict(t, mus)))
    allmu = sorted({m for _, t in chosen for m in t})
    x0 = _mu_log_axis(ax, allmu)
    series = []
    for ph, t in chosen:
        mm = list(t)
        x = np.array([x0 if m == 0 else m for m in mm], dtype=float)
        y = np.array([t[m][0] for m in mm])
        e = np.array([t[m][1] for m in mm])
        series.append(
            Series(
                rf"$\phi$ = {ph:.3f}",
                x,
                y,
                np.full_like(y, np.nan),
                e if np.isfinite(e).any() else None,
            )
        )
    ax.axhline(0.0, color="k", lw=0.8)
    if series:
        p.series(ax, series)
    else:
        p.no_data(ax, f"Q_peak at phi = {phis}")
    ax.set_xlabel(r"$\mu$")
    ax.set_ylabel(r"$Q_{\mathrm{peak}}$")
    p.param_line(ds, extra=["Q_peak from exponents.json; dataset-wide"])
    return p.finish()


def fig16(ds, loops, analysis: AnalysisData, cfg: dict):
    p = _Plot(16)
    ax = p.ax
    paper = PAPER[16]
    notes: list[str] = []
    mu = _pick_scalar(ds, "mu", cfg.get("mu"), paper["mu"][0], notes)
    at_mu = _sel(ds, mu=mu)
    g0 = _pick_scalar(
        at_mu, "gamma0", cfg.get("gamma0", cfg.get("_phi_c_gamma0")), paper["gamma0"][0], notes
    )
    at = _sel(at_mu, gamma0=g0)
    omega = _pick_scalar(
        at, "omega", cfg.get("omega", cfg.get("_phi_c_omega")), paper.get("omega"), notes
    )
    base = _sel(at, omega=omega, phi=cfg.get("phi"))
    seeds = _as_list(cfg.get("seeds"))
    if seeds is None:
        seeds = [int(s) for s in _values(base, "seed")][:2]
    series, subs = [], []
    for i, sd in enumerate(seeds):
        sub = _sel(base, seed=int(sd))
        s = _aggregate(sub, "phi", label=f"sample {i + 1} (seed {int(sd)})")
        if s.x.size == 0:
            p.missing_note(f"seed {sd}")
            continue
        s.err = s.noise.copy()
        series.append(s)
        subs.append(sub)
    p.notes += notes
    gth = _g_th(cfg)
    ax.set_yscale("symlog", linthresh=gth / 10.0)
    if series:
        p.series(ax, series)
        for i, sd in enumerate(seeds):
            pc = analysis.phi_c(mu, int(sd)) if mu is not None else math.nan
            if math.isfinite(pc):
                ax.axvline(pc, color=f"C{i}", ls=":", lw=0.8)
    else:
        p.no_data(ax, f"mu = {fmt(mu)}, gamma0 = {fmt(g0)}, seeds = {seeds}")
    ax.axhline(gth, color="k", ls="--", lw=0.9)
    from matplotlib.lines import Line2D

    p.handles.append(Line2D([], [], color="k", ls="--", label=rf"$G_{{th}}$ = {fmt(gth)} $k_n$"))
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(_G_LABEL + " (symlog)")
    p.param_line(*subs, extra=[f"mu = {fmt(mu)}, gamma0 = {fmt(g0)}"])
    return p.finish()


def fig17(ds, loops, analysis: AnalysisData, cfg: dict):
    table = _restrict(dict(sorted(analysis.phi_c_mean.items())), _as_list(cfg.get("mu")))
    p, ax, x0 = _mu_plot(17, table, r"$\phi_c$", "phi_c (phi_c.csv, seed = mean rows)")
    rows = [(m, s, v) for m, s, v in analysis.phi_c_rows if m in table or not table]
    if rows and table:
        xs = [x0 if m == 0 else m for m, _s, _v in rows]
        ax.plot(xs, [v for _m, _s, v in rows], ".", color="0.6", ms=3, gid="seeds")
    seeds = sorted({s for _m, s, _v in analysis.phi_c_rows})
    p.param_line(ds, extra=[f"seeds: {len(seeds)}; dataset-wide"])
    return p.finish()


# --------------------------------------------------------------------------- public wrappers


def fig01(ds, loops, analysis, cfg):
    return _g_vs_gamma0(1, ds, analysis, cfg)


def fig02(ds, loops, analysis, cfg):
    return _loops_plot(2, loops, cfg, frictionless_dotted=False, ds=ds)


def fig03(ds, loops, analysis, cfg):
    return _g_vs_phi(3, ds, analysis, cfg, log_y=False)


def fig04(ds, loops, analysis, cfg):
    return _g_vs_phi(4, ds, analysis, cfg, log_y=True)


def fig10(ds, loops, analysis, cfg):
    return _vs_omega(10, ds, analysis, cfg, loss=False)


def fig11(ds, loops, analysis, cfg):
    return _vs_omega(11, ds, analysis, cfg, loss=True)


def fig12(ds, loops, analysis, cfg):
    return _g_vs_gamma0(12, ds, analysis, cfg)


def fig15(ds, loops, analysis, cfg):
    return _loops_plot(15, loops, cfg, frictionless_dotted=True, ds=ds)


FIGURES: dict[int, Callable] = {
    1: fig01,
    2: fig02,
    3: fig03,
    4: fig04,
    5: fig05,
    6: fig06,
    7: fig07,
    8: fig08,
    9: fig09,
    10: fig10,
    11: fig11,
    12: fig12,
    13: fig13,
    14: fig14,
    15: fig15,
    16: fig16,
    17: fig17,
}


_RUN_KEYS = ("mu", "phi", "gamma0", "phi_offset", "omega", "seeds")


def _union(values: Iterable[Any]) -> list[float]:
    out: list[float] = []
    for v in values:
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if not any(_close(f, o) for o in out):
            out.append(f)
    return out


def figure_config(config: dict | None, fig: int) -> dict:
    """The figure's parameter block, normalised to flat keys.

    ``config['figures']['figNN']`` (also ``fig1`` / ``1``) in the layout of
    ``workflow/schemas/config.schema.yaml``: ``runs`` (a list of run blocks with
    ``mu, phi | phi_offset, gamma0, omega, seeds`` lists), ``phi_c_mu``, ``seeds``.
    The run blocks are merged into the union of each key (explicit top-level keys
    win), ``phi_c_mu`` supplies ``mu`` where no run block does. Global defaults go
    into ``_omega_default`` (``shear.omega``), ``_seeds_default``
    (``figure_seeds``), ``_phi_c_gamma0`` / ``_phi_c_omega`` (``phi_c`` block);
    ``_global`` holds the whole config.
    """
    config = config or {}
    sect = config.get("figures", config) or {}
    raw = None
    for key in (f"fig{fig:02d}", f"fig{fig}", fig, str(fig)):
        if isinstance(sect, dict) and key in sect:
            raw = sect[key]
            break
    block = dict(raw or {})
    runs = block.get("runs")
    if isinstance(runs, list) and runs:
        for key in _RUN_KEYS:
            if key in block:
                continue
            vals = _union(
                v for r in runs if isinstance(r, dict) for v in (_as_list(r.get(key)) or [])
            )
            if vals:
                block[key] = [int(v) for v in vals] if key == "seeds" else vals
    if block.get("mu") is None and block.get("phi_c_mu") is not None:
        block["mu"] = _union(_as_list(block["phi_c_mu"]))
    shear = config.get("shear") if isinstance(config.get("shear"), dict) else {}
    pc = config.get("phi_c") if isinstance(config.get("phi_c"), dict) else {}
    block["_omega_default"] = shear.get("omega")
    fs = config.get("figure_seeds")
    block["_seeds_default"] = [int(x) for x in _as_list(fs)] if fs else None
    block["_phi_c_gamma0"] = pc.get("gamma0")
    block["_phi_c_omega"] = pc.get("omega") if pc.get("omega") is not None else shear.get("omega")
    block["_global"] = config
    return block


def _cfg_omega(cfg: dict) -> Any:
    return cfg.get("omega") if cfg.get("omega") is not None else cfg.get("_omega_default")


def _cfg_seeds(cfg: dict) -> Any:
    return cfg.get("seeds") if cfg.get("seeds") is not None else cfg.get("_seeds_default")


def build_figure(fig: int, dataset_path, loops_path, analysis_dir, config: dict | None):
    """Draw figure ``fig`` and return the matplotlib Figure (nothing written)."""
    fig = int(fig)
    if fig not in FIGURES:
        from jamshear.errors import JamshearError

        raise JamshearError(f"figure {fig!r} is not allowed: choose 1..17")
    ds = _open_xr(dataset_path, "dataset")
    loops = _open_xr(loops_path, "loops file") if fig in (2, 15) else None
    analysis = load_analysis(analysis_dir)
    return FIGURES[fig](ds, loops, analysis, figure_config(config, fig))


def make_figure(
    fig: int, dataset_path, loops_path, analysis_dir, config: dict | None, out_png
) -> None:
    """Draw figure ``fig`` (1..17); write ``out_png`` and its ``.pdf`` twin atomically."""
    f = build_figure(fig, dataset_path, loops_path, analysis_dir, config)
    caption = getattr(f, "_jamshear_caption", CAPTIONS[int(fig)])
    out_png = Path(out_png)
    out_pdf = out_png.with_suffix(".pdf")
    from jamshear.provenance import provenance

    prov = provenance()
    with atomic_path(out_png) as tmp:
        f.savefig(
            tmp,
            format="png",
            dpi=130,
            metadata={
                "Title": f"Fig. {int(fig)}",
                "Description": caption,
                "Software": f"jamshear {prov['jamshear_version']} ({prov['git_commit']})",
            },
        )
    with atomic_path(out_pdf) as tmp:
        f.savefig(
            tmp,
            format="pdf",
            metadata={
                "Title": f"Fig. {int(fig)}",
                "Subject": caption[:2000],
                "Creator": f"jamshear {prov['jamshear_version']}",
            },
        )
