"""Fixed-order sums: the one rule by which the kernel and the moduli add up many terms.

A sum whose order depends on the vector width (a fast-math re-associated reduction)
differs in the last bits between CPUs, and the packing protocols are chaotic, so every
sum that feeds the dynamics, a stopping rule or an output goes through :func:`lane_sum`.
"""

from __future__ import annotations

from numba import njit

#: Lanes of the fixed-order sums (:func:`lane_sum`).
LANES = 8
#: fast-math flags of the opt-in fast passes (``JAMSHEAR_FASTMATH=1``): re-association,
#: FMA contraction, no signed zeros; never "no NaNs" (the blow-up check needs NaN).
FAST_FLAGS = {"reassoc", "contract", "nsz"}


@njit(cache=True, error_model="numpy")
def lane_sum(a):
    """Sum of a 1-d array in an order fixed by its length alone.

    Eight partial sums s_l = a[l] + a[l + 8] + a[l + 16] + ... (each a sequential IEEE
    sum), combined as ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)), then the last
    len % 8 elements in sequence. The eight chains are independent, so LLVM may keep
    them in vector registers of any width (or none) without changing a bit, which a
    re-associated (fast-math) sum would not guarantee.
    """
    n = a.shape[0]
    nb = n // LANES
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    s4 = 0.0
    s5 = 0.0
    s6 = 0.0
    s7 = 0.0
    for b in range(nb):
        k = LANES * b
        s0 += a[k]
        s1 += a[k + 1]
        s2 += a[k + 2]
        s3 += a[k + 3]
        s4 += a[k + 4]
        s5 += a[k + 5]
        s6 += a[k + 6]
        s7 += a[k + 7]
    s = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))
    for k in range(LANES * nb, n):
        s += a[k]
    return s
