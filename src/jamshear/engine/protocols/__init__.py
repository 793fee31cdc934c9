"""Protocols of the paper (Sec. II): prepare -> compress -> shear, plus a plain run.

* :mod:`.prepare`: :func:`prepare` places N bidisperse disks at random (from an integer
  seed) at phi_init and relaxes them until T < T_th.
* :mod:`.compress`: :func:`compress` raises phi in steps of dphi with the affine rescale
  of Eqs. 12-13, relaxing after every step, logging phi, P, Z, the steps taken and the
  final T, and saving the state at each requested phi.
* :mod:`.shear`: :func:`shear` applies gamma(t) = gamma0 (1 - cos wt) for a number of
  periods, records sampled time series, G' and G'' per period; :func:`run_steps`
  advances a state by a fixed number of steps.
* :mod:`.restart`: the restart files that let a killed shear run resume bit-identically
  (:data:`STOP`, :func:`install_sigterm_handler`).
"""

from jamshear.engine.protocols.compress import compress, compression_grid, parse_save_range
from jamshear.engine.protocols.prepare import (
    DEFAULT_RELAX_MAX_STEPS,
    DEFAULT_RELAX_MIN_STEPS,
    RelaxationError,
    prepare,
)
from jamshear.engine.protocols.restart import STOP, install_sigterm_handler, restart_paths
from jamshear.engine.protocols.shear import SAMPLE_KEYS, run_steps, sample_steps, shear

__all__ = [
    "DEFAULT_RELAX_MAX_STEPS",
    "DEFAULT_RELAX_MIN_STEPS",
    "RelaxationError",
    "SAMPLE_KEYS",
    "STOP",
    "compress",
    "compression_grid",
    "install_sigterm_handler",
    "parse_save_range",
    "prepare",
    "restart_paths",
    "run_steps",
    "sample_steps",
    "shear",
]
