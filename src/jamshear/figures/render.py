"""The one renderer of the curve figures: a :class:`~.specs.FigureSpec` plus data -> Figure.

:func:`render` draws a one-panel figure; :func:`draw` the curves of one spec into one
panel of a figure under construction (a figure of several panels calls it per panel).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from jamshear.analysis.offsets import offset_match_any
from jamshear.analysis.q import common_gamma0

from .derived import offset_tolerance, offsets, q_curve, sel_offset
from .inputs import AnalysisData, cfg_omega, cfg_seeds
from .plot import Plot, power_guide, weak_mask
from .select import (
    Series,
    aggregate,
    as_list,
    fmt,
    n_rows,
    pick_list,
    pick_scalar,
    row_dim,
    sel,
)
from .specs import FigureSpec


def _paper_scalar(spec: FigureSpec, key: str) -> Any:
    """The paper's single value of ``key`` for ``spec`` (first of a list; None)."""
    v = spec.paper_parameters.get(key)
    return v[0] if isinstance(v, (list, tuple)) else v


def _cfg_value(cfg: dict, key: str) -> Any:
    """The config's value of a coordinate (omega and seeds with their global defaults)."""
    if key == "omega":
        return cfg_omega(cfg)
    if key == "seed":
        return cfg_seeds(cfg)
    return cfg.get(key)


def _select(spec: FigureSpec, ds: Any, analysis: AnalysisData, cfg: dict, notes: list[str]):
    """(fixed values, base selection, group values) of ``spec`` on ``ds``."""
    fixed: dict[str, float | None] = {}
    at = ds
    for i, key in enumerate(spec.fixed):
        src = cfg_omega(cfg) if key == "omega" else cfg.get(key)
        fixed[key] = pick_scalar(at, key, src, _paper_scalar(spec, key), notes)
        if i < len(spec.fixed) - 1:
            at = sel(at, **{key: fixed[key]})
    last = spec.fixed[-1]
    narrow = {k: cfg.get(k) if k != "seed" else cfg_seeds(cfg) for k in spec.filters}
    base = sel(at, **{last: fixed[last]}, **narrow)
    if spec.offset_filter and cfg.get("phi_offset") is not None and n_rows(base):
        o = offsets(base, analysis)
        seed = np.asarray(base["seed"].values)
        keep = offset_match_any(o, as_list(cfg["phi_offset"]), seed, _offset_tol(cfg, base))
        base = base.isel(run=np.flatnonzero(keep))
    paper = spec.paper_parameters.get(spec.group)
    if spec.group == "phi_offset":
        groups = as_list(cfg.get("phi_offset")) or paper
    else:
        groups = pick_list(base, spec.group, cfg.get(spec.group), paper, notes)
    return fixed, base, groups


def _offset_tol(cfg: dict, base: Any) -> float:
    """:func:`~.derived.offset_tolerance` for the one mu of ``base`` (0 for several)."""
    mus = np.unique(np.asarray(base["mu"].values, dtype=float)) if n_rows(base) else []
    return offset_tolerance(cfg, float(mus[0])) if len(mus) == 1 else 0.0


def _curve(spec: FigureSpec, sub: Any, label: str, cfg: dict) -> Series | None:
    """The drawn curve of one group (None if it has too few points)."""
    if spec.transform is None:
        s = aggregate(sub, spec.x, var=spec.y, noise_var=spec.noise, label=label)
        return s if s.x.size >= max(spec.min_points, 1) else None
    if n_rows(sub) and "seed" in sub.variables:
        # the seed mean only where every seed has a point (else it steps between seeds)
        keep = common_gamma0(np.asarray(sub[spec.x].values), np.asarray(sub["seed"].values))
        sub = sub.isel({row_dim(sub): np.flatnonzero(keep)})
    s = aggregate(sub, spec.x, var=spec.y, noise_var=spec.noise)
    if s.x.size < spec.min_points:
        return None
    q = q_curve(s.x, s.y, cfg)
    # a Q point uses three G values: open if any of them is open
    wk = weak_mask(s, True)
    wq = wk.copy()
    wq[1:] |= wk[:-1]
    wq[:-1] |= wk[1:]
    return Series(label, s.x, q, np.full_like(q, np.nan), weak=wq)


@dataclass
class Drawn:
    """What :func:`draw` put into a panel: the fixed values, the curves, their runs and
    their group values (one entry per curve drawn)."""

    fixed: dict[str, float | None]
    series: list[Series]
    subs: list[Any]
    groups: list[Any]

    def shown(self) -> str:
        """The fixed values for the parameter line (omega has its own entry there)."""
        return ", ".join(f"{k} = {fmt(v)}" for k, v in self.fixed.items() if k != "omega")


def render(spec: FigureSpec, ds: Any, analysis: AnalysisData, cfg: dict):
    """Draw the curve figure ``spec`` from ``ds`` with the figure's config block ``cfg``."""
    p = Plot(spec.num)
    d = draw(spec, p, p.ax, ds, analysis, cfg)
    p.param_line(*d.subs, extra=[d.shown()])
    return p.finish()


def draw(
    spec: FigureSpec,
    p: Plot,
    ax: Any,
    ds: Any,
    analysis: AnalysisData,
    cfg: dict,
    legend: bool = True,
) -> Drawn:
    """Draw the curves of ``spec`` into the panel ``ax`` of ``p``: selection, curves,
    scales, guide, phi_c line, labels, notes (``legend``: legend handles for the curves)."""
    notes: list[str] = []
    fixed, base, groups = _select(spec, ds, analysis, cfg, notes)
    series, subs, drawn = [], [], []
    for g in groups:
        if spec.group == "phi_offset":
            sub = sel_offset(base, analysis, float(g), _offset_tol(cfg, base))
        else:
            extra = {k: _cfg_value(cfg, k) for k in spec.group_filters}
            sub = sel(base, **{spec.group: g}, **extra)
        s = _curve(spec, sub, spec.group_label.format(v=fmt(g, True)), cfg)
        if s is None:
            what = spec.group_text.format(v=fmt(g))
            if spec.min_points > 1:
                what += f" (needs >= {spec.min_points} {spec.x})"
            p.missing_note(what)
            continue
        series.append(s)
        subs.append(sub)
        drawn.append(g)
    for n in notes:
        p.note(n)
    if spec.xscale != "linear":
        ax.set_xscale(spec.xscale)
    if spec.yscale != "linear":
        ax.set_yscale(spec.yscale)
    if spec.zero_line:
        ax.axhline(0.0, color="k", lw=0.8)
    if series:
        p.series(ax, series, log_y=spec.yscale == "log", legend=legend)
        if spec.guide_slope is not None:
            power_guide(p, ax, series, spec.guide_slope, spec.guide_label, spec.guide_points)
    else:
        fields = {k: fmt(v) for k, v in fixed.items()}
        fields.update(groups=groups, groups_fmt=[fmt(g) for g in groups])
        p.no_data(ax, spec.no_data.format(**fields))
    if spec.phi_c_line:
        mu = fixed.get("mu")
        pc = analysis.phi_c(mu) if mu is not None else math.nan
        if math.isfinite(pc):
            from matplotlib.lines import Line2D

            ax.axvline(pc, color="0.5", ls=":", lw=1)
            p.handles.append(Line2D([], [], color="0.5", ls=":", label=rf"$\phi_c$ = {pc:.4f}"))
    ax.set_xlabel(spec.xlabel)
    ax.set_ylabel(spec.ylabel)
    return Drawn(fixed, series, subs, drawn)
