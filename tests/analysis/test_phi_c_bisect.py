"""The bisection of the fine phi_c pass (jamshear.analysis.phi_c_bisect) against a
brute-force scan of every fine state, on the synthetic tanh steps of test_phi_c_search
(height 0.2, noise 2e-4 with that noise estimate, G_th = 1e-3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jamshear.analysis.phi_c import find_phi_c
from jamshear.analysis.phi_c_bisect import bisect, fine_grid, grid_index, max_evaluations
from jamshear.analysis.phi_c_search import coarse_bracket, passes, refine_one
from jamshear.errors import JamshearError
from jamshear.naming import canon_float

FINE, COARSE, NOISE = 1e-4, 2e-3, 2e-4


def grid(start: float, stop: float, step: float) -> np.ndarray:
    n = round((stop - start) / step)
    return np.array([canon_float(start + i * step) for i in range(n + 1)])


def bisect_search(fine_all: np.ndarray, G_all: np.ndarray, coarse: np.ndarray, persist: int = 1):
    """Coarse scan -> bisection in its bracket -> refine_one on coarse + evaluated points,
    as the pipeline does; returns (result, number of fine runs, ambiguous flag)."""
    lookup = dict(zip(fine_all.tolist(), G_all.tolist(), strict=True))
    Gc = np.array([lookup[p] for p in coarse])
    pc_coarse = find_phi_c(coarse, Gc, np.full(coarse.size, NOISE), persist=persist)
    lo, hi = coarse_bracket(coarse, pc_coarse)
    g = fine_grid(lo, FINE, float(coarse.max()))
    cpass = passes(coarse, Gc, np.full(coarse.size, NOISE), 1e-3, 3.0)
    known = {grid_index(g, p): bool(ok) for p, ok in zip(coarse, cpass, strict=True) if p >= lo}

    def run(phi: float) -> bool:
        return bool(passes([phi], [lookup[phi]], [NOISE], 1e-3, 3.0)[0])

    evaluated, ambiguous = bisect(g, known, grid_index(g, lo), grid_index(g, hi), run, persist)
    phis = sorted(set(coarse.tolist()) | set(evaluated))
    G = np.array([lookup[p] for p in phis])
    r = refine_one(phis, G, np.full(len(phis), NOISE), coarse, FINE, persist=persist)
    return r, len(evaluated), ambiguous


@pytest.mark.parametrize("persist", [1, 2])
def test_bisection_equals_brute_force_for_200_random_jumps(persist: int) -> None:
    rng = np.random.default_rng(11)
    fine_all = grid(0.83, 0.85, FINE)
    coarse = grid(0.83, 0.85, COARSE)
    runs = []
    for _ in range(200):
        pc = rng.uniform(0.8321, 0.8479)
        G_all = 0.1 * (1 + np.tanh((fine_all - pc) / 1e-5)) + rng.normal(0, NOISE, fine_all.size)
        brute = find_phi_c(fine_all, G_all, np.full(fine_all.size, NOISE), persist=persist)
        r, n, amb = bisect_search(fine_all, G_all, coarse, persist)
        assert r["phi_c"] == brute, (pc, r)
        assert not amb and not r["ambiguous"]
        runs.append(n)
    # 19 interior states: at most ceil(log2 20) + persist runs, against 19 + persist
    assert max(runs) <= max_evaluations(20, persist)
    assert np.mean(runs) < 6 + persist


@pytest.mark.parametrize(
    "jump, dip, want",
    [
        # the neighbour of the coarse phi_hi fails: the search goes on above it
        (0.84395, 0.8441, 0.8442),
        # a dip next to the state the bisection converges to (found by the check)
        (0.84315, 0.8433, 0.8434),
    ],
)
def test_a_dip_above_the_jump_is_followed_and_flagged(jump: float, dip: float, want: float) -> None:
    """A state above the jump that fails (G = 0): when it is the upper neighbour of the
    answer the persistence check sees it, and the search goes on above it, as a
    brute-force find_phi_c does."""
    fine_all = grid(0.83, 0.85, FINE)
    coarse = grid(0.83, 0.85, COARSE)
    rng = np.random.default_rng(5)
    G_all = 0.1 * (1 + np.tanh((fine_all - jump) / 1e-5)) + rng.normal(0, NOISE, fine_all.size)
    G_all[fine_all == dip] = 0.0
    brute = find_phi_c(fine_all, G_all, np.full(fine_all.size, NOISE))
    assert brute == want
    r, _, amb = bisect_search(fine_all, G_all, coarse)
    assert r["phi_c"] == brute and amb and r["ambiguous"]


def test_a_failed_persistence_with_nothing_known_above_probes_the_coarse_states() -> None:
    """The quiet start's case (mu = 0.1, seed 2 of the default run): only the rechecked
    bracket ends are known (0.828 fails, 0.830 passes), the bisection closes on 0.8300,
    its upper neighbour 0.8301 fails, and no state above is known. The coarse states
    above are then run upwards until one passes (0.832 fails here, 0.834 passes), and the
    bisection goes on between 0.8301 and it, to the lowest persistently passing state,
    as a brute-force scan of every fine state finds it. Without probes it stops."""
    fine_all = grid(0.828, 0.840, FINE)
    G = {p: 0.1 if p >= 0.8334 else 0.0 for p in fine_all.tolist()}
    G[0.83] = 0.1  # an isolated rigid state below the jump
    brute = find_phi_c(fine_all, np.array([G[p] for p in fine_all]), np.full(fine_all.size, NOISE))
    assert brute == 0.8334
    g = fine_grid(0.828, FINE, 0.84)
    known = {grid_index(g, 0.828): False, grid_index(g, 0.83): True}
    coarse_idx = [grid_index(g, p) for p in (0.83, 0.832, 0.834, 0.836, 0.838, 0.84)]
    calls: list[float] = []

    def run(phi: float) -> bool:
        calls.append(phi)
        return bool(passes([phi], [G[phi]], [NOISE], 1e-3, 3.0)[0])

    order, amb = bisect(g, known, 0, grid_index(g, 0.83), run, 1, coarse_idx)
    assert amb and len(calls) == len(set(calls)) == len(order)
    assert 0.832 in calls and 0.834 in calls and 0.836 not in calls  # upwards, stops at a pass
    pts = sorted({0.828, 0.83, *order})
    assert (
        find_phi_c(np.array(pts), np.array([G[p] for p in pts]), np.full(len(pts), NOISE)) == brute
    )
    calls.clear()
    order, amb = bisect(g, known, 0, grid_index(g, 0.83), run, 1)
    assert amb and max(calls) == 0.8301  # no probes: nothing above the failed check


def test_fine_grid_and_errors() -> None:
    g = fine_grid(0.842, FINE, 0.85)
    assert g[:2] == [0.842, 0.8421] and g[-1] == 0.85 and len(g) == 81
    assert grid_index(g, 0.8441) == 21
    with pytest.raises(JamshearError, match="not on the fine grid"):
        grid_index(g, 0.84205)
    with pytest.raises(JamshearError, match="lo < top"):
        fine_grid(0.844, FINE, 0.842)
    with pytest.raises(JamshearError, match="lo failing and hi passing"):
        bisect(g, {0: True, 20: True}, 0, 20, lambda p: True)
    assert max_evaluations(20, 1) == 6 and math.isfinite(max_evaluations(1, 0))
