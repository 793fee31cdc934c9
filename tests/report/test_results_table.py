"""The results table (jamshear.report.results_table): one best-evidence rule for every
row, the sources' cells, and a missing study as one phrase."""

from __future__ import annotations

from types import SimpleNamespace

from jamshear.report import results_table as T

DEFAULT = [
    {"key": "eq16", "where": "Eq. (16)", "paper": "Delta > 0", "ours": "0.37 [0.36, 0.38]",
     "verdict": "holds"},
    {"key": "scaling_b1", "where": "Eq. (20)", "paper": "1 ± 0.02", "ours": "E1: 0.79",
     "verdict": "inconclusive at this resolution"},
    {"key": "scaling_c", "where": "Eq. (20)", "paper": "1.13 ± 0.02", "ours": "E1: 0.79",
     "verdict": "inconclusive at this resolution"},
    {"key": "appA_G_omega", "where": "App. A", "paper": "flat", "ours": "0.03",
     "verdict": "holds"},
    {"key": "appA_gstar_sqrt", "where": "App. A", "paper": "1/2", "ours": "-",
     "verdict": "not tested (fewer than 2 omegas)"},
]  # fmt: skip
PC = {
    "claims": {
        "b1": {"rows": [{"estimate": "E1 fit", "ours": "0.58"},
                        {"estimate": "model-free", "ours": "0.92"}],
               "verdict": "does not hold", "decide": ""},
        "c": {"rows": [{"estimate": "E1 fit", "ours": "n/a"},
                       {"estimate": "model-free", "ours": "n/a"}],
              "verdict": "not tested (no interval over samples)", "decide": ""},
    },
    "collapse_claim": {
        "verdict": "does not hold", "holds_on": [0.3, 3.0],
        "windows": [{"window": [10.0, 30.0], "F_ratio": {"value": 0.19, "low": 0.14,
                                                          "high": 0.26}}],
    },
}  # fmt: skip
BEYOND = {
    "omega": {
        "per_mu": {
            "1": [{"key": "appA_gstar_sqrt", "verdict": "does not hold", "ours": "0.8"},
                  {"key": "appA_G_omega", "verdict": "does not hold", "ours": "2.0"}],
            "0.01": [{"key": "appA_gstar_sqrt", "verdict": "not tested (no omega)",
                      "ours": "-"}],
        }
    }
}  # fmt: skip


def by_key(table):
    return {r.key: r for r in table}


def test_the_best_evidence_is_the_first_source_that_judges_the_claim():
    t = by_key(T.rows(DEFAULT, PC, BEYOND))
    assert (t["eq16"].best, t["eq16"].best_from) == ("holds", T.DEFAULT)
    # the paper's conditions first
    assert (t["scaling_b1"].best, t["scaling_b1"].best_from) == (
        "does not hold",
        T.PAPER_CONDITIONS,
    )
    assert t["scaling_b1"].cells[T.PAPER_CONDITIONS] == (
        "does not hold",
        "E1: 0.58; model-free: 0.92",
    )
    # a source that does not test it is passed over: the default decides c
    assert t["scaling_c"].best_from == T.DEFAULT
    # the omega sweep decides the claim whose own range it reaches (one mu refutes it) ...
    assert (t["appA_gstar_sqrt"].best, t["appA_gstar_sqrt"].best_from) == ("does not hold", T.STUDY)
    # ... and never one it judges outside the claim's range
    assert t["appA_G_omega"].cells[T.STUDY] is None and t["appA_G_omega"].best_from == T.DEFAULT
    # the collapse: judged at the paper's conditions, not run at this default
    c = t["collapse_one_F"]
    assert c.cells[T.DEFAULT] == (T.NOT_RUN, "-") and c.best == "does not hold"
    assert "one F on x = 0.3-3" in c.cells[T.PAPER_CONDITIONS][1]
    assert list(t) == [*(d["key"] for d in DEFAULT), "collapse_one_F"]  # fmt: skip


def test_a_missing_study_is_one_phrase_and_the_default_decides():
    missing = {T.PAPER_CONDITIONS: "not run", T.STUDY: "stale: made with another config"}
    t = by_key(T.rows(DEFAULT, None, None, missing))
    assert t["scaling_b1"].cells[T.PAPER_CONDITIONS] == ("not run", "-")
    assert t["appA_gstar_sqrt"].cells[T.STUDY] == ("stale: made with another config", "-")
    assert t["eq16"].cells[T.PAPER_CONDITIONS] is None  # not a claim that study judges
    assert t["scaling_b1"].best_from == T.DEFAULT
    lines = T.render(list(t.values()))
    assert lines[2].startswith("| claim | paper | default (N = 1000)")
    assert "**not run**" in lines[4 + 1]  # scaling_b1's paper-conditions cell
    assert T.tally(list(t.values())).startswith("holds: 2, does not hold: 0")


def test_the_default_report_says_where_a_claim_was_decided():
    claims = [SimpleNamespace(key="scaling_b1", decide="systematics: run at its setting"),
              SimpleNamespace(key="eq16", decide="")]  # fmt: skip
    T.note_best_evidence(claims, T.rows(DEFAULT, PC, BEYOND))
    assert claims[0].decide.endswith(
        "judged at the best evidence, paper's conditions: does not hold"
    )
    assert claims[1].decide == ""


def test_a_study_whose_pieces_are_stale_says_so_and_the_default_decides():
    pc = {"claims": {}, "pieces": [{"name": "s1-mu0.1", "source": "stale archive",
                                    "detail": "system.N"}]}  # fmt: skip
    t = by_key(T.rows(DEFAULT, pc, None))
    assert (
        t["scaling_b1"].cells[T.PAPER_CONDITIONS][0].startswith("stale: made with another config")
    )
    assert t["scaling_b1"].best_from == T.DEFAULT
    assert t["collapse_one_F"].best == "not tested (no source judges it)"
    t = by_key(T.rows(DEFAULT, {"claims": {}, "pieces": []}, None))
    assert t["scaling_b1"].cells[T.PAPER_CONDITIONS] == (T.NOT_RUN, "-")
