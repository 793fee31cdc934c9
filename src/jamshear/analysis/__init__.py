"""Analysis of the storage modulus: phi_c(mu), G_lin, the scaling law, Q, exponents.

This package turns the aggregated dataset (``docs/schema.md`` section 5: one ``run``
dimension with coordinates ``mu, phi, gamma0, omega, seed``) into the numbers the
paper reports (section 6 outputs ``phi_c.csv`` and ``exponents.json``). One module per
estimator, each owning its block of exponents.json:

* :mod:`.phi_c` -- :func:`find_phi_c`, :func:`phi_c_table`: the jamming point phi_c(mu)
  of App. D, made noise-aware (docs/physics.md, "Practical notes"); the one reader and
  writer of ``phi_c.csv`` (:func:`read_phi_c_csv`, :func:`write_phi_c_csv`).
* :mod:`.g_lin` -- :func:`g_lin`, :func:`g_lin_table`: G_lin = lim_{gamma0 -> 0} G
  (Eq. 19).
* :mod:`.g0` -- :func:`fit_power_law`, :func:`fit_glin_law`, :func:`g0_from_glin`:
  Eqs. 21-24, G_lin = G0 + A (phi - phi_c)^a, G0(mu) and Z0(mu) (Figs. 6-9).
* :mod:`.scaling` -- :func:`scaling_function`, :func:`fit_scaling`: Eq. 17 with F of
  Eq. E1 fitted by Levenberg-Marquardt (App. E): b1, b2, A0, A1 and c ~ A1.
* :mod:`.scaling_free` -- :func:`half_crossing`, :func:`fit_gamma_c`, :func:`fit_tail`: the
  model-free b1, b2 (gamma_c where G/G_lin = 1/2, regressed on ln mu and ln dphi) and c
  (the tail), the ``scaling_model_free`` block.
* :mod:`.q` -- :func:`Q_curve`, :func:`Q_curve_err`, :func:`Q_peak`, :func:`crossing_mu`:
  Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1) with its error from G's noise, its peak in a
  window that follows gamma_c and the friction where the peak changes sign (Fig. 14).
* :mod:`.uncertainty` -- :func:`samples_interval`, :func:`resample_intervals`,
  :func:`widen`: the 68 % intervals over seeds (jackknife-t / expanded bootstrap) and
  phi_c's error propagated into them, the ``interval`` of every compared number.
* :mod:`.exponents` -- :func:`run_analysis`: everything above, written atomically.
* :mod:`.settings` -- :data:`ANALYSIS_DEFAULTS` and :func:`analysis_settings`, the one
  home of the ``analysis`` block's defaults.
* :mod:`.tails` -- :func:`~.tails.tail_c_per_mu`, :func:`~.tails.tail_collapse`: the
  tails of G/G_lin past the crossover mu by mu, and whether one F holds there.
* :mod:`.second_plateau` -- :func:`~.second_plateau.second_plateau_curves`: which
  curves have a second plateau (App. B's index) and b1, b2, c without its region.
* :mod:`.offsets` -- :func:`~.offsets.offset_match`, :func:`~.offsets.assign_nominal`:
  which nominal phi - phi_c a run snapped to a saved state belongs to.
* :mod:`.frame` -- :func:`runs_frame` and the reductions the estimators share;
  :mod:`.common` -- fit covariances and JSON-safe values.

Everything is plain numpy/scipy/pandas; float coordinates are matched with
:func:`jamshear.naming.close` (one tolerance) and the paper's numbers come from
:data:`jamshear.paper.RESULTS`. Moduli are in units of k_n.
"""

from __future__ import annotations

from jamshear.analysis.exponents import analysis_runs, run_analysis, write_exponents_json
from jamshear.analysis.frame import runs_frame
from jamshear.analysis.g0 import fit_glin_law, fit_power_law, g0_from_glin
from jamshear.analysis.g_lin import g_lin, g_lin_rule, g_lin_table, g_lin_table_from_settings
from jamshear.analysis.phi_c import (
    PHI_C_COLUMNS,
    find_phi_c,
    phi_c_errors,
    phi_c_lookup,
    phi_c_table,
    phi_c_table_from_settings,
    read_phi_c_csv,
    write_phi_c_csv,
)
from jamshear.analysis.q import Q_curve, Q_curve_err, Q_peak, crossing_mu
from jamshear.analysis.scaling import fit_scaling, scaling_function, scaling_points
from jamshear.analysis.scaling_free import fit_gamma_c, fit_tail, half_crossing
from jamshear.analysis.settings import ANALYSIS_DEFAULTS, analysis_settings
from jamshear.analysis.uncertainty import (
    interval_block,
    jackknife_interval,
    resample_intervals,
    samples_interval,
    widen,
)
from jamshear.paper import RESULTS as PAPER_VALUES  # the paper's numbers, under their old name

__all__ = [
    "ANALYSIS_DEFAULTS",
    "PAPER_VALUES",
    "PHI_C_COLUMNS",
    "Q_curve",
    "Q_curve_err",
    "Q_peak",
    "analysis_runs",
    "analysis_settings",
    "crossing_mu",
    "find_phi_c",
    "fit_gamma_c",
    "fit_glin_law",
    "fit_power_law",
    "fit_scaling",
    "fit_tail",
    "g0_from_glin",
    "g_lin",
    "g_lin_table",
    "g_lin_table_from_settings",
    "g_lin_rule",
    "half_crossing",
    "interval_block",
    "jackknife_interval",
    "phi_c_errors",
    "phi_c_lookup",
    "phi_c_table",
    "phi_c_table_from_settings",
    "read_phi_c_csv",
    "resample_intervals",
    "run_analysis",
    "runs_frame",
    "samples_interval",
    "scaling_function",
    "scaling_points",
    "widen",
    "write_exponents_json",
    "write_phi_c_csv",
]
