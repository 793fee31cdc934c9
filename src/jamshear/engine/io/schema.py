"""The generic part of the HDF5 layer: schema names and versions, the :class:`Checker`
that validates attributes and datasets with one-line errors, and the attribute/dataset
helpers every file kind shares (docs/schema.md).

Every reader validates the whole layout before it returns anything (schema attribute,
schema version, each dataset's presence, shape, dtype kind and finiteness, each
attribute's presence and type) and reports the first problem as one line naming the file
and the field, e.g.::

    run.h5: field /particles/mass: expected shape (N,)=(4000,), got (3, 2)

Datasets are stored contiguously, without compression or filters and without HDF5
timestamps, so writing is fast and two identical states give identical datasets.
Attribute types: integers are written as ``numpy.int64``, floats as ``numpy.float64``,
strings as ``str``; readers return plain Python ``int`` / ``float`` / ``str``.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from jamshear.engine.params import LAW_FIELDS
from jamshear.errors import JamshearError, SchemaError

PathLike = str | Path

STATE_SCHEMA = "jamshear.state"
STATE_SCHEMA_VERSION = 1
COMPRESSION_SCHEMA = "jamshear.compression"
COMPRESSION_SCHEMA_VERSION = 1
RUN_SCHEMA = "jamshear.run"
RUN_SCHEMA_VERSION = 1

#: schema attribute -> what :func:`file_kind` returns
_KINDS = {STATE_SCHEMA: "state", COMPRESSION_SCHEMA: "compression", RUN_SCHEMA: "run"}
_VERSIONS = {
    STATE_SCHEMA: STATE_SCHEMA_VERSION,
    COMPRESSION_SCHEMA: COMPRESSION_SCHEMA_VERSION,
    RUN_SCHEMA: RUN_SCHEMA_VERSION,
}

# --- attribute specifications: name -> type ("int", "float", "str"); "float?" may be NaN
CONTACT_ATTRS: dict[str, str] = {
    "k_n": "float",
    "k_t": "float",
    "eta_n": "float",
    "eta_t": "float",
    "mu": "float",
    "history": "str",
}
#: optional contact-law attributes (the sub-models): written only for a law other than
#: the paper's, a missing one means the default (hooke, constant), so that older files
#: and the default law's files are unchanged (:meth:`ContactParams.law_record`)
LAW_ATTRS: dict[str, str] = {"normal": "str", "tangential": "str"}

# --- dataset specifications: (relative name, symbolic shape, kind, NaN allowed)
Spec = tuple[str, tuple[str | int, ...], str, bool]

_KIND_NAMES = {"f": "float (f8)", "i": "integer (i8)", "u": "unsigned integer (u1)"}
_KIND_ACCEPT = {"f": "f", "i": "iu", "u": "uib"}
_KIND_DTYPE = {"f": np.float64, "i": np.int64, "u": np.uint8}


def fmt_shape(items: tuple[Any, ...]) -> str:
    """Format a shape like Python prints a tuple: ``(N,)``, ``(N, 2)``, ``()``."""
    inner = ", ".join(str(x) for x in items)
    return f"({inner},)" if len(items) == 1 else f"({inner})"


def h5_path(base: str, name: str) -> str:
    """The absolute HDF5 path of ``name`` below the group at ``base``."""
    return "/" + "/".join(p for p in (base.strip("/"), name.strip("/")) if p)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class Checker:
    """Raises one-line :class:`SchemaError` messages naming ``src`` and a field.

    ``src`` is the file name (readers) or ``"cannot write <file>"`` (writers, which run
    the same checks on what they are about to write); ``base`` is the HDF5 group the
    relative field names live in.
    """

    def __init__(self, src: str, base: str = "/") -> None:
        self.src = src
        self.base = base

    def field_error(self, name: str, msg: str) -> SchemaError:
        return SchemaError(f"{self.src}: field {h5_path(self.base, name)}: {msg}")

    def attr_error(self, key: str, msg: str, base: str | None = None) -> SchemaError:
        where = self.base if base is None else base
        of = "" if where in ("", "/") else f" of {where}"
        return SchemaError(f"{self.src}: attribute {key}{of}: {msg}")

    def attrs(
        self, attrs: Mapping[str, Any], spec: Mapping[str, str], base: str | None = None
    ) -> dict[str, Any]:
        """Check that every attribute in ``spec`` is present and typed; return them as
        Python values."""
        out: dict[str, Any] = {}
        for key, typ in spec.items():
            if key not in attrs:
                raise self.attr_error(key, "missing", base)
            out[key] = self.attr_value(key, attrs[key], typ, base)
        return out

    def attr_value(self, key: str, v: Any, typ: str, base: str | None = None) -> Any:
        if isinstance(v, np.ndarray) and v.shape == ():
            v = v[()]
        if isinstance(v, bytes):
            v = v.decode("utf-8", errors="replace")
        is_bool = isinstance(v, bool | np.bool_)
        if typ == "str":
            if not isinstance(v, str):
                raise self.attr_error(key, f"expected a string, got {_describe(v)}", base)
            return str(v)
        if typ == "int":
            if is_bool or not isinstance(v, int | np.integer):
                raise self.attr_error(key, f"expected an integer, got {_describe(v)}", base)
            return int(v)
        # float or float? (NaN allowed)
        if is_bool or not isinstance(v, int | float | np.integer | np.floating):
            raise self.attr_error(key, f"expected a float, got {_describe(v)}", base)
        f = float(v)
        if math.isinf(f) or (math.isnan(f) and typ != "float?"):
            raise self.attr_error(key, f"must be finite, got {f!r}", base)
        return f

    def array(
        self,
        name: str,
        obj: Any,
        shape: tuple[str | int, ...],
        kind: str,
        dims: dict[str, int],
        allow_nan: bool = False,
    ) -> np.ndarray:
        """Check one dataset (an ``h5py.Dataset`` or an array) and return it as a numpy
        array of the canonical dtype. Unknown symbolic dimensions in ``shape`` are bound
        in ``dims`` from the first dataset that uses them."""
        if obj is None:
            raise self.field_error(name, "missing")
        if isinstance(obj, h5py.Group):
            raise self.field_error(name, "expected a dataset, found a group")
        got = tuple(int(s) for s in obj.shape)
        expected_sym = fmt_shape(shape)
        if len(got) != len(shape):
            raise self.field_error(name, self._shape_msg(shape, dims, got))
        for sym, actual in zip(shape, got, strict=True):
            if isinstance(sym, int):
                if sym != actual:
                    raise self.field_error(name, self._shape_msg(shape, dims, got))
            elif sym in dims:
                if dims[sym] != actual:
                    raise self.field_error(name, self._shape_msg(shape, dims, got))
        for sym, actual in zip(shape, got, strict=True):
            if isinstance(sym, str) and sym not in dims:
                dims[sym] = actual
        dtype = np.dtype(obj.dtype)
        if dtype.kind not in _KIND_ACCEPT[kind]:
            raise self.field_error(
                name, f"expected dtype {_KIND_NAMES[kind]}, got {dtype} (shape {expected_sym})"
            )
        arr = np.asarray(obj[()] if isinstance(obj, h5py.Dataset) else obj)
        if kind == "f":
            bad = ~np.isfinite(arr) if not allow_nan else np.isinf(arr)
            if np.any(bad):
                idx = tuple(int(i) for i in np.argwhere(bad)[0])
                what = "infinity" if allow_nan else "NaN or infinity"
                raise self.field_error(
                    name,
                    f"contains {what} (first at index {fmt_shape(idx)}: {attr_in(arr[idx])!r})",
                )
        elif kind == "u" and arr.size and (arr.min() < 0 or arr.max() > 3):
            raise self.field_error(name, "values must be 0..3 (bit 0: in contact, bit 1: sliding)")
        return np.ascontiguousarray(arr, dtype=_KIND_DTYPE[kind])

    @staticmethod
    def _shape_msg(shape: tuple[str | int, ...], dims: dict[str, int], got: tuple[int, ...]) -> str:
        sym = fmt_shape(shape)
        if all(isinstance(s, int) or s in dims for s in shape):
            concrete = fmt_shape(tuple(s if isinstance(s, int) else dims[s] for s in shape))
            if concrete != sym:
                sym = f"{sym}={concrete}"
        return f"expected shape {sym}, got {fmt_shape(got)}"

    def pairs(self, name: str, pairs: np.ndarray, n: int) -> None:
        """Pairs must satisfy 0 <= i < j < N (half list)."""
        if pairs.size == 0:
            return
        bad = ~((pairs[:, 0] >= 0) & (pairs[:, 0] < pairs[:, 1]) & (pairs[:, 1] < n))
        if np.any(bad):
            k = int(np.argmax(bad))
            i, j = (int(x) for x in pairs[k])
            raise self.field_error(name, f"entry {k} = ({i}, {j}) violates 0 <= i < j < N={n}")


def read_law_attrs(chk: Checker, attrs: Mapping[str, Any]) -> dict[str, str]:
    """The contact-law sub-models recorded in ``attrs`` (:data:`LAW_ATTRS`), defaults for
    the missing ones; an unknown value is a one-line :class:`SchemaError`."""
    out: dict[str, str] = {}
    for key, (allowed, default) in LAW_FIELDS.items():
        if key not in attrs:
            out[key] = default
            continue
        v = chk.attr_value(key, attrs[key], LAW_ATTRS[key])
        if v not in allowed:
            raise chk.attr_error(key, f"{v!r} is not one of {', '.join(allowed)}")
        out[key] = v
    return out


def _describe(v: Any) -> str:
    text = repr(v)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(v).__name__} {text}"


def _attr_out(key: str, v: Any) -> Any:
    """Convert a Python/numpy value into what is stored as an HDF5 attribute."""
    if isinstance(v, bool | np.bool_):
        return np.bool_(v)
    if isinstance(v, int | np.integer):
        return np.int64(v)
    if isinstance(v, float | np.floating):
        return np.float64(v)
    if isinstance(v, str):
        return v
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray | list | tuple):
        arr = np.asarray(v)
        if arr.dtype.kind == "b":
            return arr
        if arr.dtype.kind in "iu":
            return arr.astype(np.int64)
        if arr.dtype.kind == "f":
            return arr.astype(np.float64)
    raise JamshearError(
        f"attribute {key}={_describe(v)} cannot be stored: use an int, float, str or a "
        "numeric array (e.g. a JSON string for structured data)"
    )


def attr_in(v: Any) -> Any:
    """Convert an attribute read by h5py into a plain Python value (arrays stay arrays)."""
    if isinstance(v, bytes):
        return v.decode("utf-8", errors="replace")
    if isinstance(v, np.ndarray):
        return v
    if isinstance(v, np.generic):
        return v.item()
    return v


def put_attrs(obj: h5py.Group, attrs: Mapping[str, Any]) -> None:
    """Store ``attrs`` on ``obj`` in the canonical attribute types (None values skipped)."""
    for key, v in attrs.items():
        if v is None:
            continue
        obj.attrs[key] = _attr_out(key, v)


def put_dataset(grp: h5py.Group, name: str, data: np.ndarray, dtype: Any) -> None:
    """Contiguous, unfiltered, no timestamps: fast and deterministic."""
    grp.create_dataset(name, data=np.ascontiguousarray(data, dtype=dtype), track_times=False)


def h5_get(grp: h5py.Group, name: str) -> Any:
    """The object at relative ``name`` or None (a dangling/broken link counts as absent)."""
    try:
        return grp.get(name)
    except (KeyError, ValueError):
        return None


@contextlib.contextmanager
def open_read(path: PathLike) -> Iterator[h5py.File]:
    """Open ``path`` read-only, turning every low-level failure into a one-line error."""
    p = Path(path)
    if not p.exists():
        raise JamshearError(f"{path}: no such file")
    try:
        f = h5py.File(p, "r")
    except (OSError, RuntimeError, ValueError) as e:
        raise SchemaError(f"{path}: not a readable HDF5 file ({_one_line(e)})") from None
    try:
        with f:
            yield f
    except (OSError, RuntimeError) as e:  # corruption found while reading a dataset
        raise SchemaError(f"{path}: not a readable HDF5 file ({_one_line(e)})") from e


def check_schema(chk: Checker, obj: h5py.Group, schema: str) -> int:
    """Check the ``schema`` and ``schema_version`` attributes of ``obj``."""
    base = obj.name or "/"
    got = obj.attrs.get("schema")
    if got is None:
        raise chk.attr_error("schema", f"missing (expected {schema!r})", base)
    got = chk.attr_value("schema", got, "str", base)
    if got != schema:
        raise chk.attr_error("schema", f"expected {schema!r}, got {got!r}", base)
    if "schema_version" not in obj.attrs:
        raise chk.attr_error("schema_version", "missing", base)
    version = chk.attr_value("schema_version", obj.attrs["schema_version"], "int", base)
    if not 1 <= version <= _VERSIONS[schema]:
        raise chk.attr_error(
            "schema_version",
            f"{version} is not supported (this jamshear reads 1..{_VERSIONS[schema]})",
            base,
        )
    return version


def schema_of(path: PathLike, f: h5py.File) -> str:
    """The root ``schema`` attribute of ``f``, checked to be one of the known schemas."""
    chk = Checker(str(path))
    if "schema" not in f.attrs:
        raise chk.attr_error("schema", f"missing (expected one of {', '.join(_KINDS)})")
    s = chk.attr_value("schema", f.attrs["schema"], "str")
    if s not in _KINDS:
        raise chk.attr_error("schema", f"expected one of {', '.join(_KINDS)}, got {s!r}")
    return s


def root_attrs(attrs: Mapping[str, Any] | None, reserved: Mapping[str, str]) -> dict[str, Any]:
    """A copy of the caller's extra root attributes, refusing any that would overwrite a
    schema attribute (``reserved``, ``schema``, ``schema_version``)."""
    extra = dict(attrs or {})
    for key in extra:
        if key in reserved or key in ("schema", "schema_version"):
            raise JamshearError(f"attrs[{key!r}] collides with a reserved file attribute")
    return extra


def read_table(
    chk: Checker, f: h5py.Group, group: str, specs: tuple[Spec, ...]
) -> dict[str, np.ndarray]:
    """Read every dataset of ``group`` (required ones validated by ``specs``)."""
    dims: dict[str, int] = {}
    out = {
        name.split("/", 1)[1]: chk.array(name, h5_get(f, name), shape, kind, dims, nan)
        for name, shape, kind, nan in specs
    }
    grp = h5_get(f, group)
    if isinstance(grp, h5py.Group):
        for key, obj in grp.items():
            if key not in out and isinstance(obj, h5py.Dataset):
                out[key] = np.asarray(obj[()])
    return out


def check_table(
    chk: Checker, columns: Mapping[str, Any], group: str, specs: tuple[Spec, ...]
) -> dict[str, np.ndarray]:
    """Validate in-memory columns against ``specs`` (extra columns kept as they are)."""
    dims: dict[str, int] = {}
    out = {}
    for name, shape, kind, nan in specs:
        col = name.split("/", 1)[1]
        v = columns.get(col)
        out[col] = chk.array(name, None if v is None else np.asarray(v), shape, kind, dims, nan)
    for col, v in columns.items():
        if col not in out:
            arr = np.asarray(v)
            if arr.dtype.kind not in "biuf":
                raise chk.field_error(f"{group}/{col}", f"unsupported dtype {arr.dtype}")
            out[col] = arr
    return out


def file_kind(path: PathLike) -> str:
    """``"state"``, ``"compression"`` or ``"run"`` from the root ``schema`` attribute
    (:class:`SchemaError` if it is missing or unknown)."""
    with open_read(path) as f:
        return _KINDS[schema_of(path, f)]
