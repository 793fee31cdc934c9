"""Captions and titles of figures 1-18, and their reStructuredText for Snakemake's report.

Figs. 1-17 are the paper's; Fig. 18 goes beyond it (App. A's open question: Tighe's
|G*| ~ omega^(1/2) for omega tau > dZ^2), and its title says so (:func:`heading`).

:data:`CAPTIONS` is the one home of every figure's base caption: the figure draws it
under the axes (with notes on open symbols and missing data appended), the Markdown
report lists it, and :func:`write_rst` writes ``workflow/report/figNN.rst`` from it
(the captions of ``snakemake --report``; a test checks that the committed files match).
"""

from __future__ import annotations

import re
from pathlib import Path

from jamshear.provenance import atomic_path

OPEN_NOTE = (
    "Open symbols: value below 3x its noise estimate (G < 3 G_noise) or <= 0 on a log axis "
    "(the latter drawn at the lower edge as open down-triangles)."
)

CAPTIONS: dict[int, str] = {
    1: "Storage modulus G against strain amplitude gamma0 for several mu at fixed phi "
    "(paper: mu = 1e-2, 1e-3, 1e-4, 1e-5, 0 at phi = 0.87).",
    2: "Intrinsic shear stress sigma(gamma) - sigma(0) against gamma over the measured "
    "period (paper: mu = 1e-4, 1e-5, 1e-6, 0 at gamma0 = 1e-6, phi = 0.87).",
    3: "Storage modulus G against phi for several gamma0 (paper: gamma0 = 1e-6 ... 1e-3 at "
    "mu = 1e-2); dotted vertical line: phi_c(mu) from phi_c.csv.",
    4: "Storage modulus G against phi for several gamma0 (paper: gamma0 = 1e-8 ... 1e-1 at "
    "mu = 1e-5), log G axis; dotted vertical line: phi_c(mu).",
    5: "Scaling plot of Eq. (17): G/G_lin against gamma0/(mu^b1 (phi - phi_c)^b2) with the "
    "fitted exponents of exponents.json; solid line: scaling function F(x) of Eq. (E1) with "
    "the fitted A0, A1. Symbols: (gamma0, mu).",
    6: "G0(mu) = G_lin at phi -> phi_c+ against mu (exponents.json); mu = 0 (frictionless) "
    "(if present) shown separately at the left edge of the log axis, open circle."
    " Error bars: the 68 % interval over samples where there is one, else the fit error.",
    7: "G0(mu) against Z0(mu) - Z_iso (Z_iso = 3), mu > 0; solid line: Eq. (22), a "
    "least-squares line through the origin.",
    8: "Coordination number Z0 at phi_c against mu (exponents.json); mu = 0 shown separately "
    "(if present) at the left edge of the log axis. Error bars: the 68 % interval over "
    "samples where there is one, else the fit error.",
    9: "G_lin(mu, phi) - G0(mu) against phi - phi_c(mu) for every phi > phi_c with a G_lin "
    "(figure runs and phi_c scan); solid line: Eq. (23) with a = 1/2. Inset: fitted exponent a "
    "against mu (exponents.json), line a = 1/2.",
    10: "Storage modulus G against omega for several phi - phi_c (paper: 0.03, 0.003, 0.0003 "
    "at mu = 1, gamma0 = 1e-7).",
    11: "Loss modulus G'' against omega for several phi - phi_c (paper: mu = 1, gamma0 = "
    "1e-7); solid line: G'' ~ omega.",
    12: "Storage modulus G against gamma0 for several mu at fixed phi (paper: mu = 0.007, "
    "0.004, 0.001, 1e-4, 1e-5, 0 at phi = 0.845).",
    13: "Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1) against gamma0 (paper: mu = 0.001, 0.007 at "
    "phi = 0.845). A Q point is open if any G it uses is below 3x its noise.",
    14: "Q_peak against mu, every mu with a Q_peak in exponents.json (paper: phi = 0.845 and "
    "0.870); horizontal line: Q_peak = 0. "
    "A mu = 0 entry, if any, is shown separately at the left edge. Error bars: the 68 % "
    "interval over samples where there is one, else the error propagated from G's noise.",
    15: "Intrinsic shear stress sigma(gamma) - sigma(0) against gamma for several gamma0 "
    "(paper: 3e-6, 1e-6, 1e-7 at mu = 1e-6, phi = 0.87); dotted: mu = 0 at the largest "
    "gamma0.",
    16: "Storage modulus G against phi for individual samples (seeds) (paper: mu = 0.01, "
    "gamma0 = 1e-7); error bars: G_storage_noise; dashed line: G_th; symlog G axis.",
    17: "Jamming point phi_c against mu: mean over seeds +- standard error (phi_c.csv), "
    "small grey points: individual seeds; mu = 0 (if present) shown separately at the left edge.",
    18: "Beyond the paper (App. A's open question): |G*| = (G^2 + G''^2)^(1/2) (top) and the "
    "phase angle delta = atan(G''/G) (bottom) against omega for several phi - phi_c (the runs "
    "of figures.fig18, else those of Fig. 10; paper's Fig. 10: mu = 1, gamma0 = 1e-7). "
    "Dashed vertical lines: dZ^2 = (Z - Z_iso)^2 of each curve's runs (measured Z, rattlers "
    "removed, Z_iso = 3), above which Tighe predicts |G*| ~ omega^(1/2); solid line: "
    "omega^(1/2) through the points above dZ^2 (all points where these span < 2 omegas); "
    "dotted: "
    "delta = 45 deg (G'' = G, the phase of G* ~ (i omega)^(1/2)).",
}

TITLES: dict[int, str] = {
    1: "G vs gamma0",
    2: "stress-strain loops",
    3: "G vs phi (mu = 1e-2 in the paper)",
    4: "G vs phi (mu = 1e-5 in the paper)",
    5: "scaling collapse, Eq. (17)",
    6: "G0 vs mu",
    7: "G0 vs Z0 - Z_iso",
    8: "Z0 vs mu",
    9: "G_lin - G0 vs phi - phi_c",
    10: "G vs omega",
    11: "G'' vs omega",
    12: "G vs gamma0 (second plateau)",
    13: "Q vs gamma0",
    14: "Q_peak vs mu",
    15: "loops for several gamma0",
    16: "G vs phi per sample",
    17: "phi_c vs mu",
    18: "|G*| and phase angle vs omega (Tighe)",
}

#: the figures of the paper are 1 .. PAPER_FIGURES; later numbers go beyond it
PAPER_FIGURES = 17


def heading(num: int) -> str:
    """A figure's title line: its number, its source (the paper or beyond it), its title."""
    source = "Otsuki & Hayakawa 2017" if num <= PAPER_FIGURES else "beyond Otsuki & Hayakawa 2017"
    return f"Fig. {num} ({source}): {TITLES[num]}"


def _rst_literal(text: str) -> str:
    """``text`` with the inline markup of reStructuredText escaped (taken literally)."""
    for ch in ("\\", "*", "`", "|"):  # emphasis, literals, substitutions (|G*|)
        text = text.replace(ch, "\\" + ch)
    return re.sub(r"(\w)_(?=\W|$)", r"\1\\_", text)  # "name_" would be a reference


def rst_caption(num: int) -> str:
    """The reStructuredText caption of figure ``num`` for ``snakemake --report``."""
    return (
        ".. generated by `jamshear captions` from jamshear.figures.captions; do not edit\n\n"
        f"**{_rst_literal(heading(num))}**\n\n{_rst_literal(CAPTIONS[num])}\n"
    )


def write_rst(out_dir: str | Path) -> list[Path]:
    """Write ``figNN.rst`` for every figure into ``out_dir`` (atomically); returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for num in sorted(CAPTIONS):
        path = out / f"fig{num:02d}.rst"
        with atomic_path(path) as tmp:
            Path(tmp).write_text(rst_caption(num))
        paths.append(path)
    return paths
