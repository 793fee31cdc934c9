"""Run files (docs/schema.md section 3): the attributes, ``/timeseries`` and ``/moduli``
tables and the optional ``/final_state`` of one oscillatory-shear run."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import h5py
import numpy as np

from jamshear.engine.io.schema import (
    CONTACT_ATTRS,
    RUN_SCHEMA,
    RUN_SCHEMA_VERSION,
    Checker,
    PathLike,
    Spec,
    attr_in,
    check_schema,
    check_table,
    open_read,
    put_attrs,
    put_dataset,
    read_law_attrs,
    read_table,
    root_attrs,
)
from jamshear.engine.io.state import write_state_group
from jamshear.engine.params import HISTORY_RULES
from jamshear.engine.state import State
from jamshear.provenance import atomic_path, provenance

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
    "T_at_start": "float?",  # the temperature reached by that relaxation (NaN: none)
    "relax_steps_before_shear": "int",
    **CONTACT_ATTRS,
    "G_storage": "float?",
    "G_loss": "float?",
    "G_storage_noise": "float?",
    "G_loss_noise": "float?",
    "pressure": "float?",
    "Z": "float?",  # NaN when every particle is a rattler
    "n_slide_gain": "int",
    "source": "str",
}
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
_TIMESERIES_DATASETS: tuple[Spec, ...] = tuple(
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
_MODULI_DATASETS: tuple[Spec, ...] = (("moduli/period", ("P",), "i", False),) + tuple(
    (f"moduli/{c}", ("P",), "f", True) for c in RUN_MODULI_COLUMNS[1:]
)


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
    chk = Checker(f"cannot write {path}")
    extra = root_attrs(attrs, {})
    _, ts, mod = _check_run(
        chk,
        extra,
        lambda: check_table(chk, timeseries, "timeseries", _TIMESERIES_DATASETS),
        lambda: check_table(chk, moduli, "moduli", _MODULI_DATASETS),
    )
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        put_attrs(f, extra)
        put_attrs(f, {"schema": RUN_SCHEMA, "schema_version": RUN_SCHEMA_VERSION})
        put_attrs(f, provenance())
        for name, table in (("timeseries", ts), ("moduli", mod)):
            g = f.create_group(name)
            for col, arr in table.items():
                put_dataset(g, col, arr, arr.dtype)
        if final_state is not None:
            write_state_group(f.create_group("final_state"), final_state, src=chk.src)


def _check_run(
    chk: Checker,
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
    a.update(read_law_attrs(chk, attrs))  # optional: absent means hooke + constant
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
    with open_read(path) as f:
        chk = Checker(str(path))
        check_schema(chk, f, RUN_SCHEMA)
        _, ts, mod = _check_run(
            chk,
            f.attrs,
            lambda: read_table(chk, f, "timeseries", _TIMESERIES_DATASETS),
            lambda: read_table(chk, f, "moduli", _MODULI_DATASETS),
        )
        attrs = {k: attr_in(v) for k, v in f.attrs.items()}
    return {"attrs": attrs, "timeseries": ts, "moduli": mod}
