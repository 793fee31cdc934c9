"""The simulation state as a structure of flat numpy arrays.

A :class:`State` holds everything needed to continue a run bit-identically:
positions at the integer time step, peculiar velocities at the preceding half
step (leapfrog), the previous step's forces and torques (used for the dashpot
velocity estimate), and the Verlet list with every pair's tangential history.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from jamshear.engine.params import DIAMETER_RATIO, DT, ContactParams
from jamshear.errors import JamshearError


def disk_mass(diameter: np.ndarray) -> np.ndarray:
    """Mass of a disk of diameter d with m0 = 1 for d0 = 1 (m = d^2, 2D density fixed)."""
    return np.asarray(diameter, dtype=np.float64) ** 2


def moment_of_inertia(mass: np.ndarray, diameter: np.ndarray) -> np.ndarray:
    """I = m d^2 / 8 (uniform disk)."""
    return mass * diameter**2 / 8.0


def bidisperse_diameters(n: int) -> np.ndarray:
    """N/2 disks of diameter 1 followed by N/2 of diameter 1/1.4."""
    d = np.empty(n, dtype=np.float64)
    d[: n // 2] = 1.0
    d[n // 2 :] = 1.0 / DIAMETER_RATIO
    return d


def box_length_for(diameter: np.ndarray, phi: float) -> float:
    """Side L of the square box giving packing fraction phi."""
    area = float(np.sum(np.pi * diameter**2 / 4.0))
    return math.sqrt(area / phi)


@dataclass
class Neighbours:
    """Half Verlet list (i < j) with Lees-Edwards image indices and tangential history.

    ``image[k] = (kx, ky)``: the separation of pair k is
    ``r_i - r_j + (kx L + ky s, ky L)`` with s = strain * L, valid until the next rebuild
    (positions are wrapped into the box only at rebuilds).
    ``displacement`` is each particle's non-affine displacement since the last build,
    ``strain_since_build`` the total variation of the strain since then.
    """

    pairs: np.ndarray  # (M, 2) int64
    image: np.ndarray  # (M, 2) int64
    tangential_displacement: np.ndarray  # (M,) float64
    in_contact: np.ndarray  # (M,) uint8, overlap >= 0 at the last force evaluation
    displacement: np.ndarray  # (N, 2) float64
    strain_since_build: float = 0.0
    skin: float = 0.3


@dataclass
class State:
    """A packing of N disks in a square Lees-Edwards periodic box.

    Attributes follow the paper's names; ``velocity`` is the peculiar velocity p/m at
    t - dt/2, ``position`` is at t. ``strain`` is the total Lees-Edwards strain gamma
    (image shift gamma L in x), ``time`` the simulated time in tau.
    """

    position: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    diameter: np.ndarray
    mass: np.ndarray
    box_length: float
    params: ContactParams = field(default_factory=ContactParams)
    dt: float = DT
    strain: float = 0.0
    time: float = 0.0
    step: int = 0
    seed: int = -1
    force_prev: np.ndarray | None = None  # (N, 2), forces at t - dt
    torque_prev: np.ndarray | None = None  # (N,)
    neighbours: Neighbours | None = None
    attrs: dict = field(default_factory=dict)  # free-form provenance carried along

    def __post_init__(self) -> None:
        n = self.n
        self.position = np.ascontiguousarray(self.position, dtype=np.float64)
        self.velocity = np.ascontiguousarray(self.velocity, dtype=np.float64)
        self.angular_velocity = np.ascontiguousarray(self.angular_velocity, dtype=np.float64)
        self.diameter = np.ascontiguousarray(self.diameter, dtype=np.float64)
        self.mass = np.ascontiguousarray(self.mass, dtype=np.float64)
        for name, shape in (
            ("position", (n, 2)),
            ("velocity", (n, 2)),
            ("angular_velocity", (n,)),
            ("diameter", (n,)),
            ("mass", (n,)),
        ):
            arr = getattr(self, name)
            if arr.shape != shape:
                raise JamshearError(f"{name} has shape {arr.shape}, expected {shape}")
            if not np.all(np.isfinite(arr)):
                raise JamshearError(f"{name} contains NaN or infinity")
        if np.any(self.diameter <= 0) or np.any(self.mass <= 0):
            raise JamshearError("diameter and mass must be > 0 for every particle")
        if not (self.box_length > 2.0 * float(np.max(self.diameter)) + 0.0):
            raise JamshearError(
                f"box_length={self.box_length!r} is too small: must exceed twice the largest "
                "diameter"
            )
        if self.force_prev is None:
            self.force_prev = np.zeros((n, 2))
        if self.torque_prev is None:
            self.torque_prev = np.zeros(n)
        self.force_prev = np.ascontiguousarray(self.force_prev, dtype=np.float64)
        self.torque_prev = np.ascontiguousarray(self.torque_prev, dtype=np.float64)

    @property
    def n(self) -> int:
        return int(np.asarray(self.position).shape[0])

    @property
    def inertia(self) -> np.ndarray:
        return moment_of_inertia(self.mass, self.diameter)

    @property
    def phi(self) -> float:
        """Packing fraction sum(pi d^2/4) / L^2."""
        return float(np.sum(np.pi * self.diameter**2 / 4.0) / self.box_length**2)

    def copy(self) -> State:
        """A deep copy (every array and the neighbour list copied)."""
        return copy.deepcopy(self)

    @classmethod
    def from_arrays(
        cls,
        position: np.ndarray,
        diameter: np.ndarray,
        box_length: float,
        velocity: np.ndarray | None = None,
        angular_velocity: np.ndarray | None = None,
        mass: np.ndarray | None = None,
        params: ContactParams | None = None,
        dt: float = DT,
        strain: float = 0.0,
    ) -> State:
        """Build a state from plain arrays (mass defaults to d^2, velocities to 0)."""
        position = np.asarray(position, dtype=np.float64)
        n = position.shape[0]
        diameter = np.asarray(diameter, dtype=np.float64)
        return cls(
            position=position,
            velocity=np.zeros((n, 2)) if velocity is None else velocity,
            angular_velocity=np.zeros(n) if angular_velocity is None else angular_velocity,
            diameter=diameter,
            mass=disk_mass(diameter) if mass is None else mass,
            box_length=float(box_length),
            params=params or ContactParams(),
            dt=dt,
            strain=strain,
        )
