"""Claims the report tests on the dataset itself: Fig. 1 (Eq. 16, narrowing, merge), App. A.

Each number is computed per sample (seed) and its interval is :func:`seed_interval` of
the per-seed values; with one seed the interval is the run's own error (noise estimate
or fit stderr), which decides nothing (:mod:`jamshear.report.verdict`). The discontinuity
at phi_c, the continuous onset and phi_c(mu) are in :mod:`.claims_phi_c`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from jamshear.analysis import fit_power_law, g_lin, g_lin_rule
from jamshear.analysis.frame import reliable
from jamshear.analysis.offsets import offset_match
from jamshear.figures.derived import (
    G_STAR,
    G_STAR_NOISE,
    PHASE,
    complex_modulus,
    delta_z,
    offset_tolerance,
    offsets,
)
from jamshear.figures.inputs import AnalysisData, cfg_omega, figure_config, settings
from jamshear.figures.plot import NOISE_FACTOR
from jamshear.figures.select import Series, aggregate, fmt, n_rows, sel, values
from jamshear.naming import close

from .verdict import (
    GSTAR_SLOPE_TOL,
    LOSS_SLOPE_TOL,
    MIN_MU_TREND,
    MIN_NONLINEAR,
    NONLINEAR_DROP,
    NONLINEAR_RTOL,
    OMEGA_FLAT_MAX,
    OMEGA_FLAT_RTOL,
    Band,
    Claim,
    Interval,
    combine_all,
    judge,
    not_tested,
    seed_interval,
)

# --------------------------------------------------------------------------- helpers


def first(v: Any) -> Any:
    """The first element of a list (None if empty), or ``v`` itself."""
    if isinstance(v, (list, tuple)):
        return v[0] if v else None
    return v


def pm(v: float, e: float, digits: int = 3) -> str:
    """``v ± e`` (``n/a`` for a missing value, ``v`` alone for a missing error)."""
    if v is None or not math.isfinite(v):
        return "n/a"
    if e is None or not math.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def fit_power(x: Any, y: Any, sigma: Any = None) -> tuple[float, float]:
    """Exponent of y = A x^s (:func:`jamshear.analysis.fit_power_law`); NaN if not fittable."""
    try:
        r = fit_power_law(np.asarray(x, dtype=float), np.asarray(y, dtype=float), sigma)
        return float(r["value"]), float(r["stderr"])
    except Exception:  # too few or degenerate points: the claim is then "not tested"
        return math.nan, math.nan


def g_lin_curve(sub: Any, st: dict, signed: bool = False) -> tuple[float, float]:
    """G_lin of one G(gamma0) curve (mean over its seeds) with :func:`jamshear.analysis.g_lin`.

    ``signed``: a G_lin significantly below 0 counts (see ``g_lin``).
    """
    s = aggregate(sub, "gamma0")
    if s.x.size == 0:
        return math.nan, math.nan
    return g_lin(s.x, s.y, s.noise, **g_lin_rule(st), signed=signed)


def seeds_of(sub: Any) -> list[int]:
    """The seeds present in ``sub``."""
    return [int(s) for s in values(sub, "seed")]


def over_seeds(
    per_seed: dict[int, tuple[float, float]], method_one: str = "run noise"
) -> Interval | None:
    """The interval of a per-seed number: t interval over >= 2 seeds, else the one seed's error.

    ``per_seed``: seed -> (value, own error). The value is the mean over seeds.
    """
    ok = {s: v for s, v in per_seed.items() if math.isfinite(v[0])}
    if not ok:
        return None
    xs = [v[0] for v in ok.values()]
    m = float(np.mean(xs))
    iv = seed_interval(m, xs)
    if iv is not None:
        return iv
    v, e = next(iter(ok.values()))
    e = e if math.isfinite(e) else 0.0
    return Interval(v, v - e, v + e, 1, method_one)


def crossover_strain(gamma0: np.ndarray, G: np.ndarray, G_lin: float) -> float:
    """gamma_c where G/G_lin first falls through :data:`NONLINEAR_DROP` (log-log interpolation)."""
    if not (math.isfinite(G_lin) and G_lin > 0):
        return math.nan
    r = np.asarray(G, dtype=float) / G_lin
    g = np.asarray(gamma0, dtype=float)
    for i in range(1, r.size):
        if r[i - 1] >= NONLINEAR_DROP > r[i] and r[i] > 0:
            t = (math.log(NONLINEAR_DROP) - math.log(r[i - 1])) / (
                math.log(r[i]) - math.log(r[i - 1])
            )
            return float(math.exp(math.log(g[i - 1]) + t * (math.log(g[i]) - math.log(g[i - 1]))))
    return math.nan


# --------------------------------------------------------------------------- Fig. 1


def _fig1_set(ds: Any, config: dict) -> tuple[Any, float | None, list[float], dict]:
    """The Fig. 1 runs (all seeds) at its phi and omega, its mu list and the settings."""
    fc = figure_config(config, 1)
    st = settings(fc)
    phi = first(fc.get("phi"))
    if phi is None:
        vals = values(ds, "phi")
        phi = min(vals, key=lambda v: abs(v - 0.87)) if vals else None
    at = sel(ds, phi=phi, omega=first(cfg_omega(fc)))
    mus = fc.get("mu")
    mus = [float(m) for m in mus] if mus is not None else values(at, "mu")
    have = [m for m in mus if n_rows(sel(at, mu=m)) > 0]
    return at, (float(phi) if phi is not None else None), have, st


def claims_fig1(ds: Any, config: dict) -> list[Claim]:
    """Eq. 16, the narrowing of the linear regime with mu, and the nonlinear merge (Fig. 1)."""
    lin = Claim(
        "eq16",
        "Abstract; Eq. (16), Figs. 1, 2",
        "In the linear response regime G(mu -> 0+) differs from G(mu = 0): "
        "lim_{mu->0+} lim_{gamma0->0} G != lim_{gamma0->0} G(mu = 0) (frictional larger).",
        "G_lin(mu -> 0+) > G_lin(mu = 0) (Fig. 1, phi = 0.87)",
        band="Delta > 0",
        criterion="Delta = G_lin(smallest mu > 0) - G_lin(mu = 0) per seed "
        "(analysis.g_lin on each seed's G(gamma0) curve at the Fig. 1 phi and omega); "
        "interval over seeds; band Delta > 0",
    )
    narrow = Claim(
        "fig1_narrowing",
        "Sec. III, Fig. 1; Eq. (17)",
        "The linear regime narrows as mu decreases: the crossover strain gamma_c "
        "(G/G_lin = 1/2) grows with mu (gamma_c ~ mu^b1).",
        "d ln gamma_c / d ln mu > 0 (b1 = 1)",
        band="slope > 0",
        criterion=f"gamma_c per (mu > 0, seed) by log interpolation of G/G_lin through "
        f"{NONLINEAR_DROP:g}; slope of ln gamma_c on ln mu per seed (>= {MIN_MU_TREND} mu "
        "needed); interval over seeds; band slope > 0",
    )
    merge = Claim(
        "nonlinear_merge",
        "Abstract; Sec. III, Fig. 1",
        "In the nonlinear regime (large gamma0) G for mu = 0 and mu -> 0+ are almost identical.",
        "G(mu -> 0+) ~= G(mu = 0) at large gamma0",
        band=f"|r| <= {NONLINEAR_RTOL:g}",
        criterion=f"r = mean over every gamma0 with G/G_lin(smallest mu > 0) < "
        f"{NONLINEAR_DROP:g} (and G > {NOISE_FACTOR:g} x noise for both mu) of "
        f"(G(0+) - G(0)) / G(0), per seed (>= {MIN_NONLINEAR} such gamma0 needed); "
        f"interval over seeds; band |r| <= {NONLINEAR_RTOL:g}",
    )
    out = [lin, narrow, merge]
    if ds is None or n_rows(ds) == 0:
        for c in out:
            c.verdict = not_tested("no dataset")
        return out
    at, phi, have, st = _fig1_set(ds, config)
    pos = sorted(m for m in have if m > 0)
    _eq16(lin, at, phi, have, pos, st)
    _narrowing(narrow, at, pos, st)
    _merge(merge, at, have, pos, st)
    return out


def _eq16(c: Claim, at: Any, phi, have: list[float], pos: list[float], st: dict) -> None:
    if not pos or not any(m == 0 for m in have):
        c.verdict = not_tested(f"need mu = 0 and a mu > 0 at phi = {fmt(phi)}")
        return
    mmin = pos[0]
    per: dict[int, tuple[float, float]] = {}
    for s in seeds_of(sel(at, mu=[mmin, 0.0])):
        gp = g_lin_curve(sel(at, mu=mmin, seed=s), st)
        # mu = 0 signed: a frictionless packing unstable to shear (G_lin < 0) is a
        # measurement that supports Delta > 0, not a missing sample
        g0 = g_lin_curve(sel(at, mu=0.0, seed=s), st, signed=True)
        e = math.hypot(*(x if math.isfinite(x) else 0.0 for x in (gp[1], g0[1])))
        per[s] = (gp[0] - g0[0], e)
        neg = " (< 0: this frictionless packing is unstable to shear)" if g0[0] < 0 else ""
        c.details.append(
            f"seed {s}: G_lin(mu = {fmt(mmin)}) = {pm(*gp)}, G_lin(0) = {pm(*g0)} k_n{neg}"
        )
    iv = over_seeds(per)
    if iv is None:
        c.verdict = not_tested("no reliable G_lin (G above 3x noise at small gamma0)")
        return
    c.ours = f"Delta = {iv.text()}"
    c.set(judge(iv, Band(0.0, math.inf, "Delta > 0")))


def _narrowing(c: Claim, at: Any, pos: list[float], st: dict) -> None:
    per: dict[int, tuple[float, float]] = {}
    for s in seeds_of(sel(at, mu=pos)) if pos else []:
        pts = []
        for m in pos:
            sub = sel(at, mu=m, seed=s)
            gl = g_lin_curve(sub, st)[0]
            cur = aggregate(sub, "gamma0")
            gc = crossover_strain(cur.x, cur.y, gl)
            if math.isfinite(gc):
                pts.append((m, gc))
        c.details.append(
            f"seed {s}: gamma_c = "
            + (", ".join(f"{fmt(g)} (mu = {fmt(m)})" for m, g in pts) or "none")
        )
        if len(pts) >= MIN_MU_TREND:
            per[s] = fit_power(*np.array(pts).T)
    iv = over_seeds(per, "fit stderr")
    if iv is None:
        c.verdict = not_tested(f"a crossover gamma_c for fewer than {MIN_MU_TREND} mu > 0")
        return
    c.ours = f"slope = {iv.text()}"
    c.set(judge(iv, Band(0.0, math.inf, "slope > 0")))


def _merge(c: Claim, at: Any, have: list[float], pos: list[float], st: dict) -> None:
    if not pos or not any(m == 0 for m in have):
        c.verdict = not_tested("need mu = 0 and a mu > 0 in the Fig. 1 set")
        return
    mmin = pos[0]
    per: dict[int, tuple[float, float]] = {}
    for s in seeds_of(sel(at, mu=[mmin, 0.0])):
        sp = aggregate(sel(at, mu=mmin, seed=s), "gamma0")
        s0 = aggregate(sel(at, mu=0.0, seed=s), "gamma0")
        gl = g_lin_curve(sel(at, mu=mmin, seed=s), st)[0]
        rs, gs = [], []
        for i, g in enumerate(sp.x):
            j = np.flatnonzero(close(s0.x, g))
            if not j.size or not (gl > 0 and sp.y[i] / gl < NONLINEAR_DROP):
                continue
            a, b = sp.y[i], s0.y[int(j[0])]
            ok = reliable(
                np.array([a, b]), np.array([sp.noise[i], s0.noise[int(j[0])]]), NOISE_FACTOR
            )
            if ok.all():
                rs.append((a - b) / b)
                gs.append(g)
        c.details.append(
            f"seed {s}: (G(0+) - G(0))/G(0) = "
            + (
                ", ".join(f"{r:.3g} (gamma0 = {fmt(g)})" for g, r in zip(gs, rs, strict=True))
                or "none"
            )
        )
        if len(rs) >= MIN_NONLINEAR:
            # one sample's error: the scatter of r over the nonlinear range
            e = float(np.std(rs, ddof=1) / math.sqrt(len(rs)))
            per[s] = (float(np.mean(rs)), e)
    iv = over_seeds(per, "spread over gamma0")
    if iv is None:
        c.verdict = not_tested(
            f"fewer than {MIN_NONLINEAR} gamma0 with G/G_lin < {NONLINEAR_DROP:g} and G above "
            f"noise for both mu = {fmt(mmin)} and mu = 0"
        )
        return
    c.ours = f"r = {iv.text()}"
    c.set(judge(iv, Band(-NONLINEAR_RTOL, NONLINEAR_RTOL, f"|r| <= {NONLINEAR_RTOL:g}")))


# --------------------------------------------------------------------------- App. A


def _omega_groups(ds: Any, an: AnalysisData, config: dict, fig: int = 10) -> tuple[list, str]:
    """(phi - phi_c, seed, runs) with >= 2 omegas of the Fig. ``fig`` set; or [] and why.

    ``fig = 18``: the runs of Fig. 18 (its own block, else Fig. 10's: :func:`figure_config`).
    """
    fc = figure_config(config, fig)
    mu = float(first(fc.get("mu", [1.0])))
    g0 = float(first(fc.get("gamma0", [1e-7])))
    base = sel(ds, mu=mu, gamma0=g0)
    o = offsets(base, an)
    offs = fc.get("phi_offset")
    if offs is None:
        offs = sorted({float(v) for v in o[np.isfinite(o)]})
    groups = []
    seed = np.asarray(base["seed"].values) if n_rows(base) else np.array([])
    tol = offset_tolerance(fc, mu)
    for off in offs:
        # the runs of the block snapped to saved states: within tol of the nominal offset
        m = offset_match(o, float(off), seed, tol)
        sub = base.isel(run=np.flatnonzero(m)) if n_rows(base) else base
        for s in seeds_of(sub):
            ss = sel(sub, seed=s)
            if len(values(ss, "omega")) >= 2:
                groups.append((float(off), s, ss))
    return groups, f"no runs at >= 2 omegas for mu = {fmt(mu)}, gamma0 = {fmt(g0)}"


def _per_offset(
    c: Claim,
    groups: list,
    stat: Callable[[Any], tuple[float, float]],
    band: Band,
    label: str,
    none_why: str = "",
) -> None:
    """Judge ``stat`` (per seed) at each phi - phi_c; every phi - phi_c must hold.

    ``none_why``: the "not tested" reason where no group gives a number (default: no
    ``label`` computable)."""
    by_off: dict[float, dict[int, tuple[float, float]]] = {}
    for off, s, sub in groups:
        v = stat(sub)
        if math.isfinite(v[0]):
            by_off.setdefault(off, {})[s] = v
    parts, ours = [], []
    for off, per in sorted(by_off.items()):
        iv = over_seeds(per)
        o = judge(iv, band)
        if o.decide:
            o.decide = f"phi - phi_c = {fmt(off)}: {o.decide}"
        parts.append(o)
        ours.append(f"dphi = {fmt(off)}: {label} = {iv.text()}")
        c.details.append(
            f"phi - phi_c = {fmt(off)}: {o.verdict}" + (f" ({o.decide})" if o.decide else "")
        )
    if not parts:
        c.verdict = not_tested(none_why or f"no {label} computable (>= 2 omegas with data)")
        return
    c.ours = "; ".join(ours)
    c.set(combine_all(parts))


def _flat_stat(sub: Any) -> tuple[float, float]:
    s = aggregate(sub, "omega")
    m = (s.x < OMEGA_FLAT_MAX) & np.isfinite(s.y)
    if m.sum() < 2:
        return math.nan, math.nan
    y, nz = s.y[m], np.nan_to_num(s.noise[m])
    mean = float(np.mean(y))
    if mean <= 0:
        return math.nan, math.nan
    hi, lo = int(np.argmax(y)), int(np.argmin(y))
    return float((y[hi] - y[lo]) / mean), float(math.hypot(nz[hi], nz[lo]) / mean)


def _slope(s: Series, keep: np.ndarray | None = None) -> tuple[float, float]:
    """:func:`fit_power` of the positive points of ``s`` (and ``keep``), weighted by their
    noise where every one has a positive noise; NaN with fewer than 2 points."""
    ok = np.isfinite(s.y) & (s.y > 0)
    if keep is not None:
        ok &= keep
    if ok.sum() < 2:
        return math.nan, math.nan
    nz = s.noise[ok]
    sig = nz if np.isfinite(nz).all() and (nz > 0).all() else None
    return fit_power(s.x[ok], s.y[ok], sig)


def _loss_stat(sub: Any) -> tuple[float, float]:
    if "G_loss" not in sub.variables:
        return math.nan, math.nan
    return _slope(aggregate(sub, "omega", var="G_loss", noise_var="G_loss_noise"))


def _gstar_curve(sub: Any) -> Series:
    """|G*| against omega of one seed's runs (:func:`complex_modulus`)."""
    return aggregate(complex_modulus(sub), "omega", var=G_STAR, noise_var=G_STAR_NOISE)


def _gstar_stat(sub: Any) -> tuple[float, float]:
    """Slope of ln |G*| on ln omega over Tighe's window omega tau > dZ^2 (tau = 1), with dZ
    from the same runs' measured Z; NaN with fewer than 2 omegas there."""
    if "G_loss" not in sub.variables:
        return math.nan, math.nan
    dz = delta_z(sub)
    if not math.isfinite(dz):
        return math.nan, math.nan
    s = _gstar_curve(sub)
    # the project's one rule for points within their error of 0 (analysis.frame.reliable):
    # a |G*| below NOISE_FACTOR x its noise enters no slope
    return _slope(s, (s.x > dz * dz) & reliable(s.y, s.noise, NOISE_FACTOR))


def _tighe_seed(sub: Any) -> tuple[float, list[float], float, float]:
    """One seed's runs: (dZ, the omegas with omega tau > dZ^2, the largest omega, the phase
    angle atan(G''/G) there in degrees); NaN where absent."""
    dz = delta_z(sub)
    ph = aggregate(complex_modulus(sub), "omega", var=PHASE, noise_var=None)
    ok = np.isfinite(ph.y)
    if not ok.any():
        return dz, [], math.nan, math.nan
    used = [float(w) for w in ph.x[ok & (ph.x > dz * dz)]] if math.isfinite(dz) else []
    return dz, used, float(ph.x[ok][-1]), float(ph.y[ok][-1])


def _nanmean(v: list[float]) -> float:
    """The mean of the finite values of ``v`` (NaN if none)."""
    f = [x for x in v if math.isfinite(x)]
    return float(np.mean(f)) if f else math.nan


def _tighe_lines(groups: list) -> tuple[list[str], str]:
    """Per phi - phi_c: dZ, dZ^2, the omegas above dZ^2 and the phase angle at the largest
    omega (means over seeds, :func:`_tighe_seed`); and the "not tested" reason naming dZ^2
    and the largest omega of each phi - phi_c."""
    by_off: dict[float, list[tuple[float, list[float], float, float]]] = {}
    for off, _seed, sub in groups:
        by_off.setdefault(off, []).append(_tighe_seed(sub))
    lines, why = [], []
    for off, seeds in sorted(by_off.items()):
        dz = _nanmean([t[0] for t in seeds])
        dz2 = pm(dz * dz, math.nan)
        used = sorted({w for t in seeds for w in t[1]})
        w_max = max((t[2] for t in seeds if math.isfinite(t[2])), default=math.nan)
        phase = _nanmean([t[3] for t in seeds])
        lines.append(
            f"phi - phi_c = {fmt(off)}: dZ = {pm(dz, math.nan)}, dZ^2 = {dz2} (mean over "
            f"{len(seeds)} seed(s)); omegas > dZ^2: {', '.join(fmt(w) for w in used) or 'none'}; "
            f"phase angle atan(G''/G) at the largest omega ({fmt(w_max)}): "
            + (f"{phase:.3g} deg" if math.isfinite(phase) else "n/a")
        )
        why.append(f"dphi = {fmt(off)}: dZ^2 = {dz2}, largest omega = {fmt(w_max)}")
    reason = "fewer than 2 omegas with omega tau > dZ^2 at every phi - phi_c (" + "; ".join(why)
    return lines, reason + ")"


def claim_gstar(groups: list) -> Claim:
    """App. A's open question (Tighe, beyond the paper): |G*| ~ omega^(1/2) for omega tau
    > dZ^2, judged on ``groups`` (:func:`_omega_groups` of the Fig. 18 run set)."""
    c = Claim(
        "appA_gstar_sqrt",
        "App. A (Tighe, beyond the paper)",
        "|G*| ~ omega^(1/2) for omega tau > dZ^2",
        "slope d ln |G*| / d ln omega = 1/2 for omega tau > dZ^2",
        band=f"slope in [{0.5 - GSTAR_SLOPE_TOL:g}, {0.5 + GSTAR_SLOPE_TOL:g}]",
        criterion="per phi - phi_c of the Fig. 18 set (figures.fig18, else Fig. 10's) and "
        "per seed, modulus = hypot(G, G'') and dZ = mean measured Z of the runs - Z_iso "
        "(Z_iso = 3); slope of ln modulus on ln omega (analysis.fit_power_law, weights from "
        "the noise propagated from G_storage_noise, G_loss_noise) over the omegas with "
        f"omega tau > dZ^2 (tau = 1) and |G*| > {NOISE_FACTOR:g} x its noise (>= 2 such "
        "omegas); interval over seeds; band "
        f"1/2 ± {GSTAR_SLOPE_TOL:g}; every tested phi - phi_c must hold",
    )
    if not groups:
        return c
    lines, why = _tighe_lines(groups)
    c.details += lines
    _per_offset(
        c, groups, _gstar_stat, Band(0.5 - GSTAR_SLOPE_TOL, 0.5 + GSTAR_SLOPE_TOL), "slope", why
    )
    return c


def claims_omega(ds: Any, an: AnalysisData, config: dict) -> list[Claim]:
    """App. A: G flat in omega below 1e-2 (Fig. 10), G'' proportional to omega (Fig. 11),
    and its open question |G*| ~ omega^(1/2) for omega tau > dZ^2 (Fig. 18's runs)."""
    flat = Claim(
        "appA_G_omega",
        "App. A, Fig. 10",
        f"G is almost independent of omega for omega tau < {OMEGA_FLAT_MAX:g}",
        f"G(omega) flat for omega < {OMEGA_FLAT_MAX:g}",
        band=f"spread <= {OMEGA_FLAT_RTOL:g}",
        criterion=f"per phi - phi_c of the Fig. 10 set and per seed, spread = (max - min)/mean "
        f"of G over omega < {OMEGA_FLAT_MAX:g} (>= 2 omegas); interval over seeds; band "
        f"[0, {OMEGA_FLAT_RTOL:g}]; every phi - phi_c must hold",
    )
    loss = Claim(
        "appA_loss_slope",
        "App. A, Fig. 11",
        "G'' is almost proportional to omega",
        "slope d ln G'' / d ln omega = 1",
        band=f"slope in [{1 - LOSS_SLOPE_TOL:g}, {1 + LOSS_SLOPE_TOL:g}]",
        criterion="per phi - phi_c and per seed, slope of ln G'' on ln omega "
        "(analysis.fit_power_law, weights from G_loss_noise) over the omegas of the Fig. 11 "
        f"set; interval over seeds; band 1 ± {LOSS_SLOPE_TOL:g}; every phi - phi_c must hold",
    )
    if ds is None or n_rows(ds) == 0:
        gstar = claim_gstar([])
        flat.verdict = loss.verdict = gstar.verdict = not_tested("no dataset")
        return [flat, loss, gstar]
    groups, why = _omega_groups(ds, an, config)
    gstar_groups, gstar_why = _omega_groups(ds, an, config, 18)
    gstar = claim_gstar(gstar_groups)
    if not gstar_groups:
        gstar.verdict = not_tested(gstar_why)
    if not groups:
        flat.verdict = loss.verdict = not_tested(why)
        return [flat, loss, gstar]
    _per_offset(flat, groups, _flat_stat, Band(-math.inf, OMEGA_FLAT_RTOL), "spread")
    _per_offset(loss, groups, _loss_stat, Band(1 - LOSS_SLOPE_TOL, 1 + LOSS_SLOPE_TOL), "slope")
    return [flat, loss, gstar]
