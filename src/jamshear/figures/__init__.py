"""Figures 1-17 of Otsuki & Hayakawa, PRE 95, 062902 (2017), drawn from our data, and
Fig. 18 beyond the paper (App. A's open question: |G*| against omega, :mod:`.gstar`).

Public API
----------
``make_figure(fig, dataset_path, loops_path, analysis_dir, config, out_png)``
    draws figure ``fig`` (1..18) and writes ``out_png`` and ``out_png`` with the
    suffix ``.pdf``, each atomically (:func:`jamshear.provenance.atomic_path`).
``build_figure(fig, dataset_path, loops_path, analysis_dir, config)``
    the same without writing; returns the :class:`matplotlib.figure.Figure`.
``FIGURES``
    figure number -> function ``(ds, loops, analysis, cfg)``; the curve figures are
    :class:`FigureSpec` entries of ``SPECS`` drawn by :func:`render`, the others
    (loops, collapse, tables against mu, samples) keep their own function.
``CAPTIONS``
    the base caption of every figure (the report and ``workflow/report/*.rst`` use them).

Layout: :mod:`.inputs` (files, config block), :mod:`.select` (data selection, shared
with the report), :mod:`.derived` (offsets, G_lin, Q via :mod:`jamshear.analysis`),
:mod:`.plot` (the plotting helper, the open-symbol rule), :mod:`.captions`,
:mod:`.specs` + :mod:`.render` (curve figures), :mod:`.loops`, :mod:`.collapse`,
:mod:`.tables`, :mod:`.samples`, :mod:`.gstar` (special figures), :mod:`.registry`.

Selection rule: a figure selects runs by the values in its config block; a key
that is absent falls back to the paper's value if the dataset holds it, else to
what the dataset holds (the figure's parameter line and caption then say so).
Requested values without data are named in a visible "no data for ..." note and
logged as a warning; a figure without any data is still drawn (with the note).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.provenance import atomic_path, provenance

from .captions import CAPTIONS, TITLES, write_rst
from .inputs import AnalysisData, figure_config, load_analysis, open_xr
from .plot import NOISE_FACTOR, save_png
from .registry import FIGURES, LOOP_FIGURES, SPECIAL
from .render import render
from .select import fmt
from .specs import SPECS, FigureSpec

__all__ = [
    "CAPTIONS",
    "FIGURES",
    "NOISE_FACTOR",
    "SPECIAL",
    "SPECS",
    "TITLES",
    "AnalysisData",
    "FigureSpec",
    "build_figure",
    "figure_config",
    "fmt",
    "load_analysis",
    "make_figure",
    "render",
    "write_rst",
]


def build_figure(
    fig: int, dataset_path: Any, loops_path: Any, analysis_dir: Any, config: dict | None
):
    """Draw figure ``fig`` and return the matplotlib Figure (nothing written)."""
    fig = int(fig)
    if fig not in FIGURES:
        raise JamshearError(f"figure {fig!r} is not allowed: choose 1..{max(FIGURES)}")
    ds = open_xr(dataset_path, "dataset")
    loops = open_xr(loops_path, "loops file") if fig in LOOP_FIGURES else None
    analysis = load_analysis(analysis_dir)
    return FIGURES[fig](ds, loops, analysis, figure_config(config, fig))


def make_figure(
    fig: int, dataset_path: Any, loops_path: Any, analysis_dir: Any, config: dict | None, out_png
) -> None:
    """Draw figure ``fig`` (1..18); write ``out_png`` and its ``.pdf`` twin atomically."""
    f = build_figure(fig, dataset_path, loops_path, analysis_dir, config)
    caption = getattr(f, "_jamshear_caption", CAPTIONS[int(fig)])
    out_png = Path(out_png)
    out_pdf = out_png.with_suffix(".pdf")
    prov = provenance()
    save_png(f, out_png, f"Fig. {int(fig)}", caption)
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
