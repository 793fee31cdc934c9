"""Preparation (Sec. II of the paper): N bidisperse disks placed at random (from an
integer seed) at phi_init and relaxed until T < T_th."""

from __future__ import annotations

import numpy as np

from jamshear.engine.params import (
    ContactParams,
    ParameterError,
    check_n,
    check_phi,
    check_positive,
)
from jamshear.engine.simulation import Simulation, chunk_steps
from jamshear.engine.state import State, bidisperse_diameters, box_length_for, disk_mass
from jamshear.errors import JamshearError
from jamshear.progress import Progress

DEFAULT_RELAX_MIN_STEPS = 100
DEFAULT_RELAX_MAX_STEPS = 2_000_000


class RelaxationError(JamshearError):
    """The relaxation did not reach T < T_th within ``steps`` steps (final temperature
    ``T``); a front end may reword it with its own option names."""

    def __init__(self, label: str, T: float, T_th: float, steps: int) -> None:
        super().__init__(
            f"{label}: T = {T:.3g} still above T_th = {T_th:g} after {steps} steps; "
            "raise max_steps or T_th"
        )
        self.label = label
        self.T = T
        self.T_th = T_th
        self.steps = steps

    def __reduce__(self) -> tuple[type, tuple[str, float, float, int]]:
        return (type(self), (self.label, self.T, self.T_th, self.steps))


def prepare(
    n: int,
    phi_init: float,
    seed: int,
    params: ContactParams | None = None,
    dt: float = 0.05,
    T_th: float = 1e-8,
    relax_min_steps: int = DEFAULT_RELAX_MIN_STEPS,
    max_steps: int = 20_000_000,
    skin: float | None = None,
    quiet: bool = False,
) -> tuple[State, dict[str, float]]:
    """Random initial packing at ``phi_init`` relaxed to T < T_th.

    Positions are uniform in the box (overlaps allowed) from ``numpy.random.default_rng(seed)``;
    the first N/2 disks have diameter 1, the rest 1/1.4. Raises :class:`RelaxationError`
    if T < T_th is not reached within ``max_steps`` steps.
    """
    check_n(n)
    check_phi(phi_init, "phi_init")
    check_positive(T_th, "T_th")
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError("seed", seed, "must be an integer >= 0")
    params = params or ContactParams()
    diam = bidisperse_diameters(n)
    box = box_length_for(diam, phi_init)
    rng = np.random.default_rng(seed)
    pos = rng.random((n, 2)) * box
    state = State.from_arrays(pos, diam, box, mass=disk_mass(diam), params=params, dt=dt)
    state.seed = seed
    sim = Simulation(state, skin=skin)
    steps, ok, temp = _relax_with_progress(sim, T_th, relax_min_steps, max_steps, "prepare", quiet)
    if not ok:
        raise RelaxationError("prepare", temp, T_th, steps)
    out = sim.to_state()
    info = {"relax_steps": float(steps), "T_final": temp}
    return out, info


def _relax_with_progress(
    sim: Simulation, T_th: float, min_steps: int, max_steps: int, label: str, quiet: bool
) -> tuple[int, bool, float]:
    prog = Progress(label, max_steps, quiet=quiet)
    done = 0
    temp = float("nan")
    chunk = chunk_steps(sim.n) * 10
    while done < max_steps:
        want = min(chunk, max_steps - done)
        k, ok, temp = sim.relax(T_th, max(min_steps - done, 1), want)
        done += k
        prog.update(done, f"T={temp:.3g} (target {T_th:g})")
        if ok:
            return done, True, temp
    return done, False, temp
