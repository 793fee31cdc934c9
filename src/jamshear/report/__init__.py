"""The Markdown reproduction report: every claim of the paper, our number, a verdict.

``write_report(dataset_path, analysis_dir, config, out_md, figures_dir=None, extra=None)``
writes the report atomically. ``claims(...)`` returns the list of :class:`Claim`
objects it is built from (for tests and other tools).

Nothing in the report is typed in by hand except the paper's own numbers (the
"paper" column, :mod:`jamshear.paper`). Our values come from the dataset
(``dataset.nc``) and the analysis outputs (``phi_c.csv``, ``exponents.json``); every
verdict is computed from them with the criterion printed next to it:

* a number with an error bar (exponents): **holds** if |ours - paper| <= 2 sigma_c,
  sigma_c = sqrt(sigma_ours^2 + sigma_paper^2) (a missing sigma counts as 0);
* an inequality (G0 > 0, G(0+) != G(0)): **holds** if the difference exceeds
  2 sigma of the noise/uncertainty estimates;
* qualitative "almost" statements: the tolerance stated in the claim.

A claim whose inputs are absent is "not tested (reason)".

Layout: :mod:`.verdict` (the Claim record, the comparison rule), :mod:`.claims_data`
(claims on the dataset), :mod:`.claims` (claims on the fits; :func:`claims`),
:mod:`.render` (Markdown).
"""

from __future__ import annotations

from pathlib import Path

from jamshear.figures.inputs import load_analysis, open_xr
from jamshear.provenance import atomic_path

from .claims import claims
from .render import render
from .verdict import FAILS, HOLDS, N_SIGMA, Claim, compare_value, not_tested

__all__ = [
    "FAILS",
    "HOLDS",
    "N_SIGMA",
    "Claim",
    "claims",
    "compare_value",
    "not_tested",
    "render",
    "write_report",
]


def write_report(
    dataset_path,
    analysis_dir,
    config: dict | None,
    out_md,
    figures_dir=None,
    extra: dict | None = None,
) -> None:
    """Write the Markdown reproduction report to ``out_md`` atomically."""
    config = config or {}
    ds = open_xr(dataset_path, "dataset")
    an = load_analysis(analysis_dir)
    cl = claims(dataset_path, analysis_dir, config, ds=ds, analysis=an)
    out_md = Path(out_md)
    text = render(cl, ds, config, analysis_dir, figures_dir, extra, out_dir=out_md.parent)
    with atomic_path(out_md) as tmp:
        tmp.write_text(text, encoding="utf-8")
