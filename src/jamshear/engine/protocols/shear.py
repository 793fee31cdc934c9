"""Oscillatory shear (Sec. II of the paper) and a plain run.

* :func:`shear` applies gamma(t) = gamma0 (1 - cos wt) for a number of periods, records
  sampled time series, G' and G'' per period, and writes restart files
  (:mod:`.restart`) so a killed run resumes bit-identically.
* :func:`run_steps` advances a state by a fixed number of steps.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from jamshear.engine import integrator as K
from jamshear.engine import io
from jamshear.engine.moduli import (
    default_measure_period,
    moduli_per_period,
    period_bounds,
    run_moduli,
    steps_for_periods,
)
from jamshear.engine.params import ParameterError, check_positive
from jamshear.engine.protocols.restart import (
    STOP,
    read_restart,
    restart_paths,
    run_fingerprint,
    write_restart,
)
from jamshear.engine.simulation import Oscillation, Simulation, chunk_steps
from jamshear.engine.startup import since_process_start
from jamshear.engine.state import State
from jamshear.errors import JamshearError, Preempted
from jamshear.naming import canon
from jamshear.progress import Progress, log
from jamshear.provenance import provenance


def sample_steps(n_total: int, omega: float, dt: float, samples_per_period: int) -> np.ndarray:
    """Shear steps at which the time series is sampled (k T / samples_per_period)."""
    spp = 2.0 * math.pi / (omega * dt)
    k_max = int(math.floor(n_total * samples_per_period / spp - 1e-9)) + 1
    steps = np.unique(np.floor(np.arange(k_max) * spp / samples_per_period + 1e-9).astype(np.int64))
    return steps[steps < n_total]


SAMPLE_KEYS = ("step", "gamma", "sigma", "sigma_contact", "sigma_kinetic", "pressure", "Z", "T")


@dataclass
class _Run:
    """A shear run in progress: the simulation, its strain, the steps done, the stress
    of every step so far and the sampled series (what a restart file holds)."""

    sim: Simulation
    osc: Oscillation
    done: int
    sigma: np.ndarray
    samples: dict[str, list[float]]
    relax_steps: int
    T_at_start: float
    startup_s: float


def _check_args(
    gamma0: float, omega: float, periods: int, measure_period: int | None, samples_per_period: int,
    T_start: float | None,
) -> int:  # fmt: skip
    """Validate the run's arguments (one ParameterError naming the first bad one); returns
    the first measured period."""
    check_positive(gamma0, "gamma0")
    check_positive(omega, "omega")
    if not isinstance(periods, int) or periods < 1:
        raise ParameterError("periods", periods, "must be an integer >= 1")
    if measure_period is None:
        measure_period = default_measure_period(periods)
    if not (1 <= measure_period <= periods):
        raise ParameterError("measure_period", measure_period, f"must be in 1..periods={periods}")
    if samples_per_period < 4:
        raise ParameterError("samples_per_period", samples_per_period, "must be >= 4")
    if T_start is not None:
        check_positive(T_start, "T_start")
    return measure_period


def _resume(state: State, out, fp: str, n_total: int, gamma0: float, omega: float, quiet: bool):
    """The run resumed from its restart file (the newer of the two whose fingerprint
    matches), or None where there is none."""
    rpath, rprev = restart_paths(out)
    for used in (rpath, rprev):
        resumed = read_restart(used, fp, quiet)
        if resumed is not None:
            break
    else:
        return None
    rstate, done, sig_done, samples = resumed
    sim = Simulation(rstate)
    sim.load_kernels()
    startup_s = since_process_start()
    sigma = np.empty(n_total)
    sigma[:done] = sig_done
    a = rstate.attrs
    osc = Oscillation(gamma0, omega, int(a["shear_step0"]), float(a["shear_gamma_base"]))
    log(f"shear: resuming from {used.name} at step {done}/{n_total}", quiet)
    return _Run(
        sim, osc, done, sigma, samples, int(a["relax_steps_before_shear"]),
        float(a["T_at_start"]), startup_s,
    )  # fmt: skip


def _start(
    state: State, n_total: int, gamma0: float, omega: float, T_start: float | None,
    T_start_max_steps: int, quiet: bool,
) -> _Run:  # fmt: skip
    """A fresh run: relax to T < T_start first where asked, then start the strain."""
    sim = Simulation(state)
    sim.load_kernels()
    startup_s = since_process_start()  # process start -> ready for the first step
    relax_steps = 0
    T_at_start = float("nan")
    if T_start is not None:
        relax_steps, ok, T_at_start = sim.relax(T_start, 1, T_start_max_steps)
        if not ok:
            log(
                f"warning: T = {T_at_start:.3g} still above T_start = {T_start:g} after "
                f"{relax_steps} steps; shearing anyway",
                quiet,
            )
    osc = Oscillation(gamma0, omega, sim.step, sim.strain)
    sim.slide_gain = 0  # count the paper-rule trap during the shear only
    sim.attrs.update(
        shear_step0=osc.step0,
        shear_gamma_base=osc.gamma_base,
        relax_steps_before_shear=relax_steps,
        T_at_start=T_at_start,
    )
    samples: dict[str, list[float]] = {k: [] for k in SAMPLE_KEYS}
    return _Run(sim, osc, 0, np.empty(n_total), samples, relax_steps, T_at_start, startup_s)


def _sample(run: _Run, last: np.ndarray, gamma0: float, omega: float, dt: float) -> None:
    """Record the sample of the step just done (``last``: its output row)."""
    z, _, _ = run.sim.coordination()
    n_s = run.done - 1
    osc = run.osc
    s = run.samples
    s["step"].append(float(n_s))
    s["gamma"].append(float(K.strain_at(osc.step0 + n_s, 0.0, gamma0, omega, osc.step0, dt)))
    s["sigma"].append(float(last[K.OUT_SIGMA_C] + last[K.OUT_SIGMA_K]))
    s["sigma_contact"].append(float(last[K.OUT_SIGMA_C]))
    s["sigma_kinetic"].append(float(last[K.OUT_SIGMA_K]))
    s["pressure"].append(float(last[K.OUT_PRESSURE]))
    s["Z"].append(z if z > 0 else float("nan"))
    s["T"].append(float(last[K.OUT_T]))


def _advance(
    run: _Run, out, fp: str, n_total: int, gamma0: float, omega: float,
    samples_per_period: int, restart_every: int | None, quiet: bool,
) -> None:  # fmt: skip
    """Step the run to its end in chunks that stop at every sample step and restart
    point; writes a restart file every ``restart_every`` steps and on SIGTERM (then
    raises Preempted)."""
    sim, dt = run.sim, run.sim.dt
    rpath, rprev = restart_paths(out)
    samp = sample_steps(n_total, omega, dt, samples_per_period)
    chunk_max = chunk_steps(sim.n)
    prog = Progress(f"shear gamma0={canon(gamma0)} omega={canon(omega)}", n_total, quiet=quiet)
    prog.start_at(run.done)
    next_restart = ((run.done // restart_every) + 1) * restart_every if restart_every else None
    out_buf = np.empty((chunk_max + 1, K.OUT_SIZE))
    si = int(np.searchsorted(samp, run.done))
    while run.done < n_total:
        stop_at = min(n_total, run.done + chunk_max)
        if si < samp.size:
            stop_at = min(stop_at, int(samp[si]) + 1)
        if next_restart is not None:
            stop_at = min(stop_at, next_restart)
        k, _, o = sim.advance(stop_at - run.done, shear=run.osc, out=out_buf)
        run.sigma[run.done : run.done + k] = o[:k, K.OUT_SIGMA_C] + o[:k, K.OUT_SIGMA_K]
        run.done += k
        if si < samp.size and run.done == int(samp[si]) + 1:
            _sample(run, o[k - 1], gamma0, omega, dt)
            si += 1
        if next_restart is not None and run.done >= next_restart and run.done < n_total:
            write_restart(rpath, rprev, sim, run.done, fp, run.sigma, run.samples)
            next_restart += restart_every
        if STOP.requested:
            write_restart(rpath, rprev, sim, run.done, fp, run.sigma, run.samples)
            raise Preempted(
                f"shear: SIGTERM received at step {run.done}/{n_total}; restart written to {rpath}"
            )
        prog.update(run.done)
    prog.finish(run.done, f"{sim.rebuilds} list rebuilds")


def _measured(run: _Run, n_total: int, gamma0: float, omega: float, periods: int,
              measure_period: int) -> tuple[dict[str, np.ndarray], dict[str, float]]:  # fmt: skip
    """The moduli per period and the run's measured numbers (means over the measured
    periods)."""
    dt = run.sim.dt
    mod = moduli_per_period(run.sigma, gamma0, omega, dt)
    if mod["period"].size < periods:
        raise JamshearError("internal error: fewer complete periods than requested")
    pb = period_bounds(n_total, omega, dt)
    sstep = np.asarray(run.samples["step"])
    in_p = (sstep >= pb[measure_period - 1][0]) & (sstep < pb[-1][1])  # measured periods
    zs = np.asarray(run.samples["Z"])[in_p]
    res = {
        **run_moduli(mod, measure_period),
        "pressure": float(np.mean(np.asarray(run.samples["pressure"])[in_p])),
        "Z": float(np.nanmean(zs)) if np.any(np.isfinite(zs)) else float("nan"),
        "T_at_start": float(run.T_at_start),
        "relax_steps_before_shear": int(run.relax_steps),
    }
    return mod, res


def shear(
    state: State,
    out: str | os.PathLike[str],
    gamma0: float,
    omega: float,
    periods: int = 2,
    measure_period: int | None = None,
    samples_per_period: int = 500,
    T_start: float | None = None,
    T_start_max_steps: int = 2_000_000,
    restart_every: int | None = None,
    attrs: dict | None = None,
    quiet: bool = False,
) -> dict[str, float]:
    """Oscillatory shear gamma(t) = gamma0 (1 - cos wt) from ``state``; writes the run file.

    ``measure_period``: the first measured period; G and G'' are the means over periods
    ``measure_period`` .. ``periods`` and their noise the larger of the block and the
    period-to-period estimates (:func:`jamshear.engine.moduli.run_moduli`). None = 2
    (the first period, the loading transient, is dropped), 1 for a one-period run.
    ``T_start``: relax further (T < T_start) before shearing, for a quieter start.
    ``restart_every``: write ``<out>.restart.h5`` every that many steps (and on SIGTERM);
    a rerun with the same arguments resumes from it. Returns the measured moduli
    (with the temperature the shear started at, ``T_at_start``, and the relaxation
    steps it took, ``relax_steps_before_shear``).

    The steps: validate (:func:`_check_args`), resume from a restart file or start
    afresh (:func:`_resume`, :func:`_start`), step in chunks with sampling and restarts
    (:func:`_advance`), measure (:func:`_measured`) and write the run file
    (:func:`_write`).
    """
    measure_period = _check_args(
        gamma0, omega, periods, measure_period, samples_per_period, T_start
    )
    dt = state.dt
    n_total = steps_for_periods(periods, omega, dt)
    args = dict(
        gamma0=gamma0,
        omega=omega,
        periods=periods,
        samples_per_period=samples_per_period,
        T_start=T_start,
        T_start_max_steps=T_start_max_steps,
        dt=dt,
        params=state.params.as_dict(),
        step=state.step,
    )
    fp = run_fingerprint(state, args)
    run = _resume(state, out, fp, n_total, gamma0, omega, quiet)
    if run is None:
        run = _start(state, n_total, gamma0, omega, T_start, T_start_max_steps, quiet)
    _advance(run, out, fp, n_total, gamma0, omega, samples_per_period, restart_every, quiet)
    mod, res = _measured(run, n_total, gamma0, omega, periods, measure_period)
    run_attrs = {
        **(attrs or {}),
        "phi": float(canon(state.phi)),
        "gamma0": float(gamma0),
        "omega": float(omega),
        "seed": int(state.seed),
        "n": int(state.n),
        "periods": int(periods),
        "measure_period": int(measure_period),
        "samples_per_period": int(samples_per_period),
        "dt": float(dt),
        "T_start": float(T_start) if T_start is not None else float("nan"),
        "T_start_max_steps": int(T_start_max_steps),
        "n_steps": int(n_total),
        "steps_per_period": 2.0 * math.pi / (omega * dt),
        **{k: v for k, v in state.params.as_dict().items()},
        **res,
        "n_slide_gain": int(run.sim.slide_gain),
        "startup_s": round(float(run.startup_s), 3),
        "source": str((attrs or {}).get("source", "")),
    }
    _write(out, run, run_attrs, mod)
    return res


def _write(out, run: _Run, run_attrs: dict, mod: dict[str, np.ndarray]) -> None:
    """The run file (atomic) with provenance, then the restart files removed."""
    s, dt = run.samples, run.sim.dt
    ts = {"time": np.asarray(s["step"]) * dt}
    ts.update({k: np.asarray(s[k]) for k in SAMPLE_KEYS if k != "step"})
    for k, v in provenance().items():
        run_attrs.setdefault(k, v)
    io.write_run(out, attrs=run_attrs, timeseries=ts, moduli=mod, final_state=run.sim.to_state())
    for pth in restart_paths(out):
        if pth.exists():
            pth.unlink()


def run_steps(
    state: State,
    steps: int,
    gamma0: float | None = None,
    omega: float | None = None,
    quiet: bool = False,
) -> State:
    """Advance ``state`` by ``steps`` steps, with an oscillatory strain if gamma0 and omega."""
    if not isinstance(steps, int) or steps < 1:
        raise ParameterError("steps", steps, "must be an integer >= 1")
    if (gamma0 is None) != (omega is None):
        raise JamshearError(
            f"gamma0 = {gamma0!r}, omega = {omega!r}: give both (oscillatory strain) or neither"
        )
    sim = Simulation(state)
    osc = Oscillation(gamma0, omega, sim.step, sim.strain) if gamma0 is not None else None
    prog = Progress("run", steps, quiet=quiet)
    chunk = chunk_steps(sim.n)
    done = 0
    while done < steps:
        k, _, _ = sim.advance(min(chunk, steps - done), shear=osc)
        done += k
        prog.update(done)
    prog.finish(done)
    return sim.to_state()
