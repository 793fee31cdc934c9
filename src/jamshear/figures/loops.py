"""Figures 2 and 15: stress-strain loops sigma(gamma) - sigma(0) of single runs."""

from __future__ import annotations

from typing import Any

import numpy as np

from jamshear.paper import FIGURE_PARAMETERS

from .inputs import AnalysisData, cfg_omega, cfg_seeds
from .plot import Plot
from .select import fmt, n_rows, pick_list, pick_scalar, sel, values


def _loops_plot(num: int, loops: Any, cfg: dict, frictionless_dotted: bool, ds: Any = None):
    """Loops of one seed per (mu, gamma0); mu = 0 dashed (Fig. 2) or dotted at one gamma0."""
    p = Plot(num)
    ax = p.ax
    paper = FIGURE_PARAMETERS[num]
    notes: list[str] = []
    if loops is None:
        p.no_data(ax, "stress-strain loops (no loops file)")
        p.param_line(extra=[])
        ax.set_xlabel(r"$\gamma$")
        ax.set_ylabel(r"$\sigma(\gamma)-\sigma(0)\ [k_n]$")
        return p.finish()
    phi = pick_scalar(loops, "phi", cfg.get("phi"), paper.get("phi"), notes)
    at_phi = sel(loops, phi=phi)
    omega = pick_scalar(at_phi, "omega", cfg_omega(cfg), paper.get("omega"), notes)
    base = sel(at_phi, omega=omega, seed=cfg_seeds(cfg))
    mus = pick_list(base, "mu", cfg.get("mu"), paper.get("mu"), notes)
    g0s = pick_list(base, "gamma0", cfg.get("gamma0"), paper.get("gamma0"), notes)
    if not g0s:
        g0s = list(paper.get("gamma0", []))
    # (legend label, plain text for notes, selection, linestyle, color)
    curves: list[tuple[str, str, Any, str, str]] = []
    ci = 0
    if frictionless_dotted:
        g_ref = float(cfg.get("gamma0_mu0", max(g0s))) if g0s else None
        for mu in [m for m in mus if m != 0]:
            for g in g0s:
                curves.append(
                    (
                        rf"$\mu$ = {fmt(mu, True)}, $\gamma_0$ = {fmt(g, True)}",
                        f"mu = {fmt(mu)}, gamma0 = {fmt(g)}",
                        sel(base, mu=mu, gamma0=g),
                        "-",
                        f"C{ci}",
                    )
                )
                ci += 1
        if any(m == 0 for m in mus) and g_ref is not None:
            curves.append(
                (
                    rf"$\mu$ = 0, $\gamma_0$ = {fmt(g_ref, True)} (dotted)",
                    f"mu = 0, gamma0 = {fmt(g_ref)} (dotted)",
                    sel(base, mu=0.0, gamma0=g_ref),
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
                        f"mu = {fmt(mu)}, gamma0 = {fmt(g)}",
                        sel(base, mu=mu, gamma0=g),
                        ls,
                        c,
                    )
                )
                ci += 1
    from matplotlib.lines import Line2D

    used = []
    for label, text, sub, ls, c in curves:
        if n_rows(sub) == 0:
            p.missing_note(text)
            continue
        seeds = values(sub, "seed")
        one = sel(sub, seed=int(seeds[0])) if seeds else sub
        g = np.asarray(one["gamma"].values, dtype=float)[0]
        s = np.asarray(one["sigma"].values, dtype=float)[0]
        ok = np.isfinite(g) & np.isfinite(s)
        g, s = g[ok], s[ok]
        if g.size == 0:
            p.missing_note(f"{text} (empty loop)")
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
            sel(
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


def fig02(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    """Fig. 2: loops for several mu at one gamma0; mu = 0 dashed."""
    return _loops_plot(2, loops, cfg, frictionless_dotted=False, ds=ds)


def fig15(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    """Fig. 15: loops for several gamma0 at one mu > 0; mu = 0 dotted at the largest gamma0."""
    return _loops_plot(15, loops, cfg, frictionless_dotted=True, ds=ds)
