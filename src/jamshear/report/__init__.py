"""The Markdown reproduction report: every claim of the paper, our number, a verdict.

``write_report(dataset_path, analysis_dir, config, out_md, figures_dir=None, extra=None)``
writes the report atomically. ``claims(...)`` returns the list of :class:`Claim`
objects it is built from (for tests and other tools).

Nothing in the report is typed in by hand except the paper's own numbers
(:mod:`jamshear.paper`). Our values come from the dataset (``dataset.nc``) and the
analysis outputs (``phi_c.csv``, ``exponents.json`` with its ``interval`` blocks); every
verdict is one of four outcomes of one rule (:mod:`.verdict`): each claim is a band B
(the paper's statement) and our 68 % interval I over samples; **holds** if I lies in B,
**does not hold** if they are disjoint, **inconclusive at this resolution** otherwise
(with the half-width that would decide), **not tested (reason)** without inputs or with
fewer points than the claim needs. One claim per physical statement.

Layout: :mod:`.verdict` (the rule, the tolerances, the Claim record), :mod:`.claims_data`
(Fig. 1 and App. A claims on the dataset), :mod:`.claims_phi_c` (the jump at phi_c, the
continuous onset, phi_c(mu)), :mod:`.claims` (claims on the fits; :func:`claims`),
:mod:`.render` (Markdown), :mod:`.systematics` (the systematics table, docs/systematics.md,
and its "systematics:" lines in the report).
"""

from __future__ import annotations

from pathlib import Path

from jamshear.figures.inputs import load_analysis, open_xr
from jamshear.provenance import atomic_path

from .claims import claims
from .render import render
from .verdict import (
    FAILS,
    HOLDS,
    INCONCLUSIVE,
    NOT_TESTED,
    TOLERANCES,
    Band,
    Claim,
    Interval,
    Outcome,
    judge,
    judge_entry,
    not_tested,
)

__all__ = [
    "FAILS",
    "HOLDS",
    "INCONCLUSIVE",
    "NOT_TESTED",
    "TOLERANCES",
    "Band",
    "Claim",
    "Interval",
    "Outcome",
    "claims",
    "judge",
    "judge_entry",
    "not_tested",
    "render",
    "write_report",
]


def write_report(
    dataset_path,
    analysis_dir,
    config: dict | None,
    out_md,
    figures_dir=None,
    extra: dict | None = None,
    systematics=None,
    beyond=None,
    paper_conditions=None,
) -> None:
    """Write the Markdown reproduction report to ``out_md`` atomically.

    ``systematics``: the summary JSON of ``jamshear systematics`` (a path), if any;
    ``beyond``: that of ``jamshear beyond`` (a path; its section "Beyond the paper");
    ``paper_conditions``: that of ``jamshear paper-conditions`` (a path). With either of
    the last two the report opens with the results table at the best evidence
    (:mod:`jamshear.report.results_table`)."""
    config = config or {}
    ds = open_xr(dataset_path, "dataset")
    an = load_analysis(analysis_dir)
    out_md = Path(out_md)
    summary, link = None, None
    if systematics is not None:
        from .systematics import read_summary

        summary = read_summary(systematics)
        link = _link(summary.get("doc"), out_md)
        extra = {**(extra or {}), "studies": [_studies_line(systematics, summary)]}
    cl = claims(
        dataset_path,
        analysis_dir,
        config,
        ds=ds,
        analysis=an,
        systematics=summary,
        systematics_link=link,
    )
    lines, b, pc = None, None, None
    if beyond is not None:
        from .beyond import read_summary as read_beyond
        from .beyond import report_lines

        b = read_beyond(beyond)
        blink = _link(b.get("doc"), out_md)
        lines = report_lines(b, blink)
    if paper_conditions is not None:
        from .paper_conditions import SUMMARY_SCHEMA
        from .summary_file import read_summary_file

        pc = read_summary_file(paper_conditions, SUMMARY_SCHEMA)
    table = None
    if b is not None or pc is not None:
        from .results_table import claims_as_rows, note_best_evidence, rows

        missing = {
            src: "not run"
            for src, got in (("paper's conditions", pc), ("beyond the default's range", b))
            if got is None
        }
        table = rows(claims_as_rows(cl), pc, b, missing)
        note_best_evidence(cl, table)
    text = render(
        cl, ds, config, analysis_dir, figures_dir, extra, out_dir=out_md.parent, beyond=lines,
        table=table, rule_link=_rule_link(out_md),
    )  # fmt: skip
    with atomic_path(out_md) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _studies_line(path, summary: dict) -> str:
    """Where the systematics lines come from: how many finished variants were read from
    the archive (docs/archive) and how many ran under this results tree."""
    done = [v for v in summary.get("variants", []) if v.get("status") == "done"]
    kept = [v for v in done if v.get("archived") and not v["archived"].get("stale")]
    return (
        f"studies: {path}: {len(done)} finished systematics variants, {len(kept)} read from "
        f"their archived outputs (docs/archive), {len(done) - len(kept)} run under this "
        "results tree"
    )


def _rule_link(out_md: Path) -> str:
    """The relative link from the report to the repository's docs/verdicts.md."""
    from jamshear.pipeline.repo import repo_root

    return _link(str(repo_root() / "docs" / "verdicts.md"), out_md) or "docs/verdicts.md"


def _link(doc: str | None, out_md: Path) -> str | None:
    """The relative link from the report to a summary's page (its ``doc``), if any."""
    import os

    if not doc:
        return None
    return Path(os.path.relpath(Path(doc).resolve(), out_md.parent.resolve())).as_posix()
