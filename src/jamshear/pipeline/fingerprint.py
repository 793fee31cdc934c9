"""Fingerprint of a pipeline's results: does this machine reproduce ours?

A fingerprint (JSON, ``schema = "jamshear.fingerprint"``) holds

* ``dataset``: the sha256 of the raw bytes (native little-endian, C order) of every
  data variable and coordinate of ``results/dataset.nc`` with its dtype and shape;
* ``phi_c_csv``: the sha256 of ``results/analysis/phi_c.csv``;
* ``exponents``: every number of ``results/analysis/exponents.json`` by its key path
  (provenance and time stamps left out), written with ``repr`` so that the JSON keeps
  every bit.

Provenance attributes (package version, git commit, time stamps) are never part of it.
:func:`compare` lists what differs, one line each. The simulation outputs (every array
of dataset.nc, and phi_c.csv, which is read off them) must match bit for bit: the
engine's arithmetic is target independent. The numbers of exponents.json are compared
with a relative tolerance :data:`EXPONENTS_RTOL`: the fits run in numpy, SciPy and
LAPACK, whose transcendental functions and BLAS kernels are chosen per CPU (AVX-512,
AVX2, ...) and may differ in the last bits; a fit that moves by more than 1e-6 is a
different result, not round-off.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from jamshear.errors import JamshearError
from jamshear.provenance import atomic_path

SCHEMA = "jamshear.fingerprint"
SCHEMA_VERSION = 1

#: relative tolerance on the numbers of exponents.json (see the module docstring)
EXPONENTS_RTOL = 1e-6

#: keys of exponents.json that are provenance, not results
_VOLATILE = {"jamshear_version", "git_commit", "created_utc", "schema", "schema_version"}


def _sha256_array(values: np.ndarray) -> str:
    arr = np.ascontiguousarray(values)
    if arr.dtype.kind in "fiub" and arr.dtype.byteorder == ">":
        arr = arr.astype(arr.dtype.newbyteorder("<"))
    if arr.dtype.kind in "US":
        data = "\x1f".join(map(str, arr.ravel().tolist())).encode()
    elif arr.dtype.kind == "O":
        data = "\x1f".join(map(repr, arr.ravel().tolist())).encode()
    else:
        data = arr.tobytes()
    return hashlib.sha256(data).hexdigest()


def _numbers(obj: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    """(key path, number) for every numeric leaf of a JSON document."""
    if isinstance(obj, Mapping):
        for k in sorted(obj):
            if not path and k in _VOLATILE:
                continue
            yield from _numbers(obj[k], f"{path}/{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{path}[{i}]")
    elif isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return
    elif isinstance(obj, (int, float)):
        yield path, obj


def fingerprint(results: str | os.PathLike[str]) -> dict[str, Any]:
    """The fingerprint of a ``results/`` folder (see the module docstring)."""
    import xarray as xr

    root = Path(results)
    ds_path = root / "dataset.nc"
    csv_path = root / "analysis" / "phi_c.csv"
    exp_path = root / "analysis" / "exponents.json"
    for p in (ds_path, csv_path, exp_path):
        if not p.is_file():
            raise JamshearError(f"fingerprint: {p} is missing (run the pipeline first)")
    out: dict[str, Any] = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION, "dataset": {}}
    try:
        with xr.open_dataset(ds_path, engine="h5netcdf") as ds:
            for name in sorted(map(str, ds.variables)):
                v = ds[name]
                vals = np.asarray(v.values)
                out["dataset"][name] = {
                    "dtype": str(vals.dtype),
                    "shape": list(vals.shape),
                    "sha256": _sha256_array(vals),
                }
    except (OSError, ValueError) as exc:
        raise JamshearError(f"fingerprint: cannot read {ds_path}: {exc}") from exc
    out["phi_c_csv"] = hashlib.sha256(csv_path.read_bytes()).hexdigest()
    try:
        doc = json.loads(exp_path.read_text())
    except json.JSONDecodeError as exc:
        raise JamshearError(f"fingerprint: {exp_path} is not JSON: {exc}") from exc
    out["exponents"] = {k: (repr(v) if isinstance(v, float) else v) for k, v in _numbers(doc)}
    return out


def _numbers_match(a: Any, b: Any, rtol: float) -> bool:
    if a == b:
        return True
    try:
        fa, fb = float(a), float(b)
    except (TypeError, ValueError):
        return False
    if math.isnan(fa) or math.isnan(fb):
        return math.isnan(fa) and math.isnan(fb)
    return abs(fa - fb) <= rtol * max(abs(fa), abs(fb))


def compare(
    mine: Mapping[str, Any], reference: Mapping[str, Any], rtol: float = EXPONENTS_RTOL
) -> list[str]:
    """Lines naming every difference between two fingerprints (empty: they match).

    Arrays and the phi_c table must be identical; the numbers of exponents.json agree
    within ``rtol`` (relative; 0 asks for identical numbers).
    """
    diffs: list[str] = []
    a, b = mine.get("dataset", {}), reference.get("dataset", {})
    for name in sorted(set(a) | set(b)):
        if name not in a:
            diffs.append(f"dataset.nc: variable {name} missing here")
        elif name not in b:
            diffs.append(f"dataset.nc: variable {name} not in the reference")
        elif a[name] != b[name]:
            how = "shape/dtype" if a[name]["shape"] != b[name]["shape"] else "values"
            diffs.append(f"dataset.nc: {name} differs ({how})")
    if mine.get("phi_c_csv") != reference.get("phi_c_csv"):
        diffs.append("analysis/phi_c.csv differs")
    ea, eb = mine.get("exponents", {}), reference.get("exponents", {})
    for key in sorted(set(ea) | set(eb)):
        va, vb = ea.get(key), eb.get(key)
        if va is None or vb is None or not _numbers_match(va, vb, rtol):
            diffs.append(f"exponents.json{key}: {_show(va)} here, {_show(vb)} in the reference")
    return diffs


def _show(v: Any) -> str:
    if v is None:
        return "absent"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return "nan" if math.isnan(f) else repr(f)


def read(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a fingerprint JSON file, checking its schema."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text())
    except FileNotFoundError as exc:
        raise JamshearError(f"fingerprint: {p} does not exist") from exc
    except json.JSONDecodeError as exc:
        raise JamshearError(f"fingerprint: {p} is not JSON: {exc}") from exc
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
        raise JamshearError(f"fingerprint: {p} is not a {SCHEMA} file")
    return doc


def write(doc: Mapping[str, Any], path: str | os.PathLike[str]) -> None:
    """Write a fingerprint atomically (sorted keys, one stable text for one result)."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
