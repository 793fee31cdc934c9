"""The docs/ scripts that made the committed measurements.

compare_verdicts.py (the robustness comparison of two reports, issue 10 item 8) on two
hand-written claims tables with known answers: a decided verdict against its opposite
is a disagreement, against "inconclusive" it is not; intervals are compared label by
label. Every script: bad input (no folder, a missing file) is one line and exit 2.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"
SCRIPT = DOCS / "compare_verdicts.py"
HEAD = "| claim | paper | ours | criterion | verdict |\n|---|---|---|---|---|\n"


def _module():
    spec = importlib.util.spec_from_file_location("compare_verdicts", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _report(tmp_path: Path, name: str, rows: list[str]) -> Path:
    p = tmp_path / f"{name}.md"
    p.write_text("# report\n\n" + HEAD + "\n".join(rows) + "\n", encoding="utf-8")
    return p


def test_disagreement_and_overlap_are_found(tmp_path: Path, capsys) -> None:
    a = _report(
        tmp_path,
        "a",
        [
            "| `b1` (E17) | 1 | E1: 0.75 [0.72, 0.78]; free: 0.82 [0.80, 0.84] | c | **holds** |",
            "| `c` (Eq. 17) | 1 | 0.78 [0.76, 0.80] (n = 2) | c | **holds** |",
            "| `q` (Fig. 14) | 0 | 0.1 [-0.2, 0.4] | c | **inconclusive at this resolution** |",
        ],
    )
    b = _report(
        tmp_path,
        "b",
        [
            "| `b1` (E17) | 1 | E1: 0.77 [0.74, 0.80]; free: 0.90 [0.88, 0.92] | c | **holds** |",
            "| `c` (Eq. 17) | 1 | 0.60 [0.55, 0.65] (n = 2) | c | **does not hold** |",
            "| `q` (Fig. 14) | 0 | 0.3 [0.2, 0.4] | c | **holds** |",
        ],
    )
    assert _module().main([f"A={a}", f"B={b}"]) == 0
    rows = {
        line.split("`")[1]: line for line in capsys.readouterr().out.splitlines() if "`" in line
    }
    assert rows["b1"].endswith("| yes | **no** (free) |")  # E1 overlaps, free does not
    assert rows["c"].endswith("| **no** | **no** |")  # holds vs does not hold
    assert rows["q"].endswith("| yes | yes |")  # inconclusive is undecided, never "no"


@pytest.mark.parametrize(
    ("script", "args"),
    [
        ("compare_verdicts.py", []),
        ("compare_verdicts.py", ["A={missing}/report.md", "B={missing}/report.md"]),
        ("refresh_docs.py", ["{missing}"]),
        ("unjammed_noise.py", []),
        ("unjammed_noise.py", ["{missing}"]),
        ("periods_measure.py", ["{missing}"]),
        ("discontinuity_periods.py", ["{missing}"]),
        ("discontinuity_periods.py", ["{missing}", "-1e-12"]),  # T_start must be > 0
        ("relax_cap.py", ["{missing}"]),
        ("relax_cap.py", ["{missing}", "{missing}"]),
        ("lammps_bench.py", ["many"]),  # N must be an integer
        ("lammps_bench.py", ["63"]),  # N must be even and >= 64
        ("lammps_bench.py", ["1000", "2000", "3"]),  # at most 2 arguments
        ("lammps_moduli.py", ["--n", "63"]),  # N must be even
        ("lammps_moduli.py", ["--rows", "sticking,nonsense"]),  # an unknown regime
        ("lammps_moduli.py", ["--n", "abc"]),  # not an integer (argparse, one line)
        ("bench_compare.py", ["{missing}", "{missing}"]),  # not checkouts
        ("bench_compare.py", ["--rounds"]),  # an option without its value
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, script: str, args: list[str]) -> None:
    missing = tmp_path / "no-such-run"
    r = subprocess.run(
        [sys.executable, str(DOCS / script), *(a.format(missing=missing) for a in args)],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert r.returncode == 2, r.stderr
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{script}: error: "), r.stderr
