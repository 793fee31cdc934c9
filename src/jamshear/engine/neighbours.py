"""Neighbour search in a Lees-Edwards (sheared periodic) box.

A cell list finds, for each particle i, the particles j > i whose minimum-image
distance is below d_ij + skin; the result is a half Verlet list in CSR form
(``start[i]:start[i+1]`` indexes ``nbr_j``), sorted by j within each i, with fixed
image indices (kx, ky) per entry. Between rebuilds positions are *not* wrapped, so
the separation of entry k is

    dx = x_i - x_j + kx L + ky s(t),   dy = y_i - y_j + ky L,   s = gamma L,

valid for any Lees-Edwards shift. The list is rebuilt when

    2 D + Gamma (d_max + 2 D) >= skin,

where D is the largest non-affine displacement since the build and Gamma the total
variation of the strain since then (the affine part moves a pair at height
difference dy by Gamma |dy|). The tangential history of every pair is carried over
by merging the old and new sorted lists (:func:`carry_history`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def wrap_positions(pos: np.ndarray, box: float, shift: float) -> None:
    """Wrap positions into [0, L)^2 in place, moving x by -/+ s across the y boundary."""
    n = pos.shape[0]
    for i in range(n):
        x = pos[i, 0]
        y = pos[i, 1]
        ky = math.floor(y / box)
        if ky != 0:
            y -= ky * box
            x -= ky * shift
        x -= math.floor(x / box) * box
        # guard against round-off landing exactly on L
        if x >= box:
            x -= box
        if y >= box:
            y -= box
        pos[i, 0] = x
        pos[i, 1] = y


@njit(cache=True, inline="always")
def _pair_image(xi, yi, xj, yj, box, shift):
    """Minimum-image (kx, ky) and squared distance for wrapped positions."""
    dy = yi - yj
    ky = -math.floor(dy / box + 0.5)
    dy += ky * box
    dx = xi - xj + ky * shift
    kx = -math.floor(dx / box + 0.5)
    dx += kx * box
    return kx, ky, dx * dx + dy * dy


@njit(cache=True)
def build_list(
    pos: np.ndarray, diam: np.ndarray, box: float, shift: float, skin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Build the half Verlet list for *wrapped* positions.

    Returns ``(start, nbr_j, kx, ky)``. Uses a cell list when the box holds at least
    3 x 3 cells of side >= d_max + skin, else an O(N^2) loop (tiny systems).
    """
    n = pos.shape[0]
    dmax = 0.0
    for i in range(n):
        if diam[i] > dmax:
            dmax = diam[i]
    rlist = dmax + skin
    inv_box = 1.0 / box
    nc = int(math.floor(box / rlist))
    counts = np.zeros(n, dtype=np.int64)
    # pass 1 counts, pass 2 fills; identical traversal order in both
    cap = 0
    start = np.zeros(n + 1, dtype=np.int64)
    nbr_j = np.empty(0, dtype=np.int64)
    kxs = np.empty(0, dtype=np.int64)
    kys = np.empty(0, dtype=np.int64)
    ncell = nc if nc >= 3 else 1
    w = box / ncell
    head = -np.ones(ncell * ncell, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    if nc >= 3:
        for i in range(n - 1, -1, -1):
            cx = min(int(pos[i, 0] / w), nc - 1)
            cy = min(int(pos[i, 1] / w), nc - 1)
            c = cy * nc + cx
            nxt[i] = head[c]
            head[c] = i
    for npass in range(2):
        if npass == 1:
            start[0] = 0
            for i in range(n):
                start[i + 1] = start[i] + counts[i]
            cap = start[n]
            nbr_j = np.empty(cap, dtype=np.int64)
            kxs = np.empty(cap, dtype=np.int64)
            kys = np.empty(cap, dtype=np.int64)
        for i in range(n):
            xi = pos[i, 0]
            yi = pos[i, 1]
            base = start[i]
            cnt = 0
            if nc >= 3:
                cy = min(int(yi / w), nc - 1)
                for dcy in range(-1, 2):
                    ry = cy + dcy
                    ky_img = 0
                    if ry < 0:
                        ry += nc
                        ky_img = 1
                    elif ry >= nc:
                        ry -= nc
                        ky_img = -1
                    # images in this row sit at x_j - ky_img * s: look around x_i + ky_img * s
                    xc = xi + ky_img * shift
                    xc -= math.floor(xc / box) * box
                    cx0 = min(int(xc / w), nc - 1)
                    for dcx in range(-1, 2):
                        rx = cx0 + dcx
                        if rx < 0:
                            rx += nc
                        elif rx >= nc:
                            rx -= nc
                        j = head[ry * nc + rx]
                        while j >= 0:
                            if j > i:
                                dy = yi - pos[j, 1] + ky_img * box
                                dx = xi - pos[j, 0] + ky_img * shift
                                kx = -math.floor(dx * inv_box + 0.5)
                                dx += kx * box
                                rc = 0.5 * (diam[i] + diam[j]) + skin
                                if dx * dx + dy * dy < rc * rc:
                                    if npass == 1:
                                        nbr_j[base + cnt] = j
                                        kxs[base + cnt] = kx
                                        kys[base + cnt] = ky_img
                                    cnt += 1
                            j = nxt[j]
            else:
                for j in range(i + 1, n):
                    kx, ky, r2 = _pair_image(xi, yi, pos[j, 0], pos[j, 1], box, shift)
                    rc = 0.5 * (diam[i] + diam[j]) + skin
                    if r2 < rc * rc:
                        if npass == 1:
                            nbr_j[base + cnt] = j
                            kxs[base + cnt] = kx
                            kys[base + cnt] = ky
                        cnt += 1
            if npass == 0:
                counts[i] = cnt
            else:
                # insertion sort of this particle's entries by j (deterministic order)
                for a in range(base + 1, base + cnt):
                    jj = nbr_j[a]
                    kk = kxs[a]
                    ll = kys[a]
                    b = a - 1
                    while b >= base and nbr_j[b] > jj:
                        nbr_j[b + 1] = nbr_j[b]
                        kxs[b + 1] = kxs[b]
                        kys[b + 1] = kys[b]
                        b -= 1
                    nbr_j[b + 1] = jj
                    kxs[b + 1] = kk
                    kys[b + 1] = ll
    return start, nbr_j, kxs, kys


@njit(cache=True)
def carry_history(
    start_old: np.ndarray,
    nbr_old: np.ndarray,
    delta_old: np.ndarray,
    inc_old: np.ndarray,
    start_new: np.ndarray,
    nbr_new: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Tangential history and contact flags for the new list, keyed by the pair (i, j).

    Both lists are sorted by j within each i, so a merge walk is O(M). A pair that is
    in contact cannot be missing from the new list (the skin criterion guarantees
    it); pairs only in the old list had zero history.
    """
    n = start_new.shape[0] - 1
    m = nbr_new.shape[0]
    delta = np.zeros(m, dtype=np.float64)
    inc = np.zeros(m, dtype=np.uint8)
    for i in range(n):
        a = start_old[i]
        a_end = start_old[i + 1]
        for b in range(start_new[i], start_new[i + 1]):
            j = nbr_new[b]
            while a < a_end and nbr_old[a] < j:
                a += 1
            if a < a_end and nbr_old[a] == j:
                delta[b] = delta_old[a]
                inc[b] = inc_old[a]
    return delta, inc


@njit(cache=True)
def seed_history(
    start: np.ndarray,
    nbr_j: np.ndarray,
    pairs: np.ndarray,
    values: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """History for a fresh list from a (M, 2) table of pairs i<j and their delta_t."""
    m = nbr_j.shape[0]
    delta = np.zeros(m, dtype=np.float64)
    inc = np.zeros(m, dtype=np.uint8)
    for q in range(pairs.shape[0]):
        i = pairs[q, 0]
        j = pairs[q, 1]
        if i > j:
            i, j = j, i
        for b in range(start[i], start[i + 1]):
            if nbr_j[b] == j:
                delta[b] = values[q]
                inc[b] = 1
                break
    return delta, inc


def pairs_from_csr(start: np.ndarray, nbr_j: np.ndarray) -> np.ndarray:
    """Expand CSR to an (M, 2) array of (i, j)."""
    counts = np.diff(start)
    i = np.repeat(np.arange(start.shape[0] - 1, dtype=np.int64), counts)
    return np.stack([i, nbr_j.astype(np.int64)], axis=1)


def csr_from_pairs(pairs: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(start, nbr_j) from an (M, 2) pair table, which must be sorted by (i, j) with
    0 <= i < j < N and no duplicates (the order :func:`build_list` produces)."""
    from jamshear.errors import JamshearError

    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if pairs.shape[0]:
        di = np.diff(pairs[:, 0])
        if np.any(di < 0) or np.any((di == 0) & (np.diff(pairs[:, 1]) <= 0)):
            raise JamshearError("/neighbours/pairs must be sorted by (i, j) without duplicates")
        if pairs.min() < 0 or pairs.max() >= n or np.any(pairs[:, 0] >= pairs[:, 1]):
            raise JamshearError("/neighbours/pairs must hold indices 0 <= i < j < N")
    counts = np.bincount(pairs[:, 0], minlength=n) if pairs.shape[0] else np.zeros(n, np.int64)
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    return start, np.ascontiguousarray(pairs[:, 1])
