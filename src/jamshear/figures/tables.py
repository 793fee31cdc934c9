"""Figures 6, 7, 8, 14, 17: tabulated values (exponents.json, phi_c.csv) against mu.

mu = 0 (frictionless) has no place on a log mu axis: it gets its own labelled slot at
the left edge (:func:`jamshear.figures.plot.mu_log_axis`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from jamshear.naming import close
from jamshear.paper import FIGURE_PARAMETERS

from .derived import glin_lookup
from .inputs import AnalysisData
from .plot import Plot, mu_log_axis
from .select import Series, as_list, fmt, mu_table, restrict, val


def _mu_plot(
    num: int,
    table: dict[float, tuple[float, float]],
    ylabel: str,
    what: str,
    zero_line: bool = False,
    ref_lines: Sequence[tuple[float, str]] = (),
):
    p = Plot(num)
    ax = p.ax
    mus = list(table)
    x0 = mu_log_axis(ax, mus)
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
    for (m, _ph, sd), r in glin_lookup(ds, analysis, cfg).items():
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
    mus = as_list(cfg.get("mu"))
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


def fig06(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    notes: list[str] = []
    table = restrict(mu_table(analysis.exponents.get("G0")), as_list(cfg.get("mu")))
    table = _with_mu0(notes, table, ds, analysis, cfg, 0, "G_lin")
    p, ax, _x0 = _mu_plot(6, table, r"$G_0\ [k_n]$", "G0(mu) in exponents.json")
    p.notes += notes
    p.param_line(ds, extra=["from exponents.json; dataset-wide"])
    return p.finish()


def fig07(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    p = Plot(7)
    ax = p.ax
    G0 = mu_table(analysis.exponents.get("G0"))
    Z0 = mu_table(analysis.exponents.get("Z0"))
    mus = as_list(cfg.get("mu"))
    common = [m for m in G0 if m > 0 and any(close(m, z) for z in Z0)]
    if mus is not None:
        for m in mus:
            if not any(close(m, c) for c in common):
                p.missing_note(f"mu = {fmt(m)}")
        common = [m for m in common if any(close(m, w) for w in mus)]
    if common:
        zk = {m: next(v for z, v in Z0.items() if close(z, m)) for m in common}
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
        k = val(slope)[0]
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


def fig08(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    notes: list[str] = []
    table = restrict(mu_table(analysis.exponents.get("Z0")), as_list(cfg.get("mu")))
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


def fig14(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    p = Plot(14)
    ax = p.ax
    qp = analysis.exponents.get("Q_peak") if analysis.exponents else None
    tables: dict[float, dict[float, tuple[float, float]]] = {}
    if isinstance(qp, dict):
        for k, v in qp.items():
            try:
                tables[float(k)] = mu_table(v)
            except ValueError:
                continue
    phis = [float(v) for v in (as_list(cfg.get("phi")) or FIGURE_PARAMETERS[14]["phi"])]
    mus = None  # every mu with a Q_peak at that phi (the analysis uses all of them)
    chosen: list[tuple[float, dict]] = []
    for ph in phis:
        # Q_peak has one home, the analysis (window, grid and errors); no second estimate
        t = next((v for k, v in tables.items() if close(k, ph)), None)
        if not t:
            p.missing_note(f"phi = {fmt(ph)}")
            continue
        chosen.append((ph, restrict(t, mus)))
    allmu = sorted({m for _, t in chosen for m in t})
    x0 = mu_log_axis(ax, allmu)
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


def fig17(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    table = restrict(dict(sorted(analysis.phi_c_mean.items())), as_list(cfg.get("mu")))
    p, ax, x0 = _mu_plot(17, table, r"$\phi_c$", "phi_c (phi_c.csv, seed = mean rows)")
    rows = [(m, s, v) for m, s, v in analysis.phi_c_rows if m in table or not table]
    if rows and table:
        xs = [x0 if m == 0 else m for m, _s, _v in rows]
        ax.plot(xs, [v for _m, _s, v in rows], ".", color="0.6", ms=3, gid="seeds")
    seeds = sorted({s for _m, s, _v in analysis.phi_c_rows})
    p.param_line(ds, extra=[f"seeds: {len(seeds)}; dataset-wide"])
    return p.finish()
