"""How many periods each shear run gets, and which are measured (issue 10, item 7).

Measured on one default-run state (N = 1000, seed 1, mu = 1e-3, phi = 0.87,
omega = 2e-3, 8 periods; docs/periods.md):

* period 1 is the loading transient (G off by up to 100 % at gamma0 = 1e-6): it is
  dropped (``shear.measure_period``: null = from period 2 on);
* periods 2+ agree to ~1 % up to gamma0 = 1e-2, but at gamma0 = 0.1 (yielding) G jumps
  by +-30 % from period to period, so there one period is one noisy sample: at gamma0
  >= ``shear.yield_gamma0`` a run gets at least ``shear.yield_periods`` periods, whose
  mean and spread are the measurement;
* at omega above the base ``shear.omega`` a period is shorter, so the run gets more of
  them (``shear.same_averaging_time``): the measured time is at least that of a run at
  the base omega, and the noise of G is comparable across the omega sweep (two periods
  of 63 tau at omega = 0.1 gave G = 12 where the base omega gives 0.3); below it a
  period is longer, and fewer (at least one measured) give that time.

Every consumer (the shear rule, the cost model, the sweep's docs) asks :func:`run_periods`.

A run's whole protocol (:class:`Protocol`: periods, the first measured period, the start
temperature) is :func:`run_protocol`; a non-default one (``shear.measure_period`` or
``shear.T_start`` set) is part of the run's file name (:func:`protocol_tag`, issue 17), so
that a variant measured another way never shares a file with the default's runs, and the
shear rule reads the protocol back from the name (:func:`path_protocol`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any, NamedTuple

from jamshear.engine.moduli import default_measure_period
from jamshear.naming import CANON_FLOAT_RE, canon


def first_measured(cfg: Mapping[str, Any]) -> int:
    """The first measured period of every run (``shear.measure_period`` or the default)."""
    sh = cfg["shear"]
    mp = sh.get("measure_period")
    return int(mp) if mp is not None else default_measure_period(int(sh["periods"]))


def run_periods(cfg: Mapping[str, Any], gamma0: float, omega: float) -> int:
    """Periods of the shear run at (gamma0, omega): ``shear.periods`` at the base omega,
    more at a higher omega and fewer at a lower one (the same measured time, at least
    one measured period), at least ``shear.yield_periods`` at a yielding amplitude."""
    sh = cfg["shear"]
    periods = int(sh["periods"])
    first = first_measured(cfg)
    measured = periods - first + 1
    base = float(sh["omega"])
    if sh.get("same_averaging_time", True):
        # the measured time M 2 pi / omega at least that at the base omega: more periods
        # above it, fewer (at least one) below it
        measured = max(1, math.ceil(measured * omega / base - 1e-9))
    total = first - 1 + measured
    yield_g = sh.get("yield_gamma0")
    if yield_g is not None and gamma0 >= float(yield_g) * (1 - 1e-9):
        total = max(total, int(sh.get("yield_periods", periods)))
    return total


# ----------------------------------------------------------------------------- protocol

#: regex of a run path's protocol tag (:func:`protocol_tag`): empty, ``_p{periods}m{first}``,
#: ``_T{T_start}`` or both (floats canonical, :data:`jamshear.naming.CANON_FLOAT_RE`)
PROTOCOL_TAG_RE = rf"(?:_p[1-9][0-9]*m[1-9][0-9]*)?(?:_T{CANON_FLOAT_RE})?"


class Protocol(NamedTuple):
    """How one shear run is made beyond its key: periods, first measured period, start.

    ``measure_period`` None: the engine's default (period 2 on; 1 for a one-period run);
    ``T_start`` None: the compression state as saved (T < T_th).
    """

    periods: int
    measure_period: int | None = None
    T_start: float | None = None

    def shear_args(self) -> str:
        """The ``jamshear shear`` options beyond ``--periods`` (empty for the default)."""
        args = []
        if self.measure_period is not None:
            args.append(f"--measure-period {self.measure_period}")
        if self.T_start is not None:
            args.append(f"--T-start {canon(self.T_start)}")
        return " ".join(args)


def run_protocol(cfg: Mapping[str, Any], gamma0: float, omega: float) -> Protocol:
    """The protocol of the config's run at (gamma0, omega): :func:`run_periods`,
    ``shear.measure_period`` and ``shear.T_start``."""
    sh = cfg["shear"]
    mp = sh.get("measure_period")
    ts = sh.get("T_start")
    return Protocol(
        run_periods(cfg, gamma0, omega),
        int(mp) if mp is not None else None,
        float(ts) if ts is not None else None,
    )


def protocol_tag(cfg: Mapping[str, Any], gamma0: float, omega: float) -> str:
    """The suffix of a run's file name that its non-default protocol adds (issue 17).

    ``""`` unless the config sets ``shear.measure_period`` (then ``_p{periods}m{first}``:
    a run measured over other periods is another run, e.g. the mean of periods 4-8 of 8)
    or ``shear.T_start`` (then ``_T{T_start}``: a run from a quieter start). Every config
    with both null -- every shipped one -- keeps its paths as they were; its runs'
    periods follow from the config (:func:`run_periods`) as before.
    """
    p = run_protocol(cfg, gamma0, omega)
    return tag_of(p)


def tag_of(p: Protocol) -> str:
    """The path tag of a protocol (:func:`protocol_tag`)."""
    tag = f"_p{p.periods}m{p.measure_period}" if p.measure_period is not None else ""
    if p.T_start is not None:
        tag += f"_T{canon(p.T_start)}"
    return tag


def path_protocol(untagged: Mapping[str, Any], gamma0: float, omega: float, tag: str) -> Protocol:
    """The protocol a run file's name stands for: its tag (:func:`protocol_tag`) or, for
    an untagged name, :func:`run_periods` of ``untagged`` (the config whose untagged runs
    share this tree: the config itself, or a systematics variant's base) with the
    default measurement and start. Raises :class:`ValueError` on a malformed tag."""
    if not re.fullmatch(PROTOCOL_TAG_RE, tag):
        raise ValueError(f"not a protocol tag: {tag!r}")
    m = re.match(r"_p(\d+)m(\d+)", tag)
    t = re.search(rf"_T({CANON_FLOAT_RE})$", tag)
    periods = int(m.group(1)) if m else run_periods(untagged, gamma0, omega)
    return Protocol(
        periods,
        int(m.group(2)) if m else None,
        float(t.group(1)) if t else None,
    )
