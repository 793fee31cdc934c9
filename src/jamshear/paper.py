"""Every number and setting of Otsuki & Hayakawa, PRE 95, 062902 (2017), once.

The analysis writes :data:`RESULTS` into ``exponents.json`` ("paper" blocks), the
report compares against them, the figures fall back on :data:`FIGURE_PARAMETERS`
where a figure's config block is silent. Values with an error are
``{"value": v, "stderr": e}`` (the paper's quoted uncertainty).
"""

from __future__ import annotations

from typing import Any

#: fitted numbers: Eq. 20 and App. E (b1, b2, c = A1, A0), Eq. 23 (a), Fig. 14
#: (the mu at which Q_peak crosses 1/2, per phi), Z_iso of Eq. 22
RESULTS: dict[str, Any] = {
    "b1": {"value": 1.00, "stderr": 0.02},
    "b2": {"value": 0.90, "stderr": 0.02},
    "c": {"value": 1.13, "stderr": 0.02},
    "A0": {"value": -1.13, "stderr": 0.22},
    "A1": {"value": 1.13, "stderr": 0.02},
    "a": {"value": 0.52, "stderr": 0.1},
    "Z_iso": 3.0,
    "crossing_mu": {"0.845": 0.004, "0.87": 0.009},
}

#: the simulation set-up of Sec. II
SETUP: dict[str, float] = {
    "N": 4000,
    "omega": 1e-4,
    "T_th": 1e-8,
    "dphi": 1e-4,
    "dt": 0.05,
    "phi_init": 0.75,
}

#: App. D's threshold on G for the jamming point (a definition, not a result)
G_TH = 1e-3

#: App. D's strain amplitude of the runs that locate the jamming point
PHI_C_GAMMA0 = 1e-7

#: the parameter sets of each figure (mu, phi, gamma0, omega, offsets phi - phi_c)
FIGURE_PARAMETERS: dict[int, dict[str, Any]] = {
    1: {"phi": 0.87, "mu": [1e-2, 1e-3, 1e-4, 1e-5, 0.0], "omega": 1e-4},
    2: {"phi": 0.87, "mu": [1e-4, 1e-5, 1e-6, 0.0], "gamma0": [1e-6], "omega": 1e-4},
    3: {"mu": [1e-2], "gamma0": [1e-6, 1e-5, 1e-4, 1e-3], "omega": 1e-4},
    4: {
        "mu": [1e-5],
        "gamma0": [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1],
        "omega": 1e-4,
    },
    5: {"phi_offset": [1e-4, 2e-4, 5e-4, 1e-3, 1e-2, 3e-2], "omega": 1e-4},
    6: {},
    7: {"mu": [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]},
    8: {},
    9: {"mu": [0.01, 0.05, 0.1, 0.5, 1.0], "omega": 1e-4},
    10: {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [0.03, 0.003, 0.0003]},
    11: {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [0.03, 0.003, 0.0003]},
    12: {"phi": 0.845, "mu": [0.007, 0.004, 0.001, 1e-4, 1e-5, 0.0], "omega": 1e-4},
    13: {"phi": 0.845, "mu": [0.001, 0.007], "omega": 1e-4},
    14: {"phi": [0.845, 0.870]},
    15: {"phi": 0.87, "mu": [1e-6, 0.0], "gamma0": [3e-6, 1e-6, 1e-7], "omega": 1e-4},
    16: {"mu": [0.01], "gamma0": [1e-7], "omega": 1e-4},
    17: {},
}


def value(name: str) -> float:
    """The paper's central value of a fitted number (``RESULTS[name]["value"]``)."""
    return float(RESULTS[name]["value"])


def stderr(name: str) -> float:
    """The paper's quoted uncertainty of a fitted number."""
    return float(RESULTS[name]["stderr"])
