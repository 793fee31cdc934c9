"""The systematics study in the report and in docs/systematics.md (jamshear.report.systematics).

On a hand-made summary with known shifts: each scaling claim gets its "systematics:"
line; a "does not hold" that one axis's shifted interval moves into the paper's band
becomes "inconclusive at this resolution" naming that axis, one that no axis can move
stays; without a summary nothing changes. The Markdown has a table per axis and a
conclusion filled from the numbers; the table command's bad input is one line, exit 2.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

from jamshear.report import systematics as rs
from jamshear.report.claims import claims_scaling
from jamshear.report.render import render
from jamshear.report.verdict import FAILS, INCONCLUSIVE

REPO = Path(__file__).resolve().parents[2]


def _block(v, lo, hi, n=2):
    return {
        "value": v,
        "stderr": 0.01,
        "interval": {
            "low": lo,
            "high": hi,
            "level": 0.68,
            "method": "jackknife-seeds",
            "n_samples": n,
            "phi_c_shift": None,
        },
        "n_points": 50,
        "reason": None,
    }


#: b1 far below the paper's band [0.95, 1.05] in both estimates; b2 inside its band
EXPS = {
    "scaling": {
        "b1": _block(0.78, 0.75, 0.81),
        "b2": _block(0.9, 0.88, 0.92),
        "c": _block(0.77, 0.75, 0.79),
        "n_points": 50,
    },
    "scaling_model_free": {
        "b1": _block(0.83, 0.81, 0.85),
        "b2": _block(0.91, 0.89, 0.93),
        "c": _block(0.70, 0.6, 0.8),
        "n_points": 20,
    },
}


def _shift(v, lo, hi, verdict):
    return {
        "value": v,
        "low": lo,
        "high": hi,
        "n_samples": 2,
        "method": "paired",
        "verdict": verdict,
        "gap_fraction": None,
    }


NOISE = "not beyond the noise"
ZERO = (0.0, -0.01, 0.01, NOISE)


def _entry(name, axis, b1, b1_mf):
    sh = {
        est: {"b1": _shift(*b), "b2": _shift(*ZERO), "c": _shift(*ZERO), "b2c": _shift(*ZERO)}
        for est, b in (("E1", b1), ("model_free", b1_mf))
    }
    return {
        "name": name,
        "axis": axis,
        "label": f"{axis} label",
        "shift": sh,
        "paired": True,
        "exponents": {},
        "baseline_exponents": {},
        "status": "done",
    }


def _summary(*entries):
    return {
        "schema": "jamshear.systematics",
        "schema_version": 1,
        "variants": list(entries),
        "analysis_axes": [],
        "paper": {"b1": 1.0, "b2": 0.9, "c": 1.13, "b2c": 1.017},
    }


def _claims():
    return {c.key: c for c in claims_scaling(copy.deepcopy(EXPS))}


def test_claims_without_a_summary_are_unchanged():
    before = _claims()
    assert before["scaling_b1"].verdict == FAILS and before["scaling_b2"].verdict != FAILS
    after = _claims()
    rs.apply_systematics(list(after.values()), _summary())  # no shifts at all
    for k, c in after.items():
        assert (c.verdict, c.decide, c.systematics) == (before[k].verdict, before[k].decide, "")
    text = render(list(after.values()), None, {}, "analysis")
    assert "- systematics:" not in text


def test_an_axis_that_moves_b1_into_the_band_makes_it_inconclusive():
    big = _entry(
        "N4000", "N", (0.20, 0.15, 0.25, "toward the paper"), (0.12, 0.10, 0.14, "toward the paper")
    )
    small = _entry(
        "periods8",
        "periods",
        (0.01, 0.0, 0.02, "not beyond the noise"),
        (0.01, -0.01, 0.03, "not beyond the noise"),
    )
    cl = _claims()
    rs.apply_systematics(list(cl.values()), _summary(small, big))
    b1 = cl["scaling_b1"]
    # E1 [0.75, 0.81] + [0.15, 0.25] = [0.90, 1.06] meets the band [0.95, 1.05]
    assert b1.verdict == INCONCLUSIVE
    assert "N label" in b1.decide and "periods label" not in b1.decide
    # the line names the largest shift first, both estimates, and links the doc
    assert b1.systematics.startswith("largest shifts of b1: N label: E1 +0.200 [+0.150, +0.250]")
    assert "(toward the paper)" in b1.systematics and rs.LINK in b1.systematics
    assert b1.systematics.index("N label") < b1.systematics.index("periods label")
    # c: no axis moves it (shifts of 0 +- 0.01): it still does not hold, with its line
    assert cl["scaling_c"].verdict == FAILS and cl["scaling_c"].systematics
    text = render(list(cl.values()), None, {}, "analysis")
    assert "- systematics: largest shifts of b1" in text


def test_several_deciding_axes_are_listed_apart():
    """Two axes that each move b1 into the band: the decide line counts them and
    separates their labels (which hold commas) by semicolons; one axis reads as before."""
    a = _entry("N4000", "N", (0.20, 0.15, 0.25, "toward the paper"), ZERO)
    b = _entry("periods8", "periods", (0.18, 0.14, 0.22, "toward the paper"), ZERO)
    a["label"] = "N = 4000, mu = 0.01, 0.1"
    cl = _claims()
    rs.apply_systematics(list(cl.values()), _summary(a, b))
    d = cl["scaling_b1"].decide
    assert "the shift of each of 2 axes moves the interval into the band" in d
    assert "(N = 4000, mu = 0.01, 0.1; periods label)" in d
    cl = _claims()
    rs.apply_systematics(list(cl.values()), _summary(b))
    assert cl["scaling_b1"].decide.startswith(
        "systematics: the shift of periods label moves the interval into the band; "
        "that axis decides it"
    )


def test_a_shift_that_stops_short_of_the_band_keeps_does_not_hold():
    short = _entry(
        "omega",
        "omega",
        (0.05, 0.04, 0.06, "toward the paper"),
        (0.02, 0.01, 0.03, "toward the paper"),
    )
    cl = _claims()
    rs.apply_systematics(list(cl.values()), _summary(short))
    # E1 [0.79, 0.87] and model-free [0.82, 0.88]: both still below 0.95
    assert cl["scaling_b1"].verdict == FAILS and "omega label" in cl["scaling_b1"].systematics


def test_the_continuous_onset_is_judged_on_every_mu_with_b2c():
    """The onset claim (combine_all over mu, band s > 0.5): an axis whose b2 c shift
    lifts every failing mu's interval past 0.5 makes it inconclusive."""
    import math

    from jamshear.report.verdict import Band, Claim, Interval, Outcome

    def claim():
        c = Claim("continuous_onset", "Eq. 25", "onset", "s = b2 c", verdict=FAILS)
        c.rows = [("mu = 0.01", Interval(0.3, 0.2, 0.4, 2), Outcome(FAILS))]
        c.band_range, c.combine = Band(0.5, math.inf), "all"
        return c

    lift = _entry("x", "N", ZERO, ZERO)
    for est in ("E1", "model_free"):
        lift["shift"][est]["b2c"] = _shift(0.3, 0.2, 0.4, "toward the paper")
    c = claim()
    rs.apply_systematics([c], _summary(lift))
    assert c.verdict == INCONCLUSIVE and "N label" in c.decide
    assert c.systematics.startswith("largest shifts of b2 c: N label")
    c = claim()
    rs.apply_systematics([c], _summary(_entry("y", "omega", ZERO, ZERO)))
    assert c.verdict == FAILS


def test_markdown_has_a_table_per_axis_and_a_conclusion():
    done = _entry(
        "N4000", "N", (0.20, 0.15, 0.25, "toward the paper"), (0.12, 0.10, 0.14, "toward the paper")
    )
    ex = {
        e: {
            q: {"value": 0.8, "low": 0.75, "high": 0.85, "n_samples": 2}
            for q in ("b1", "b2", "c", "b2c")
        }
        for e in ("E1", "model_free")
    }
    done.update(
        exponents=ex,
        baseline_exponents=ex,
        paper=True,
        description="N = 4000.",
        config="config/systematics/N4000.yaml",
        cost={"wall_h": 1.7, "budget_h": 2.5},
        measured=None,
    )
    pending = {
        "name": "omega1e-4",
        "axis": "omega",
        "label": "omega = 1e-4",
        "status": "not yet run",
        "config": "config/systematics/omega1e-4.yaml",
        "cost": {"wall_h": 1.4, "budget_h": 2.5},
        "paired": True,
    }
    base = {
        "name": "baseline",
        "axis": "baseline",
        "label": "default",
        "status": "done",
        "config": "config/systematics/baseline.yaml",
        "cost": {"wall_h": 0.0, "budget_h": 1.0},
    }
    s = _summary(base, done, pending)
    s["baseline"] = {"exponents": ex}
    s["extrapolation"] = {
        "axes": ["N label"],
        "missing": ["omega = 1e-4"],
        "E1": {q: {"value": 1.0, "low": 0.9, "high": 1.1} for q in "b1 b2 c".split()},
        "model_free": {},
    }
    text = rs.render_markdown(s)
    assert "### Axis `N`" in text and "### Axis `omega`" in text
    assert "| shift (paired) | E1 | +0.200 [+0.150, +0.250]: **toward the paper**" in text
    assert "Not yet run (see the commands above)." in text  # the omega axis
    assert "- **b1 (E1)**: baseline 0.800, paper 1.000, gap +0.200." in text
    assert "not yet run: omega = 1e-4" in text
    assert "`N4000` (N label), E1: b1 = 0.800 [0.750, 0.850]" in text
    assert "| `omega1e-4` | omega | omega = 1e-4 |" in text


def test_a_subset_variants_gap_fraction_names_its_subsets_baseline():
    """The shift of a variant compared on a subset (omega1e-4) is a fraction of the gap
    of the baseline on that subset (0.9 -> 1.0 here: 0.05 is 50 %), not of the whole-set
    gap printed at the head of the line (0.8 -> 1.0); the line says which."""
    v = _entry("omega1e-4", "omega", (0.05, 0.04, 0.06, "toward the paper"), ZERO)
    v["shift"]["E1"]["b1"]["gap_fraction"] = 0.5
    v["compare"] = {"scaling_mu": [0.01, 0.1]}
    v["baseline_exponents"] = {"E1": {"b1": {"value": 0.9, "low": 0.85, "high": 0.95}}}
    w = _entry("N2000", "N", (0.05, 0.04, 0.06, "toward the paper"), ZERO)
    w["shift"]["E1"]["b1"]["gap_fraction"] = 0.25
    for e in (v, w):
        e.update(
            config=f"config/systematics/{e['name']}.yaml", cost={"wall_h": 1.0, "budget_h": 2.0}
        )
    s = _summary(v, w)
    s["baseline"] = {"exponents": {"E1": {"b1": {"value": 0.8, "low": 0.7, "high": 0.9}}}}
    text = rs.render_markdown(s)
    line = next(ln for ln in text.splitlines() if ln.startswith("- **b1 (E1)**"))
    assert "baseline 0.800, paper 1.000, gap +0.200." in line
    assert "(toward the paper, 50 % of the gap on its subset, baseline there 0.900)" in line
    assert "(toward the paper, 25 % of the gap)" in line  # a whole-set variant: as before


def test_a_compared_subset_variant_also_shows_its_whole_set():
    """A variant with systematics.compare (N4000: its shift on the subset it shares with
    the baseline) gets a "whole set" row per estimate, and its whole set -- not the
    compared subset -- is what it measured "at the paper's conditions"."""
    v = _entry("N4000", "N", ZERO, ZERO)
    ex = {e: {q: {"value": 0.8, "low": 0.7, "high": 0.9} for q in rs.Q_LABEL} for e in rs.EST_LABEL}
    full = {
        e: {q: {"value": 0.95, "low": 0.9, "high": 1.0} for q in rs.Q_LABEL} for e in rs.EST_LABEL
    }
    v.update(
        exponents=ex,
        baseline_exponents=ex,
        exponents_full=full,
        compare={"scaling_mu": [0.01, 0.1], "scaling_dphi_min": 4e-4},
        paper=True,
        config="config/systematics/N4000.yaml",
        cost={"wall_h": 1.7, "budget_h": 2.5},
    )
    s = _summary(v)
    s["baseline"] = {"exponents": ex}
    text = rs.render_markdown(s)
    assert "| `N4000` as compared | E1 | 0.800 [0.700, 0.900]" in text
    assert "| `N4000` whole set | E1 | 0.950 [0.900, 1.000]" in text
    assert "on the subset scaling_mu = [0.01, 0.1], scaling_dphi_min = 0.0004" in text
    measured = text.split("Measured directly")[1]
    assert "`N4000` (N label), E1: b1 = 0.950 [0.900, 1.000]" in measured
    # a variant without compare keeps its single row
    del v["exponents_full"]
    text = rs.render_markdown(_summary(v) | {"baseline": {"exponents": ex}})
    assert "| `N4000` | E1 | 0.800" in text and "whole set" not in text


def test_read_summary_checks_the_schema(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps(_summary()))
    assert rs.read_summary(p)["schema"] == "jamshear.systematics"
    p.write_text(json.dumps({"schema": "other"}))
    with pytest.raises(Exception, match="not a jamshear.systematics"):
        rs.read_summary(p)


@pytest.mark.parametrize(
    "args",
    [
        ["--configs", "config/config.yaml"],  # not a variant
        ["--configs", "config/systematics/periods8.yaml"],  # no baseline
        ["--configs", "{tmp}/missing.yaml"],
    ],
)
def test_table_command_bad_input_is_one_line_and_exit_2(tmp_path, args, capsys, monkeypatch):
    from jamshear.cli import main

    monkeypatch.chdir(REPO)
    argv = [a.format(tmp=tmp_path) for a in args]
    with pytest.raises(SystemExit) if "missing" in args[-1] else _nothing():
        rc = main(["systematics", *argv, "--out", str(tmp_path / "s.md")])
        assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jamshear systematics: error: "), err


def _nothing():
    import contextlib

    return contextlib.nullcontext()


def test_table_command_as_a_process(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "systematics", "--configs",
         "config/systematics/periods8.yaml", "--out", str(tmp_path / "s.md")],
        capture_output=True, text=True, cwd=REPO, check=False,
    )  # fmt: skip
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip() == (
        "jamshear systematics: error: need exactly one baseline variant "
        "(systematics.axis: baseline), found 0"
    )


@pytest.mark.slow
def test_docs_systematics_md_is_the_table_commands_output(tmp_path):
    """docs/systematics.md is what `jamshear systematics` writes from the committed
    archive alone (docs/archive, an empty --root): every number on the page comes from
    finished runs kept in the repository. Regenerate with the command after archiving."""
    out = tmp_path / "systematics.md"
    cmd = [sys.executable, "-m", "jamshear.cli", "systematics", "--root", str(tmp_path)]
    r = subprocess.run(
        [*cmd, "--out", str(out), "--json", str(tmp_path / "s.json")],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    text = (REPO / "docs" / "systematics.md").read_text()
    assert text == out.read_text(), (
        "docs/systematics.md is not the table command's output from docs/archive: "
        "jamshear systematics --root <empty dir> --out docs/systematics.md"
    )
    for p in sorted((REPO / "config" / "systematics").glob("*.yaml")):
        assert f"`{p.stem}`" in text, p.stem


def test_an_axis_away_from_the_papers_protocol_cannot_make_it_inconclusive():
    """The same shift as N4000's above, from an axis whose setting is not the paper's
    (``paper: false``, e.g. a narrower x window or the coulomb-truncate rule): b1 keeps
    "does not hold", its line still names the shift; with ``paper: null`` (a setting the
    paper does not state) it may decide, as with ``paper: true``."""
    for paper, verdict in ((False, FAILS), (None, INCONCLUSIVE), (True, INCONCLUSIVE)):
        e = _entry(
            "x_max30", "x_window", (0.20, 0.15, 0.25, "toward the paper"),
            (0.12, 0.10, 0.14, "toward the paper"),
        )  # fmt: skip
        e["paper"] = paper
        cl = _claims()
        rs.apply_systematics(list(cl.values()), _summary(e))
        assert cl["scaling_b1"].verdict == verdict, paper
        assert "x_window label" in cl["scaling_b1"].systematics
