"""The continuous-onset claim's choice of gamma0 (report/claims_phi_c.py), on curves
made by hand: the fit is per seed, so the choice must count each seed's own points."""

from __future__ import annotations

import numpy as np

from jamshear.report.claims_phi_c import _nonlinear_pick

#: the Eq. 17 tail's offsets (three per seed) and one phi = 0.87 run per seed, whose
#: phi - phi_c differs from seed to seed (each seed has its own phi_c)
TAIL = np.array([0.002, 0.005, 0.01])


def _seed(s: int, tail_gamma0: bool = True) -> dict[float, tuple]:
    far = 0.0275 + 1e-4 * s
    x_lin = np.r_[TAIL, far]
    g_lin = 0.2 + np.sqrt(x_lin)  # the linear G at the smallest gamma0
    curves = {1e-7: (x_lin, g_lin, 1e-3 * g_lin)}
    if tail_gamma0:  # gamma0 = 5e-3 on the three tail offsets: G at 0.2 x G_lin
        curves[5e-3] = (TAIL, 0.2 * g_lin[:3], 1e-3 * g_lin[:3])
    # gamma0 = 0.1 at phi = 0.87 only: one point of this seed, deep in the nonlinear regime
    curves[0.1] = (np.array([far]), np.array([0.05 * g_lin[3]]), np.array([1e-4]))
    return curves


def test_the_pick_counts_points_per_seed_not_pooled():
    per_seed = {s: _seed(s) for s in (1, 2, 3, 4)}
    # pooled, gamma0 = 0.1 has 4 points at 4 phi - phi_c (one per seed) and would be
    # picked; no seed has more than one there, so the per-seed fits need 5e-3
    g, pts = _nonlinear_pick(per_seed)
    assert g == 5e-3 and sorted(pts) == [1, 2, 3, 4]
    for x, y, _n in pts.values():
        np.testing.assert_array_equal(x, TAIL)
        assert np.all(y < 0.5 * (0.2 + np.sqrt(TAIL)))


def test_one_seed_with_points_is_the_fallback_and_none_is_none():
    per_seed = {1: _seed(1), 2: _seed(2, tail_gamma0=False)}
    g, pts = _nonlinear_pick(per_seed)
    assert g == 5e-3 and list(pts) == [1]
    assert _nonlinear_pick({1: _seed(1, tail_gamma0=False)}) is None
    assert _nonlinear_pick({}) is None
