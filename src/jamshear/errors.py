"""Error types whose message is the one line a user sees."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

#: exit status of a usage error or bad input (the CLI's and the docs scripts')
EXIT_USAGE = 2


class JamshearError(Exception):
    """A user-facing error: bad input, a bad file, or a failed run.

    The CLI prints ``jamshear: error: <message>`` and exits non-zero; the message must
    name the offending value and what is allowed.
    """


class SchemaError(JamshearError):
    """A file does not match the documented schema (the message names the field)."""


class BlowUpError(JamshearError):
    """The integration produced NaN/inf or an excessive displacement."""


class Preempted(JamshearError):
    """SIGTERM arrived during a shear run: a restart file was written and the run stopped."""


def need_file(path: Path, what: str) -> Path:
    """``path`` if it is a file, else a :class:`JamshearError` naming it and ``what``
    it should have been (e.g. "report of a finished run")."""
    if not path.is_file():
        raise JamshearError(f"{path}: no such file (expected the {what})")
    return path


def script_exit(main: Callable[[], int | None], prog: str) -> NoReturn:
    """Run a helper script's ``main`` (docs/*.py) the way the CLI runs a subcommand: a
    :class:`JamshearError` becomes one line ``<prog>: error: <message>`` and exit status
    :data:`EXIT_USAGE`, no traceback."""
    try:
        rc = main() or 0
    except JamshearError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        rc = EXIT_USAGE
    sys.exit(rc)
