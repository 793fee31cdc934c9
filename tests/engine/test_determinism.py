"""Same seed, same numbers whatever the CPU the code is compiled for (issue 9).

prepare + compress + one period of shear (N = 128) run in subprocesses, each with its
own numba cache, compiled for different targets:

* ``host``: the default (numba compiles for this CPU);
* ``generic``: baseline x86-64 (SSE2, no FMA, 128-bit vectors);
* ``haswell``: AVX2 + FMA (256-bit), with numpy's SIMD dispatch capped at AVX2
  (``NPY_DISABLE_CPU_FEATURES``), OpenBLAS's Haswell kernels and glibc's libm variants
  without AVX2/FMA -- an AVX2 machine as far as this host can pretend to be one;
* ``znver1``: AMD Zen 1 (the machine that made docs/, AVX2 + FMA);
* ``skylake-avx512``: AVX-512 (512-bit vectors), where this host can run it.

``NUMBA_CPU_FEATURES=""`` makes numba use the named CPU's own feature set (by default it
would keep the host's features and change only the tuning). Every dataset and every
attribute of every output file (state, compression with its log and saved states,
run file with time series, moduli and final state) must agree byte for byte.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

from jamshear.provenance import VOLATILE_ATTRS

_AVX2_MACHINE = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Haswell",
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512VL,-AVX512BW,-AVX2,-FMA",
}
VARIANTS: dict[str, dict[str, str]] = {
    "host": {},
    "generic": {"NUMBA_CPU_NAME": "generic", "NUMBA_CPU_FEATURES": ""},
    "haswell": {"NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": "", **_AVX2_MACHINE},
    "znver1": {"NUMBA_CPU_NAME": "znver1", "NUMBA_CPU_FEATURES": ""},
    "skylake-avx512": {"NUMBA_CPU_NAME": "skylake-avx512", "NUMBA_CPU_FEATURES": ""},
}
#: CPU flags (as /proc/cpuinfo names them) that skylake-avx512 code needs
_AVX512_FLAGS = {"avx512f", "avx512cd", "avx512dq", "avx512bw", "avx512vl"}

COMMANDS = (
    ("prepare", "--n", "128", "--phi", "0.84", "--seed", "3", "--mu", "0.01"),
    ("compress", "--in", "init.h5", "--mu", "0.01", "--phi-stop", "0.86", "--dphi", "0.005"),
    ("shear", "--in", "comp.h5", "--phi", "0.86", "--gamma0", "1e-3", "--omega", "0.05"),
)
OUTPUTS = {
    "prepare": ("--out", "init.h5"),
    "compress": ("--save-phi", "0.85,0.86", "--out", "comp.h5"),
    "shear": ("--periods", "1", "--samples-per-period", "50", "--no-restart", "--out", "run.h5"),
}


def _host_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def _run_variant(name: str, env_extra: dict[str, str], root: Path) -> Path:
    """Run the three commands in ``root / name`` with the variant's environment."""
    d = root / name
    d.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_CPU", "NPY_DIS"))}
    env.update(env_extra, NUMBA_CACHE_DIR=str(root / f"cache-{name}"), NUMBA_NUM_THREADS="1")
    for cmd in COMMANDS:
        args = [sys.executable, "-m", "jamshear.cli", *cmd, *OUTPUTS[cmd[0]], "--quiet"]
        r = subprocess.run(args, cwd=d, env=env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"{name}: {' '.join(cmd)} failed:\n{r.stderr[-2000:]}"
    return d


def _differences(a: Path, b: Path) -> list[str]:
    """Every dataset or attribute whose bytes differ between two files (provenance aside)."""
    diffs: list[str] = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names: list[str] = []
        fa.visit(names.append)
        other: list[str] = []
        fb.visit(other.append)
        if sorted(names) != sorted(other):
            return [f"{a.name}: different trees"]
        for name in ["/", *names]:
            xa, xb = fa[name], fb[name]
            keys = (set(xa.attrs) | set(xb.attrs)) - VOLATILE_ATTRS
            for key in sorted(keys):
                va, vb = xa.attrs.get(key), xb.attrs.get(key)
                if np.asarray(va).tobytes() != np.asarray(vb).tobytes():
                    diffs.append(f"{a.name}:{name} attribute {key}: {va!r} != {vb!r}")
            if isinstance(xa, h5py.Dataset):
                da, db = np.asarray(xa[()]), np.asarray(xb[()])
                if da.shape != db.shape or da.tobytes() != db.tobytes():
                    n = int(np.sum(da != db)) if da.shape == db.shape else "shape"
                    diffs.append(f"{a.name}:{name}: {n} of {da.size} values differ")
    return diffs


@pytest.mark.slow
def test_outputs_do_not_depend_on_the_compilation_target(tmp_path: Path) -> None:
    variants = dict(VARIANTS)
    if not _AVX512_FLAGS <= _host_flags():
        del variants["skylake-avx512"]
    workers = max(1, min(len(variants), os.cpu_count() or 1))
    with ThreadPoolExecutor(workers) as pool:
        futures = {n: pool.submit(_run_variant, n, e, tmp_path) for n, e in variants.items()}
        dirs = {n: f.result() for n, f in futures.items()}
    ref = dirs.pop("host")
    report = []
    for name, d in dirs.items():
        for fname in ("init.h5", "comp.h5", "run.h5"):
            report += [f"{name} vs host: {line}" for line in _differences(ref / fname, d / fname)]
    assert not report, "outputs depend on the target:\n" + "\n".join(report)


def test_fastmath_opt_in_is_close_to_the_portable_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    """JAMSHEAR_FASTMATH=1 runs the re-associated passes: over a short sheared run they
    agree with the portable ones to round-off (a chaotic packing amplifies the last-bit
    differences ~e-fold per few hundred steps, so 300 steps stay far below 1e-8), and
    the state says that its numbers depend on the CPU."""
    from jamshear.engine.bench import make_packing
    from jamshear.engine.simulation import FASTMATH_ENV, Oscillation, Simulation

    st = make_packing(256, 0.86, 0.01, seed=2, relax_steps=2000)
    out = {}
    for flag in ("", "1"):
        monkeypatch.setenv(FASTMATH_ENV, flag)
        sim = Simulation(st)
        trace = sim.run(300, shear=Oscillation(1e-3, 0.05))
        out[flag] = (sim.to_state(), trace["sigma"])
    (portable, sig_p), (fast, sig_f) = out[""], out["1"]
    assert "kernel_fastmath" not in portable.attrs and fast.attrs["kernel_fastmath"] == 1
    assert not np.array_equal(sig_p, sig_f)  # the fast path really ran
    np.testing.assert_allclose(fast.position, portable.position, rtol=0, atol=1e-10)
    np.testing.assert_allclose(sig_f, sig_p, rtol=1e-8, atol=1e-14)
