"""A thin Python driver around the numba kernel: the notebook-level API.

>>> from jamshear.engine import io
>>> from jamshear.engine.simulation import Oscillation, Simulation
>>> state = io.load_state("init.h5")        # a jamshear.engine.state.State
>>> sim = Simulation(state)                 # builds the neighbour list
>>> trace = sim.run(1000)                   # plain dynamics, per-step observables
>>> trace = sim.run(5000, shear=Oscillation(gamma0=1e-4, omega=1e-2))
>>> sim.observables()                       # sigma, pressure, T, Z ... at the current step
>>> state = sim.to_state()                  # a State (save it with io.save_state)

Everything the kernel needs lives in flat arrays owned by the Simulation, so a run
split into several :meth:`Simulation.run` calls is bit-identical to one call.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from jamshear.engine import integrator as K
from jamshear.engine.interrupt import deferred_sigint
from jamshear.engine.neighbours import (
    build_list,
    csr_from_pairs,
    pairs_from_csr,
    seed_history,
    wrap_positions,
)
from jamshear.engine.params import ContactParams, ParameterError
from jamshear.engine.startup import load_numba_target
from jamshear.engine.state import Neighbours, State
from jamshear.errors import BlowUpError, JamshearError

DEFAULT_SKIN = 0.25

#: Environment variable that opts in to the fast-math kernel passes: ``1`` = the sums
#: over pairs and particles are re-associated for the CPU's vector width and
#: multiplies and adds may be fused, about 20 % faster at N = 4000, but the results
#: then depend on the CPU (and differ from the default, portable ones in the last
#: bits, which a chaotic packing turns into different packings). Default: unset.
FASTMATH_ENV = "JAMSHEAR_FASTMATH"


def fastmath_requested() -> bool:
    """True if ``JAMSHEAR_FASTMATH=1`` (any other value: the portable default)."""
    return os.environ.get(FASTMATH_ENV, "") == "1"


@dataclass(frozen=True)
class Oscillation:
    """gamma(t) = gamma_base + gamma0 (1 - cos(omega (t - t0))), t0 = start of the run.

    ``step0``/``gamma_base`` default to the current step and strain when the run starts.
    """

    gamma0: float
    omega: float
    step0: int | None = None
    gamma_base: float | None = None

    def __post_init__(self) -> None:
        if not (self.gamma0 > 0 and math.isfinite(self.gamma0)):
            raise ParameterError("gamma0", self.gamma0, "must be > 0 and finite")
        if not (self.omega > 0 and math.isfinite(self.omega)):
            raise ParameterError("omega", self.omega, "must be > 0 and finite")


OUT_COLUMNS = ("sigma_contact", "sigma_kinetic", "pressure", "T", "U", "KE", "KE_rot", "n_contact")


class Simulation:
    """Owns the kernel arrays for one State and advances them."""

    def __init__(
        self,
        state: State,
        skin: float | None = None,
        velocity_mode: int = 2,
        max_step_displacement: float = 0.1,
    ) -> None:
        load_numba_target()  # before the first kernel call: numba's target without SciPy
        st = state.copy()
        self.params: ContactParams = st.params
        self.dt = float(st.dt)
        if velocity_mode not in (0, 2):
            raise JamshearError(
                f"velocity_mode={velocity_mode!r} is not allowed: 0 (half-step) or 2 (extrapolated)"
            )
        self.velocity_mode = int(velocity_mode)
        self.max_step_displacement = float(max_step_displacement)
        self.pos = st.position
        self.vel = st.velocity
        self.angvel = st.angular_velocity
        self.diam = st.diameter
        self.mass = st.mass
        self.inertia = st.inertia
        self.fprev = st.force_prev
        self.tprev = st.torque_prev
        self.step = int(st.step)
        self.time = float(st.time)
        self.seed = int(st.seed)
        self.attrs = {k: v for k, v in st.attrs.items() if not k.startswith("_")}
        # reference point of the time axis: carried through restarts in attrs
        self._step0 = int(st.attrs.get("time_origin_step", st.step))
        self._time0 = float(st.attrs.get("time_origin", st.time))
        self.attrs["time_origin_step"] = self._step0
        self.attrs["time_origin"] = self._time0
        self.slide_gain = int(st.attrs.get("n_slide_gain", 0) or 0)
        self.rebuilds = 0
        self.sc = np.zeros(K.SC_SIZE)
        self.sc[K.SC_BOX] = st.box_length
        self.sc[K.SC_STRAIN] = st.strain
        nb = st.neighbours
        if skin is None:
            skin = nb.skin if nb is not None else DEFAULT_SKIN
        self.sc[K.SC_SKIN] = float(skin)
        if st.box_length <= 2.0 * (float(np.max(self.diam)) + skin):
            raise JamshearError(
                f"box_length={st.box_length:.4g} is too small for the neighbour list: it must "
                f"exceed 2 (d_max + skin) = {2.0 * (float(np.max(self.diam)) + skin):.4g}"
            )
        if nb is not None and nb.skin == skin:
            self.start, self.nbr_j = csr_from_pairs(nb.pairs, st.n)
            self.kx = np.ascontiguousarray(nb.image[:, 0], dtype=np.int64)
            self.ky = np.ascontiguousarray(nb.image[:, 1], dtype=np.int64)
            self.delta = np.ascontiguousarray(nb.tangential_displacement, dtype=np.float64)
            self.inc = np.ascontiguousarray(nb.in_contact, dtype=np.uint8)
            self.disp = np.ascontiguousarray(nb.displacement, dtype=np.float64)
            self.sc[K.SC_TV] = nb.strain_since_build
        else:
            contacts = st.attrs.get("_contacts")
            if nb is not None:
                keep = nb.in_contact.astype(bool)
                contacts = (nb.pairs[keep], nb.tangential_displacement[keep])
            self.rebuild(contacts)

    # ------------------------------------------------------------------ internals
    def kernel_bundles(self) -> tuple[K.Particles, K.Verlet, K.Law, K.Stepping]:
        """The simulation's arrays and settings as the kernel takes them (the arrays
        themselves, not copies: :func:`jamshear.engine.integrator.advance` updates them)."""
        p = self.params
        particles = K.Particles(
            self.pos,
            self.vel,
            self.angvel,
            self.diam,
            self.mass,
            self.inertia,
            self.fprev,
            self.tprev,
            self.disp,
        )
        verlet = K.Verlet(self.start, self.nbr_j, self.kx, self.ky, self.delta, self.inc)
        law = K.Law(
            float(p.k_n),
            float(p.k_t),
            float(p.eta_n),
            float(p.eta_t),
            float(p.mu),
            p.history_code,
            p.normal_code,
            p.tangential_code,
        )
        stepping = K.Stepping(
            self.dt, self.velocity_mode, self.max_step_displacement, fastmath_requested()
        )
        return particles, verlet, law, stepping

    def load_kernels(self) -> None:
        """Load the compiled step kernel now (from numba's cache, or compile it) with a
        call that does no step, so that the first real step is not charged with it
        (``startup_s`` of a shear run, ``jamshear bench``). The state is unchanged."""
        particles, verlet, law, stepping = self.kernel_bundles()
        drive = K.Drive(False, 0.0, 0.0, 0.0, 0)
        control = K.Control(self.step, 0, 0, 0.0, False)
        out = np.empty((1, K.OUT_SIZE))
        status = np.zeros(K.ST_SIZE, dtype=np.int64)
        with deferred_sigint():
            K.advance(particles, verlet, self.sc, law, stepping, drive, control, out, status)

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    @property
    def box_length(self) -> float:
        return float(self.sc[K.SC_BOX])

    @property
    def strain(self) -> float:
        return float(self.sc[K.SC_STRAIN])

    @property
    def phi(self) -> float:
        return float(np.sum(np.pi * self.diam**2 / 4.0) / self.box_length**2)

    def rebuild(self, contacts: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Wrap positions and rebuild the list; history from the current list or ``contacts``."""
        box = self.box_length
        shift = self.strain * box
        wrap_positions(self.pos, box, shift)
        start, nbr, kx, ky = build_list(self.pos, self.diam, box, shift, self.sc[K.SC_SKIN])
        if contacts is None and hasattr(self, "start"):
            from jamshear.engine.neighbours import carry_history

            delta, inc = carry_history(self.start, self.nbr_j, self.delta, self.inc, start, nbr)
        elif contacts is not None:
            pairs = np.asarray(contacts[0], dtype=np.int64).reshape(-1, 2)
            vals = np.asarray(contacts[1], dtype=np.float64).reshape(-1)
            delta, inc = seed_history(start, nbr, pairs, vals)
        else:
            delta = np.zeros(nbr.shape[0])
            inc = np.zeros(nbr.shape[0], dtype=np.uint8)
        self.start, self.nbr_j, self.kx, self.ky, self.delta, self.inc = (
            start,
            nbr,
            kx,
            ky,
            delta,
            inc,
        )
        self.disp = np.zeros((self.n, 2))
        self.sc[K.SC_TV] = 0.0
        self.rebuilds += 1

    def set_mu(self, mu: float) -> None:
        """Change the friction coefficient (keeps the tangential history)."""
        self.params = self.params.replace(mu=float(mu))

    def reset_history(self) -> None:
        self.delta[:] = 0.0

    def rescale(self, factor: float) -> None:
        """Scale the box and all positions by ``factor`` (Eqs. 12-13), then rebuild."""
        self.pos *= factor
        self.sc[K.SC_BOX] *= factor
        self.rebuild()

    # ------------------------------------------------------------------ stepping
    def advance(
        self,
        nsteps: int,
        shear: Oscillation | None = None,
        T_th: float = 0.0,
        relax_min_steps: int = 0,
        out: np.ndarray | None = None,
        want_energy: bool = False,
    ) -> tuple[int, bool, np.ndarray]:
        """Run up to ``nsteps`` steps in one kernel call.

        Returns (steps done, relaxed flag, per-step observables (steps, 8)).
        Raises :class:`BlowUpError` naming the step and particle on a blow-up.
        """
        if nsteps <= 0:
            return 0, False, np.zeros((0, K.OUT_SIZE))
        if out is None or out.shape[0] < nsteps:
            out = np.empty((nsteps, K.OUT_SIZE))
        status = np.zeros(K.ST_SIZE, dtype=np.int64)
        if shear is not None:
            on, g_base, g0, w, s0 = True, shear.gamma_base, shear.gamma0, shear.omega, shear.step0
            if g_base is None or s0 is None:
                raise JamshearError("Oscillation.step0 and gamma_base must be set (use run())")
        else:
            on, g_base, g0, w, s0 = False, 0.0, 0.0, 0.0, 0
        particles, verlet, law, stepping = self.kernel_bundles()
        if stepping.fastmath:  # saved states say that their numbers depend on the CPU
            self.attrs["kernel_fastmath"] = 1
        drive = K.Drive(on, float(g_base), float(g0), float(w), int(s0))
        control = K.Control(
            self.step, int(nsteps), int(relax_min_steps), float(T_th), bool(want_energy)
        )
        with deferred_sigint():  # Ctrl-C inside numba's dispatcher would crash the process
            res = K.advance(particles, verlet, self.sc, law, stepping, drive, control, out, status)
        self.start, self.nbr_j, self.kx, self.ky, self.delta, self.inc = res
        done = int(status[K.ST_STEPS])
        self.step += done
        # time is a function of the step alone, so that however a run is cut into
        # calls (restarts, sampling) the same step gives bit-identical times
        self.time = self._time0 + (self.step - self._step0) * self.dt
        self.rebuilds += int(status[K.ST_REBUILDS])
        self.slide_gain += int(status[K.ST_SLIDE_GAIN])
        if status[K.ST_ERROR]:
            p = int(status[K.ST_ERR_PARTICLE])
            raise BlowUpError(
                f"numerical blow-up at step {int(status[K.ST_ERR_STEP])}: particle {p} moved "
                f"farther than {self.max_step_displacement} of its diameter in one step or its "
                f"velocity is not finite (v = {self.vel[p].tolist()}); reduce dt or check the input"
            )
        return done, bool(status[K.ST_RELAXED]), out[:done]

    def run(
        self,
        nsteps: int,
        shear: Oscillation | None = None,
        record: bool = True,
    ) -> dict[str, np.ndarray]:
        """Advance ``nsteps`` steps; return per-step observables (at t_n) if ``record``.

        ``shear`` without step0/gamma_base starts the oscillation now from the current strain.
        """
        if shear is not None and (shear.step0 is None or shear.gamma_base is None):
            shear = Oscillation(shear.gamma0, shear.omega, self.step, self.strain)
        out = np.empty((max(nsteps, 0), K.OUT_SIZE))
        step0 = self.step
        self.advance(nsteps, shear=shear, out=out, want_energy=record)
        if not record:
            return {}
        trace = {name: out[:, c].copy() for c, name in enumerate(OUT_COLUMNS)}
        trace["sigma"] = trace["sigma_contact"] + trace["sigma_kinetic"]
        trace["step"] = np.arange(step0, step0 + nsteps, dtype=np.int64)
        return trace

    def relax(self, T_th: float, min_steps: int, max_steps: int) -> tuple[int, bool, float]:
        """Run at least ``min_steps`` steps, then until T < T_th (at most ``max_steps``).

        Returns (steps taken, whether T < T_th was reached, final T).
        """
        chunk = chunk_steps(self.n)
        done = 0
        temp = float("nan")
        out = np.empty((chunk, K.OUT_SIZE))
        while done < max_steps:
            want = min(chunk, max_steps - done)
            k, relaxed, o = self.advance(
                want, T_th=T_th, relax_min_steps=max(min_steps - done, 1), out=out
            )
            done += k
            if k:
                temp = float(o[k - 1, K.OUT_T])
            if relaxed:
                return done, True, temp
        return done, False, temp

    # ------------------------------------------------------------------ observables
    def coordination(self) -> tuple[float, float, int]:
        """(Z with rattlers removed, raw Z, number of rattlers) from the last force evaluation."""
        zmin = 2 if self.params.mu > 0 else 3
        z, zraw, nr = K.coordination(self.n, self.start, self.nbr_j, self.inc, zmin)
        return float(z), float(zraw), int(nr)

    def observables(self) -> dict[str, float]:
        """Observables at the current step, from one probe step on a copy (state untouched)."""
        probe = Simulation(
            self.to_state(),
            skin=self.sc[K.SC_SKIN],
            velocity_mode=self.velocity_mode,
            max_step_displacement=self.max_step_displacement,
        )
        trace = probe.run(1)
        z, zraw, nr = probe.coordination()
        res = {k: float(v[0]) for k, v in trace.items() if k != "step"}
        res.update(Z=z, Z_raw=zraw, n_rattlers=float(nr), phi=self.phi, strain=self.strain)
        res["E_total"] = res["U"] + res["KE"] + res["KE_rot"]
        return res

    def to_state(self) -> State:
        """A State snapshot (copies), including the neighbour list for exact restarts."""
        attrs = dict(self.attrs)
        attrs["n_slide_gain"] = self.slide_gain
        nb = Neighbours(
            pairs=pairs_from_csr(self.start, self.nbr_j),
            image=np.stack([self.kx, self.ky], axis=1).astype(np.int64),
            tangential_displacement=self.delta.copy(),
            in_contact=self.inc.copy(),
            displacement=self.disp.copy(),
            strain_since_build=float(self.sc[K.SC_TV]),
            skin=float(self.sc[K.SC_SKIN]),
        )
        return State(
            position=self.pos.copy(),
            velocity=self.vel.copy(),
            angular_velocity=self.angvel.copy(),
            diameter=self.diam.copy(),
            mass=self.mass.copy(),
            box_length=self.box_length,
            params=self.params,
            dt=self.dt,
            strain=self.strain,
            time=self.time,
            step=self.step,
            seed=self.seed,
            force_prev=self.fprev.copy(),
            torque_prev=self.tprev.copy(),
            neighbours=nb,
            attrs=attrs,
        )


def chunk_steps(n: int) -> int:
    """Steps per kernel call: about 1e8 / N (a second or two), for progress and signals."""
    return int(min(max(2e7 // max(n, 1), 200), 100_000))
