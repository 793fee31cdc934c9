"""Figures 5 and 9: the scaling collapse of Eq. (17) and G_lin - G0 against phi - phi_c."""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from jamshear import paper
from jamshear.analysis import scaling_function
from jamshear.analysis.offsets import OFFSET_RTOL, offset_match_any
from jamshear.naming import canon, close
from jamshear.paper import FIGURE_PARAMETERS

from .derived import glin_lookup, offset_tolerance, offsets
from .inputs import AnalysisData, cfg_omega, cfg_seeds
from .plot import Plot, mu_log_axis, power_guide
from .select import Series, as_list, fmt, mu_table, n_rows, pick_list, pick_scalar, sel, val

log = logging.getLogger("jamshear.figures")


def _scaling_exponents(analysis: AnalysisData, notes: list[str]) -> dict[str, float]:
    sc = analysis.exponents.get("scaling", {}) if analysis.exponents else {}
    out = {}
    for k in ("b1", "b2", "A0", "A1"):
        out[k] = val(sc.get(k))[0]
    if not all(math.isfinite(v) for v in out.values()):
        pap = sc.get("paper", {}) if isinstance(sc, dict) else {}
        for k, v in out.items():
            if not math.isfinite(v):
                pv = val(pap.get(k))[0]
                out[k] = pv if math.isfinite(pv) else paper.value(k)
        notes.append(
            "Fitted scaling exponents missing in exponents.json: the paper's "
            "values (Eq. 20, E1) are used for the axes and the line."
        )
    return out


def fig05(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    p = Plot(5, figsize=(6.8, 6.0))
    ax = p.ax
    notes: list[str] = []
    ex = _scaling_exponents(analysis, notes)
    omega = pick_scalar(ds, "omega", cfg_omega(cfg), FIGURE_PARAMETERS[5].get("omega"), notes)
    base = sel(ds, omega=omega, seed=cfg_seeds(cfg), phi=cfg.get("phi"))
    if n_rows(base):
        mu_all = np.asarray(base["mu"].values, dtype=float)
        base = base.isel(run=np.flatnonzero(mu_all > 0))
    mus = pick_list(base, "mu", cfg.get("mu"), None, notes)
    g0s = pick_list(base, "gamma0", cfg.get("gamma0"), None, notes)
    offs = as_list(cfg.get("phi_offset"))
    glin = glin_lookup(ds, analysis, cfg)
    series, subs = [], []
    for mu in mus:
        for g in g0s:
            sub = sel(base, mu=mu, gamma0=g)
            if n_rows(sub) == 0:
                continue
            o = offsets(sub, analysis)
            keep = np.isfinite(o) & (o > 0)
            if offs is not None:
                seed = np.asarray(sub["seed"].values)
                keep &= offset_match_any(o, offs, seed, offset_tolerance(cfg, mu))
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
            fx = np.asarray(scaling_function(xx, ex["A0"], ex["A1"]), dtype=float)
            ax.plot(xx, fx, "k-", lw=1.3, gid="F")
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


def fig09(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
    p = Plot(9, figsize=(6.6, 5.8))
    ax = p.ax
    notes: list[str] = []
    G0 = mu_table(analysis.exponents.get("G0"))
    omega = pick_scalar(ds, "omega", cfg_omega(cfg), FIGURE_PARAMETERS[9].get("omega"), notes)
    base = sel(ds, omega=omega, seed=cfg.get("seeds"))
    if n_rows(base):
        base = base.isel(run=np.flatnonzero(np.asarray(base["mu"].values, float) > 0))
    mus = pick_list(base, "mu", cfg.get("mu"), FIGURE_PARAMETERS[9].get("mu"), notes)
    glin = glin_lookup(ds, analysis, cfg)
    series, subs = [], []
    for mu in mus:
        g0 = next((v for m, v in G0.items() if close(m, mu)), None)
        sub = sel(base, mu=mu)
        if n_rows(sub) == 0 or g0 is None:
            p.missing_note(f"mu = {fmt(mu)}" + (" (G0 missing)" if g0 is None else ""))
            continue
        o = offsets(sub, analysis)
        # one point per (phi, seed): G_lin
        pts: dict[tuple[str, int], tuple[float, float, float]] = {}
        for ph, sd, oo in zip(sub["phi"].values, sub["seed"].values, o, strict=True):
            # every phi > phi_c with a G_lin: the fig09 runs and the phi_c scan
            if not (np.isfinite(oo) and oo > 0):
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
            if not xs or not close(xs[-1], v, OFFSET_RTOL):
                xs.append(v)
        y, nz = [], []
        for v in xs:
            m = close(arr[:, 0], v, OFFSET_RTOL) & np.isfinite(arr[:, 1])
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
        power_guide(p, ax, series, 0.5, r"$\propto(\phi-\phi_c)^{1/2}$", 50)
    else:
        p.no_data(ax, "G_lin at phi > phi_c and G0 (exponents.json)")
    ax.set_xlabel(r"$\phi - \phi_c(\mu)$")
    ax.set_ylabel(r"$G^{(\mathrm{lin})} - G_0\ [k_n]$")
    # inset: a(mu)
    ain = mu_table((analysis.exponents.get("a") or {}).get("per_mu"))
    ins = ax.inset_axes([0.62, 0.1, 0.34, 0.3])
    x0 = mu_log_axis(ins, list(ain))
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
        ov = val((analysis.exponents.get("a") or {}).get("overall"))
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
