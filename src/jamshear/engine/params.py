"""Physical and numerical parameters, with the paper's values as defaults.

Units: d0 = 1 (large-disk diameter), m0 = 1 (large-disk mass), k_n = 1, so tau = 1.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from jamshear.engine import laws
from jamshear.errors import JamshearError

#: history rules for the tangential spring (see docs/physics.md)
HISTORY_RULES = ("paper", "coulomb-truncate")
#: integer codes passed to the numba kernel
HISTORY_CODE = {"paper": 0, "coulomb-truncate": 1}
#: normal elastic laws: k_n xi (the paper's, default) or k_n xi^(3/2) (d0 = 1), and
#: the tangential stiffness: k_t (the paper's, default) or k_t sqrt(xi); from the one
#: registry, :mod:`jamshear.engine.laws`
NORMAL_LAWS = laws.names("normal")
TANGENTIAL_LAWS = laws.names("tangential")
#: the contact-law sub-models, field -> (allowed values, the paper's default)
LAW_FIELDS: dict[str, tuple[tuple[str, ...], str]] = {
    f: (laws.names(f), laws.default(f)) for f in laws.FIELDS
}

DIAMETER_RATIO = 1.4  # d_small = d0 / 1.4
PHI_INIT = 0.75
DT = 0.05
T_TH = 1.0e-8


class ParameterError(JamshearError):
    """A bad value of a named engine parameter: ``gamma0 = 0.0: must be > 0 and finite``.

    The engine names its Python parameter (``name``), never a command-line option; a
    front end that knows which option set the parameter rewords the error with
    ``value`` and ``reason`` (the CLI says ``--gamma0 0.0 is not allowed: ...``).
    """

    def __init__(self, name: str, value: object, reason: str) -> None:
        super().__init__(f"{name} = {value!r}: {reason}")
        self.name = name
        self.value = value
        self.reason = reason

    def __reduce__(self) -> tuple[type, tuple[str, object, str]]:
        return (type(self), (self.name, self.value, self.reason))


@dataclass(frozen=True)
class ContactParams:
    """Cundall-Strack contact law parameters (Eqs. 1-8 of the paper).

    Defaults are the paper's: k_t = k_n = 1, eta_t = eta_n = sqrt(m0 k_n) = 1.
    ``history`` selects how the tangential spring behaves while sliding:
    ``"paper"`` freezes delta_t (Eq. 7 as printed), ``"coulomb-truncate"`` sets
    k_t |delta_t| = mu F_n^el (the LAMMPS/Cundall-Strack variant).
    ``normal``: the normal elastic law, ``"hooke"`` (k_n xi, the paper's) or ``"hertz"``
    (k_n xi^(3/2)); ``tangential``: the tangential stiffness, ``"constant"`` (k_t) or
    ``"mindlin"`` (k_t sqrt(xi), energy-conserving rescaling of the history: see
    :mod:`jamshear.engine.contact`). mindlin with mu = 0 is allowed: the Coulomb cap
    makes the tangential force 0 under any stiffness law, so it is the frictionless
    model (a sweep over mu that includes 0 needs no special case).
    """

    k_n: float = 1.0
    k_t: float = 1.0
    eta_n: float = 1.0
    eta_t: float = 1.0
    mu: float = 0.0
    history: str = "paper"
    normal: str = "hooke"
    tangential: str = "constant"

    def __post_init__(self) -> None:
        for name in ("k_n", "k_t", "eta_n", "eta_t", "mu"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or v != v or v < 0 or v == float("inf"):
                raise ParameterError(name, v, "must be a finite number >= 0")
        if self.k_n <= 0:
            raise ParameterError("k_n", self.k_n, "must be > 0")
        if self.history not in HISTORY_RULES:
            raise ParameterError(
                "history", self.history, f"choose one of {', '.join(HISTORY_RULES)}"
            )
        for name in LAW_FIELDS:
            check_law(name, getattr(self, name))

    @property
    def history_code(self) -> int:
        return HISTORY_CODE[self.history]

    @property
    def normal_code(self) -> int:
        return laws.code("normal", self.normal)

    @property
    def tangential_code(self) -> int:
        return laws.code("tangential", self.tangential)

    @property
    def is_paper_law(self) -> bool:
        """True for the paper's elastic law (hooke + constant)."""
        return all(getattr(self, k) == d for k, (_, d) in LAW_FIELDS.items())

    def law_record(self) -> dict[str, str]:
        """The sub-model fields to record in files: ``normal`` and ``tangential`` when
        they differ from the paper's law, else nothing. Readers take a missing field as
        the default, so files of the default law stay byte-identical to the files
        written before the sub-models existed (and old files load unchanged)."""
        return {} if self.is_paper_law else {k: str(getattr(self, k)) for k in LAW_FIELDS}

    def as_dict(self) -> dict[str, float | str]:
        """The parameters as recorded in files and restart fingerprints: every field,
        except the sub-models of the paper's law (see :meth:`law_record`)."""
        d = asdict(self)
        for k in LAW_FIELDS:
            del d[k]
        d.update(self.law_record())
        return d

    def replace(self, **kw: float | str) -> ContactParams:
        return replace(self, **kw)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Numerics:
    """Integration and neighbour-list settings."""

    dt: float = DT
    skin: float = 0.3
    #: stop with an error if a particle moves farther than this fraction of its diameter in a step
    max_step_displacement: float = 0.1
    extra: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (self.dt > 0 and self.dt < 1.0):
            raise ParameterError("dt", self.dt, "must be in (0, 1) tau")
        if not (self.skin > 0 and self.skin <= 1.0):
            raise ParameterError("skin", self.skin, "must be in (0, 1] d0")


def check_law(name: str, value: object) -> str:
    """Validate a contact-law sub-model ``name`` (``normal`` or ``tangential``): one of
    its allowed values (a :class:`ParameterError` naming the value and those allowed)."""
    allowed = LAW_FIELDS[name][0]
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(name, value, f"choose one of {', '.join(allowed)}")
    return value


def check_n(n: int) -> int:
    """Validate the particle number: even (50:50 bidisperse) and positive."""
    if not isinstance(n, int) or isinstance(n, bool) or n <= 0 or n % 2:
        raise ParameterError("n", n, "N must be a positive even integer")
    return n


def check_phi(phi: float, name: str = "phi") -> float:
    """Validate a packing fraction named ``name``: in (0, 1)."""
    if not (0.0 < phi < 1.0):
        raise ParameterError(name, phi, "must be in (0, 1)")
    return float(phi)


def check_positive(x: float, name: str) -> float:
    """Validate the parameter ``name``: > 0 and finite."""
    if not (x > 0 and x < float("inf")):
        raise ParameterError(name, x, "must be > 0 and finite")
    return float(x)


def check_mu(mu: float) -> float:
    """Validate the friction coefficient: >= 0 and finite."""
    if not (mu >= 0 and mu < float("inf")):
        raise ParameterError("mu", mu, "must be >= 0 and finite")
    return float(mu)
