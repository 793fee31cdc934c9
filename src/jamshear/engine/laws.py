"""The contact laws' sub-models, registered once: name, kernel code, xi exponent.

Every table of the laws reads this one: the kernel's integer codes
(:mod:`jamshear.engine.contact` ``NORMAL_*``, ``TANGENTIAL_*``), the parameters'
allowed values and defaults (:mod:`jamshear.engine.params`), the command line's
``--normal``/``--tangential`` choices, the config schema's enums (checked against this
by tests/pipeline/test_contact_law.py) and the exponents the studies beyond the paper
predict b2 from (:func:`jamshear.report.beyond.predicted_b2`).

To add a sub-model: a row here (its next code), its branch in the two small functions
of :mod:`jamshear.engine.contact` that switch on the code, the schema's enum, and a
physics test of it (tests/engine/test_hertz.py is the model).
"""

from __future__ import annotations

from typing import NamedTuple


class SubModel(NamedTuple):
    """One sub-model of the contact law."""

    name: str  #: as configs, files and the command line write it
    code: int  #: the integer the numba kernel switches on
    exponent: float  #: F_n ~ xi^exponent (normal) or k_t ~ xi^exponent (tangential)


#: the normal elastic force, k_n xi (hooke, the paper's: first, the default) or k_n xi^(3/2)
NORMAL = (
    SubModel("hooke", 0, 1.0),
    SubModel("hertz", 1, 1.5),
)
#: the tangential stiffness, k_t (constant, the paper's: first, the default) or k_t sqrt(xi)
TANGENTIAL = (
    SubModel("constant", 0, 0.0),
    SubModel("mindlin", 1, 0.5),
)
#: field of the contact parameters -> its sub-models
FIELDS = {"normal": NORMAL, "tangential": TANGENTIAL}


def names(field: str) -> tuple[str, ...]:
    """The allowed values of ``field`` ("normal" or "tangential"), default first."""
    return tuple(m.name for m in FIELDS[field])


def default(field: str) -> str:
    """The paper's sub-model of ``field``."""
    return FIELDS[field][0].name


def code(field: str, name: str) -> int:
    """The kernel code of sub-model ``name`` of ``field``."""
    return next(m.code for m in FIELDS[field] if m.name == name)
