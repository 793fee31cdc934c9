"""The one plotting helper of the figures: a figure under construction, the noise rule.

Noise rule: a point whose value is below :data:`NOISE_FACTOR` times its noise estimate
(``G < 3 G_storage_noise``; for fitted quantities, value < 3 x stderr), or that is <= 0
on a logarithmic axis, is drawn with an open symbol; non-positive values on a log axis
are drawn at the lower edge with an open down-triangle.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot, no global
backend switch), i.e. rendered by Agg.
"""

from __future__ import annotations

import logging
import math
import textwrap
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from jamshear.naming import close

from .captions import CAPTIONS, OPEN_NOTE, heading
from .select import Series, fmt, n_rows, values

log = logging.getLogger("jamshear.figures")

#: open-symbol rule: value < NOISE_FACTOR * noise
NOISE_FACTOR = 3.0
MARKERS = ["o", "s", "^", "D", "<", ">", "p", "h", "*", "X", "P", "d"]  # "v": floor
G_LABEL = r"$G\ [k_n]$"


def weak_mask(s: Series, log_y: bool) -> np.ndarray:
    """The points of ``s`` drawn open: below 3x noise, <= 0 on a log axis, or marked weak."""
    w = np.zeros(len(s.y), dtype=bool)
    with np.errstate(invalid="ignore"):
        fin = np.isfinite(s.noise)
        w[fin] = s.y[fin] < NOISE_FACTOR * s.noise[fin]
        if log_y:
            w |= s.y <= 0
    if s.weak is not None:
        w |= np.asarray(s.weak, dtype=bool)
    return w


class Plot:
    """A figure under construction: axes, legend handles, notes, caption.

    ``rows`` > 1 stacks that many panels sharing the x axis (:attr:`axes`, top first;
    :attr:`ax` is the top one, which gets the legend).
    """

    def __init__(self, num: int, figsize: tuple[float, float] = (6.4, 5.6), rows: int = 1):
        from matplotlib.figure import Figure

        self.num = num
        self.fig = Figure(figsize=figsize, dpi=100)
        self.fig.subplots_adjust(left=0.14, right=0.96, top=0.86, bottom=0.21, hspace=0.08)
        self.ax = self.fig.add_subplot(rows, 1, 1)
        self.axes = [self.ax] + [
            self.fig.add_subplot(rows, 1, i + 1, sharex=self.ax) for i in range(1, rows)
        ]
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
        legend: bool = True,
    ) -> None:
        """Draw curves: a line through all points, filled/open markers, error bars.

        ``legend``: add a legend handle per curve (off for a second panel of the same
        curves)."""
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
            weak = weak_mask(s, log_y)[ok]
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
            if legend:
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
        self.note(f"No data for {what}.")

    def note(self, text: str) -> None:
        """A note for the caption, once (two panels of one figure may find the same)."""
        if text not in self.notes:
            self.notes.append(text)

    def missing_note(self, what: str) -> None:
        """One requested curve without data: named in the corner note and the caption."""
        if what not in self.missing:
            self.missing.append(what)
            log.warning("Fig. %d: no data for %s", self.num, what)

    def param_line(self, *subs, extra: Iterable[str] = ()) -> None:
        """N, omega, periods of the runs actually used, plus figure-specific items."""
        parts = list(extra)
        ns, ws, ps = set(), set(), set()
        for sub in subs:
            if sub is None or n_rows(sub) == 0:
                continue
            for key, bag in (("N", ns), ("n", ns), ("omega", ws)):
                if key in sub.variables:
                    for v in values(sub, key):
                        bag.add(fmt(v) if key == "omega" else str(int(v)))
            if "G_storage_period" in sub.variables:
                arr = np.asarray(sub["G_storage_period"].values, dtype=float)
                if arr.ndim == 2:
                    for k in np.unique(np.isfinite(arr).sum(axis=1)):
                        ps.add(str(int(k)))
            elif "periods" in sub.variables:
                for v in values(sub, "periods"):
                    ps.add(str(int(v)))
        parts.append("N = " + (", ".join(sorted(ns, key=int)) if ns else "?"))
        parts.append("omega = " + (", ".join(sorted(ws, key=float)) if ws else "?") + " 1/tau")
        parts.append("periods = " + (", ".join(sorted(ps, key=int)) if ps else "?"))
        self.params = parts

    # -- finishing -----------------------------------------------------------
    def caption(self) -> str:
        """The full caption: base caption, open-symbol note, missing data, figure notes."""
        text = f"Fig. {self.num}. " + CAPTIONS[self.num]
        if self.open_used:
            text += " " + OPEN_NOTE
        if self.missing:
            text += " No data for " + "; ".join(self.missing) + "."
        for n in self.notes:
            text += " " + n
        return text

    def finish(self, ax: Any = None, legend: bool = True, legend_kw: dict | None = None):
        """Legend, title, parameter line and caption; returns the finished Figure."""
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
        self.fig.suptitle(heading(self.num), fontsize=10, y=0.985)
        self.fig.text(0.5, 0.935, "; ".join(self.params), ha="center", fontsize=7, gid="params")
        cap = self.caption()
        self.fig.text(
            0.02, 0.01, textwrap.fill(cap, 125), ha="left", va="bottom", fontsize=6, gid="caption"
        )
        self.fig._jamshear_caption = cap  # type: ignore[attr-defined]
        return self.fig


def mu_log_axis(ax: Any, mus: Sequence[float]) -> float | None:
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
        return "0" if close(x, x0) else base(x)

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


def power_guide(
    p: Plot, ax: Any, series: list[Series], slope: float, label: str, n: int = 50
) -> None:
    """A guide line C x^slope through the positive points of ``series`` (least squares in log).

    C = exp(mean(ln y - slope ln x)); drawn over the x range of those points.
    """
    from matplotlib.lines import Line2D

    allx = np.concatenate([s.x for s in series])
    ally = np.concatenate([s.y for s in series])
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(allx) & np.isfinite(ally) & (allx > 0) & (ally > 0)
    if not ok.any():
        return
    C = float(np.exp(np.mean(np.log(ally[ok]) - slope * np.log(allx[ok]))))
    xx = np.logspace(math.log10(allx[ok].min()), math.log10(allx[ok].max()), n)
    ax.plot(xx, C * xx**slope, "k-", lw=1.2)
    p.handles.append(Line2D([], [], color="k", label=label))


def save_png(fig: Any, path: Any, title: str, description: str = "", dpi: int = 130) -> None:
    """Write ``fig`` as a PNG at ``path`` atomically, its title, description and the
    jamshear version and commit in the PNG's metadata (the one writer of a figure's PNG)."""
    from jamshear.provenance import atomic_path, provenance

    prov = provenance()
    meta = {"Title": title}
    if description:
        meta["Description"] = description
    meta["Software"] = f"jamshear {prov['jamshear_version']} ({prov['git_commit']})"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, metadata=meta)
