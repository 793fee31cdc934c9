"""HDF5 state, compression and run files (docs/schema.md sections 1-3).

Every writer goes through :func:`jamshear.provenance.atomic_path`, so a file at its
final name is always complete: a crash or an exception leaves the previous file (or
nothing) and no temporary file. Every reader validates the whole layout before it
returns anything (schema attribute, schema version, each dataset's presence, shape,
dtype kind and finiteness, each attribute's presence and type) and reports the first
problem as one line naming the file and the field, e.g.::

    run.h5: field /particles/mass: expected shape (N,)=(4000,), got (3, 2)

Datasets are stored contiguously, without compression or filters and without HDF5
timestamps, so writing is fast and two identical states give identical datasets;
:func:`compare_files` checks that (byte for byte) for the determinism tests.

Attribute types: integers are written as ``numpy.int64``, floats as ``numpy.float64``,
strings as ``str``; readers return plain Python ``int`` / ``float`` / ``str``.
"""

from __future__ import annotations

import contextlib
import math
import shutil
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import h5py
import numpy as np

from jamshear.engine.params import HISTORY_RULES, ContactParams
from jamshear.engine.state import Neighbours, State
from jamshear.errors import JamshearError, SchemaError
from jamshear.naming import canon
from jamshear.provenance import VOLATILE_ATTRS, atomic_path, provenance

__all__ = [
    "COMPRESSION_LOG_COLUMNS",
    "COMPRESSION_SCHEMA",
    "COMPRESSION_SCHEMA_VERSION",
    "CompressionWriter",
    "RUN_MODULI_COLUMNS",
    "RUN_SCHEMA",
    "RUN_SCHEMA_VERSION",
    "RUN_TIMESERIES_COLUMNS",
    "STATE_SCHEMA",
    "STATE_SCHEMA_VERSION",
    "compare_files",
    "file_kind",
    "list_states",
    "load_state",
    "read_compression_log",
    "read_run",
    "save_state",
    "write_run",
    "write_state_group",
]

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

#: attributes :func:`provenance` adds to the root of every file
_PROVENANCE_KEYS = frozenset({"jamshear_version", "git_commit", "created_utc"})

# --- attribute specifications: name -> type ("int", "float", "str"); "float?" may be NaN
_CONTACT_ATTRS: dict[str, str] = {
    "k_n": "float",
    "k_t": "float",
    "eta_n": "float",
    "eta_t": "float",
    "mu": "float",
    "history": "str",
}
_STATE_ATTRS: dict[str, str] = {
    "schema": "str",
    "schema_version": "int",
    "n": "int",
    "box_length": "float",
    "strain": "float",
    "time": "float",
    "step": "int",
    "phi": "float",
    "dt": "float",
    "seed": "int",
    **_CONTACT_ATTRS,
}
_NEIGHBOUR_ATTRS: dict[str, str] = {"strain_since_build": "float", "skin": "float"}
_COMPRESSION_ATTRS: dict[str, str] = {
    **_CONTACT_ATTRS,
    "seed": "int",
    "n": "int",
    "dphi": "float",
    "T_th": "float",
    "phi_init": "float",
}
_RUN_ATTRS: dict[str, str] = {
    "phi": "float",
    "gamma0": "float",
    "omega": "float",
    "seed": "int",
    "n": "int",
    "periods": "int",
    "measure_period": "int",
    "samples_per_period": "int",
    "dt": "float",
    "T_start": "float?",  # NaN when the run did not start from a thermal state
    **_CONTACT_ATTRS,
    "G_storage": "float?",
    "G_loss": "float?",
    "G_storage_noise": "float?",
    "G_loss_noise": "float?",
    "pressure": "float?",
    "Z": "float?",  # NaN when every particle is a rattler
    "n_slide_gain": "int",
    "source": "str",
}

# --- dataset specifications: (relative name, symbolic shape, kind, NaN allowed)
_Spec = tuple[str, tuple[str | int, ...], str, bool]
_PARTICLE_DATASETS: tuple[_Spec, ...] = (
    ("particles/position", ("N", 2), "f", False),
    ("particles/velocity", ("N", 2), "f", False),
    ("particles/angular_velocity", ("N",), "f", False),
    ("particles/diameter", ("N",), "f", False),
    ("particles/mass", ("N",), "f", False),
    ("particles/force_prev", ("N", 2), "f", False),
    ("particles/torque_prev", ("N",), "f", False),
    ("contacts/pairs", ("M", 2), "i", False),
    ("contacts/tangential_displacement", ("M",), "f", False),
)
_NEIGHBOUR_DATASETS: tuple[_Spec, ...] = (
    ("neighbours/pairs", ("K", 2), "i", False),
    ("neighbours/image", ("K", 2), "i", False),
    ("neighbours/tangential_displacement", ("K",), "f", False),
    ("neighbours/in_contact", ("K",), "u", False),
    ("neighbours/displacement", ("N", 2), "f", False),
)
#: /log columns of a compression file (Z is NaN when every particle is a rattler)
COMPRESSION_LOG_COLUMNS: tuple[str, ...] = (
    "phi",
    "pressure",
    "Z",
    "Z_raw",
    "relax_steps",
    "T_final",
    "n_contacts",
)
_LOG_DATASETS: tuple[_Spec, ...] = (
    ("log/phi", ("L",), "f", False),
    ("log/pressure", ("L",), "f", False),
    ("log/Z", ("L",), "f", True),
    ("log/Z_raw", ("L",), "f", False),
    ("log/relax_steps", ("L",), "i", False),
    ("log/T_final", ("L",), "f", False),
    ("log/n_contacts", ("L",), "i", False),
)
#: /timeseries columns of a run file (Z is NaN when every particle is a rattler)
RUN_TIMESERIES_COLUMNS: tuple[str, ...] = (
    "time",
    "gamma",
    "sigma",
    "sigma_contact",
    "sigma_kinetic",
    "pressure",
    "Z",
    "T",
)
_TIMESERIES_DATASETS: tuple[_Spec, ...] = tuple(
    (f"timeseries/{c}", ("S",), "f", c == "Z") for c in RUN_TIMESERIES_COLUMNS
)
#: /moduli columns of a run file (the moduli may be NaN for a period that has none)
RUN_MODULI_COLUMNS: tuple[str, ...] = (
    "period",
    "G_storage",
    "G_loss",
    "G_storage_noise",
    "G_loss_noise",
)
_MODULI_DATASETS: tuple[_Spec, ...] = (("moduli/period", ("P",), "i", False),) + tuple(
    (f"moduli/{c}", ("P",), "f", True) for c in RUN_MODULI_COLUMNS[1:]
)

_KIND_NAMES = {"f": "float (f8)", "i": "integer (i8)", "u": "unsigned integer (u1)"}
_KIND_ACCEPT = {"f": "f", "i": "iu", "u": "uib"}
_KIND_DTYPE = {"f": np.float64, "i": np.int64, "u": np.uint8}


# ----------------------------------------------------------------------------- helpers


def _fmt_shape(items: tuple[Any, ...]) -> str:
    """Format a shape like Python prints a tuple: ``(N,)``, ``(N, 2)``, ``()``."""
    inner = ", ".join(str(x) for x in items)
    return f"({inner},)" if len(items) == 1 else f"({inner})"


def _join(base: str, name: str) -> str:
    """The absolute HDF5 path of ``name`` below the group at ``base``."""
    return "/" + "/".join(p for p in (base.strip("/"), name.strip("/")) if p)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class _Checker:
    """Raises one-line :class:`SchemaError` messages naming ``src`` and a field.

    ``src`` is the file name (readers) or ``"cannot write <file>"`` (writers, which run
    the same checks on what they are about to write); ``base`` is the HDF5 group the
    relative field names live in.
    """

    def __init__(self, src: str, base: str = "/") -> None:
        self.src = src
        self.base = base

    def field_error(self, name: str, msg: str) -> SchemaError:
        return SchemaError(f"{self.src}: field {_join(self.base, name)}: {msg}")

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
        expected_sym = _fmt_shape(shape)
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
                    f"contains {what} (first at index {_fmt_shape(idx)}: {_attr_in(arr[idx])!r})",
                )
        elif kind == "u" and arr.size and (arr.min() < 0 or arr.max() > 3):
            raise self.field_error(name, "values must be 0..3 (bit 0: in contact, bit 1: sliding)")
        return np.ascontiguousarray(arr, dtype=_KIND_DTYPE[kind])

    @staticmethod
    def _shape_msg(shape: tuple[str | int, ...], dims: dict[str, int], got: tuple[int, ...]) -> str:
        sym = _fmt_shape(shape)
        if all(isinstance(s, int) or s in dims for s in shape):
            concrete = _fmt_shape(tuple(s if isinstance(s, int) else dims[s] for s in shape))
            if concrete != sym:
                sym = f"{sym}={concrete}"
        return f"expected shape {sym}, got {_fmt_shape(got)}"

    def pairs(self, name: str, pairs: np.ndarray, n: int) -> None:
        """Pairs must satisfy 0 <= i < j < N (half list)."""
        if pairs.size == 0:
            return
        bad = ~((pairs[:, 0] >= 0) & (pairs[:, 0] < pairs[:, 1]) & (pairs[:, 1] < n))
        if np.any(bad):
            k = int(np.argmax(bad))
            i, j = (int(x) for x in pairs[k])
            raise self.field_error(name, f"entry {k} = ({i}, {j}) violates 0 <= i < j < N={n}")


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


def _attr_in(v: Any) -> Any:
    """Convert an attribute read by h5py into a plain Python value (arrays stay arrays)."""
    if isinstance(v, bytes):
        return v.decode("utf-8", errors="replace")
    if isinstance(v, np.ndarray):
        return v
    if isinstance(v, np.generic):
        return v.item()
    return v


def _put_attrs(obj: h5py.Group, attrs: Mapping[str, Any]) -> None:
    for key, v in attrs.items():
        if v is None:
            continue
        obj.attrs[key] = _attr_out(key, v)


def _put_dataset(grp: h5py.Group, name: str, data: np.ndarray, dtype: Any) -> None:
    """Contiguous, unfiltered, no timestamps: fast and deterministic."""
    grp.create_dataset(name, data=np.ascontiguousarray(data, dtype=dtype), track_times=False)


def _get(grp: h5py.Group, name: str) -> Any:
    """The object at relative ``name`` or None (a dangling/broken link counts as absent)."""
    try:
        return grp.get(name)
    except (KeyError, ValueError):
        return None


@contextlib.contextmanager
def _open_read(path: PathLike) -> Iterator[h5py.File]:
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


def _check_schema(chk: _Checker, obj: h5py.Group, schema: str) -> int:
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


def _schema_of(path: PathLike, f: h5py.File) -> str:
    chk = _Checker(str(path))
    if "schema" not in f.attrs:
        raise chk.attr_error("schema", f"missing (expected one of {', '.join(_KINDS)})")
    s = chk.attr_value("schema", f.attrs["schema"], "str")
    if s not in _KINDS:
        raise chk.attr_error("schema", f"expected one of {', '.join(_KINDS)}, got {s!r}")
    return s


def _extra_attrs(attrs: Mapping[str, Any], reserved: Mapping[str, str]) -> dict[str, Any]:
    return {k: _attr_in(v) for k, v in attrs.items() if k not in reserved}


# ----------------------------------------------------------------------------- states


def _state_contacts(state: State) -> tuple[np.ndarray, np.ndarray]:
    """The contacts to store: from the neighbour list, else ``attrs['_contacts']``."""
    nb = state.neighbours
    if nb is not None:
        mask = (np.asarray(nb.in_contact) & 1) == 1
        return np.asarray(nb.pairs)[mask], np.asarray(nb.tangential_displacement)[mask]
    seeded = state.attrs.get("_contacts")
    if seeded is not None:
        pairs, dt = seeded
        return np.asarray(pairs).reshape(-1, 2), np.asarray(dt).reshape(-1)
    return np.zeros((0, 2), dtype=np.int64), np.zeros(0)


def _state_records(
    state: State, chk: _Checker
) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, Any] | None]:
    """Attributes, datasets and neighbour attributes of ``state``, validated with the
    same specification the reader applies (so nothing unreadable is ever written)."""
    p = state.params
    attrs: dict[str, Any] = {}
    for key, v in state.attrs.items():
        if key.startswith("_") or key in _PROVENANCE_KEYS or v is None:
            continue  # private in-memory data; provenance belongs to the file root
        if key in _STATE_ATTRS:
            raise JamshearError(
                f"state.attrs[{key!r}] collides with the state-file attribute {key!r} "
                "(set the State field instead)"
            )
        attrs[key] = v
    attrs.update(
        schema=STATE_SCHEMA,
        schema_version=np.int64(STATE_SCHEMA_VERSION),
        n=np.int64(state.n),
        box_length=np.float64(state.box_length),
        strain=np.float64(state.strain),
        time=np.float64(state.time),
        step=np.int64(state.step),
        phi=np.float64(state.phi),
        dt=np.float64(state.dt),
        seed=np.int64(state.seed),
        k_n=np.float64(p.k_n),
        k_t=np.float64(p.k_t),
        eta_n=np.float64(p.eta_n),
        eta_t=np.float64(p.eta_t),
        mu=np.float64(p.mu),
        history=str(p.history),
    )
    chk.attrs(attrs, _STATE_ATTRS)
    pairs, tdisp = _state_contacts(state)
    raw: dict[str, Any] = {
        "particles/position": state.position,
        "particles/velocity": state.velocity,
        "particles/angular_velocity": state.angular_velocity,
        "particles/diameter": state.diameter,
        "particles/mass": state.mass,
        "particles/force_prev": state.force_prev,
        "particles/torque_prev": state.torque_prev,
        "contacts/pairs": pairs,
        "contacts/tangential_displacement": tdisp,
    }
    specs = _PARTICLE_DATASETS
    nb_attrs: dict[str, Any] | None = None
    nb = state.neighbours
    if nb is not None:
        raw.update(
            {
                "neighbours/pairs": nb.pairs,
                "neighbours/image": nb.image,
                "neighbours/tangential_displacement": nb.tangential_displacement,
                "neighbours/in_contact": nb.in_contact,
                "neighbours/displacement": nb.displacement,
            }
        )
        specs = specs + _NEIGHBOUR_DATASETS
        nb_attrs = {
            "strain_since_build": np.float64(nb.strain_since_build),
            "skin": np.float64(nb.skin),
        }
        chk.attrs(nb_attrs, _NEIGHBOUR_ATTRS, base=_join(chk.base, "neighbours"))
    dims = {"N": state.n}
    data = {
        name: chk.array(name, np.asarray(raw[name]), shape, kind, dims, nan)
        for name, shape, kind, nan in specs
    }
    chk.pairs("contacts/pairs", data["contacts/pairs"], state.n)
    if nb is not None:
        chk.pairs("neighbours/pairs", data["neighbours/pairs"], state.n)
    return attrs, data, nb_attrs


def write_state_group(h5group: h5py.Group, state: State, *, _src: str | None = None) -> None:
    """Write ``state`` into an (empty) HDF5 group in the section-1 layout.

    Used directly by writers that embed states (``/states/<phi>`` of a compression
    file, ``/final_state`` of a run file). The group gets its own ``schema`` /
    ``schema_version`` and state attributes, plus the items of ``state.attrs``
    (skipping None, keys starting with ``_`` and provenance keys, which belong to the
    file root). ``/contacts`` holds the neighbour entries with bit 0 of ``in_contact`` set
    (bit 1 flags a contact that was sliding at the last force evaluation)
    (or ``state.attrs['_contacts']`` when the state has no neighbour list), and
    ``/neighbours`` the full list when ``state.neighbours`` is not None.
    Raises :class:`SchemaError` (``cannot write ...: field ...``) if the state holds
    something a reader would reject, e.g. NaN positions.
    """
    src = _src or f"cannot write {h5group.file.filename}"
    chk = _Checker(src, h5group.name or "/")
    attrs, data, nb_attrs = _state_records(state, chk)
    _put_attrs(h5group, attrs)
    for name, arr in data.items():
        grp_name, ds_name = name.split("/")
        grp = h5group.require_group(grp_name)
        _put_dataset(grp, ds_name, arr, arr.dtype)
    if nb_attrs is not None:
        _put_attrs(h5group["neighbours"], nb_attrs)


def _root_attrs(attrs: Mapping[str, Any] | None, reserved: Mapping[str, str]) -> dict[str, Any]:
    extra = dict(attrs or {})
    for key in extra:
        if key in reserved or key in ("schema", "schema_version"):
            raise JamshearError(f"attrs[{key!r}] collides with a reserved file attribute")
    return extra


def save_state(
    path: PathLike,
    state: State,
    attrs: Mapping[str, Any] | None = None,
    group: str | None = None,
) -> None:
    """Write a state file (section 1) atomically.

    ``attrs`` are extra root attributes (e.g. ``config``, a YAML/JSON string; None
    values are skipped); the root also gets :func:`provenance`. With ``group`` (e.g.
    ``"/final_state"``) the state is written into that group instead of the root: if
    ``path`` exists, a copy of it with the group added (replacing any group of that
    name) is renamed onto it, so the update is atomic too.
    """
    extra = _root_attrs(attrs, _STATE_ATTRS)
    src = f"cannot write {path}"
    with atomic_path(path) as tmp:
        if group is not None and Path(path).exists():
            with _open_read(path):
                pass  # a clear error if the existing file is not HDF5
            shutil.copyfile(path, tmp)
            mode = "a"
        else:
            mode = "w"
        with h5py.File(tmp, mode) as f:
            if group is None or group.strip("/") == "":
                target: h5py.Group = f
            else:
                if group in f:
                    del f[group]
                target = f.create_group(group)
            write_state_group(target, state, _src=src)
            _put_attrs(f, extra)
            _put_attrs(f, provenance())


def _read_state_group(path: PathLike, g: h5py.Group) -> State:
    """Validate and read the state stored in group ``g`` (section-1 layout)."""
    base = g.name or "/"
    chk = _Checker(str(path), base)
    _check_schema(chk, g, STATE_SCHEMA)
    a = chk.attrs(g.attrs, _STATE_ATTRS)
    n = a["n"]
    if n <= 0:
        raise chk.attr_error("n", f"must be > 0, got {n}")
    dims = {"N": n}
    data = {
        name: chk.array(name, _get(g, name), shape, kind, dims, nan)
        for name, shape, kind, nan in _PARTICLE_DATASETS
    }
    for name in ("particles/diameter", "particles/mass"):
        arr = data[name]
        if np.any(arr <= 0):
            k = int(np.argmax(arr <= 0))
            raise chk.field_error(name, f"must be > 0 (entry {k} is {_attr_in(arr[k])!r})")
    chk.pairs("contacts/pairs", data["contacts/pairs"], n)
    d = data["particles/diameter"]
    if not a["box_length"] > 2.0 * float(np.max(d)):
        raise chk.attr_error(
            "box_length", f"{a['box_length']!r} must exceed twice the largest diameter"
        )
    phi = float(np.sum(np.pi * d**2 / 4.0) / a["box_length"] ** 2)
    if not math.isclose(a["phi"], phi, rel_tol=1e-9):
        raise chk.attr_error(
            "phi", f"{a['phi']!r} disagrees with sum(pi d^2/4)/box_length^2 = {phi!r}"
        )
    if not a["dt"] > 0:
        raise chk.attr_error("dt", f"must be > 0, got {a['dt']!r}")
    if a["history"] not in HISTORY_RULES:
        raise chk.attr_error(
            "history", f"{a['history']!r} is not one of {', '.join(HISTORY_RULES)}"
        )
    try:
        params = ContactParams(
            k_n=a["k_n"],
            k_t=a["k_t"],
            eta_n=a["eta_n"],
            eta_t=a["eta_t"],
            mu=a["mu"],
            history=a["history"],
        )
    except JamshearError as e:
        raise SchemaError(f"{path}: contact attributes of {base}: {e}") from None

    extra = _extra_attrs(g.attrs, _STATE_ATTRS)
    neighbours: Neighbours | None = None
    nb_grp = _get(g, "neighbours")
    if nb_grp is not None:
        if not isinstance(nb_grp, h5py.Group):
            raise chk.field_error("neighbours", "expected a group, found a dataset")
        nbd = {
            name: chk.array(name, _get(g, name), shape, kind, dims, nan)
            for name, shape, kind, nan in _NEIGHBOUR_DATASETS
        }
        chk.pairs("neighbours/pairs", nbd["neighbours/pairs"], n)
        nba = chk.attrs(nb_grp.attrs, _NEIGHBOUR_ATTRS, base=nb_grp.name)
        if not nba["skin"] > 0:
            raise chk.attr_error("skin", f"must be > 0, got {nba['skin']!r}", nb_grp.name)
        mask = (nbd["neighbours/in_contact"] & 1) == 1
        if not (
            np.array_equal(nbd["neighbours/pairs"][mask], data["contacts/pairs"])
            and np.array_equal(
                nbd["neighbours/tangential_displacement"][mask],
                data["contacts/tangential_displacement"],
            )
        ):
            raise chk.field_error(
                "contacts", "disagrees with the /neighbours entries that have in_contact == 1"
            )
        neighbours = Neighbours(
            pairs=nbd["neighbours/pairs"],
            image=nbd["neighbours/image"],
            tangential_displacement=nbd["neighbours/tangential_displacement"],
            in_contact=nbd["neighbours/in_contact"],
            displacement=nbd["neighbours/displacement"],
            strain_since_build=nba["strain_since_build"],
            skin=nba["skin"],
        )
    else:
        extra["_contacts"] = (data["contacts/pairs"], data["contacts/tangential_displacement"])
    try:
        return State(
            position=data["particles/position"],
            velocity=data["particles/velocity"],
            angular_velocity=data["particles/angular_velocity"],
            diameter=d,
            mass=data["particles/mass"],
            box_length=a["box_length"],
            params=params,
            dt=a["dt"],
            strain=a["strain"],
            time=a["time"],
            step=a["step"],
            seed=a["seed"],
            force_prev=data["particles/force_prev"],
            torque_prev=data["particles/torque_prev"],
            neighbours=neighbours,
            attrs=extra,
        )
    except JamshearError as e:  # should be unreachable after the checks above
        raise SchemaError(f"{path}: state in {base}: {e}") from None


def _nearest(values: list[float], x: float, k: int = 5) -> str:
    if not values:
        return "no states are saved"
    near = sorted(sorted(values, key=lambda v: (abs(v - x), v))[:k])
    return "nearest saved: " + ", ".join(canon(v) for v in near)


def load_state(path: PathLike, phi: float | None = None, group: str | None = None) -> State:
    """Read and validate a state.

    - a state file: the state at its root (``group`` None or ``"/"``); with ``phi``
      the state's packing fraction must match it (rel. 1e-9);
    - a compression file: ``phi=`` selects ``/states/<canon(phi)>`` (a
      :class:`JamshearError` names the requested phi and the nearest saved ones);
    - a run file: its ``/final_state`` (the default for run files);
    - any file: ``group=`` names the group holding the state explicitly.

    If the state has no ``/neighbours`` (the Verlet list must be rebuilt),
    ``neighbours`` is None and the saved contacts are returned as
    ``state.attrs["_contacts"] = (pairs (M, 2) int64, tangential_displacement (M,))``
    so the engine can seed each rebuilt pair's delta_t from them; keys starting with
    ``_`` are never written back as attributes (but :func:`save_state` stores
    ``_contacts`` as ``/contacts`` again when the state still has no list).
    Other non-schema attributes (provenance, ``config``, ...) end up in ``state.attrs``.
    """
    with _open_read(path) as f:
        schema = None if group is not None else _schema_of(path, f)
        if group is not None:
            g = _get(f, group)
            if not isinstance(g, h5py.Group):
                raise SchemaError(f"{path}: field {_join('/', group)}: no such group")
        elif schema == COMPRESSION_SCHEMA:
            saved = _list_states(path, f)
            if phi is None:
                raise JamshearError(
                    f"{path}: is a compression file: choose a state with phi= "
                    f"({_nearest(saved, 0.0, k=len(saved))})"
                )
            key = canon(phi)
            g = _get(f, f"states/{key}")
            if not isinstance(g, h5py.Group):
                raise JamshearError(
                    f"{path}: phi={key} is not saved in this compression file "
                    f"({_nearest(saved, float(phi))})"
                )
        elif schema == RUN_SCHEMA:
            g = _get(f, "final_state")
            if not isinstance(g, h5py.Group):
                raise SchemaError(f"{path}: field /final_state: missing")
        else:
            g = f
        state = _read_state_group(path, g)
    if phi is not None and schema != COMPRESSION_SCHEMA:
        if not math.isclose(state.phi, float(phi), rel_tol=1e-9):
            raise JamshearError(
                f"{path}: holds a state at phi={canon(state.phi)}, not the requested "
                f"phi={canon(phi)}"
            )
    return state


# ----------------------------------------------------------------------------- compression


def _list_states(path: PathLike, f: h5py.File) -> list[float]:
    chk = _Checker(str(path))
    _check_schema(chk, f, COMPRESSION_SCHEMA)
    states = _get(f, "states")
    if states is None:
        return []
    if not isinstance(states, h5py.Group):
        raise chk.field_error("states", "expected a group, found a dataset")
    out = []
    for key in states:
        try:
            out.append(float(key))
        except ValueError:
            raise chk.field_error(f"states/{key}", "name is not a number") from None
    return sorted(out)


def list_states(path: PathLike) -> list[float]:
    """The packing fractions saved under ``/states`` of a compression file, ascending."""
    with _open_read(path) as f:
        return _list_states(path, f)


def read_compression_log(path: PathLike) -> dict[str, np.ndarray]:
    """The ``/log`` table of a compression file: column name -> 1-D array (all columns,
    the required ones checked for presence, equal length, dtype and finiteness)."""
    with _open_read(path) as f:
        chk = _Checker(str(path))
        _check_schema(chk, f, COMPRESSION_SCHEMA)
        chk.attrs(f.attrs, _COMPRESSION_ATTRS)
        return _read_table(chk, f, "log", _LOG_DATASETS)


def _read_table(
    chk: _Checker, f: h5py.Group, group: str, specs: tuple[_Spec, ...]
) -> dict[str, np.ndarray]:
    """Read every dataset of ``group`` (required ones validated by ``specs``)."""
    dims: dict[str, int] = {}
    out = {
        name.split("/", 1)[1]: chk.array(name, _get(f, name), shape, kind, dims, nan)
        for name, shape, kind, nan in specs
    }
    grp = _get(f, group)
    if isinstance(grp, h5py.Group):
        for key, obj in grp.items():
            if key not in out and isinstance(obj, h5py.Dataset):
                out[key] = np.asarray(obj[()])
    return out


def _check_table(
    chk: _Checker, columns: Mapping[str, Any], group: str, specs: tuple[_Spec, ...]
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


class CompressionWriter:
    """Writes a compression file (section 2) atomically, as a context manager::

        with CompressionWriter("compress.h5", attrs) as w:
            w.add_state(0.85, state)
            w.set_log({"phi": ..., "pressure": ..., ...})

    Everything goes to a temporary file next to ``path`` which is renamed onto
    ``path`` only when the ``with`` block exits cleanly; on an exception the
    temporary file is removed and nothing is left behind. ``attrs`` must hold the
    root attributes of section 2 (contact parameters, ``seed``, ``n``, ``dphi``,
    ``T_th``, ``phi_init``; extra ones such as ``config`` are allowed).
    :meth:`set_log` must be called before the block ends.
    """

    def __init__(self, path: PathLike, attrs: Mapping[str, Any]) -> None:
        self.path = Path(path)
        self._chk = _Checker(f"cannot write {path}")
        self._chk.attrs(attrs, _COMPRESSION_ATTRS)
        self._attrs = _root_attrs(attrs, {})
        self._cm: contextlib.AbstractContextManager[Path] | None = None
        self._file: h5py.File | None = None
        self._log: dict[str, np.ndarray] | None = None
        self._phis: list[str] = []

    def __enter__(self) -> CompressionWriter:
        self._cm = atomic_path(self.path)
        tmp = self._cm.__enter__()
        try:
            self._file = h5py.File(tmp, "w")
            _put_attrs(self._file, self._attrs)
            _put_attrs(
                self._file,
                {"schema": COMPRESSION_SCHEMA, "schema_version": COMPRESSION_SCHEMA_VERSION},
            )
            _put_attrs(self._file, provenance())
            self._file.create_group("states")
        except BaseException as e:
            if self._file is not None:
                self._file.close()
            self._cm.__exit__(type(e), e, e.__traceback__)
            raise
        return self

    def _open_file(self) -> h5py.File:
        if self._file is None or not self._file.id.valid:
            raise JamshearError(f"{self.path}: CompressionWriter is not open (use it in a with)")
        return self._file

    def add_state(self, phi: float, state: State) -> None:
        """Store ``state`` as ``/states/<canon(phi)>``; ``phi`` must be the state's
        packing fraction (rel. 1e-6) and not saved already."""
        f = self._open_file()
        key = canon(phi)
        if key in self._phis:
            raise JamshearError(f"{self.path}: phi={key} is already saved")
        if not math.isclose(state.phi, float(phi), rel_tol=1e-6):
            raise JamshearError(
                f"{self.path}: cannot save the state as phi={key}: its packing fraction is "
                f"{state.phi!r}"
            )
        g = f["states"].create_group(key)
        write_state_group(g, state, _src=f"cannot write {self.path}")
        self._phis.append(key)

    def set_log(self, columns: Mapping[str, Any]) -> None:
        """Set the ``/log`` table: the columns of section 2 (equal lengths; ``Z`` may
        hold NaN), extra numeric columns allowed. Written when the block exits."""
        self._open_file()
        chk = _Checker(f"cannot write {self.path}")
        self._log = _check_table(chk, columns, "log", _LOG_DATASETS)

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> bool:
        assert self._cm is not None and self._file is not None
        f, cm = self._file, self._cm
        if exc_type is None:
            try:
                if self._log is None:
                    raise JamshearError(
                        f"cannot write {self.path}: set_log() was not called before closing"
                    )
                log = f.create_group("log")
                for col, arr in self._log.items():
                    _put_dataset(log, col, arr, arr.dtype)
                f.close()
            except BaseException as e:
                f.close()
                cm.__exit__(type(e), e, e.__traceback__)
                raise
            cm.__exit__(None, None, None)  # renames onto path
        else:
            f.close()
            cm.__exit__(exc_type, exc, tb)  # removes the temporary file
        return False


# ----------------------------------------------------------------------------- runs


def write_run(
    path: PathLike,
    *,
    attrs: Mapping[str, Any],
    timeseries: Mapping[str, Any],
    moduli: Mapping[str, Any],
    final_state: State | None,
) -> None:
    """Write a run file (section 3) atomically, after checking ``attrs``,
    ``timeseries`` and ``moduli`` against the schema (extra attributes and columns are
    stored too). ``final_state`` goes to ``/final_state`` unless it is None."""
    chk = _Checker(f"cannot write {path}")
    extra = _root_attrs(attrs, {})
    _, ts, mod = _check_run(
        chk,
        extra,
        lambda: _check_table(chk, timeseries, "timeseries", _TIMESERIES_DATASETS),
        lambda: _check_table(chk, moduli, "moduli", _MODULI_DATASETS),
    )
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        _put_attrs(f, extra)
        _put_attrs(f, {"schema": RUN_SCHEMA, "schema_version": RUN_SCHEMA_VERSION})
        _put_attrs(f, provenance())
        for name, table in (("timeseries", ts), ("moduli", mod)):
            g = f.create_group(name)
            for col, arr in table.items():
                _put_dataset(g, col, arr, arr.dtype)
        if final_state is not None:
            write_state_group(f.create_group("final_state"), final_state, _src=chk.src)


def _check_run(
    chk: _Checker,
    attrs: Mapping[str, Any],
    timeseries: Callable[[], dict[str, np.ndarray]],
    moduli: Callable[[], dict[str, np.ndarray]],
) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Checks shared by :func:`write_run` and :func:`read_run`."""
    a = chk.attrs(attrs, _RUN_ATTRS)
    if a["history"] not in HISTORY_RULES:
        raise chk.attr_error(
            "history", f"{a['history']!r} is not one of {', '.join(HISTORY_RULES)}"
        )
    if a["periods"] < 1:
        raise chk.attr_error("periods", f"must be >= 1, got {a['periods']}")
    if not 1 <= a["measure_period"] <= a["periods"]:
        raise chk.attr_error(
            "measure_period", f"must be in 1..periods={a['periods']}, got {a['measure_period']}"
        )
    ts = timeseries()
    mod = moduli()
    period = mod["period"]
    if not np.array_equal(period, np.arange(1, a["periods"] + 1)):
        raise chk.field_error(
            "moduli/period", f"expected 1..periods={a['periods']}, got {period.tolist()[:10]}"
        )
    return a, ts, mod


def read_run(path: PathLike) -> dict[str, Any]:
    """Read and validate a run file: ``{"attrs": {...}, "timeseries": {col: array},
    "moduli": {col: array}}`` (attributes as Python values; every stored column is
    returned). The final state is read with ``load_state(path, group="/final_state")``.
    """
    with _open_read(path) as f:
        chk = _Checker(str(path))
        _check_schema(chk, f, RUN_SCHEMA)
        _, ts, mod = _check_run(
            chk,
            f.attrs,
            lambda: _read_table(chk, f, "timeseries", _TIMESERIES_DATASETS),
            lambda: _read_table(chk, f, "moduli", _MODULI_DATASETS),
        )
        attrs = {k: _attr_in(v) for k, v in f.attrs.items()}
    return {"attrs": attrs, "timeseries": ts, "moduli": mod}


# ----------------------------------------------------------------------------- generic


def file_kind(path: PathLike) -> str:
    """``"state"``, ``"compression"`` or ``"run"`` from the root ``schema`` attribute
    (:class:`SchemaError` if it is missing or unknown)."""
    with _open_read(path) as f:
        return _KINDS[_schema_of(path, f)]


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
            diffs.append(f"{name}: attribute {key}: {_attr_in(xa[key])!r} != {_attr_in(ya[key])!r}")


def _compare_datasets(name: str, dx: h5py.Dataset, dy: h5py.Dataset, diffs: list[str]) -> None:
    if dx.dtype != dy.dtype or dx.shape != dy.shape:
        diffs.append(
            f"{name}: dtype/shape {dx.dtype}{_fmt_shape(dx.shape)} != {dy.dtype}"
            f"{_fmt_shape(dy.shape)}"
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
            f"{_fmt_shape(idx)}: {_attr_in(x.reshape(-1)[k])!r} != "
            f"{_attr_in(y.reshape(-1)[k])!r})"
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
    with _open_read(a) as fa, _open_read(b) as fb:

        def walk(x: h5py.Group, y: h5py.Group) -> None:
            name = x.name or "/"
            _compare_attrs(name, x.attrs, y.attrs, ignore_attrs, diffs, str(a), str(b))
            for key in sorted(set(x.keys()) | set(y.keys())):
                child = _join(name, key)
                ox, oy = _get(x, key), _get(y, key)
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
