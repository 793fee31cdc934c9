"""The ``jamshear`` command line.

Engine:   prepare, compress, shear, run, moduli, bench
Pipeline: aggregate, phi-c, analyze, figures, report, estimate

Every subcommand validates its arguments before any work, writes outputs atomically,
and reports a bad input as one line ``jamshear <cmd>: error: <message>`` with exit
status 2 (a SIGTERM-interrupted shear run exits with 143 after writing its restart).
Heavy modules (numba kernels, xarray, matplotlib) are imported lazily per subcommand.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path

from jamshear import __version__
from jamshear.errors import JamshearError, Preempted

EXIT_USAGE = 2
EXIT_PREEMPTED = 143


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and no abbreviated options
    (``--phi`` must not silently mean ``--phi-stop``)."""

    def __init__(self, *args: object, **kw: object) -> None:
        kw.setdefault("allow_abbrev", False)
        super().__init__(*args, **kw)  # type: ignore[arg-type]

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _float(
    name: str,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = True,
    hi_open: bool = True,
):
    """argparse type: a finite float in a range, with a message naming the option."""

    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be finite")
        bad = (lo is not None and (v <= lo if lo_open else v < lo)) or (
            hi is not None and (v >= hi if hi_open else v > hi)
        )
        if bad:
            lo_s = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
            hi_s = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
            rng = (
                f"in {lo_s}, {hi_s}"
                if lo is not None and hi is not None
                else (
                    f"> {lo:g}"
                    if lo is not None and lo_open
                    else f">= {lo:g}"
                    if lo is not None
                    else f"< {hi:g}"
                )
            )
            raise argparse.ArgumentTypeError(f"{v:g} is not allowed: must be {rng}")
        return v

    conv.__name__ = name
    return conv


def _int(name: str, lo: int | None = None, even: bool = False):
    def conv(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if lo is not None and v < lo:
            raise argparse.ArgumentTypeError(f"{v} is not allowed: must be >= {lo}")
        if even and v % 2:
            raise argparse.ArgumentTypeError(
                f"{v} is not allowed: N must be even (50:50 bidisperse mixture)"
            )
        return v

    conv.__name__ = name
    return conv


POS = _float("positive", 0.0)
NONNEG = _float("non-negative", 0.0, lo_open=False)
PHI = _float("phi", 0.0, 1.0)


def _existing(text: str) -> Path:
    p = Path(text)
    if not p.exists():
        raise argparse.ArgumentTypeError(f"{text}: no such file")
    if p.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a directory, expected a file")
    return p


def _existing_dir(text: str) -> Path:
    p = Path(text)
    if not p.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: no such folder")
    return p


def _contact_args(p: argparse.ArgumentParser, mu_required: bool = False) -> None:
    g = p.add_argument_group("contact law (paper defaults)")
    g.add_argument(
        "--mu",
        type=NONNEG,
        required=mu_required,
        default=None if mu_required else 0.0,
        help="friction coefficient mu >= 0",
    )
    g.add_argument("--k-n", type=POS, default=1.0, help="normal spring constant (1)")
    g.add_argument("--k-t", type=NONNEG, default=1.0, help="tangential spring constant (1)")
    g.add_argument("--eta-n", type=NONNEG, default=1.0, help="normal viscosity (1)")
    g.add_argument("--eta-t", type=NONNEG, default=1.0, help="tangential viscosity (1)")
    g.add_argument(
        "--history",
        choices=("paper", "coulomb-truncate"),
        default="paper",
        help="tangential history rule while sliding (paper)",
    )


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="jamshear", description=__doc__.split("\n\n")[0])
    ap.add_argument("--version", action="version", version=f"jamshear {__version__}")
    sub = ap.add_subparsers(
        dest="cmd",
        required=True,
        parser_class=_Parser,
        metavar="{prepare,compress,shear,run,moduli,bench,aggregate,phi-c,"
        "analyze,figures,report,estimate}",
    )

    p = sub.add_parser("prepare", help="random packing at phi_init, relaxed to T < T_th")
    p.add_argument("--n", type=_int("n", 2, even=True), required=True, help="even N >= 2")
    p.add_argument("--phi", type=PHI, default=0.75, help="initial packing fraction (0.75)")
    p.add_argument("--seed", type=_int("seed", 0), required=True, help="integer seed >= 0")
    p.add_argument("--dt", type=_float("dt", 0.0, 1.0), default=0.05, help="time step (0.05)")
    p.add_argument("--T-th", type=POS, default=1e-8, help="relaxation threshold (1e-8)")
    p.add_argument("--relax-min-steps", type=_int("steps", 1), default=100)
    p.add_argument("--max-steps", type=_int("steps", 1), default=20_000_000)
    _contact_args(p)
    p.add_argument("--out", required=True, help="state file to write")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("compress", help="compress in steps of dphi, saving states")
    p.add_argument("--in", dest="inp", type=_existing, required=True, help="state file")
    p.add_argument("--mu", type=NONNEG, required=True, help="friction coefficient mu >= 0")
    p.add_argument("--phi-stop", type=PHI, required=True, help="final packing fraction")
    p.add_argument("--dphi", type=POS, required=True, help="compression increment")
    p.add_argument("--T-th", type=POS, default=1e-8, help="relaxation threshold (1e-8)")
    p.add_argument("--save-phi", default="", help="comma-separated phi values to save")
    p.add_argument("--save-range", default=None, help="START:STOP:STEP phi values to save")
    p.add_argument(
        "--fine",
        default=None,
        help="START:STOP:STEP: compress in steps of STEP inside START..STOP and save each state",
    )
    p.add_argument("--relax-min-steps", type=_int("steps", 1), default=100)
    p.add_argument("--max-relax-steps", type=_int("steps", 1), default=2_000_000)
    p.add_argument("--out", required=True, help="compression file to write")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("shear", help="oscillatory shear gamma0 (1 - cos wt); writes a run file")
    p.add_argument(
        "--in",
        dest="inp",
        type=_existing,
        required=True,
        help="compression file (with --phi) or state file",
    )
    p.add_argument("--phi", type=PHI, default=None, help="which saved state of a compression file")
    p.add_argument("--gamma0", type=POS, required=True, help="strain amplitude > 0")
    p.add_argument("--omega", type=POS, required=True, help="angular frequency > 0")
    p.add_argument("--periods", type=_int("periods", 1), default=2)
    p.add_argument(
        "--measure-period",
        type=_int("period", 1),
        default=None,
        help="which period is reported (default: the last)",
    )
    p.add_argument("--samples-per-period", type=_int("samples", 4), default=500)
    p.add_argument(
        "--T-start",
        type=POS,
        default=None,
        help="relax further to T < T_start before shearing (quieter start)",
    )
    p.add_argument(
        "--T-start-max-steps",
        type=_int("steps", 1),
        default=200_000,
        help="at most this many relaxation steps for --T-start (200000)",
    )
    p.add_argument("--mu", type=NONNEG, default=None, help="must match the state's mu if given")
    p.add_argument(
        "--seed", type=_int("seed", 0), default=None, help="must match the state's seed if given"
    )
    p.add_argument(
        "--restart-every",
        type=_int("steps", 1),
        default=None,
        help="write <out>.restart.h5 every K steps (default: ~10 min of work)",
    )
    p.add_argument("--no-restart", action="store_true", help="never write restart files")
    p.add_argument("--out", required=True, help="run file to write")
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("run", help="advance a state a fixed number of steps")
    p.add_argument("--in", dest="inp", type=_existing, required=True)
    p.add_argument("--phi", type=PHI, default=None)
    p.add_argument("--steps", type=_int("steps", 1), required=True)
    p.add_argument("--gamma0", type=POS, default=None)
    p.add_argument("--omega", type=POS, default=None)
    p.add_argument("--out", required=True)
    p.add_argument("--quiet", action="store_true")

    p = sub.add_parser("moduli", help="G and G'' per period of a run file")
    p.add_argument("--in", dest="inp", type=_existing, required=True)
    p.add_argument("--period", type=_int("period", 1), default=None)
    p.add_argument("--out", default=None, help=".json or .csv (default: print)")

    p = sub.add_parser("bench", help="ns per particle-step of the shear kernel")
    p.add_argument("--n", type=_int("n", 2, even=True), default=4000)
    p.add_argument("--phi", type=PHI, default=0.87)
    p.add_argument("--mu", type=NONNEG, default=0.01)
    p.add_argument("--steps", type=_int("steps", 10), default=2000)
    p.add_argument("--repeats", type=_int("repeats", 1), default=3)
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("aggregate", help="run files -> xarray dataset (h5netcdf)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--runs", nargs="+", type=_existing)
    g.add_argument("--runs-list", type=_existing, help="file with one run path per line")
    g.add_argument(
        "--runs-of-config",
        action="store_true",
        help="the run files of --config's sweep (with --phi-c also the runs placed relative "
        "to phi_c) and, for --loops-out, the loops its figures draw",
    )
    p.add_argument("--out", required=True)
    p.add_argument("--loops-out", default=None)
    p.add_argument("--loop-keys", default=None, help="file listing the runs whose loops to keep")
    p.add_argument("--config", type=_existing, default=None, help="pipeline config (stored)")
    p.add_argument("--phi-c", type=_existing, default=None)
    p.add_argument(
        "--fine-of",
        type=_existing,
        default=None,
        help="with --runs-of-config: add the fine phi_c scan runs given this phi_c_coarse.csv",
    )

    p = sub.add_parser("phi-c", help="jamming points phi_c(mu, seed) from a scan dataset")
    p.add_argument("--dataset", type=_existing, required=True)
    p.add_argument(
        "--fine-dataset",
        type=_existing,
        default=None,
        help="the fine scan (phi_c.refine): phi_c by the coarse-to-fine search",
    )
    p.add_argument("--config", type=_existing, required=True)
    p.add_argument("--out", required=True)

    p = sub.add_parser("analyze", help="fits and exponents (exponents.json)")
    p.add_argument("--dataset", type=_existing, required=True)
    p.add_argument("--config", type=_existing, required=True)
    p.add_argument("--phi-c", type=_existing, default=None)
    p.add_argument("--out-dir", required=True)

    p = sub.add_parser("figures", help="draw one figure of the paper")
    p.add_argument("--dataset", type=_existing, required=True)
    p.add_argument("--loops", type=_existing, default=None)
    p.add_argument("--analysis-dir", required=True)
    p.add_argument("--config", type=_existing, required=True)
    p.add_argument(
        "--fig", type=_int("fig", 1), required=True, choices=range(1, 18), metavar="1..17"
    )
    p.add_argument("--out", required=True, help="PNG path (a PDF is written beside it)")

    p = sub.add_parser(
        "captions", help="write the figure captions of `snakemake --report` (figNN.rst)"
    )
    p.add_argument("--out", required=True, help="directory, e.g. workflow/report")

    p = sub.add_parser("report", help="the reproduction report (Markdown)")
    p.add_argument("--dataset", type=_existing, required=True)
    p.add_argument("--analysis-dir", required=True)
    p.add_argument("--config", type=_existing, required=True)
    p.add_argument("--figures-dir", default=None)
    p.add_argument("--benchmarks-dir", default=None)
    p.add_argument("--out", required=True)

    p = sub.add_parser("estimate", help="job counts and core-hours of a config")
    p.add_argument("--config", type=_existing, required=True)
    p.add_argument("--ns", type=POS, default=None, help="ns per particle-step (default: bench)")

    p = sub.add_parser(
        "fingerprint",
        help="sha256 of a results folder's dataset, phi_c table and exponents; "
        "compare with a reference",
    )
    p.add_argument("results", type=_existing_dir, help="the results/ folder of a pipeline run")
    p.add_argument("--against", type=_existing, default=None, help="reference fingerprint JSON")
    p.add_argument("--out", default=None, help="write this folder's fingerprint here")
    p.add_argument(
        "--rtol",
        type=float,
        default=None,
        help="relative tolerance on the numbers of exponents.json (default 1e-6; 0: identical)",
    )
    return ap


def _check_out(path: str) -> Path:
    out = Path(path)
    if out.exists() and out.is_dir():
        raise JamshearError(f"--out {path}: is a directory")
    return out


@contextlib.contextmanager
def _as_options(*names: str, **renamed: str) -> Iterator[None]:
    """Reword the engine's parameter errors (``gamma0 = 0.0: must be > 0 and finite``) with
    the option that set the parameter (``--gamma0 0.0 is not allowed: ...``).

    ``names``: the parameters that are options of this command under their own name
    (``T_th`` is ``--T-th``); ``renamed``: parameter -> option where the names differ
    (``phi_init="--phi"``). Errors about other parameters keep the engine's words.
    """
    from jamshear.engine.params import ParameterError

    try:
        yield
    except ParameterError as e:
        opt = renamed.get(e.name) or ("--" + e.name.replace("_", "-") if e.name in names else None)
        if opt is None:
            raise
        raise JamshearError(f"{opt} {e.value!r} is not allowed: {e.reason}") from None


#: contact-law parameters and their options (prepare)
_CONTACT_OPTIONS = ("k_n", "k_t", "eta_n", "eta_t", "mu", "history")


# ----------------------------------------------------------------------------- commands
def cmd_prepare(a: argparse.Namespace) -> None:
    from jamshear.engine import io
    from jamshear.engine.params import ContactParams
    from jamshear.engine.protocols import RelaxationError, prepare

    out = _check_out(a.out)
    try:
        with _as_options("n", "seed", "dt", "T_th", *_CONTACT_OPTIONS, phi_init="--phi"):
            params = ContactParams(a.k_n, a.k_t, a.eta_n, a.eta_t, a.mu, a.history)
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

    out = _check_out(a.out)
    save = []
    if a.save_phi:
        try:
            save += [float(x) for x in a.save_phi.split(",") if x.strip()]
        except ValueError:
            raise JamshearError(
                f"--save-phi {a.save_phi!r} is not allowed: expected comma-separated numbers"
            ) from None
    with _as_options("save_range", "mu", "phi_stop", "dphi", "T_th", "fine"):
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


def _load_for_run(a: argparse.Namespace):
    from jamshear.engine import io

    kind = io.file_kind(a.inp)
    if kind == "compression" and a.phi is None:
        saved = io.list_states(a.inp)
        raise JamshearError(
            f"--in {a.inp} is a compression file: give --phi (saved: "
            f"{', '.join(str(x) for x in saved[:8])}{' ...' if len(saved) > 8 else ''})"
        )
    return io.load_state(a.inp, phi=a.phi)


def cmd_shear(a: argparse.Namespace) -> None:
    from jamshear.engine.protocols import install_sigterm_handler, shear
    from jamshear.naming import canon

    out = _check_out(a.out)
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
        # about 10 minutes of work at ~60 ns per particle-step (README, Run time)
        restart_every = max(1000, int(600.0 / (60e-9 * st.n)))
    if a.no_restart:
        restart_every = None
    install_sigterm_handler()
    shear_options = ("gamma0", "omega", "periods", "measure_period", "samples_per_period")
    with _as_options(*shear_options, "T_start"):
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
    out = _check_out(a.out)
    st = _load_for_run(a)
    with _as_options("steps", "gamma0", "omega"):
        new = run_steps(st, a.steps, a.gamma0, a.omega, quiet=a.quiet)
    io.save_state(out, new, attrs={"source": str(a.inp), "protocol": "run"})


def cmd_moduli(a: argparse.Namespace) -> None:
    from jamshear.engine import io
    from jamshear.provenance import atomic_path

    run = io.read_run(a.inp)
    mod = run["moduli"]
    attrs = run["attrs"]
    periods = [int(p) for p in mod["period"]]
    if a.period is not None and a.period not in periods:
        raise JamshearError(
            f"--period {a.period} is not allowed: the run has periods 1..{len(periods)}"
        )
    rows = []
    for i, p in enumerate(periods):
        if a.period is not None and p != a.period:
            continue
        rows.append(
            {
                "period": p,
                **{
                    k: float(mod[k][i])
                    for k in ("G_storage", "G_loss", "G_storage_noise", "G_loss_noise")
                },
            }
        )
    keys = (
        "phi",
        "mu",
        "gamma0",
        "omega",
        "seed",
        "n",
        "measure_period",
        "G_storage",
        "G_loss",
        "G_storage_noise",
        "G_loss_noise",
        "pressure",
        "Z",
        "n_slide_gain",
    )
    summary = {k: attrs[k] for k in keys if k in attrs}
    doc = {"run": str(a.inp), **summary, "periods": rows}
    if a.out is None:
        print(f"{'period':>6} {'G_storage':>14} {'noise':>10} {'G_loss':>14} {'noise':>10}")
        for r in rows:
            print(
                f"{r['period']:>6} {r['G_storage']:>14.6g} {r['G_storage_noise']:>10.2g} "
                f"{r['G_loss']:>14.6g} {r['G_loss_noise']:>10.2g}"
            )
        return
    out = _check_out(a.out)
    with atomic_path(out) as tmp:
        if out.suffix == ".csv":
            cols = ["period", "G_storage", "G_storage_noise", "G_loss", "G_loss_noise"]
            lines = [",".join(cols)] + [",".join(repr(r[c]) for c in cols) for r in rows]
            tmp.write_text("\n".join(lines) + "\n")
        elif out.suffix == ".json":
            tmp.write_text(
                json.dumps(_finite(doc), indent=1, default=_json_default, allow_nan=False)
            )
        else:
            raise JamshearError(f"--out {a.out}: unknown format, use .json or .csv")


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

    r = run_benchmark(a.n, a.phi, a.mu, a.steps, a.repeats)
    if a.json:
        print(json.dumps(r))
        return
    print(
        f"jamshear {__version__} bench: {r['ns_per_particle_step']:.1f} ns/particle-step "
        f"(N={r['n']}, phi={r['phi']}, mu={r['mu']}, {r['steps']} shear steps, stress every "
        f"step, best of {a.repeats}, 1 thread, {r['machine']}; {r['pairs_in_list'] / r['n']:.2f} "
        f"list pairs and {r['contacts'] / r['n']:.2f} contacts per particle)"
    )
    parts = ", ".join(f"{k} {v:.1f}" for k, v in r["passes_ns_per_particle"].items())
    print(f"  per pass, ns/particle (timed separately): {parts}")


def cmd_aggregate(a: argparse.Namespace) -> None:
    from jamshear.pipeline import sweep
    from jamshear.pipeline.dataset import aggregate

    loop_keys = a.loop_keys
    if a.runs_of_config:
        if a.config is None:
            raise JamshearError("--runs-of-config needs --config (the pipeline config)")
        if a.loop_keys is not None:
            raise JamshearError("--loop-keys is not allowed with --runs-of-config")
        cfg = _config(a.config)
        keys = sweep.all_runs(cfg, a.phi_c)
        if a.fine_of is not None:
            keys = sorted(
                set(keys) | set(sweep.fine_scan_runs(cfg, a.fine_of)), key=sweep.RunKey.sort_key
            )
        runs = [sweep.run_path(cfg, k) for k in keys]
        loop_keys = [k._asdict() for k in sweep.loop_runs(cfg)]
    elif a.runs_list is not None:
        runs = [ln.strip() for ln in Path(a.runs_list).read_text().splitlines() if ln.strip()]
    else:
        runs = [str(p) for p in a.runs]
    config_text = Path(a.config).read_text() if a.config else None
    aggregate(runs, a.out, a.loops_out, loop_keys, config_text, a.phi_c)
    print(f"aggregated {len(runs)} runs into {a.out}")


def _config(path: Path) -> dict:
    from jamshear.pipeline.config import load_config

    return load_config(path)


def cmd_phi_c(a: argparse.Namespace) -> None:
    import xarray as xr

    from jamshear.analysis import analysis_settings, phi_c_table_from_settings, write_phi_c_csv

    cfg = _config(a.config)
    settings = analysis_settings(cfg)
    with xr.open_dataset(a.dataset, engine="h5netcdf") as ds:
        ds.load()
        if a.fine_dataset is None:
            df = phi_c_table_from_settings(ds, settings)
        else:
            from jamshear.analysis.phi_c_search import refined_table
            from jamshear.pipeline.sweep import fine_step

            with xr.open_dataset(a.fine_dataset, engine="h5netcdf") as fine:
                fine.load()
                df = refined_table(
                    ds,
                    fine,
                    fine_step(cfg),
                    gamma0=settings["gamma0_phi_c"],
                    G_th=settings["G_th"],
                    noise_factor=settings["noise_factor"],
                    persist=int(settings["persist"]),
                )
    write_phi_c_csv(df, a.out)


def cmd_analyze(a: argparse.Namespace) -> None:
    import xarray as xr

    from jamshear.analysis import run_analysis

    cfg = _config(a.config)
    with xr.open_dataset(a.dataset, engine="h5netcdf") as ds:
        ds.load()
        run_analysis(ds, cfg, a.out_dir, phi_c=a.phi_c)


def cmd_figures(a: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from jamshear.figures import make_figure

    cfg = _config(a.config)
    make_figure(a.fig, a.dataset, a.loops, a.analysis_dir, cfg, a.out)


def cmd_captions(a: argparse.Namespace) -> None:
    from jamshear.figures import write_rst

    for path in write_rst(a.out):
        print(path)


def cmd_report(a: argparse.Namespace) -> None:
    from jamshear.report import write_report

    cfg = _config(a.config)
    extra = {}
    if a.benchmarks_dir:
        extra["benchmarks_dir"] = a.benchmarks_dir
    write_report(a.dataset, a.analysis_dir, cfg, a.out, figures_dir=a.figures_dir, extra=extra)


def cmd_estimate(a: argparse.Namespace) -> None:
    from jamshear.pipeline.cost import format_estimate

    cfg = _config(a.config)
    ns = a.ns
    if ns is None:
        from jamshear.engine.bench import run_benchmark

        ns = run_benchmark(1000, 0.87, 0.01, 500, 2, passes=False)["ns_per_particle_step"]
    print(format_estimate(cfg, ns))


def cmd_fingerprint(a: argparse.Namespace) -> None:
    from jamshear.pipeline import fingerprint as fp

    mine = fp.fingerprint(a.results)
    if a.out:
        fp.write(mine, _check_out(a.out))
    if a.against is None:
        if not a.out:
            print(json.dumps(mine, indent=1, sort_keys=True))
        return
    rtol = fp.EXPONENTS_RTOL if a.rtol is None else a.rtol
    if not (rtol >= 0.0 and math.isfinite(rtol)):
        raise JamshearError(f"--rtol {a.rtol!r} is not allowed: must be >= 0")
    diffs = fp.compare(mine, fp.read(a.against), rtol=rtol)
    if not diffs:
        n = len(mine["dataset"]) + 1 + len(mine["exponents"])
        print(f"match: {n} arrays, tables and numbers identical to {a.against}")
        return
    for line in diffs:
        print(f"differs: {line}")
    raise JamshearError(f"{len(diffs)} difference(s) from {a.against}")


COMMANDS = {
    "prepare": cmd_prepare,
    "compress": cmd_compress,
    "shear": cmd_shear,
    "run": cmd_run,
    "moduli": cmd_moduli,
    "bench": cmd_bench,
    "aggregate": cmd_aggregate,
    "phi-c": cmd_phi_c,
    "analyze": cmd_analyze,
    "figures": cmd_figures,
    "captions": cmd_captions,
    "report": cmd_report,
    "estimate": cmd_estimate,
    "fingerprint": cmd_fingerprint,
}


def main(argv: list[str] | None = None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)

    try:
        COMMANDS[a.cmd](a)
    except Preempted as exc:
        print(f"jamshear {a.cmd}: {exc}", file=sys.stderr)
        return EXIT_PREEMPTED
    except JamshearError as exc:
        print(f"jamshear {a.cmd}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"jamshear {a.cmd}: interrupted", file=sys.stderr)
        return 130
    except SystemError as exc:  # Ctrl-C during a numba kernel call arrives wrapped
        if not _caused_by_interrupt(exc):
            raise
        print(f"jamshear {a.cmd}: interrupted", file=sys.stderr)
        return 130
    return 0


def _caused_by_interrupt(exc: BaseException | None) -> bool:
    """Whether a KeyboardInterrupt is in the chain of causes of ``exc``."""
    for _ in range(32):  # chains are short; a bound guards against cycles
        if exc is None:
            return False
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


if __name__ == "__main__":
    sys.exit(main())
