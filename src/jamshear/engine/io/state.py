"""State files (docs/schema.md section 1): save, load and list states.

A state is written in the section-1 layout either at a file's root (a state file) or in a
group of another file (``/states/<phi>`` of a compression file, ``/final_state`` of a run
file, via :func:`write_state_group`). Writers go through
:func:`jamshear.provenance.atomic_path`, so a file at its final name is always complete.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from jamshear.engine.io.schema import (
    COMPRESSION_SCHEMA,
    CONTACT_ATTRS,
    LAW_ATTRS,
    RUN_SCHEMA,
    STATE_SCHEMA,
    STATE_SCHEMA_VERSION,
    Checker,
    PathLike,
    Spec,
    attr_in,
    check_schema,
    h5_get,
    h5_path,
    open_read,
    put_attrs,
    put_dataset,
    read_law_attrs,
    root_attrs,
    schema_of,
)
from jamshear.engine.params import HISTORY_RULES, ContactParams
from jamshear.engine.state import Neighbours, State
from jamshear.errors import JamshearError, SchemaError
from jamshear.naming import canon
from jamshear.provenance import atomic_path, provenance

#: attributes :func:`provenance` adds to the root of every file
_PROVENANCE_KEYS = frozenset({"jamshear_version", "git_commit", "created_utc"})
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
    **CONTACT_ATTRS,
}
_NEIGHBOUR_ATTRS: dict[str, str] = {"strain_since_build": "float", "skin": "float"}
#: every attribute the state layout owns: the required ones and the optional law ones
_RESERVED_ATTRS: dict[str, str] = {**_STATE_ATTRS, **LAW_ATTRS}

_PARTICLE_DATASETS: tuple[Spec, ...] = (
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
_NEIGHBOUR_DATASETS: tuple[Spec, ...] = (
    ("neighbours/pairs", ("K", 2), "i", False),
    ("neighbours/image", ("K", 2), "i", False),
    ("neighbours/tangential_displacement", ("K",), "f", False),
    ("neighbours/in_contact", ("K",), "u", False),
    ("neighbours/displacement", ("N", 2), "f", False),
)


def _extra_attrs(attrs: Mapping[str, Any], reserved: Mapping[str, str]) -> dict[str, Any]:
    return {k: attr_in(v) for k, v in attrs.items() if k not in reserved}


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
    state: State, chk: Checker
) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, Any] | None]:
    """Attributes, datasets and neighbour attributes of ``state``, validated with the
    same specification the reader applies (so nothing unreadable is ever written)."""
    p = state.params
    attrs: dict[str, Any] = {}
    for key, v in state.attrs.items():
        if key.startswith("_") or key in _PROVENANCE_KEYS or v is None:
            continue  # private in-memory data; provenance belongs to the file root
        if key in _RESERVED_ATTRS:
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
    attrs.update(p.law_record())  # the sub-models, unless the paper's law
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
        chk.attrs(nb_attrs, _NEIGHBOUR_ATTRS, base=h5_path(chk.base, "neighbours"))
    dims = {"N": state.n}
    data = {
        name: chk.array(name, np.asarray(raw[name]), shape, kind, dims, nan)
        for name, shape, kind, nan in specs
    }
    chk.pairs("contacts/pairs", data["contacts/pairs"], state.n)
    if nb is not None:
        chk.pairs("neighbours/pairs", data["neighbours/pairs"], state.n)
    return attrs, data, nb_attrs


def write_state_group(h5group: h5py.Group, state: State, *, src: str | None = None) -> None:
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
    ``src`` is the prefix of error messages (default ``cannot write <file>``).
    """
    src = src or f"cannot write {h5group.file.filename}"
    chk = Checker(src, h5group.name or "/")
    attrs, data, nb_attrs = _state_records(state, chk)
    put_attrs(h5group, attrs)
    for name, arr in data.items():
        grp_name, ds_name = name.split("/")
        grp = h5group.require_group(grp_name)
        put_dataset(grp, ds_name, arr, arr.dtype)
    if nb_attrs is not None:
        put_attrs(h5group["neighbours"], nb_attrs)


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
    extra = root_attrs(attrs, _STATE_ATTRS)
    src = f"cannot write {path}"
    with atomic_path(path) as tmp:
        if group is not None and Path(path).exists():
            with open_read(path):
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
            write_state_group(target, state, src=src)
            put_attrs(f, extra)
            put_attrs(f, provenance())


def _read_state_group(path: PathLike, g: h5py.Group) -> State:
    """Validate and read the state stored in group ``g`` (section-1 layout)."""
    base = g.name or "/"
    chk = Checker(str(path), base)
    check_schema(chk, g, STATE_SCHEMA)
    a = chk.attrs(g.attrs, _STATE_ATTRS)
    n = a["n"]
    if n <= 0:
        raise chk.attr_error("n", f"must be > 0, got {n}")
    dims = {"N": n}
    data = {
        name: chk.array(name, h5_get(g, name), shape, kind, dims, nan)
        for name, shape, kind, nan in _PARTICLE_DATASETS
    }
    for name in ("particles/diameter", "particles/mass"):
        arr = data[name]
        if np.any(arr <= 0):
            k = int(np.argmax(arr <= 0))
            raise chk.field_error(name, f"must be > 0 (entry {k} is {attr_in(arr[k])!r})")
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
    law = read_law_attrs(chk, g.attrs)  # absent (older files, the paper's law): defaults
    try:
        params = ContactParams(
            k_n=a["k_n"],
            k_t=a["k_t"],
            eta_n=a["eta_n"],
            eta_t=a["eta_t"],
            mu=a["mu"],
            history=a["history"],
            **law,
        )
    except JamshearError as e:
        raise SchemaError(f"{path}: contact attributes of {base}: {e}") from None

    extra = _extra_attrs(g.attrs, _RESERVED_ATTRS)
    neighbours: Neighbours | None = None
    nb_grp = h5_get(g, "neighbours")
    if nb_grp is not None:
        if not isinstance(nb_grp, h5py.Group):
            raise chk.field_error("neighbours", "expected a group, found a dataset")
        nbd = {
            name: chk.array(name, h5_get(g, name), shape, kind, dims, nan)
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
    with open_read(path) as f:
        schema = None if group is not None else schema_of(path, f)
        if group is not None:
            g = h5_get(f, group)
            if not isinstance(g, h5py.Group):
                raise SchemaError(f"{path}: field {h5_path('/', group)}: no such group")
        elif schema == COMPRESSION_SCHEMA:
            saved = _list_states(path, f)
            if phi is None:
                raise JamshearError(
                    f"{path}: is a compression file: choose a state with phi= "
                    f"({_nearest(saved, 0.0, k=len(saved))})"
                )
            key = canon(phi)
            g = h5_get(f, f"states/{key}")
            if not isinstance(g, h5py.Group):
                raise JamshearError(
                    f"{path}: phi={key} is not saved in this compression file "
                    f"({_nearest(saved, float(phi))})"
                )
        elif schema == RUN_SCHEMA:
            g = h5_get(f, "final_state")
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


def _list_states(path: PathLike, f: h5py.File) -> list[float]:
    chk = Checker(str(path))
    check_schema(chk, f, COMPRESSION_SCHEMA)
    states = h5_get(f, "states")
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
    with open_read(path) as f:
        return _list_states(path, f)
