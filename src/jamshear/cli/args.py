"""Argument types and checks shared by the subcommands: one error line per bad value.

Every type names the option and what is allowed; :func:`as_options` rewords the
engine's parameter errors with the option names.
"""

from __future__ import annotations

import argparse
import contextlib
import math
from collections.abc import Callable, Iterator
from pathlib import Path

from jamshear.engine.params import NORMAL_LAWS, TANGENTIAL_LAWS
from jamshear.errors import EXIT_USAGE, JamshearError

EXIT_PREEMPTED = 143


#: a command line's entry point, argv -> exit status: :func:`jamshear.cli.main`, handed to
#: the commands with a parser of their own (the worker, the study driver) so that they
#: need not import the package above them
Entry = Callable[[list[str]], int]


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and no abbreviated options
    (``--phi`` must not silently mean ``--phi-stop``)."""

    def __init__(self, *args: object, **kw: object) -> None:
        kw.setdefault("allow_abbrev", False)
        super().__init__(*args, **kw)  # type: ignore[arg-type]

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def float_type(
    name: str,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = True,
    hi_open: bool = True,
):
    """argparse type: a finite float in a range, with a message naming the option."""

    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be finite")
        bad = (lo is not None and (v <= lo if lo_open else v < lo)) or (
            hi is not None and (v >= hi if hi_open else v > hi)
        )
        if bad:
            lo_s = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
            hi_s = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
            rng = (
                f"in {lo_s}, {hi_s}"
                if lo is not None and hi is not None
                else (
                    f"> {lo:g}"
                    if lo is not None and lo_open
                    else f">= {lo:g}"
                    if lo is not None
                    else f"< {hi:g}"
                )
            )
            raise argparse.ArgumentTypeError(f"{v:g} is not allowed: must be {rng}")
        return v

    conv.__name__ = name
    return conv


def int_type(name: str, lo: int | None = None, even: bool = False):
    def conv(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if lo is not None and v < lo:
            raise argparse.ArgumentTypeError(f"{v} is not allowed: must be >= {lo}")
        if even and v % 2:
            raise argparse.ArgumentTypeError(
                f"{v} is not allowed: N must be even (50:50 bidisperse mixture)"
            )
        return v

    conv.__name__ = name
    return conv


POS = float_type("positive", 0.0)
NONNEG = float_type("non-negative", 0.0, lo_open=False)
PHI = float_type("phi", 0.0, 1.0)


def existing_file(text: str) -> Path:
    p = Path(text)
    if not p.exists():
        raise argparse.ArgumentTypeError(f"{text}: no such file")
    if p.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a directory, expected a file")
    return p


def existing_dir(text: str) -> Path:
    p = Path(text)
    if not p.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: no such folder")
    return p


def add_contact_args(p: argparse.ArgumentParser, mu_required: bool = False) -> None:
    g = p.add_argument_group("contact law (paper defaults)")
    g.add_argument(
        "--mu",
        type=NONNEG,
        required=mu_required,
        default=None if mu_required else 0.0,
        help="friction coefficient mu >= 0",
    )
    g.add_argument("--k-n", type=POS, default=1.0, help="normal spring constant (1)")
    g.add_argument("--k-t", type=NONNEG, default=1.0, help="tangential spring constant (1)")
    g.add_argument("--eta-n", type=NONNEG, default=1.0, help="normal viscosity (1)")
    g.add_argument("--eta-t", type=NONNEG, default=1.0, help="tangential viscosity (1)")
    g.add_argument(
        "--history",
        choices=("paper", "coulomb-truncate"),
        default="paper",
        help="tangential history rule while sliding (paper)",
    )
    g.add_argument(
        "--normal",
        choices=NORMAL_LAWS,
        default="hooke",
        help="normal elastic law: hooke (k_n xi, the paper's) or hertz (k_n xi^1.5) (hooke)",
    )
    g.add_argument(
        "--tangential",
        choices=TANGENTIAL_LAWS,
        default="constant",
        help="tangential stiffness: constant (k_t, the paper's) or mindlin (k_t sqrt(xi)) "
        "(constant)",
    )


def add_law_check_args(p: argparse.ArgumentParser) -> None:
    """``--normal`` / ``--tangential`` of a command that continues a state (compress,
    shear, run): the law is the state's, set at prepare; a value given must match it."""
    p.add_argument(
        "--normal",
        choices=NORMAL_LAWS,
        default=None,
        help="must match the state's normal law if given (set at prepare)",
    )
    p.add_argument(
        "--tangential",
        choices=TANGENTIAL_LAWS,
        default=None,
        help="must match the state's tangential stiffness if given (set at prepare)",
    )


def check_out(path: str, option: str = "--out") -> Path:
    """An output file's path, checked before any work: not a directory, and its folder
    exists or can be made (made now, empty) and is writable; else one error line."""
    import os

    out = Path(path)
    if out.exists() and out.is_dir():
        raise JamshearError(f"{option} {path}: is a directory")
    folder = out.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise JamshearError(f"{option} {path}: cannot make its folder ({exc.strerror})") from None
    if not os.access(folder, os.W_OK):
        raise JamshearError(f"{option} {path}: its folder {folder} is not writable")
    return out


@contextlib.contextmanager
def as_options(*names: str, **renamed: str) -> Iterator[None]:
    """Reword the engine's parameter errors (``gamma0 = 0.0: must be > 0 and finite``) with
    the option that set the parameter (``--gamma0 0.0 is not allowed: ...``).

    ``names``: the parameters that are options of this command under their own name
    (``T_th`` is ``--T-th``); ``renamed``: parameter -> option where the names differ
    (``phi_init="--phi"``). Errors about other parameters keep the engine's words.
    """
    from jamshear.engine.params import ParameterError

    try:
        yield
    except ParameterError as e:
        opt = renamed.get(e.name) or ("--" + e.name.replace("_", "-") if e.name in names else None)
        if opt is None:
            raise
        raise JamshearError(f"{opt} {e.value!r} is not allowed: {e.reason}") from None


#: contact-law parameters and their options (prepare)
CONTACT_OPTIONS = ("k_n", "k_t", "eta_n", "eta_t", "mu", "history", "normal", "tangential")
