"""One results table: every claim at the default, at the paper's conditions and in the
other studies, and its verdict at the best evidence (docs/verdicts.md has the rule).

**The best-evidence rule** (one rule, the same for every row; :data:`ORDER`): a claim's
verdict is that of the first source in the order

1. **the paper's conditions** (N = 4000, omega = 1e-4, the paper's 2 periods:
   docs/paper_conditions.md), where it judges the claim;
2. **a study that reaches the claim's own range where the default cannot** (the omega
   sweep up to omega tau = 1 for App. A's |G*| ~ omega^(1/2) above omega tau = dZ^2);
3. **the default run** (N = 1000, omega = 2e-3),

that judges it with a verdict other than "not tested". A source that judges a claim
outside the range the claim states (the omega sweep's G(omega) and G'' slope over
omega up to 1, beyond the paper's <= 0.1) is shown and never chosen.

The default's column comes from its claims (the report's own, or the rows of a report's
Summary table); the studies' from their summaries (``jamshear paper-conditions``,
``jamshear beyond``), read from results/ where they ran and from docs/archive otherwise.
A study that is missing or stale shows that in its cells as one phrase.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .verdict import NOT_TESTED, Outcome, combine_all, outcome_of

__all__ = [
    "DEFAULT",
    "ORDER",
    "PAPER_CONDITIONS",
    "STUDY",
    "Row",
    "claims_as_rows",
    "default_claims",
    "render",
    "rows",
    "summary_rows",
    "tally",
]

DEFAULT, PAPER_CONDITIONS, STUDY = "default", "paper's conditions", "beyond the default's range"
#: the best-evidence order
ORDER = (PAPER_CONDITIONS, STUDY, DEFAULT)
#: the paper-conditions summary's claims, by the report's claim key
_PC_CLAIMS = {"scaling_b1": "b1", "scaling_b2": "b2", "scaling_c": "c"}
#: the omega sweep's claims that are judged on the claim's own range there
_OMEGA_OWN_RANGE = {"appA_gstar_sqrt"}
#: the phrase of a source that has no result
NOT_RUN = "not run"


@dataclass
class Row:
    """One claim: its key and paper cell, each source's (verdict, ours) where it judges
    it (None: the source does not judge this claim), the verdict at the best evidence
    and its source."""

    key: str
    where: str
    paper: str
    cells: dict[str, tuple[str, str] | None]
    best: str
    best_from: str


def _pc_cells(pc: Mapping[str, Any] | None) -> dict[str, tuple[str, str]]:
    """The paper-conditions summary's verdicts by claim key."""
    if pc is None:
        return {}
    if not pc.get("claims"):  # no piece has finished: say why in every cell it judges
        stale = [p for p in pc.get("pieces", []) if p.get("source") == "stale archive"]
        phrase = (
            f"stale: made with another config ({stale[0]['name']}: {stale[0]['detail']})"
            if stale
            else NOT_RUN
        )
        return {k: (phrase, "-") for k in [*_PC_CLAIMS, "collapse_one_F"]}
    out = {}
    for key, name in _PC_CLAIMS.items():
        c = (pc.get("claims") or {}).get(name)
        if c is None:
            continue
        ours = "; ".join(f"{r['estimate'].split()[0]}: {r['ours']}" for r in c["rows"])
        verdict = c["verdict"] + (f" ({c['decide']})" if c.get("decide") else "")
        out[key] = (verdict, ours)
    cc = pc.get("collapse_claim")
    if cc:
        rng = cc.get("holds_on")
        where = f"one F on x = {rng[0]:g}-{rng[1]:g}" if rng else "one F on no x window"
        worst = [
            w for w in cc.get("windows", [])
            if (w.get("F_ratio") or {}).get("value") is not None
        ]  # fmt: skip
        far = worst[-1] if worst else None
        tail = (
            f"; F ratio at x = {far['window'][0]:g}-{far['window'][1]:g}: "
            f"{far['F_ratio']['value']:.3g} [{far['F_ratio']['low']:.3g}, "
            f"{far['F_ratio']['high']:.3g}]"
            if far and far["F_ratio"].get("low") is not None
            else ""
        )
        out["collapse_one_F"] = (cc["verdict"], where + tail)
    return out


def _beyond_cells(beyond: Mapping[str, Any] | None) -> dict[str, tuple[str, str]]:
    """The omega sweep's verdicts on the claims it judges on their own range, over its mu
    (one that does not hold refutes a claim about every mu: :func:`combine_all`)."""
    per_mu = ((beyond or {}).get("omega") or {}).get("per_mu") or {}
    out = {}
    for key in _OMEGA_OWN_RANGE:
        parts, ours = [], []
        for mu, claims in sorted(per_mu.items(), key=lambda kv: float(kv[0])):
            for c in claims:
                if c.get("key") == key:
                    parts.append(Outcome(c["verdict"], c.get("decide", "")))
                    if c.get("ours") and c["ours"] != "-":
                        ours.append(f"mu = {mu}: {c['ours']}")
        if parts:
            comb = combine_all(parts)
            out[key] = (comb.verdict, "; ".join(ours) or "-")
    return out


def rows(
    default: Sequence[Mapping[str, str]],
    paper_conditions: Mapping[str, Any] | None,
    beyond: Mapping[str, Any] | None,
    missing: Mapping[str, str] | None = None,
) -> list[Row]:
    """The table: ``default`` the default's claims (``key``, ``where``, ``paper``,
    ``ours``, ``verdict``; a claim the studies judge and the default lacks is added with
    the default's cell "not run"); the two studies' summaries (None where absent);
    ``missing``: a phrase per source that has no summary ("not run", "stale: ...")."""
    missing = dict(missing or {})
    pc, by = _pc_cells(paper_conditions), _beyond_cells(beyond)
    keys = [d["key"] for d in default]
    extra = [k for k in [*pc, *by] if k not in keys]
    base = {d["key"]: d for d in default}
    out = []
    for key in keys + extra:
        d = base.get(key)
        cells: dict[str, tuple[str, str] | None] = {
            DEFAULT: (d["verdict"], d["ours"]) if d else (NOT_RUN, "-"),
            PAPER_CONDITIONS: pc.get(key),
            STUDY: by.get(key),
        }
        for src, phrase in missing.items():
            if cells.get(src) is None and _judges(src, key):
                cells[src] = (phrase, "-")
        best, best_from = NOT_TESTED, DEFAULT
        for src in ORDER:
            cell = cells.get(src)
            if cell is not None and outcome_of(cell[0]) != NOT_TESTED and cell[0] != NOT_RUN \
                    and not cell[0].startswith("stale"):  # fmt: skip
                best, best_from = cell[0], src
                break
        else:
            dv = cells[DEFAULT][0] if cells[DEFAULT] else NOT_RUN
            best = dv if dv.startswith(NOT_TESTED) else f"{NOT_TESTED} (no source judges it)"
        where, paper = (d["where"], d["paper"]) if d else _definition(key)
        out.append(Row(key, where, paper, cells, best, best_from))
    return out


def _judges(src: str, key: str) -> bool:
    if src == PAPER_CONDITIONS:
        return key in _PC_CLAIMS or key == "collapse_one_F"
    if src == STUDY:
        return key in _OMEGA_OWN_RANGE
    return True


def _definition(key: str) -> tuple[str, str]:
    """Where in the paper and what it says, for a claim the default's rows lack (one the
    studies judge): from the claim's own definition."""
    from .claims_collapse import claim_collapse_of_rows

    if key == "collapse_one_F":
        c = claim_collapse_of_rows(None)
        return c.where, c.paper
    return "", ""


def _cell(c: tuple[str, str] | None) -> str:
    if c is None:
        return "-"
    verdict, ours = c
    v = verdict.split(" (")[0] if verdict.startswith("not tested") else verdict
    return f"{ours}: **{v}**" if ours and ours != "-" else f"**{v}**"


def render(table: Sequence[Row], rule_link: str = "docs/verdicts.md") -> list[str]:
    """The table as Markdown lines, with a line naming the rule."""
    out = [
        f"Verdict at the best evidence: the first of the paper's conditions, a study that "
        f"reaches the claim's own range, the default run that judges the claim "
        f"([the rule]({rule_link})).",
        "",
        "| claim | paper | default (N = 1000) | paper's conditions (N = 4000, omega = 1e-4) "
        "| beyond the default's range | at the best evidence |",
        "|---|---|---|---|---|---|",
    ]
    for r in table:
        cells = " | ".join(_cell(r.cells.get(s)) for s in (DEFAULT, PAPER_CONDITIONS, STUDY))
        out.append(
            f"| `{r.key}` ({r.where}) | {r.paper} | {cells} | **{outcome_of(r.best)}** "
            f"({r.best_from}) |"
        )
    return out


def note_best_evidence(claim_list: Sequence[Any], table: Sequence[Row]) -> None:
    """Where a claim's best evidence is not the default run, its "what would decide it"
    says so (in place): the default's own decide text named a run (the paper's N, omega)
    that has been made; the reader is told its verdict there."""
    best = {r.key: r for r in table}
    for c in claim_list:
        r = best.get(c.key)
        if r is None or r.best_from == DEFAULT:
            continue
        cell = r.cells.get(r.best_from)
        said = cell[0] if cell else r.best
        c.decide = (
            c.decide + "; " if c.decide else ""
        ) + f"judged at the best evidence, {r.best_from}: {said}"


def tally(table: Sequence[Row]) -> str:
    """The count of each verdict at the best evidence."""
    from .verdict import OUTCOMES

    n = {v: 0 for v in OUTCOMES}
    for r in table:
        n[outcome_of(r.best)] += 1
    return ", ".join(f"{v}: {n[v]}" for v in OUTCOMES)


def split_row(line: str) -> list[str]:
    """The cells of one Markdown table row; ``\\|`` inside a cell is not a separator."""
    import re

    from jamshear.errors import JamshearError

    body = line.strip()
    if not (body.startswith("|") and body.endswith("|")):
        raise JamshearError(f"not a table row: {line!r}")
    return [c.strip() for c in re.split(r"(?<!\\)\|", body[1:-1])]


def summary_rows(report: str) -> list[dict[str, str]]:
    """The rows of a report's "## Summary" table, each as {column header: cell}."""
    from jamshear.errors import JamshearError

    lines = report.splitlines()
    try:
        start = lines.index("## Summary")
    except ValueError:
        raise JamshearError("no '## Summary' section in the report") from None
    table = []
    for line in lines[start + 1 :]:
        if line.startswith("|"):
            table.append(line)
        elif table or line.startswith("#"):
            break
    if len(table) < 3:
        raise JamshearError("the report's '## Summary' has no table with rows")
    head = split_row(table[0])
    rows_ = [dict(zip(head, split_row(t), strict=True)) for t in table[2:]]
    for key in ("claim", "paper", "verdict"):
        if key not in head:
            raise JamshearError(f"the Summary table has no column {key!r} (has {head})")
    return rows_


def default_claims(report: str) -> list[dict[str, str]]:
    """The default's claims (key, where, paper, ours, verdict) from a report's Summary."""
    import re

    from jamshear.errors import JamshearError

    out = []
    for r in summary_rows(report):
        m = re.match(r"`([^`]+)` \((.*)\)$", r["claim"])
        ours = [k for k in r if k.startswith("ours")]
        if m is None or len(ours) != 1:
            raise JamshearError(f"not a claim row of a report: {r}")
        out.append({"key": m.group(1), "where": m.group(2), "paper": r["paper"],
                    "ours": r[ours[0]], "verdict": r["verdict"].strip().strip("*")})  # fmt: skip
    return out


def claims_as_rows(claim_list: Sequence[Any]) -> list[dict[str, str]]:
    """The report's own claims as :func:`rows`' default input (cells escaped)."""

    def esc(s: str) -> str:
        return str(s).replace("|", "\\|")

    return [{"key": c.key, "where": esc(c.where), "paper": esc(c.paper), "ours": esc(c.ours),
             "verdict": esc(c.verdict)} for c in claim_list]  # fmt: skip
