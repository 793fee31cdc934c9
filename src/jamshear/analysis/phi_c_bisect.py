"""Bisection for phi_c inside a coarse bracket (the fine pass of ``phi_c.refine``).

The coarse scan brackets the jump: phi_lo failed the test of
:func:`jamshear.analysis.phi_c.find_phi_c`, phi_hi passed it persistently
(:func:`jamshear.analysis.phi_c_search.coarse_bracket`). A fine scan would run every
fine state in between (19 runs for a 2e-3 bracket at 1e-4); bisection runs about
log2(20) + persist = 5-6, in one job per (mu, seed), which is what makes App. D's 1e-4
affordable in the default configuration.

The bisection keeps the invariant "lo fails, hi passes" on the fine grid; when the two
are neighbours it checks that ``persist`` fine states above hi pass too (the
persistence rule of find_phi_c). If one fails, G is not monotonic there (a noise spike
or a fragile state): the search goes on above the failing state, and the bracket is
reported as ambiguous. Either way the caller hands every evaluated point, with the
coarse ones, to :func:`jamshear.analysis.phi_c_search.refine_one`, so that phi_c has
one definition: the evaluated points around the answer are fine neighbours, and for a
G(phi) monotonic in the bracket the result equals that of a brute-force fine scan (test:
tests/analysis/test_phi_c_bisect.py, against every fine state).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from jamshear.errors import JamshearError
from jamshear.naming import canon_float


def fine_grid(lo: float, step: float, top: float) -> list[float]:
    """The fine states lo, lo + step, ... up to ``top`` (the last scan state, where the
    fine compression states end): canonical floats. Raises unless lo < top and step > 0."""
    if not step > 0 or not top > lo:
        raise JamshearError(f"bisection: need lo < top and step > 0, got {lo}, {top}, {step}")
    n = int(math.floor((top - lo) / step + 1e-6))
    return [canon_float(lo + j * step) for j in range(n + 1)]


def grid_index(grid: list[float], phi: float) -> int:
    """Index of ``phi`` on ``grid``; raises if it is not a grid state (rel. 1e-9)."""
    for i, p in enumerate(grid):
        if abs(p - phi) <= 1e-9 * max(1.0, abs(phi)):
            return i
    raise JamshearError(f"bisection: phi = {phi} is not on the fine grid {grid[0]}..{grid[-1]}")


def bisect(
    grid: list[float],
    known: dict[int, bool],
    lo: int,
    hi: int,
    passes: Callable[[float], bool],
    persist: int = 1,
    probes: list[int] | None = None,
) -> tuple[list[float], bool]:
    """Bisect on ``grid`` (:func:`fine_grid`) between ``lo`` (fails) and ``hi`` (passes):
    indices of the coarse bracket. ``known``: the coarse results on the grid (index ->
    passes); ``passes(phi)`` runs one state. Returns (the phis run, in order; whether a
    persistence check failed, i.e. the bracket is ambiguous).

    Ends with adjacent lo (fails) and hi (passes) whose ``persist`` upper neighbours
    on the grid pass; where one fails, goes on between it and the next state known to
    pass. Where none above is known to pass, ``probes`` (grid indices, e.g. the coarse
    states: with a quiet start the scan's own results are not reused) are run upwards
    from the failing state until one passes. ``passes`` is called at most once per phi.
    """
    seen = dict(known)
    if seen.get(lo, False) or not seen.get(hi, False) or not lo < hi:
        raise JamshearError(f"bisection: need lo < hi with lo failing and hi passing ({lo}, {hi})")
    order: list[float] = []

    def test(i: int) -> bool:
        if i not in seen:
            seen[i] = bool(passes(grid[i]))
            order.append(grid[i])
        return seen[i]

    ambiguous = False
    while True:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if test(mid):
                hi = mid
            else:
                lo = mid
        failed = next(
            (hi + j for j in range(1, persist + 1) if hi + j < len(grid) and not test(hi + j)),
            None,
        )
        if failed is None:
            return order, ambiguous
        ambiguous = True  # G is not monotonic here: the jump (for find_phi_c) lies above
        lo = failed
        up = next((i for i in sorted(seen) if i > lo and seen[i]), None)
        if up is None:
            up = next((i for i in sorted(probes or []) if i > lo and test(i)), None)
        if up is None:
            return order, ambiguous
        hi = up


def max_evaluations(n_bracket: int, persist: int) -> int:
    """Runs of one clean bisection of a bracket of ``n_bracket`` fine steps (the cost
    model's bound): ceil(log2 n_bracket) + persist."""
    return max(0, math.ceil(math.log2(max(n_bracket, 1)))) + persist
