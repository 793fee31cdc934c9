"""Figure 16: G against phi for individual samples (seeds), with G_th (App. D)."""

from __future__ import annotations

import math
from typing import Any

from jamshear.paper import FIGURE_PARAMETERS

from .inputs import AnalysisData, g_th
from .plot import G_LABEL, Plot
from .select import aggregate, as_list, fmt, pick_scalar, sel, values


def fig16(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    p = Plot(16)
    ax = p.ax
    paper = FIGURE_PARAMETERS[16]
    notes: list[str] = []
    mu = pick_scalar(ds, "mu", cfg.get("mu"), paper["mu"][0], notes)
    at_mu = sel(ds, mu=mu)
    g0 = pick_scalar(
        at_mu, "gamma0", cfg.get("gamma0", cfg.get("_phi_c_gamma0")), paper["gamma0"][0], notes
    )
    at = sel(at_mu, gamma0=g0)
    omega = pick_scalar(
        at, "omega", cfg.get("omega", cfg.get("_phi_c_omega")), paper.get("omega"), notes
    )
    base = sel(at, omega=omega, phi=cfg.get("phi"))
    seeds = as_list(cfg.get("seeds"))
    if seeds is None:
        seeds = [int(s) for s in values(base, "seed")][:2]
    series, subs = [], []
    for i, sd in enumerate(seeds):
        sub = sel(base, seed=int(sd))
        s = aggregate(sub, "phi", label=f"sample {i + 1} (seed {int(sd)})")
        if s.x.size == 0:
            p.missing_note(f"seed {sd}")
            continue
        s.err = s.noise.copy()
        series.append(s)
        subs.append(sub)
    p.notes += notes
    gth = g_th(cfg)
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
    ax.set_ylabel(G_LABEL + " (symlog)")
    p.param_line(*subs, extra=[f"mu = {fmt(mu)}, gamma0 = {fmt(g0)}"])
    return p.finish()
