"""Engine subcommands: prepare, compress, shear, run, moduli, bench.

Heavy modules (numba kernels) are imported lazily inside each command.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from jamshear import __version__
from jamshear.cli.args import CONTACT_OPTIONS, as_options, check_out
from jamshear.errors import JamshearError


def cmd_prepare(a: argparse.Namespace) -> None:
    from jamshear.engine import io
    from jamshear.engine.params import ContactParams
    from jamshear.engine.protocols import RelaxationError, prepare

    out = check_out(a.out)
    try:
        with as_options("n", "seed", "dt", "T_th", *CONTACT_OPTIONS, phi_init="--phi"):
            params = ContactParams(
                a.k_n, a.k_t, a.eta_n, a.eta_t, a.mu, a.history, a.normal, a.tangential
            )
            st, info = prepare(
                a.n,
                a.phi,
                a.seed,
                params,
                dt=a.dt,
                T_th=a.T_th,
                relax_min_steps=a.relax_min_steps,
                max_steps=a.max_steps,
                quiet=a.quiet,
            )
    except RelaxationError as e:
        raise JamshearError(
            f"{e.label}: T = {e.T:.3g} still above --T-th {e.T_th:g} after {e.steps} steps; "
            "raise --max-steps or --T-th"
        ) from None
    io.save_state(
        out,
        st,
        attrs={
            "T_th": a.T_th,
            "relax_steps": int(info["relax_steps"]),
            "T_final": info["T_final"],
            "protocol": "prepare",
        },
    )


def cmd_compress(a: argparse.Namespace) -> None:
    from jamshear.engine import io
    from jamshear.engine.params import ParameterError
    from jamshear.engine.protocols import compress, parse_save_range

    out = check_out(a.out)
    save = []
    if a.save_phi:
        try:
            save += [float(x) for x in a.save_phi.split(",") if x.strip()]
        except ValueError:
            raise JamshearError(
                f"--save-phi {a.save_phi!r} is not allowed: expected comma-separated numbers"
            ) from None
    with as_options("save_range", "mu", "phi_stop", "dphi", "T_th", "fine"):
        if a.save_range:
            save += parse_save_range(a.save_range)
        fine = None
        if a.fine:
            try:
                pts = parse_save_range(a.fine)
            except ParameterError:
                raise JamshearError(
                    f"--fine {a.fine!r} is not allowed: expected START:STOP:STEP with STEP > 0 "
                    "and STOP >= START, e.g. 0.834:0.848:0.0001"
                ) from None
            fine = (pts[0], pts[-1], float(a.fine.split(":")[2]))
            save += pts
        st = io.load_state(a.inp)
        check_law(a, st)
        compress(
            st,
            out,
            a.mu,
            a.phi_stop,
            a.dphi,
            a.T_th,
            save,
            a.relax_min_steps,
            a.max_relax_steps,
            attrs={"source": str(a.inp)},
            quiet=a.quiet,
            fine=fine,
        )


def check_law(a: argparse.Namespace, state) -> None:
    """Refuse ``--normal`` / ``--tangential`` values that differ from the state's law
    (one line): a state is continued only under the contact law it was made with."""
    for opt, key in (("--normal", "normal"), ("--tangential", "tangential")):
        want = getattr(a, key, None)
        have = getattr(state.params, key)
        if want is not None and want != have:
            raise JamshearError(
                f"{opt} {want} does not match the state's {key} = {have} ({a.inp}); "
                "the contact law is set at prepare"
            )


def _load_for_run(a: argparse.Namespace):
    from jamshear.engine import io

    kind = io.file_kind(a.inp)
    if kind == "compression" and a.phi is None:
        saved = io.list_states(a.inp)
        raise JamshearError(
            f"--in {a.inp} is a compression file: give --phi (saved: "
            f"{', '.join(str(x) for x in saved[:8])}{' ...' if len(saved) > 8 else ''})"
        )
    st = io.load_state(a.inp, phi=a.phi)
    check_law(a, st)
    return st


def cmd_shear(a: argparse.Namespace) -> None:
    from jamshear.engine.protocols import install_sigterm_handler, shear
    from jamshear.naming import canon

    out = check_out(a.out)
    moduli_out = None
    if a.moduli_out is not None:  # checked before the run, not after it
        moduli_out = moduli_format(check_out(a.moduli_out), "--moduli-out")
    st = _load_for_run(a)
    if a.mu is not None and canon(a.mu) != canon(st.params.mu):
        raise JamshearError(
            f"--mu {a.mu:g} does not match the state's mu = {st.params.mu:g} "
            f"({a.inp}); friction is set at compression"
        )
    if a.seed is not None and a.seed != st.seed:
        raise JamshearError(f"--seed {a.seed} does not match the state's seed = {st.seed}")
    if a.measure_period is not None and a.measure_period > a.periods:
        raise JamshearError(
            f"--measure-period {a.measure_period} is not allowed: must be in "
            f"1..{a.periods} (--periods)"
        )
    restart_every = a.restart_every
    if restart_every is None and not a.no_restart:
        # about 10 minutes of work at ~60 ns per particle-step (docs/performance.md)
        restart_every = max(1000, int(600.0 / (60e-9 * st.n)))
    if a.no_restart:
        restart_every = None
    install_sigterm_handler()
    shear_options = ("gamma0", "omega", "periods", "measure_period", "samples_per_period")
    with as_options(*shear_options, "T_start"):
        res = shear(
            st,
            out,
            a.gamma0,
            a.omega,
            a.periods,
            a.measure_period,
            a.samples_per_period,
            a.T_start,
            T_start_max_steps=a.T_start_max_steps,
            restart_every=restart_every,
            attrs={"source": str(a.inp)},
            quiet=a.quiet,
        )
    if a.moduli_out is not None:
        write_moduli(moduli_document(out), moduli_out, "--moduli-out")
    if not a.quiet:
        print(
            f"G_storage = {res['G_storage']:.6g} +- {res['G_storage_noise']:.2g}, "
            f"G_loss = {res['G_loss']:.6g} +- {res['G_loss_noise']:.2g}",
            file=sys.stderr,
        )


def cmd_run(a: argparse.Namespace) -> None:
    from jamshear.engine import io
    from jamshear.engine.protocols import run_steps

    if (a.gamma0 is None) != (a.omega is None):
        raise JamshearError("--gamma0 and --omega go together: give both or neither")
    out = check_out(a.out)
    st = _load_for_run(a)
    with as_options("steps", "gamma0", "omega"):
        new = run_steps(st, a.steps, a.gamma0, a.omega, quiet=a.quiet)
    io.save_state(out, new, attrs={"source": str(a.inp), "protocol": "run"})


_SUMMARY_KEYS = (
    "phi",
    "mu",
    "gamma0",
    "omega",
    "seed",
    "n",
    "periods",
    "measure_period",
    "n_measured_periods",
    "G_storage",
    "G_loss",
    "G_storage_noise",
    "G_loss_noise",
    "G_storage_noise_block",
    "G_loss_noise_block",
    "G_storage_spread",
    "G_loss_spread",
    "pressure",
    "Z",
    "n_slide_gain",
)


def moduli_document(run_path: Path, period: int | None = None) -> dict:
    """The moduli summary of a run file: the run's attributes (:data:`_SUMMARY_KEYS`)
    and G, G'' with their noise for every period (or only ``period``)."""
    from jamshear.engine import io

    run = io.read_run(run_path)
    mod = run["moduli"]
    attrs = run["attrs"]
    periods = [int(p) for p in mod["period"]]
    if period is not None and period not in periods:
        raise JamshearError(
            f"--period {period} is not allowed: the run has periods 1..{len(periods)}"
        )
    rows = [
        {
            "period": p,
            **{
                k: float(mod[k][i])
                for k in ("G_storage", "G_loss", "G_storage_noise", "G_loss_noise")
            },
        }
        for i, p in enumerate(periods)
        if period is None or p == period
    ]
    summary = {k: attrs[k] for k in _SUMMARY_KEYS if k in attrs}
    return {"run": str(run_path), **summary, "periods": rows}


def moduli_format(out: Path, option: str) -> Path:
    """``out`` if it names a moduli format (.json, .csv), else the one-line error."""
    if out.suffix not in (".json", ".csv"):
        raise JamshearError(f"{option} {out}: unknown format, use .json or .csv")
    return out


def write_moduli(doc: dict, out: Path, option: str = "--out") -> None:
    """Write a :func:`moduli_document` atomically as .json or .csv (by suffix)."""
    from jamshear.provenance import atomic_path

    moduli_format(out, option)
    with atomic_path(out) as tmp:
        if out.suffix == ".csv":
            cols = ["period", "G_storage", "G_storage_noise", "G_loss", "G_loss_noise"]
            rows = doc["periods"]
            lines = [",".join(cols)] + [",".join(repr(r[c]) for c in cols) for r in rows]
            tmp.write_text("\n".join(lines) + "\n")
        else:
            tmp.write_text(
                json.dumps(_finite(doc), indent=1, default=_json_default, allow_nan=False)
            )


def cmd_moduli(a: argparse.Namespace) -> None:
    doc = moduli_document(a.inp, a.period)
    if a.out is None:
        print(f"{'period':>6} {'G_storage':>14} {'noise':>10} {'G_loss':>14} {'noise':>10}")
        for r in doc["periods"]:
            print(
                f"{r['period']:>6} {r['G_storage']:>14.6g} {r['G_storage_noise']:>10.2g} "
                f"{r['G_loss']:>14.6g} {r['G_loss_noise']:>10.2g}"
            )
        return
    write_moduli(doc, check_out(a.out))


def _finite(o: object) -> object:
    """NaN/inf -> None (JSON null), recursively: e.g. Z of a packing that is all rattlers."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    return o


def _json_default(o: object) -> object:
    import numpy as np

    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return None if not np.isfinite(o) else float(o)
    return str(o)


def cmd_bench(a: argparse.Namespace) -> None:
    from jamshear.engine.bench import run_benchmark

    # the law goes to run_benchmark only when it is not the paper's
    law = (
        {}
        if (a.normal, a.tangential) == ("hooke", "constant")
        else {
            "normal": a.normal,
            "tangential": a.tangential,
        }
    )
    r = run_benchmark(a.n, a.phi, a.mu, a.steps, a.repeats, **law)
    if a.json:
        print(json.dumps(r))
        return
    print(
        f"jamshear {__version__} bench: {r['ns_per_particle_step']:.1f} ns/particle-step "
        f"(N={r['n']}, phi={r['phi']}, mu={r['mu']}, {a.normal}/{a.tangential}, "
        f"{r['steps']} shear steps, stress every "
        f"step, best of {a.repeats}, 1 thread, {r['machine']}; {r['pairs_in_list'] / r['n']:.2f} "
        f"list pairs and {r['contacts'] / r['n']:.2f} contacts per particle)"
    )
    per_pair = r.get("passes_ns_per_pair", {})
    parts = ", ".join(
        f"{k} {v:.1f}" + (f" ({per_pair[k]:.2f})" if k in per_pair else "")
        for k, v in r["passes_ns_per_particle"].items()
    )
    print(f"  per pass, ns/particle (ns/list pair) (timed separately): {parts}")
    print(
        f"  start-up: {r['startup_s']:.2f} s from process start to the loaded step kernel "
        "(a shear job's cost before its first step)"
    )
