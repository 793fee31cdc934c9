"""The steady tails' pipeline (jamshear.pipeline.steady): the x >= 3 runs of an archived
piece as 6-period shear targets, and the archive step's check that a remade run is the
archived one (period 2 bit for bit) before its later periods are used."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jamshear.analysis.steady import CAP_PERIODS, X_MIN
from jamshear.errors import JamshearError
from jamshear.pipeline import steady
from jamshear.pipeline.archive import default_archive
from jamshear.pipeline.paper_conditions import pieces

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def piece():
    all_pieces = pieces(REPO, default_archive())
    p = next(p for p in all_pieces if p.name == "s1-mu0.1")
    return p, all_pieces


def test_the_tail_runs_of_an_archived_piece_are_its_x_ge_3_runs_as_6_period_targets(piece):
    p, all_pieces = piece
    rows = steady.tail_runs(p, all_pieces, REPO, default_archive())
    assert len(rows) == 13  # the piece's x >= 3 points of the model-free collapse
    assert all(r["x"] >= X_MIN and r["seed"] == 1 and r["mu"] == 0.1 for r in rows)
    assert [r["x"] for r in rows] == sorted((r["x"] for r in rows), reverse=True)
    t = steady.targets(p.cfg, rows)
    assert all(x.endswith(f"_w0.0001_p{CAP_PERIODS}m2.json") and "/moduli/seed1/mu0.1/" in x
               for x in t)  # fmt: skip
    # the 6-period check archived earlier is one of them (phi 0.8332, gamma0 = 1e-3), and
    # its period 2 is the archive's 2-period G
    check = json.loads((REPO / "docs/archive/results/paper-conditions/period-checks/"
                        "mu0.1_phi0.8332_g1e-3_p6.json").read_text())  # fmt: skip
    r = next(r for r in rows if r["phi"] == 0.8332 and r["gamma0"] == 1e-3)
    assert check["periods"][1]["G_storage"] == r["G_2"]


def _fake_runs(root: Path, p, rows, g2_shift: float = 0.0) -> None:
    for r in rows:
        path = root / steady.targets(p.cfg, [r])[0]
        path.parent.mkdir(parents=True, exist_ok=True)
        g = [r["G_2"] * 1.1, r["G_2"] + g2_shift, *[r["G_2"]] * (CAP_PERIODS - 2)]
        per = [{"period": i + 1, "G_storage": v, "G_storage_noise": 1e-6, "G_loss": v / 2,
                "G_loss_noise": 1e-6} for i, v in enumerate(g)]  # fmt: skip
        path.write_text(json.dumps({"periods": per}))


def test_archive_checks_period_2_and_writes_nothing_on_a_mismatch(piece, tmp_path: Path):
    p, all_pieces = piece
    rows = steady.tail_runs(p, all_pieces, REPO, default_archive())[:3]
    archive = tmp_path / "archive"
    _fake_runs(tmp_path, p, rows, g2_shift=1e-12)
    with pytest.raises(JamshearError, match="differs from the archived"):
        steady.archive_piece(p, rows, tmp_path, archive)
    assert not (archive / steady.STEADY_DIR).exists()
    _fake_runs(tmp_path, p, rows)
    out = steady.archive_piece(p, rows, tmp_path, archive)
    doc = steady.load_rows(archive)["s1-mu0.1"]
    assert out.name == "s1-mu0.1.json" and len(doc["runs"]) == 3
    assert all(r["rule"]["status"] == "stationary" for r in doc["runs"])
    assert doc["period2_matches_archive"] is True and doc["cap_periods"] == CAP_PERIODS
    (tmp_path / steady.targets(p.cfg, rows[:1])[0]).unlink()
    with pytest.raises(JamshearError, match="missing or unreadable"):
        steady.archive_piece(p, rows, tmp_path, archive)
    bad = archive / steady.STEADY_DIR / "x.json"
    bad.write_text("{}")
    with pytest.raises(JamshearError, match="not a steady-tails file"):
        steady.load_rows(archive)


def test_the_page_builds_from_remade_runs(piece, tmp_path: Path):
    from jamshear.report.steady import build_summary, render_markdown

    p, all_pieces = piece
    rows = steady.tail_runs(p, all_pieces, REPO, default_archive())
    _fake_runs(tmp_path, p, rows)
    archive = tmp_path / "archive"
    steady.archive_piece(p, rows, tmp_path, archive)
    s = build_summary(all_pieces, steady.load_rows(archive), REPO, default_archive())
    assert s["replaced"] == {"replaced": 13, "dropped": 0, "unmatched": 0}
    # the fake steady G equals G_2: every estimator gives the 2-period numbers
    for est in ("E1", "model_free"):
        for q in ("b1", "b2"):
            a = s["two_period"]["exponents"][est][q]["value"]
            assert s["steady"]["exponents"][est][q]["value"] == pytest.approx(a, rel=1e-9)
    text = render_markdown(s)
    assert "| s1-mu0.1 | 1 | 0.1 | yes | 13 |" in text and "not yet" in text


def test_a_piece_a_session_could_not_finish_is_archived_as_partial(piece, tmp_path: Path):
    from jamshear.report.steady import build_summary, render_markdown

    p, all_pieces = piece
    rows = steady.tail_runs(p, all_pieces, REPO, default_archive())
    _fake_runs(tmp_path, p, rows[:5])
    archive = tmp_path / "archive"
    with pytest.raises(JamshearError, match="missing or unreadable"):
        steady.archive_piece(p, rows, tmp_path, archive)
    steady.archive_piece(p, rows, tmp_path, archive, partial=True)
    doc = steady.load_rows(archive)["s1-mu0.1"]
    assert (len(doc["runs"]), doc["planned"], doc["complete"]) == (5, 13, False)
    s = build_summary(all_pieces, steady.load_rows(archive), REPO, default_archive())
    assert s["replaced"]["replaced"] == 5
    text = render_markdown(s)
    assert "partly (5 of 13)" in text and "the 8 runs not yet remade" in text
