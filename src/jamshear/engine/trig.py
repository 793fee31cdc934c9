"""cos and sin in plain IEEE arithmetic, the same bits on every x86-64 CPU.

The C library's ``cos``/``sin`` are not: glibc picks an FMA or an SSE2 build of the
same algorithm at load time (its "ifunc" variants), and the two differ in the last bit
for some arguments (measured: a shear run under ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA``
diverged from the default after a few thousand steps). The strain gamma(t) and rate
gdot(t) of the oscillation and the Fourier basis of the moduli feed the outputs, so
they use these functions instead.

The algorithm is fdlibm's (Sun Microsystems, 1993; the FreeBSD msun kernels
``k_sin.c``/``k_cos.c``): Cody-Waite reduction by pi/2 with three 33-bit pieces of
pi/2 (always all three rounds, keeping the rounding error of each), then
the minimax polynomials on [-pi/4, pi/4]. Error below 1 ulp for |x| < 2^19 pi/2
(~8e5; the phase omega t of any run is far below). Larger arguments fall back to
:func:`math.cos`/:func:`math.sin`. Strict arithmetic (no fast-math, so no FMA
contraction): every target computes the same rounding of the same operations.
"""

from __future__ import annotations

import math

from numba import njit

_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11  # second 33 bits
_PIO2_3 = 2.02226624871116645580e-21  # third 33 bits
_PIO2_3T = 8.47842766036889956997e-32  # pi/2 - (_PIO2_1 + _PIO2_2 + _PIO2_3)
_MEDIUM = 823549.6875  # 2^19 pi/2: the reduction is exact below

_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10

_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(cache=True, inline="always")
def _reduce(t):
    """0 <= t < _MEDIUM -> (n, y0, y1) with t = n pi/2 + y0 + y1, |y0 + y1| <~ pi/4.

    Each product fn * piece is exact (33-bit pieces, fn < 2^20) and the rounding error
    of each subtraction is kept (Fast2Sum), so y0 + y1 carries ~118 bits of the
    reduced argument."""
    fn = math.floor(t * _INVPIO2 + 0.5)
    r1 = t - fn * _PIO2_1  # exact
    w2 = fn * _PIO2_2
    r2 = r1 - w2
    e2 = (r1 - r2) - w2
    w3 = fn * _PIO2_3
    r3 = r2 - w3
    e3 = (r2 - r3) - w3
    w = fn * _PIO2_3T - (e2 + e3)
    y0 = r3 - w
    y1 = (r3 - y0) - w
    return int(fn), y0, y1


@njit(cache=True, inline="always")
def _k_sin(x, y):
    """sin(x + y) on [-pi/4, pi/4], y the tail of x (fdlibm __kernel_sin, iy = 1)."""
    z = x * x
    v = z * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@njit(cache=True, inline="always")
def _k_cos(x, y):
    """cos(x + y) on [-pi/4, pi/4] (FreeBSD __kernel_cos)."""
    z = x * x
    w = z * z
    r = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@njit(cache=True)
def cos(x: float) -> float:
    """cos(x), the same bits on every CPU (see the module docstring)."""
    t = abs(x)
    if not t < _MEDIUM:  # huge, inf or NaN
        return math.cos(x)
    n, y0, y1 = _reduce(t)
    q = n & 3
    if q == 0:
        return _k_cos(y0, y1)
    if q == 1:
        return -_k_sin(y0, y1)
    if q == 2:
        return -_k_cos(y0, y1)
    return _k_sin(y0, y1)


@njit(cache=True)
def sin(x: float) -> float:
    """sin(x), the same bits on every CPU (see the module docstring)."""
    t = abs(x)
    if not t < _MEDIUM:
        return math.sin(x)
    n, y0, y1 = _reduce(t)
    q = n & 3
    if q == 0:
        s = _k_sin(y0, y1)
    elif q == 1:
        s = _k_cos(y0, y1)
    elif q == 2:
        s = -_k_sin(y0, y1)
    else:
        s = -_k_cos(y0, y1)
    return -s if x < 0.0 else s
