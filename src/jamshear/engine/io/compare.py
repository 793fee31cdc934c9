"""Byte-for-byte comparison of two HDF5 files, for the determinism and restart tests:
the tree of groups and datasets, each dataset's dtype, shape and bytes, and attributes."""

from __future__ import annotations

from typing import Any

import h5py
import numpy as np

from jamshear.engine.io.schema import PathLike, attr_in, fmt_shape, h5_get, h5_path, open_read
from jamshear.provenance import VOLATILE_ATTRS


def _bytes_equal(x: np.ndarray, y: np.ndarray) -> np.ndarray | bool:
    """Per-element byte equality of two arrays of equal dtype and shape (NaN == NaN
    when the bits agree, 0.0 != -0.0); a bool for object/string arrays."""
    if x.dtype.kind == "O":  # variable-length strings
        return np.asarray(x == y, dtype=bool).reshape(-1)
    xf = np.ascontiguousarray(x).reshape(-1)
    yf = np.ascontiguousarray(y).reshape(-1)
    size = x.dtype.itemsize
    if size == 0:
        return np.ones(xf.shape, dtype=bool)
    bx = xf.view(np.uint8).reshape(xf.size, size)
    by = yf.view(np.uint8).reshape(yf.size, size)
    return np.all(bx == by, axis=1)


def _values_equal(x: Any, y: Any) -> bool:
    if isinstance(x, np.ndarray | np.generic) or isinstance(y, np.ndarray | np.generic):
        xa, ya = np.asarray(x), np.asarray(y)
        if type(x) is not type(y) or xa.dtype != ya.dtype or xa.shape != ya.shape:
            return False
        eq = _bytes_equal(xa, ya)
        return bool(eq) if isinstance(eq, bool) else bool(np.all(eq))
    return type(x) is type(y) and x == y


def _compare_attrs(
    name: str, xa: Any, ya: Any, ignore: frozenset[str] | set[str], diffs: list[str], a: str, b: str
) -> None:
    keys = sorted((set(xa.keys()) | set(ya.keys())) - set(ignore))
    for key in keys:
        if key not in ya:
            diffs.append(f"{name}: attribute {key} only in {a}")
        elif key not in xa:
            diffs.append(f"{name}: attribute {key} only in {b}")
        elif not _values_equal(xa[key], ya[key]):
            diffs.append(f"{name}: attribute {key}: {attr_in(xa[key])!r} != {attr_in(ya[key])!r}")


def _compare_datasets(name: str, dx: h5py.Dataset, dy: h5py.Dataset, diffs: list[str]) -> None:
    if dx.dtype != dy.dtype or dx.shape != dy.shape:
        diffs.append(
            f"{name}: dtype/shape {dx.dtype}{fmt_shape(dx.shape)} != {dy.dtype}"
            f"{fmt_shape(dy.shape)}"
        )
        return
    x, y = np.asarray(dx[()]), np.asarray(dy[()])
    eq = _bytes_equal(x, y)
    if isinstance(eq, bool):
        if not eq:
            diffs.append(f"{name}: values differ")
        return
    n_diff = int(eq.size - np.count_nonzero(eq))
    if n_diff:
        k = int(np.argmin(eq))
        idx = tuple(int(i) for i in np.unravel_index(k, x.shape)) if x.shape else ()
        diffs.append(
            f"{name}: values differ at {n_diff} of {eq.size} elements (first at index "
            f"{fmt_shape(idx)}: {attr_in(x.reshape(-1)[k])!r} != "
            f"{attr_in(y.reshape(-1)[k])!r})"
        )


def compare_files(
    a: PathLike, b: PathLike, ignore_attrs: frozenset[str] | set[str] = VOLATILE_ATTRS
) -> list[str]:
    """Every difference between two HDF5 files, one line each (empty: identical).

    Compares the tree of groups and datasets, each dataset's dtype, shape and bytes
    (so NaN positions/payloads and the sign of zero count), and every attribute of
    every object except those named in ``ignore_attrs`` (by default the provenance
    attributes that legitimately differ between identical runs).
    """
    diffs: list[str] = []
    with open_read(a) as fa, open_read(b) as fb:

        def walk(x: h5py.Group, y: h5py.Group) -> None:
            name = x.name or "/"
            _compare_attrs(name, x.attrs, y.attrs, ignore_attrs, diffs, str(a), str(b))
            for key in sorted(set(x.keys()) | set(y.keys())):
                child = h5_path(name, key)
                ox, oy = h5_get(x, key), h5_get(y, key)
                if oy is None:
                    diffs.append(f"{child}: only in {a}")
                elif ox is None:
                    diffs.append(f"{child}: only in {b}")
                elif isinstance(ox, h5py.Group) and isinstance(oy, h5py.Group):
                    walk(ox, oy)
                elif isinstance(ox, h5py.Dataset) and isinstance(oy, h5py.Dataset):
                    _compare_attrs(child, ox.attrs, oy.attrs, ignore_attrs, diffs, str(a), str(b))
                    _compare_datasets(child, ox, oy, diffs)
                else:
                    diffs.append(f"{child}: a group in one file, a dataset in the other")

        walk(fa, fb)
    return diffs
