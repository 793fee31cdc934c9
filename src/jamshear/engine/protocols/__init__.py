"""Protocols of the paper (Sec. II): prepare -> compress -> shear, plus a plain run.

* :func:`prepare` places N bidisperse disks at random (from an integer seed) at
  phi_init and relaxes them until T < T_th.
* :func:`compress` raises phi in steps of dphi with the affine rescale of Eqs. 12-13,
  relaxing after every step (at least ``relax_min_steps`` steps so that the forces
  created by the rescale act, then until T < T_th), logging phi, P, Z, the steps
  taken and the final T, and saving the state at each requested phi.
* :func:`shear` applies gamma(t) = gamma0 (1 - cos wt) for a number of periods,
  records sampled time series, G and G'' per period, and writes restart files so a
  killed run resumes bit-identically.
* :func:`run_steps` advances a state by a fixed number of steps.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import signal
from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np

from jamshear.engine import integrator as K
from jamshear.engine import io
from jamshear.engine.moduli import moduli_per_period, period_bounds, steps_for_periods
from jamshear.engine.params import ContactParams, check_mu, check_n, check_phi, check_positive
from jamshear.engine.simulation import Oscillation, Simulation, _chunk_steps
from jamshear.engine.state import State, bidisperse_diameters, box_length_for, disk_mass
from jamshear.errors import JamshearError, Preempted
from jamshear.naming import canon
from jamshear.progress import Progress, log
from jamshear.provenance import atomic_path, provenance

DEFAULT_RELAX_MIN_STEPS = 100
DEFAULT_RELAX_MAX_STEPS = 2_000_000


class _StopFlag:
    requested = False


STOP = _StopFlag()


def install_sigterm_handler() -> None:
    """On SIGTERM set a flag; the shear loop writes a restart and stops at the next chunk."""

    def _handler(signum: int, frame: object) -> None:  # noqa: ARG001
        STOP.requested = True

    signal.signal(signal.SIGTERM, _handler)


# ---------------------------------------------------------------------------- prepare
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
    the first N/2 disks have diameter 1, the rest 1/1.4.
    """
    check_n(n)
    check_phi(phi_init, "phi")
    check_positive(T_th, "T-th")
    if not isinstance(seed, int) or seed < 0:
        raise JamshearError(f"--seed {seed!r} is not allowed: must be an integer >= 0")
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
        raise JamshearError(
            f"prepare: T = {temp:.3g} still above --T-th {T_th:g} after {steps} steps; "
            "raise the step limit or T_th"
        )
    out = sim.to_state()
    info = {"relax_steps": float(steps), "T_final": temp}
    return out, info


def _relax_with_progress(
    sim: Simulation, T_th: float, min_steps: int, max_steps: int, label: str, quiet: bool
) -> tuple[int, bool, float]:
    prog = Progress(label, max_steps, quiet=quiet)
    done = 0
    temp = float("nan")
    chunk = _chunk_steps(sim.n) * 10
    while done < max_steps:
        want = min(chunk, max_steps - done)
        k, ok, temp = sim.relax(T_th, max(min_steps - done, 1), want)
        done += k
        prog.update(done, f"T={temp:.3g} (target {T_th:g})")
        if ok:
            return done, True, temp
    return done, False, temp


# ---------------------------------------------------------------------------- compress
def compression_grid(phi_init: float, phi_stop: float, dphi: float) -> list[float]:
    """phi_init + k dphi for k = 1.. up to phi_stop, rounded to 10 significant digits."""
    check_positive(dphi, "dphi")
    k_max = int(math.floor((phi_stop - phi_init) / dphi + 1e-6))
    return [float(canon(phi_init + k * dphi)) for k in range(1, k_max + 1)]


def parse_save_range(spec: str) -> list[float]:
    """'START:STOP:STEP' -> the list START, START+STEP, ... <= STOP (canonical floats)."""
    try:
        a, b, c = (float(x) for x in spec.split(":"))
    except ValueError:
        raise JamshearError(
            f"--save-range {spec!r} is not allowed: expected START:STOP:STEP, e.g. 0.83:0.88:0.001"
        ) from None
    if not (c > 0 and b >= a):
        raise JamshearError(
            f"--save-range {spec!r} is not allowed: need STEP > 0 and STOP >= START"
        )
    k = int(math.floor((b - a) / c + 1e-6))
    return [float(canon(a + i * c)) for i in range(k + 1)]


def compress(
    state: State,
    out: str | os.PathLike[str],
    mu: float,
    phi_stop: float,
    dphi: float,
    T_th: float = 1e-8,
    save_phis: Sequence[float] = (),
    relax_min_steps: int = DEFAULT_RELAX_MIN_STEPS,
    max_relax_steps: int = DEFAULT_RELAX_MAX_STEPS,
    attrs: dict | None = None,
    quiet: bool = False,
) -> dict[str, np.ndarray]:
    """Compress ``state`` to ``phi_stop`` in steps of ``dphi`` at friction ``mu``.

    The initial state is first re-relaxed at its own phi with the new mu (its
    tangential history reset), so every mu starts from the same configuration.
    Writes the compression file ``out`` (states at ``save_phis``, and the log).
    """
    check_mu(mu)
    check_phi(phi_stop, "phi-stop")
    check_positive(T_th, "T-th")
    phi0 = float(canon(state.phi))
    if phi_stop <= phi0:
        raise JamshearError(
            f"--phi-stop {phi_stop!r} is not allowed: must exceed the input's phi = {phi0}"
        )
    grid = compression_grid(phi0, phi_stop, dphi)
    if not grid:
        raise JamshearError(f"--dphi {dphi!r} is larger than phi-stop - phi = {phi_stop - phi0:g}")
    grid_set = {canon(p): p for p in grid}
    wanted: dict[str, float] = {}
    for p in save_phis:
        key = canon(p)
        if key not in grid_set:
            raise JamshearError(
                f"save phi {p!r} is not on the compression grid {phi0} + k * {dphi:g} "
                f"(up to {grid[-1]}): choose phi values on that grid"
            )
        wanted[key] = grid_set[key]
    sim = Simulation(state)
    sim.set_mu(mu)
    sim.reset_history()
    cols: dict[str, list[float]] = {c: [] for c in io.COMPRESSION_LOG_COLUMNS}
    root = {
        **(attrs or {}),
        **{k: v for k, v in sim.params.as_dict().items()},
        "seed": int(state.seed),
        "n": int(state.n),
        "dphi": float(dphi),
        "T_th": float(T_th),
        "phi_init": phi0,
        "phi_stop": float(phi_stop),
        "relax_min_steps": int(relax_min_steps),
    }
    prog = Progress(f"compress mu={canon(mu)}", len(grid), quiet=quiet)
    unrelaxed = 0
    with io.CompressionWriter(out, root) as writer:
        steps, ok, temp = sim.relax(T_th, relax_min_steps, max_relax_steps)
        phi_old = phi0
        for k, phi in enumerate(grid):
            sim.rescale(math.sqrt(phi_old / phi))
            phi_old = phi
            steps, ok, temp = sim.relax(T_th, relax_min_steps, max_relax_steps)
            if not ok:
                unrelaxed += 1
            obs = sim.observables()  # P at the relaxed state (probe step on a copy)
            z, zraw, _ = sim.coordination()
            cols["phi"].append(phi)
            cols["pressure"].append(obs["pressure"])
            cols["Z"].append(z if z > 0 else float("nan"))
            cols["Z_raw"].append(zraw)
            cols["relax_steps"].append(steps)
            cols["T_final"].append(temp)
            cols["n_contacts"].append(int(sim.inc.sum()))
            if canon(phi) in wanted:
                st = sim.to_state()
                writer.add_state(phi, st)
            prog.update(
                k + 1, f"phi={phi}, P={obs['pressure']:.3g}, Z={z:.3f}, relax {steps} steps"
            )
        log_cols = {
            c: np.asarray(v, dtype=np.int64 if c in ("relax_steps", "n_contacts") else np.float64)
            for c, v in cols.items()
        }
        writer.set_log(log_cols)
    prog.finish(len(grid), f"{unrelaxed} steps hit the relaxation limit")
    if unrelaxed:
        log(f"warning: {unrelaxed} compression steps did not reach T < {T_th:g}", quiet)
    return log_cols


# ---------------------------------------------------------------------------- shear
def sample_steps(n_total: int, omega: float, dt: float, samples_per_period: int) -> np.ndarray:
    """Shear steps at which the time series is sampled (k T / samples_per_period)."""
    spp = 2.0 * math.pi / (omega * dt)
    k_max = int(math.floor(n_total * samples_per_period / spp - 1e-9)) + 1
    steps = np.unique(np.floor(np.arange(k_max) * spp / samples_per_period + 1e-9).astype(np.int64))
    return steps[steps < n_total]


def _fingerprint(state: State, args: dict) -> str:
    h = hashlib.sha256()
    for arr in (state.position, state.velocity, state.angular_velocity, state.diameter):
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update(json.dumps(args, sort_keys=True).encode())
    return h.hexdigest()


def restart_paths(out: str | os.PathLike[str]) -> tuple[Path, Path]:
    """(latest, previous) restart files next to the output."""
    out = Path(out)
    return out.with_name(out.name + ".restart.h5"), out.with_name(out.name + ".restart.prev.h5")


def _checksum(f: h5py.File) -> str:
    h = hashlib.sha256()

    def visit(name: str, obj: h5py.Group | h5py.Dataset) -> None:
        h.update(name.encode())
        if isinstance(obj, h5py.Dataset):
            h.update(f"{obj.dtype.str}{obj.shape}".encode())
            h.update(np.ascontiguousarray(obj[()]).tobytes())
        for key in sorted(obj.attrs):  # group/dataset attributes (e.g. /state step, box)
            h.update(key.encode())
            h.update(repr(obj.attrs[key]).encode())

    f.visititems(visit)
    for key in sorted(f.attrs):
        if key != "checksum":
            h.update(key.encode())
            h.update(repr(f.attrs[key]).encode())
    return h.hexdigest()


def _write_restart(
    path: Path,
    prev: Path,
    sim: Simulation,
    done: int,
    fp: str,
    sigma: np.ndarray,
    samples: dict[str, list[float]],
) -> None:
    if path.exists():
        os.replace(path, prev)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["schema"] = "jamshear.restart"
            f.attrs["schema_version"] = 1
            f.attrs["fingerprint"] = fp
            f.attrs["steps_done"] = np.int64(done)
            f.attrs["n_slide_gain"] = np.int64(sim.slide_gain)
            io.write_state_group(f.create_group("state"), sim.to_state())
            f.create_dataset("series/sigma", data=sigma[:done])
            for k, v in samples.items():
                f.create_dataset(f"samples/{k}", data=np.asarray(v, dtype=np.float64))
            f.attrs["checksum"] = _checksum(f)


def _read_restart(path: Path, fp: str, quiet: bool) -> tuple | None:
    """(state, steps_done, sigma, samples) from a valid restart, else None (with a warning).

    Warnings are printed even when ``quiet``: a restart file is never dropped silently.
    """
    if not path.exists():
        return None
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("schema") != "jamshear.restart":
                raise ValueError("not a jamshear restart file")
            if f.attrs.get("checksum") != _checksum(f):
                raise ValueError("checksum mismatch (corrupt or truncated)")
            if f.attrs.get("fingerprint") != fp:
                log(
                    f"warning: {path} belongs to a different run (arguments or input differ); "
                    "ignoring it",
                )
                return None
            done = int(f.attrs["steps_done"])
            sigma = f["series/sigma"][()]
            samples = {k: list(f[f"samples/{k}"][()]) for k in f["samples"]}
        state = io.load_state(path, group="/state")
        if sigma.shape[0] != done:
            raise ValueError("series length does not match steps_done")
        return state, done, sigma, samples
    except Exception as exc:  # noqa: BLE001 - any failure means: do not use this file
        log(f"warning: ignoring restart file {path}: {exc}")
        return None


SAMPLE_KEYS = ("step", "gamma", "sigma", "sigma_contact", "sigma_kinetic", "pressure", "Z", "T")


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

    ``T_start``: relax further (T < T_start) before shearing, for a quieter start.
    ``restart_every``: write ``<out>.restart.h5`` every that many steps (and on SIGTERM);
    a rerun with the same arguments resumes from it. Returns the measured moduli.
    """
    check_positive(gamma0, "gamma0")
    check_positive(omega, "omega")
    if not isinstance(periods, int) or periods < 1:
        raise JamshearError(f"--periods {periods!r} is not allowed: must be an integer >= 1")
    measure_period = periods if measure_period is None else measure_period
    if not (1 <= measure_period <= periods):
        raise JamshearError(
            f"--measure-period {measure_period!r} is not allowed: must be in 1..{periods}"
        )
    if samples_per_period < 4:
        raise JamshearError(f"--samples-per-period {samples_per_period!r} is not allowed: >= 4")
    if T_start is not None:
        check_positive(T_start, "T-start")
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
    fp = _fingerprint(state, args)
    rpath, rprev = restart_paths(out)
    resumed, used = None, rpath
    for used in (rpath, rprev):
        resumed = _read_restart(used, fp, quiet)
        if resumed is not None:
            break
    if resumed is not None:
        rstate, done, sig_done, samples = resumed
        sim = Simulation(rstate)
        sigma = np.empty(n_total)
        sigma[:done] = sig_done
        osc = Oscillation(
            gamma0, omega, int(rstate.attrs["shear_step0"]), float(rstate.attrs["shear_gamma_base"])
        )
        relax_steps = int(rstate.attrs["relax_steps_before_shear"])
        T_at_start = float(rstate.attrs["T_at_start"])
        log(f"shear: resuming from {used.name} at step {done}/{n_total}", quiet)
    else:
        sim = Simulation(state)
        relax_steps = 0
        T_at_start = float("nan")
        if T_start is not None:
            relax_steps, ok, T_at_start = sim.relax(T_start, 1, T_start_max_steps)
            if not ok:
                log(
                    f"warning: T = {T_at_start:.3g} still above --T-start {T_start:g} after "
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
        done = 0
        sigma = np.empty(n_total)
        samples = {k: [] for k in SAMPLE_KEYS}
    samp = sample_steps(n_total, omega, dt, samples_per_period)
    chunk_max = _chunk_steps(sim.n)
    prog = Progress(f"shear gamma0={canon(gamma0)} omega={canon(omega)}", n_total, quiet=quiet)
    prog.start_at(done)
    next_restart = ((done // restart_every) + 1) * restart_every if restart_every else None
    out_buf = np.empty((chunk_max + 1, K.OUT_SIZE))
    si = int(np.searchsorted(samp, done))
    while done < n_total:
        stop_at = min(n_total, done + chunk_max)
        if si < samp.size:
            stop_at = min(stop_at, int(samp[si]) + 1)
        if next_restart is not None:
            stop_at = min(stop_at, next_restart)
        k, _, o = sim.advance(stop_at - done, shear=osc, out=out_buf)
        sigma[done : done + k] = o[:k, K.OUT_SIGMA_C] + o[:k, K.OUT_SIGMA_K]
        done += k
        if si < samp.size and done == int(samp[si]) + 1:
            last = o[k - 1]
            z, _, _ = sim.coordination()
            n_s = done - 1
            samples["step"].append(float(n_s))
            samples["gamma"].append(
                float(K.strain_at(osc.step0 + n_s, 0.0, gamma0, omega, osc.step0, dt))
            )
            samples["sigma"].append(float(last[K.OUT_SIGMA_C] + last[K.OUT_SIGMA_K]))
            samples["sigma_contact"].append(float(last[K.OUT_SIGMA_C]))
            samples["sigma_kinetic"].append(float(last[K.OUT_SIGMA_K]))
            samples["pressure"].append(float(last[K.OUT_PRESSURE]))
            samples["Z"].append(z if z > 0 else float("nan"))
            samples["T"].append(float(last[K.OUT_T]))
            si += 1
        if next_restart is not None and done >= next_restart and done < n_total:
            _write_restart(rpath, rprev, sim, done, fp, sigma, samples)
            next_restart += restart_every
        if STOP.requested:
            _write_restart(rpath, rprev, sim, done, fp, sigma, samples)
            raise Preempted(
                f"shear: SIGTERM received at step {done}/{n_total}; restart written to {rpath}"
            )
        prog.update(done)
    prog.finish(done, f"{sim.rebuilds} list rebuilds")
    mod = moduli_per_period(sigma, gamma0, omega, dt)
    if mod["period"].size < periods:
        raise JamshearError("internal error: fewer complete periods than requested")
    p = measure_period - 1
    bounds = period_bounds(n_total, omega, dt)[p]
    sstep = np.asarray(samples["step"])
    in_p = (sstep >= bounds[0]) & (sstep < bounds[1])
    zs = np.asarray(samples["Z"])[in_p]
    res = {
        "G_storage": float(mod["G_storage"][p]),
        "G_loss": float(mod["G_loss"][p]),
        "G_storage_noise": float(mod["G_storage_noise"][p]),
        "G_loss_noise": float(mod["G_loss_noise"][p]),
        "pressure": float(np.mean(np.asarray(samples["pressure"])[in_p])),
        "Z": float(np.nanmean(zs)) if np.any(np.isfinite(zs)) else float("nan"),
    }
    final = sim.to_state()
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
        "T_at_start": T_at_start,
        "T_start_max_steps": int(T_start_max_steps),
        "relax_steps_before_shear": int(relax_steps),
        "n_steps": int(n_total),
        "steps_per_period": 2.0 * math.pi / (omega * dt),
        **{k: v for k, v in state.params.as_dict().items()},
        **res,
        "n_slide_gain": int(sim.slide_gain),
        "source": str((attrs or {}).get("source", "")),
    }
    ts = {
        "time": np.asarray(samples["step"]) * dt,
        "gamma": np.asarray(samples["gamma"]),
        "sigma": np.asarray(samples["sigma"]),
        "sigma_contact": np.asarray(samples["sigma_contact"]),
        "sigma_kinetic": np.asarray(samples["sigma_kinetic"]),
        "pressure": np.asarray(samples["pressure"]),
        "Z": np.asarray(samples["Z"]),
        "T": np.asarray(samples["T"]),
    }
    for k, v in provenance().items():
        run_attrs.setdefault(k, v)
    io.write_run(out, attrs=run_attrs, timeseries=ts, moduli=mod, final_state=final)
    for pth in (rpath, rprev):
        if pth.exists():
            pth.unlink()
    return res


# ---------------------------------------------------------------------------- run
def run_steps(
    state: State,
    steps: int,
    gamma0: float | None = None,
    omega: float | None = None,
    quiet: bool = False,
) -> State:
    """Advance ``state`` by ``steps`` steps, with an oscillatory strain if gamma0 and omega."""
    if not isinstance(steps, int) or steps < 1:
        raise JamshearError(f"--steps {steps!r} is not allowed: must be an integer >= 1")
    if (gamma0 is None) != (omega is None):
        raise JamshearError("--gamma0 and --omega go together: give both or neither")
    sim = Simulation(state)
    osc = Oscillation(gamma0, omega, sim.step, sim.strain) if gamma0 is not None else None
    prog = Progress("run", steps, quiet=quiet)
    chunk = _chunk_steps(sim.n)
    done = 0
    while done < steps:
        k, _, _ = sim.advance(min(chunk, steps - done), shear=osc)
        done += k
        prog.update(done)
    prog.finish(done)
    return sim.to_state()
