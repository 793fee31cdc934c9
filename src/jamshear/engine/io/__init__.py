"""HDF5 state, compression and run files (docs/schema.md sections 1-3).

Every writer goes through :func:`jamshear.provenance.atomic_path`, so a file at its
final name is always complete: a crash or an exception leaves the previous file (or
nothing) and no temporary file. Every reader validates the whole layout before it
returns anything and reports the first problem as one line naming the file and the
field. The modules:

- :mod:`.schema`: schema names/versions, the :class:`~.schema.Checker` and the shared
  attribute/dataset helpers; :func:`file_kind`;
- :mod:`.state`: state files (:func:`save_state`, :func:`load_state`,
  :func:`list_states`, :func:`write_state_group`);
- :mod:`.compression`: compression files (:class:`CompressionWriter`,
  :func:`read_compression_log`);
- :mod:`.run`: run files (:func:`write_run`, :func:`read_run`);
- :mod:`.compare`: :func:`compare_files` (byte-for-byte, for the determinism tests).

``from jamshear.engine import io; io.save_state(...)`` is the intended use.
"""

from jamshear.engine.io.compare import compare_files
from jamshear.engine.io.compression import (
    COMPRESSION_LOG_COLUMNS,
    CompressionWriter,
    read_compression_log,
)
from jamshear.engine.io.run import (
    RUN_MODULI_COLUMNS,
    RUN_TIMESERIES_COLUMNS,
    read_run,
    write_run,
)
from jamshear.engine.io.schema import (
    COMPRESSION_SCHEMA,
    COMPRESSION_SCHEMA_VERSION,
    RUN_SCHEMA,
    RUN_SCHEMA_VERSION,
    STATE_SCHEMA,
    STATE_SCHEMA_VERSION,
    file_kind,
)
from jamshear.engine.io.state import list_states, load_state, save_state, write_state_group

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
