"""The ``jamshear`` command line.

Engine:   prepare, compress, shear, run, moduli, bench       (:mod:`.engine_commands`)
Pipeline: aggregate, phi-c, analyze, figures, captions, report, systematics, beyond,
          paper-conditions, archive, estimate, fingerprint
          (:mod:`.pipeline_commands`); the parser in :mod:`.parser`, the argument
          types and checks in :mod:`.args`

Every subcommand validates its arguments before any work, writes outputs atomically,
and reports a bad input as one line ``jamshear <cmd>: error: <message>`` with exit
status 2 (a SIGTERM-interrupted shear run exits with 143 after writing its restart).
Heavy modules (numba kernels, xarray, matplotlib) are imported lazily per subcommand.
"""

from __future__ import annotations

import contextlib
import os
import sys

from jamshear.cli.args import EXIT_PREEMPTED, EXIT_USAGE
from jamshear.cli.engine_commands import (
    cmd_bench,
    cmd_compress,
    cmd_moduli,
    cmd_prepare,
    cmd_run,
    cmd_shear,
)
from jamshear.cli.parser import OWN_PARSERS, build_parser
from jamshear.cli.pipeline_commands import (
    cmd_aggregate,
    cmd_analyze,
    cmd_archive,
    cmd_beyond,
    cmd_captions,
    cmd_estimate,
    cmd_figures,
    cmd_fingerprint,
    cmd_paper_conditions,
    cmd_phi_c,
    cmd_phi_c_bisect,
    cmd_report,
    cmd_systematics,
)
from jamshear.errors import JamshearError, Preempted

__all__ = ["COMMANDS", "EXIT_PREEMPTED", "EXIT_USAGE", "OWN_PARSERS", "build_parser", "main"]

COMMANDS = {
    "prepare": cmd_prepare,
    "compress": cmd_compress,
    "shear": cmd_shear,
    "run": cmd_run,
    "moduli": cmd_moduli,
    "bench": cmd_bench,
    "aggregate": cmd_aggregate,
    "phi-c": cmd_phi_c,
    "phi-c-bisect": cmd_phi_c_bisect,
    "analyze": cmd_analyze,
    "figures": cmd_figures,
    "captions": cmd_captions,
    "report": cmd_report,
    "systematics": cmd_systematics,
    "beyond": cmd_beyond,
    "paper-conditions": cmd_paper_conditions,
    "archive": cmd_archive,
    "estimate": cmd_estimate,
    "fingerprint": cmd_fingerprint,
}


def main(argv: list[str] | None = None) -> int:
    """Run ``jamshear <argv>`` (default: the process's arguments); the exit status. An
    engine command runs in the warm worker where ``JAMSHEAR_WORKER`` names one
    (:mod:`jamshear.cli.worker`), else here."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] and argv[0] in OWN_PARSERS:  # a command line with its own parser
        import importlib

        module, func = OWN_PARSERS[argv[0]]
        return getattr(importlib.import_module(module), func)(argv[1:], main)
    if os.environ.get("JAMSHEAR_WORKER"):
        from jamshear.cli.worker import delegate

        rc = delegate(argv)
        if rc is not None:
            return rc
    ap = build_parser()
    a = ap.parse_args(argv)

    try:
        with _one_writer(a):
            COMMANDS[a.cmd](a)
    except Preempted as exc:
        print(f"jamshear {a.cmd}: {exc}", file=sys.stderr)
        return EXIT_PREEMPTED
    except JamshearError as exc:
        print(f"jamshear {a.cmd}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"jamshear {a.cmd}: interrupted", file=sys.stderr)
        return 130
    except SystemError as exc:  # Ctrl-C during a numba kernel call arrives wrapped
        if not _caused_by_interrupt(exc):
            raise
        print(f"jamshear {a.cmd}: interrupted", file=sys.stderr)
        return 130
    return 0


#: the engine commands that make a file or folder, and the option naming it
WRITERS = {"prepare": "out", "compress": "out", "shear": "out", "run": "out",
           "phi-c-bisect": "out_dir"}  # fmt: skip


def _one_writer(a: object) -> contextlib.AbstractContextManager[None]:
    """The output lock of an engine command that writes (:mod:`jamshear.locks`): a second
    process making the same output waits for the first to end."""
    opt = WRITERS.get(getattr(a, "cmd", ""))
    out = getattr(a, opt, None) if opt else None
    if not out:
        return contextlib.nullcontext()
    from jamshear.locks import output_lock
    from jamshear.progress import log

    return output_lock(out, say=lambda msg: log(f"jamshear {a.cmd}: {msg}", False))


def _caused_by_interrupt(exc: BaseException | None) -> bool:
    """Whether a KeyboardInterrupt is in the chain of causes of ``exc``."""
    for _ in range(32):  # chains are short; a bound guards against cycles
        if exc is None:
            return False
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False
