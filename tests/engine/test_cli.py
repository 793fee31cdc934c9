"""The ``jamshear`` command line (docs/schema.md section 4), mostly run as subprocesses.

* Invalid arguments and bad inputs give one clear error line, a non-zero exit, and
  leave no output (nor a stray temporary file) behind; a failed command leaves an
  existing output untouched; an interrupted writer cleans up after itself.
* prepare -> compress -> shear is deterministic (bit-identical files, provenance aside).
* --help, moduli (table / .json / .csv), run --steps and bench.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from jamshear.engine import io
from jamshear.provenance import VOLATILE_ATTRS

JAMSHEAR = (sys.executable, "-m", "jamshear.cli")
#: a short shear run of the shared packing (2 periods of 2513 steps)
SHORT_SHEAR = tuple(
    "shear --in comp.h5 --phi 0.87 --gamma0 1e-4 --omega 0.05 --samples-per-period 50 "
    "--out run.h5 --quiet".split()
)


def jamshear(*args: object, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*JAMSHEAR, *(str(a) for a in args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def ok(r: subprocess.CompletedProcess[str]) -> subprocess.CompletedProcess[str]:
    assert r.returncode == 0, f"{' '.join(r.args[3:])} failed ({r.returncode}):\n{r.stderr}"
    return r


def temp_files(d: Path) -> list[str]:
    """Leftovers of jamshear.provenance.atomic_path (``.<name>.<random>.tmp``)."""
    return sorted(p.name for p in d.rglob(".*.tmp"))


def mentions(text: str, token: str) -> bool:
    """``token`` occurs in ``text`` as a whole word, number or option (``0`` does not match
    ``0.05``, nor ``--phi`` ``--phi-stop``)."""
    return re.search(rf"(?<![\w.]){re.escape(token)}(?![\w.-])", text) is not None


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def short_run(
    packing: SimpleNamespace, jamshear_main, tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """A directory with copies of init.h5 / comp.h5 and run.h5 made by SHORT_SHEAR."""
    d = tmp_path_factory.mktemp("short_run")
    shutil.copy2(packing.init, d / "init.h5")
    shutil.copy2(packing.comp, d / "comp.h5")
    rc, _, err = jamshear_main(SHORT_SHEAR, d)
    assert rc == 0, err
    return d


@pytest.fixture(scope="module")
def bad_files(
    packing: SimpleNamespace, short_run: Path, tmp_path_factory: pytest.TempPathFactory
) -> SimpleNamespace:
    d = tmp_path_factory.mktemp("bad_inputs")
    rng = np.random.default_rng(0)
    (d / "garbage.h5").write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    data = packing.init.read_bytes()
    (d / "trunc_state.h5").write_bytes(data[: len(data) // 2])
    with h5py.File(d / "nofields.h5", "w") as f:  # valid HDF5, claims to be a state, is empty
        f.attrs["schema"] = "jamshear.state"
        f.attrs["schema_version"] = 1
    (d / "a_directory").mkdir()
    return SimpleNamespace(dir=d, init=packing.init, comp=packing.comp, run=short_run / "run.h5")


# ----------------------------------------------------------------------------- bad input
def _shear(inp: str, *extra: str, gamma0: str = "1e-4", omega: str = "0.05") -> list[str]:
    return ["shear", "--in", inp, "--gamma0", gamma0, "--omega", omega, *extra, "--quiet"]


def _compress(*extra: str, inp: str = "{init}", mu: str = "0.01") -> list[str]:
    return ["compress", "--in", inp, "--mu", mu, *"--phi-stop 0.87 --dphi 0.01".split(), *extra,
            "--quiet"]  # fmt: skip


PREP = ["prepare", "--seed", "1", "--quiet"]
PHI = ("--phi", "0.87")

#: (id, argv without --out ({name}: a file of bad_files), words the error line must contain)
BAD = [
    ("n-odd", [*PREP, "--n", "63"], ["--n", "63", "even"]),
    ("n-zero", [*PREP, "--n", "0"], ["--n", "0"]),
    ("n-negative", [*PREP, "--n", "-4"], ["--n", "-4"]),
    ("phi-above-1", [*PREP, "--n", "64", "--phi", "1.2"], ["--phi", "1.2"]),
    ("phi-zero", [*PREP, "--n", "64", "--phi", "0"], ["--phi", "0"]),
    ("mu-negative", [*PREP, "--n", "64", "--mu", "-0.1"], ["--mu", "-0.1"]),
    ("seed-negative", ["prepare", "--n", "64", "--seed", "-1"], ["--seed", "-1"]),
    ("relaxation-fails", [*PREP, "--n", "64", "--max-steps", "1"], ["--T-th"]),
    ("unknown-option", [*PREP, "--n", "64", "--bogus"], ["--bogus"]),
    ("compress-mu-negative", _compress(mu="-0.1"), ["--mu", "-0.1"]),
    ("compress-save-phi-off-grid", _compress("--save-phi", "0.855"), ["0.855", "grid"]),
    ("gamma0-zero", _shear("{comp}", *PHI, gamma0="0"), ["--gamma0", "0"]),
    ("gamma0-negative", _shear("{comp}", *PHI, gamma0="-1"), ["--gamma0", "-1"]),
    ("omega-zero", _shear("{comp}", *PHI, omega="0"), ["--omega", "0"]),
    ("omega-nan", _shear("{comp}", *PHI, omega="nan"), ["--omega", "nan"]),
    ("in-missing", _shear("missing.h5"), ["--in", "missing.h5"]),
    ("in-directory", _shear("{a_directory}"), ["--in", "a_directory"]),
    ("in-random-bytes", _shear("{garbage}", *PHI), ["garbage.h5"]),
    ("in-truncated-state", _shear("{trunc_state}"), ["trunc_state.h5"]),
    ("in-missing-fields", _shear("{nofields}"), ["nofields.h5", "missing"]),
    ("compression-without-phi", _shear("{comp}"), ["--phi", "0.85", "0.87"]),
    ("phi-not-saved", _shear("{comp}", "--phi", "0.86"), ["0.86", "0.85", "0.87"]),
    ("mu-mismatch", _shear("{comp}", *PHI, "--mu", "0.1"), ["--mu", "0.1", "0.01"]),
    (
        "measure-period-after-periods",
        _shear("{comp}", *PHI, "--periods", "2", "--measure-period", "3"),
        ["--measure-period", "3"],
    ),
    (
        "run-gamma0-without-omega",
        ["run", "--in", "{comp}", *PHI, "--steps", "100", "--gamma0", "1e-4", "--quiet"],
        ["--gamma0", "--omega"],
    ),
    ("run-steps-zero", ["run", "--in", "{comp}", *PHI, "--steps", "0"], ["--steps", "0"]),
    ("moduli-in-state-file", ["moduli", "--in", "{init}"], ["init.h5", "jamshear.run"]),
    ("moduli-bad-period", ["moduli", "--in", "{run}", "--period", "3"], ["--period", "3"]),
    ("moduli-unknown-format", ["moduli", "--in", "{run}", "--out", "out.txt"], ["out.txt"]),
]


def _argv(template: list[str], files: SimpleNamespace) -> list[str]:
    paths = {k: str(v) for k, v in vars(files).items() if k != "dir"}
    paths.update({p.stem: str(p) for p in files.dir.iterdir()})
    argv = [a.format(**paths) for a in template]
    if "--out" not in argv:
        argv += ["--out", "out.json" if argv[0] == "moduli" else "out.h5"]
    return argv


@pytest.fixture(scope="module")
def bad_results(
    bad_files: SimpleNamespace, tmp_path_factory: pytest.TempPathFactory
) -> dict[str, tuple[Path, list[str], subprocess.CompletedProcess[str]]]:
    """Every BAD command, each in its own empty directory, run a few at a time."""
    root = tmp_path_factory.mktemp("bad_runs")

    def one(case: tuple[str, list[str], list[str]]):
        name, template, _ = case
        cwd = root / name
        cwd.mkdir()
        argv = _argv(template, bad_files)
        return name, (cwd, argv, jamshear(*argv, cwd=cwd, timeout=120))

    with ThreadPoolExecutor(max_workers=4) as pool:
        return dict(pool.map(one, BAD))


@pytest.mark.parametrize("name, words", [(c[0], c[2]) for c in BAD], ids=[c[0] for c in BAD])
def test_bad_input_gives_one_error_line_and_no_output(
    name: str, words: list[str], bad_results: dict
) -> None:
    cwd, argv, r = bad_results[name]
    assert r.returncode != 0, f"jamshear {' '.join(argv)} succeeded:\n{r.stderr}"
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), f"expected one error line, got:\n{r.stderr}"
    assert lines[0].startswith("jamshear") and "error:" in lines[0], lines[0]
    for w in words:
        assert mentions(lines[0], w), f"{w!r} not in the error line {lines[0]!r}"
    assert r.stdout == ""
    out = cwd / argv[argv.index("--out") + 1]
    assert not out.exists(), f"{out.name} was written by a failed command"
    assert sorted(p.name for p in cwd.iterdir()) == [], "the failed command left files behind"
    assert temp_files(cwd) == []


@pytest.mark.parametrize(
    "opt, argv",
    [
        # --phi is no option of compress (if taken for --phi-stop, 2 is out of range)
        (
            "--phi",
            [
                "compress",
                "--in",
                "{init}",
                "--mu",
                "0.01",
                "--phi-stop",
                "0.8",
                "--phi",
                "2",
                "--dphi",
                "0.01",
            ],
        ),
        # --gamma is no option of run (if taken for --gamma0, -1 is out of range)
        ("--gamma", ["run", "--in", "{init}", "--steps", "10", "--gamma", "-1", "--omega", "1"]),
    ],
    ids=["compress--phi", "run--gamma"],
)
def test_abbreviated_option_is_rejected(
    opt: str, argv: list[str], packing: SimpleNamespace, tmp_path: Path
) -> None:
    """argparse's prefix matching (allow_abbrev) must not turn an unknown option into
    another one: `compress --phi 0.87` would silently set --phi-stop."""
    argv = [a.format(init=packing.init) for a in argv] + ["--out", "out.h5", "--quiet"]
    r = jamshear(*argv, cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert re.search(rf"unrecognized arguments: {opt}(?![\w-])", r.stderr), r.stderr
    assert list(tmp_path.iterdir()) == []


def test_failed_command_leaves_an_existing_output_untouched(
    packing: SimpleNamespace, tmp_path: Path
) -> None:
    out = tmp_path / "out.h5"
    out.write_bytes(b"previous result")
    r = jamshear(
        *_shear(str(packing.comp), "--phi", "0.87", "--mu", "0.5"), "--out", out, cwd=tmp_path
    )
    assert r.returncode == 2 and "--mu" in r.stderr
    assert out.read_bytes() == b"previous result"
    assert temp_files(tmp_path) == []


@pytest.mark.parametrize("wait", [0.4, 1.0, 1.7])
def test_interrupted_compress_leaves_nothing_behind(
    packing: SimpleNamespace, tmp_path: Path, wait: float
) -> None:
    """Ctrl-C (SIGINT) in the middle of a compression, i.e. during a kernel call: no output,
    no temporary file, and one 'interrupted' line with exit status 130 (no traceback).

    Three moments, because before jamshear.engine.interrupt a SIGINT that reached the
    process while numba boxed a kernel's results crashed it (SIGSEGV, temporary file left
    behind) in about 3 of 10 tries at random moments; one try caught that one time in 3."""
    # 6000 compression steps: ~6 s (600 took ~1.2 s with the current kernel, too close
    # to the waits below), of which at most two are run
    argv = "compress --mu 0.01 --phi-stop 0.87 --dphi 0.00002 --out out.h5 --quiet".split()
    argv += ["--in", str(packing.init)]
    proc = subprocess.Popen(
        [*JAMSHEAR, *argv],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a suite started in the background (nohup ... &) hands its children SIGINT
        # ignored, and Python then installs no KeyboardInterrupt handler: restore it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        t0 = time.monotonic()
        while not temp_files(tmp_path):
            assert proc.poll() is None, f"compress ended early:\n{proc.communicate()[1]}"
            assert time.monotonic() - t0 < 60, "compress never opened its temporary file"
            time.sleep(0.01)
        time.sleep(1.0)  # well inside the compression
        assert proc.poll() is None, f"compress ended early:\n{proc.communicate()[1]}"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert not (tmp_path / "out.h5").exists(), f"exit {proc.returncode}: {err}"
    assert temp_files(tmp_path) == []
    assert "Traceback" not in err, err
    assert proc.returncode == 130, err
    assert err.splitlines() == ["jamshear compress: interrupted"], err


def test_outputs_respect_the_umask(packing: SimpleNamespace, short_run: Path) -> None:
    """Outputs get the usual 0o666 & ~umask permissions, as any file h5py or open() makes
    (atomic_path's mkstemp creates 0o600 files, unreadable for the group on a cluster)."""
    umask = os.umask(0)
    os.umask(umask)
    want = 0o666 & ~umask
    for p in (packing.init, packing.comp, short_run / "run.h5"):
        assert p.stat().st_mode & 0o777 == want, f"{p.name}: mode {p.stat().st_mode & 0o777:o}"


# ----------------------------------------------------------------------------- determinism
def _datasets(path: Path) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    with h5py.File(path, "r") as f:
        f.visititems(
            lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None
        )
    return out


def _attrs(path: Path) -> dict[str, dict[str, str]]:
    out: dict[str, dict[str, str]] = {}
    with h5py.File(path, "r") as f:

        def visit(name: str, obj: h5py.HLObject) -> None:
            out[name] = {k: repr(v) for k, v in obj.attrs.items() if k not in VOLATILE_ATTRS}

        visit("/", f)
        f.visititems(visit)
    return out


def test_same_seed_gives_bit_identical_files(
    packing: SimpleNamespace, short_run: Path, jamshear_main, tmp_path: Path
) -> None:
    """prepare -> compress -> shear again, in another directory (and in this process, where
    the fixtures' prepare and compress ran as subprocesses): identical files; another seed
    gives another packing."""

    def ok_here(*args: object) -> None:
        rc, _, err = jamshear_main(args, tmp_path)
        assert rc == 0, err

    ok_here(*packing.prepare_args)
    assert io.compare_files(packing.init, tmp_path / "init.h5") == []
    ok_here(*packing.compress_args)
    assert io.compare_files(packing.comp, tmp_path / "comp.h5") == []
    ok_here(*SHORT_SHEAR)
    a, b = short_run / "run.h5", tmp_path / "run.h5"
    assert io.compare_files(a, b) == []
    # the same, spelt out: every dataset byte for byte, every non-provenance attribute
    da, db = _datasets(a), _datasets(b)
    assert sorted(da) == sorted(db)
    assert {"timeseries/sigma", "moduli/G_storage", "final_state/particles/position"} <= set(da)
    for name in da:
        assert da[name].dtype == db[name].dtype and da[name].shape == db[name].shape, name
        assert da[name].tobytes() == db[name].tobytes(), name
    assert _attrs(a) == _attrs(b)

    ok_here("prepare", "--n", 64, "--seed", 2, "--mu", 0.01, "--out", "seed2.h5", "--quiet")
    diffs = io.compare_files(packing.init, tmp_path / "seed2.h5")
    assert any(d.startswith("/particles/position") for d in diffs), diffs
    assert any("seed" in d for d in diffs), diffs


# ----------------------------------------------------------------------------- help
HELP = {
    "prepare": "--n --phi --seed --mu --T-th --dt --k-n --k-t --eta-n --eta-t --history --out",
    "compress": "--in --mu --phi-stop --dphi --T-th --save-phi --save-range --out",
    "shear": "--in --phi --gamma0 --omega --periods --measure-period --samples-per-period "
    "--T-start --mu --restart-every --out",
    "run": "--in --phi --steps --gamma0 --omega --out",
    "moduli": "--in --period --out",
    "bench": "--n --phi --mu --steps",
}


@pytest.mark.parametrize("cmd", sorted(HELP))
def test_help(cmd: str, tmp_path: Path) -> None:
    r = ok(jamshear(cmd, "--help", cwd=tmp_path))
    assert f"jamshear {cmd}" in r.stdout
    for opt in HELP[cmd].split():
        assert mentions(r.stdout, opt), f"{cmd} --help does not mention {opt}"
    assert list(tmp_path.iterdir()) == []


def test_top_level_help_lists_the_commands(tmp_path: Path) -> None:
    r = ok(jamshear("--help", cwd=tmp_path))
    for cmd in HELP:
        assert cmd in r.stdout


# ----------------------------------------------------------------------------- moduli
def test_moduli_table_json_and_csv(short_run: Path, tmp_path: Path) -> None:
    run = io.read_run(short_run / "run.h5")
    mod, attrs = run["moduli"], run["attrs"]
    assert mod["period"].tolist() == [1, 2]

    r = ok(jamshear("moduli", "--in", short_run / "run.h5", cwd=tmp_path))
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["period", "G_storage", "noise", "G_loss", "noise"]
    rows = [ln.split() for ln in lines[1:]]
    assert [int(x[0]) for x in rows] == [1, 2]
    for i, x in enumerate(rows):
        np.testing.assert_allclose(float(x[1]), mod["G_storage"][i], rtol=1e-5)
        np.testing.assert_allclose(float(x[2]), mod["G_storage_noise"][i], rtol=0.06)
        np.testing.assert_allclose(float(x[3]), mod["G_loss"][i], rtol=1e-5)
        np.testing.assert_allclose(float(x[4]), mod["G_loss_noise"][i], rtol=0.06)

    ok(jamshear("moduli", "--in", short_run / "run.h5", "--out", "m.json", cwd=tmp_path))
    doc = json.loads((tmp_path / "m.json").read_text())
    for k in ("G_storage", "G_loss", "G_storage_noise", "G_loss_noise", "pressure", "Z"):
        assert doc[k] == attrs[k], k  # exact: JSON floats round-trip
    assert doc["measure_period"] == 2 and doc["n"] == 64 and doc["seed"] == 1
    # the run records its start-up (process start -> loaded kernel; in-process here, so
    # it is the test session's age: positive, and volatile in file comparisons)
    assert attrs["startup_s"] > 0.0 and "startup_s" in VOLATILE_ATTRS
    assert doc["gamma0"] == 1e-4 and doc["omega"] == 0.05 and doc["mu"] == 0.01
    assert doc["G_storage"] == mod["G_storage"][1]
    assert [p["period"] for p in doc["periods"]] == [1, 2]
    for i, p in enumerate(doc["periods"]):
        for k in ("G_storage", "G_loss", "G_storage_noise", "G_loss_noise"):
            assert p[k] == mod[k][i], (i, k)

    ok(
        jamshear(
            "moduli", "--in", short_run / "run.h5", "--out", "m.csv", "--period", "2", cwd=tmp_path
        )
    )
    with open(tmp_path / "m.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 1 and int(table[0]["period"]) == 2
    for k in ("G_storage", "G_loss", "G_storage_noise", "G_loss_noise"):
        assert float(table[0][k]) == mod[k][1], k
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.csv", "m.json"]


# ----------------------------------------------------------------------------- run, bench
def test_run_advances_the_step(packing: SimpleNamespace, jamshear_main, tmp_path: Path) -> None:
    rc, _, err = jamshear_main(
        ["run", "--in", packing.comp, "--phi", "0.87", "--steps", "100", "--out", "adv.h5"],
        tmp_path,
    )
    assert rc == 0, err
    before = io.load_state(packing.comp, phi=0.87)
    after = io.load_state(tmp_path / "adv.h5")
    assert io.file_kind(tmp_path / "adv.h5") == "state"
    assert after.step == before.step + 100
    assert after.time == pytest.approx(before.time + 100 * before.dt)
    assert after.n == 64 and after.params == before.params and after.strain == before.strain
    assert not np.array_equal(after.position, before.position)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adv.h5"]


def test_bench_prints_ns_per_particle_step(tmp_path: Path) -> None:
    r = ok(jamshear("bench", "--n", "256", "--steps", "50", "--repeats", "1", cwd=tmp_path))
    assert re.search(r"\d+(\.\d+)? ns/particle-step \(N=256\b", r.stdout), r.stdout
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 3, r.stdout
    # the per-pass breakdown names every pass of a kernel step
    for name in ("gather_geometry", "contact_law", "scatter", "kick_drift", "pair_passes"):
        assert re.search(rf"\b{name} \d+\.\d", lines[1]), lines[1]
    # and the start-up: process start -> loaded kernel, a positive time below a minute
    # (numba's cache is warm after the other tests; a cold compile takes ~30 s)
    m = re.search(r"start-up: (\d+\.\d+) s from process start", lines[2])
    assert m and 0.0 < float(m.group(1)) < 120.0, lines[2]
