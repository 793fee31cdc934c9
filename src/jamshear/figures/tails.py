"""The model-free collapse of the study at the paper's conditions: G/G_lin against x =
gamma0 / gamma_c(curve), one colour per mu (docs/gallery/paper_conditions_tails.png).

No exponent enters x (gamma_c is each curve's own crossover, G/G_lin = 1/2), so Eq. 17
puts every curve of every mu on one F(x): where the colours part, no b1 can bring them
together, and the tail window of :func:`jamshear.analysis.tails.tail_collapse` is
shaded. Drawn from the summary's ``collapse`` rows (no data of its own); written with
its provenance, atomically.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .plot import MARKERS, save_png

__all__ = ["tails_figure", "write_tails_figure"]

_COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange"]


def tails_figure(rows: Sequence[Mapping[str, Any]], pairs: Sequence[Mapping[str, Any]] = ()):
    """The figure (a :class:`matplotlib.figure.Figure`) of the ``collapse`` rows (``mu,
    seed, dphi, x, F``): every point with 0 < F, a line per curve; ``pairs``
    (:func:`~jamshear.analysis.tails.tail_collapse`) shade their x window."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 5.0), dpi=100)
    ax = fig.add_subplot(1, 1, 1)
    mus = sorted({float(r["mu"]) for r in rows})
    seeds = sorted({int(r["seed"]) for r in rows})
    for p in pairs:
        lo, hi = p["x_window"]
        ax.axvspan(lo, hi, color="0.9", zorder=0)
    for i, mu in enumerate(mus):
        colour = _COLOURS[i % len(_COLOURS)]
        for j, seed in enumerate(seeds):
            mine = [r for r in rows if float(r["mu"]) == mu and int(r["seed"]) == seed]
            for dphi in sorted({float(r["dphi"]) for r in mine}):
                c = sorted((r for r in mine if float(r["dphi"]) == dphi), key=lambda r: r["x"])
                x = np.array([r["x"] for r in c], dtype=float)
                F = np.array([r["F"] for r in c], dtype=float)
                ok = np.isfinite(x) & np.isfinite(F) & (x > 0) & (F > 0)
                ax.plot(x[ok], F[ok], "-", color=colour, alpha=0.35, lw=0.8)
                ax.plot(x[ok], F[ok], MARKERS[j % len(MARKERS)], color=colour, ms=3.5,
                        mfc="none", alpha=0.8)  # fmt: skip
        ax.plot([], [], "-o", color=colour, mfc="none", label=f"mu = {mu:g}")
    for j, seed in enumerate(seeds):
        ax.plot([], [], MARKERS[j % len(MARKERS)], color="0.3", mfc="none", label=f"sample {seed}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$x = \gamma_0 / \gamma_c$ (each curve's own crossover)")
    ax.set_ylabel(r"$G / G^{(\mathrm{lin})}$")
    ax.axhline(0.5, color="0.6", lw=0.6, ls=":")
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title("Model-free collapse at the paper's conditions (N = 4000, omega = 1e-4)",
                 fontsize=9)  # fmt: skip
    fig.subplots_adjust(left=0.13, right=0.97, top=0.92, bottom=0.12)
    return fig


def write_tails_figure(
    path: str | Path, rows: Sequence[Mapping[str, Any]], pairs: Sequence[Mapping[str, Any]] = ()
) -> None:
    """:func:`tails_figure` as a PNG at ``path``, atomically, with its provenance."""
    save_png(tails_figure(rows, pairs), path, "paper conditions: model-free collapse", dpi=110)
