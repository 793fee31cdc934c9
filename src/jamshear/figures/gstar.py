"""Figure 18, beyond the paper: App. A's open question, Tighe's |G*| ~ omega^(1/2).

The paper (App. A) did not see Tighe's |G*| ~ omega^(1/2) and says its omega range was
too small for the condition omega tau > dZ^2 = (Z - Z_iso)^2. This figure shows what
decides it: |G*| = hypot(G, G'') (top) and the phase angle delta = atan(G''/G) (bottom)
against omega, one curve per phi - phi_c (seed means, error bars the seed spread, as
the curve figures of :mod:`.render`), dZ^2 of each curve's runs as a dashed vertical line
in the curve's colour, an omega^(1/2) guide through the points above dZ^2, and 45 deg
(G'' = G: the phase of G* ~ (i omega)^(1/2)) on the phase panel. The runs: the config's
``figures.fig18`` block if it names runs, else Fig. 10's
(:data:`jamshear.figures.inputs.RUN_SET_FALLBACK`). The report's claim
``appA_gstar_sqrt`` judges the slope on the same runs.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from .derived import G_STAR, G_STAR_NOISE, PHASE, PHASE_NOISE, complex_modulus, delta_z
from .inputs import RUN_SET_FALLBACK, AnalysisData
from .plot import Plot, power_guide
from .render import Drawn, draw
from .select import Series, fmt
from .specs import FigureSpec

#: the top panel: |G*| against omega, one curve per phi - phi_c (Fig. 10's selection)
MODULUS = FigureSpec(
    num=18,
    paper_num=RUN_SET_FALLBACK[18],
    x="omega",
    group="phi_offset",
    fixed=("mu", "gamma0"),
    y=G_STAR,
    noise=G_STAR_NOISE,
    filters=("seed", "omega"),
    yscale="log",
    ylabel=r"$|G^*|\ [k_n]$",
    group_label=r"$\phi-\phi_c$ = {v}",
    group_text="phi - phi_c = {v}",
    no_data="mu = {mu}, gamma0 = {gamma0}, phi - phi_c = {groups}",
)
#: the bottom panel: the phase angle of the same runs
PHASE_ANGLE = replace(
    MODULUS,
    y=PHASE,
    noise=PHASE_NOISE,
    yscale="linear",
    xlabel=r"$\omega\ [\tau^{-1}]$",
    ylabel=r"$\delta = \arctan(G''/G)$ [deg]",
)
#: the phase angle of G* ~ (i omega)^(1/2): G'' = G
SQRT_PHASE_DEG = 45.0
#: a dZ^2 further than this factor outside the omega range drawn is named, not drawn
DZ2_MARGIN = 10.0


def dz2_of(sub: Any) -> float:
    """dZ^2 = (Z - Z_iso)^2 of the runs ``sub`` (:func:`.derived.delta_z`)."""
    dz = delta_z(sub)
    return dz * dz if math.isfinite(dz) else math.nan


def above(s: Series, limit: float) -> Series:
    """The points of ``s`` at x > ``limit`` (Tighe's window omega tau > dZ^2)."""
    keep = s.x > limit if math.isfinite(limit) else np.zeros(s.x.size, dtype=bool)
    err = s.err[keep] if s.err is not None else None
    return Series(s.label, s.x[keep], s.y[keep], s.noise[keep], err)


def _mark_dz2(p: Plot, drawn: Drawn) -> list[float]:
    """The dashed dZ^2 line of every curve (its colour) on every panel; returns dZ^2."""
    from matplotlib.lines import Line2D

    xs = np.concatenate([s.x for s in drawn.series]) if drawn.series else np.array([])
    lo, hi = (float(xs.min()) / DZ2_MARGIN, float(xs.max()) * DZ2_MARGIN) if xs.size else (0, 0)
    out, marked = [], False
    for i, (sub, g) in enumerate(zip(drawn.subs, drawn.groups, strict=True)):
        dz2 = dz2_of(sub)
        out.append(dz2)
        name = MODULUS.group_text.format(v=fmt(g))
        if not math.isfinite(dz2):
            p.note(f"No Z for {name}: dZ^2 not marked.")
        elif lo <= dz2 <= hi:
            for ax in p.axes:
                ax.axvline(dz2, color=f"C{i}", ls="--", lw=0.9, gid="dz2")
            marked = True
        else:
            p.note(f"dZ^2 = {fmt(dz2)} of {name} lies outside the omega range drawn.")
    if marked:
        p.handles.append(Line2D([], [], color="0.4", ls="--", label=r"$\Delta Z^2$ (curve colour)"))
    return out


def fig18(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    """Fig. 18: |G*| and the phase angle against omega with dZ^2 marked (module docstring)."""
    p = Plot(18, figsize=(6.4, 7.6), rows=2)
    top, bottom = p.axes
    data = complex_modulus(ds)
    mod = draw(MODULUS, p, top, data, analysis, cfg)
    draw(PHASE_ANGLE, p, bottom, data, analysis, cfg, legend=False)
    top.tick_params(labelbottom=False)
    if mod.series:
        dz2 = _mark_dz2(p, mod)
        window = [above(s, d) for s, d in zip(mod.series, dz2, strict=True)]
        spans = np.unique(np.concatenate([w.x for w in window])).size >= 2
        guide = window if spans else mod.series
        power_guide(p, top, guide, 0.5, r"$|G^*|\propto\omega^{1/2}$", 20)
        bottom.axhline(SQRT_PHASE_DEG, color="k", ls=":", lw=0.9, gid="phase45")
    run_set = cfg.get("_run_set", 18)
    extra = [mod.shown()] + ([f"runs of Fig. {run_set}"] if run_set != 18 else [])
    p.param_line(*mod.subs, extra=extra)
    return p.finish()
