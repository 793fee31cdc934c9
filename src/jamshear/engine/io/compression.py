"""Compression files (docs/schema.md section 2): the states saved along a compression
and the ``/log`` table, written atomically by :class:`CompressionWriter`."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import h5py
import numpy as np

from jamshear.engine.io.schema import (
    COMPRESSION_SCHEMA,
    COMPRESSION_SCHEMA_VERSION,
    CONTACT_ATTRS,
    Checker,
    PathLike,
    Spec,
    check_schema,
    check_table,
    open_read,
    put_attrs,
    put_dataset,
    read_table,
    root_attrs,
)
from jamshear.engine.io.state import write_state_group
from jamshear.engine.state import State
from jamshear.errors import JamshearError
from jamshear.naming import canon
from jamshear.provenance import atomic_path, provenance

_COMPRESSION_ATTRS: dict[str, str] = {
    **CONTACT_ATTRS,
    "seed": "int",
    "n": "int",
    "dphi": "float",
    "T_th": "float",
    "phi_init": "float",
}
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
_LOG_DATASETS: tuple[Spec, ...] = (
    ("log/phi", ("L",), "f", False),
    ("log/pressure", ("L",), "f", False),
    ("log/Z", ("L",), "f", True),
    ("log/Z_raw", ("L",), "f", False),
    ("log/relax_steps", ("L",), "i", False),
    ("log/T_final", ("L",), "f", False),
    ("log/n_contacts", ("L",), "i", False),
)


def read_compression_log(path: PathLike) -> dict[str, np.ndarray]:
    """The ``/log`` table of a compression file: column name -> 1-D array (all columns,
    the required ones checked for presence, equal length, dtype and finiteness)."""
    with open_read(path) as f:
        chk = Checker(str(path))
        check_schema(chk, f, COMPRESSION_SCHEMA)
        chk.attrs(f.attrs, _COMPRESSION_ATTRS)
        return read_table(chk, f, "log", _LOG_DATASETS)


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
        self._chk = Checker(f"cannot write {path}")
        self._chk.attrs(attrs, _COMPRESSION_ATTRS)
        self._attrs = root_attrs(attrs, {})
        self._cm: contextlib.AbstractContextManager[Path] | None = None
        self._file: h5py.File | None = None
        self._log: dict[str, np.ndarray] | None = None
        self._phis: list[str] = []

    def __enter__(self) -> CompressionWriter:
        self._cm = atomic_path(self.path)
        tmp = self._cm.__enter__()
        try:
            self._file = h5py.File(tmp, "w")
            put_attrs(self._file, self._attrs)
            put_attrs(
                self._file,
                {"schema": COMPRESSION_SCHEMA, "schema_version": COMPRESSION_SCHEMA_VERSION},
            )
            put_attrs(self._file, provenance())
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
        write_state_group(g, state, src=f"cannot write {self.path}")
        self._phis.append(key)

    def set_log(self, columns: Mapping[str, Any]) -> None:
        """Set the ``/log`` table: the columns of section 2 (equal lengths; ``Z`` may
        hold NaN), extra numeric columns allowed. Written when the block exits."""
        self._open_file()
        chk = Checker(f"cannot write {self.path}")
        self._log = check_table(chk, columns, "log", _LOG_DATASETS)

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
                    put_dataset(log, col, arr, arr.dtype)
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
