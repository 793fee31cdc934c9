"""The settings of the analysis: the one home of their defaults.

:data:`ANALYSIS_DEFAULTS` are the defaults of the config's ``analysis`` block; the
config schema (``workflow/schemas/config.schema.yaml``) repeats them as ``default``
values for the validator, and ``tests/analysis/test_settings.py`` checks that the two
agree. :func:`analysis_settings` is how every consumer (``jamshear phi-c``,
``jamshear analyze``, the figures) reads the block.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from jamshear.errors import JamshearError

__all__ = ["ANALYSIS_DEFAULTS", "analysis_settings"]

#: defaults of the ``analysis`` block of the configuration (see ``run_analysis``):
#: the phi_c criterion (G_th, noise_factor, persist, gamma0_phi_c), the G_lin plateau
#: (glin_*), Q_peak (Q_*, Q_window: the window follows gamma_c; Q_min_log_step: the
#: closest gamma0 spacing a second difference is taken over), the Eq. 17 fits
#: (scaling_*: the yielding bound scaling_gamma0_max, the dphi and x windows, the E1
#: residuals, the tail of the model-free c) and
#: the Eq. 24 fit (glin_law_min_points). In a loaded config ``gamma0_phi_c`` is filled from
#: ``phi_c.gamma0`` (schema default 1e-7, the paper's scan amplitude). The keys whose
#: default is None have no schema default (a loaded config leaves them out, so adding one
#: changed no existing config's text): ``scaling_residuals`` None means "log".
ANALYSIS_DEFAULTS: dict[str, Any] = {
    "G_th": 1e-3,
    "noise_factor": 3.0,
    "persist": 1,
    "gamma0_phi_c": 1e-7,
    "glin_max_gamma0": 1e-6,
    "glin_rtol": 0.05,
    "glin_method": "mean",
    "Q_phis": [0.845, 0.87],
    "Q_gamma0_min": 1e-4,
    "Q_smooth": 0,
    "Q_window": 100.0,
    "Q_min_log_step": 0.25,
    "scaling_mu": None,
    "scaling_dphi_max": None,
    "scaling_dphi_min": None,
    "scaling_x_max": None,
    "scaling_residuals": None,
    "scaling_p0": [1.0, 0.9, -1.0, 1.1],
    "scaling_gamma0_max": 1e-2,
    "scaling_tail_dphi_max": 3e-3,
    "scaling_tail_x_min": 10.0,
    "glin_law_min_points": 4,
}


def analysis_settings(config: Mapping[str, Any] | None) -> dict[str, Any]:
    """``config["analysis"]`` merged over :data:`ANALYSIS_DEFAULTS` (a new dict).

    A key present in the block wins, even with the value None (``scaling_mu: null``
    means "all mu"). Keys of the block that the analysis does not know are not an
    error (other parts of the pipeline may keep settings there) but are listed, sorted,
    under ``"ignored_keys"`` so that a misspelt key shows in ``exponents.json``. A
    missing or null block gives (copies of) the defaults; a block that is not a mapping raises
    :class:`JamshearError`.
    """
    block = (config or {}).get("analysis") or {}
    if not isinstance(block, Mapping):
        raise JamshearError(f"config 'analysis' must be a mapping, got {type(block).__name__}")
    s = {k: block[k] if k in block else copy.deepcopy(v) for k, v in ANALYSIS_DEFAULTS.items()}
    s["ignored_keys"] = sorted(str(k) for k in set(block) - set(ANALYSIS_DEFAULTS))
    return s
