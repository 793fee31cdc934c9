"""G and G'' against LAMMPS's pair_style granular on a LAMMPS-made packing
(docs/lammps_moduli.py, docs/validation.md): the cross-check that a faster kernel has
not changed the physics. Skipped where LAMMPS is not installed or does not load
(``pip install lammps mpich``).

Small and short (N = 64, omega = 1e-2, 2 periods, dt = 0.01: ~15 s), all five regimes:
frictionless, sticking (mu = 1), sliding (mu = 0.01, coulomb-truncate), hertz (mu =
100) and hertz + mindlin (mu = 1). At N = 64 the two codes agree to 0.2 % in G and
0.6 % in G''; the tolerance is the issue's 1 %.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "docs" / "lammps_moduli.py"


def _lammps_loads() -> bool:
    code = (
        f"import sys; sys.path.insert(0, {str(REPO / 'docs')!r}); "
        "from lammps_common import open_lammps; open_lammps().close()"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return r.returncode == 0


@pytest.mark.slow
def test_moduli_agree_with_lammps_granular(tmp_path: Path) -> None:
    if not _lammps_loads():
        pytest.skip("LAMMPS is not installed or does not load (pip install lammps mpich)")
    out = tmp_path / "lammps.json"
    args = ["--n", "64", "--omega", "1e-2", "--periods", "2", "--json", str(out)]
    r = subprocess.run(
        [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=900
    )
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    assert sorted(res["rows"]) == sorted(
        ["frictionless", "sticking", "sliding", "hertz", "hertz-mindlin"]
    )
    for name, row in res["rows"].items():
        assert row["lammps"]["periods_measured"] == 1, name
        assert abs(row["rel_diff_G"]) < 0.01, (name, row["rel_diff_G"])
        assert abs(row["rel_diff_G_loss"]) < 0.01, (name, row["rel_diff_G_loss"])
    # the regimes are what they say: no contact slides at mu = 1, some do at mu = 0.01
    assert res["rows"]["sticking"]["jamshear"]["sliding"] == 0
    assert res["rows"]["sliding"]["jamshear"]["sliding"] > 0
