"""Compare the verdicts of several reproduction reports (issue 10, item 8: robustness).

    python3 docs/compare_verdicts.py NAME=results/report.md NAME2=other/report.md ...

Reads the claims table of each report (rows ``| `claim` (...) | paper | ours |
criterion | **verdict** |``) and prints a Markdown table: one row per claim, the
verdict and our number in each report, and whether the decided verdicts agree (a claim
that is "holds" in one report and "does not hold" in another disagrees; "inconclusive"
or "not tested" in either counts as undecided there, never as a disagreement), and
whether our numbers agree: each ``value [low, high]`` of a claim's cell against the
one with the same label in the other reports (the 68 % intervals overlap or not; with
two independent sets of samples about one in four true pairs of 68 % intervals fails
to overlap when both are right-sized, so a few "no" are expected, many are not).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from jamshear.errors import JamshearError, need_file, script_exit

CELL = re.compile(r"(?<!\\)\|")  # a table cell border (escaped \| is text)
NUM = r"-?\d[\d.]*(?:e[-+]?\d+)?"
INTERVAL = re.compile(rf"({NUM}) \[({NUM}), ({NUM})\]")
DECIDED = ("holds", "does not hold")


def verdicts(path: Path) -> dict[str, tuple[str, str]]:
    """claim -> (verdict word(s), our number) of one report's claims table."""
    out = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in CELL.split(line.strip())]
        if len(cells) != 7 or not cells[1].startswith("`") or not cells[5].startswith("**"):
            continue
        claim = cells[1].split("`")[1]
        v = cells[5].strip("*").strip()
        word = next((d for d in (*DECIDED, "inconclusive", "not tested") if v.startswith(d)), v)
        out[claim] = (word, cells[3])
    return out


def intervals(ours: str) -> dict[str, tuple[float, float, float]]:
    """label -> (value, low, high) of each ``value [low, high]`` of one cell.

    The label is the text before the number in its ``;``-separated part ("E1:",
    "dphi = 0.03: slope =", ...), so that parts are compared with their namesakes.
    """
    out = {}
    for part in ours.split(";"):
        m = INTERVAL.search(part)
        if m:
            label = part[: m.start()].strip()
            out[label] = (float(m[1]), float(m[2]), float(m[3]))
    return out


def overlap(cells: list[str]) -> str:
    """'yes' if each labelled interval overlaps its namesakes in the other reports."""
    ivs = [intervals(c) for c in cells]
    if len(ivs) < 2:
        return "-"
    common = [k for k in ivs[0] if all(k in v for v in ivs[1:])]
    if not common:
        return "-"
    bad = [k for k in common if max(v[k][1] for v in ivs) > min(v[k][2] for v in ivs)]
    if not bad:
        return "yes"
    return "**no**" + (
        f" ({', '.join(k.rstrip(':= ') or '-' for k in bad)})" if len(common) > 1 else ""
    )


def main(argv: list[str]) -> int:
    if len(argv) < 2 or any("=" not in a for a in argv):
        raise JamshearError(f"arguments {argv}: need two or more NAME=path/to/report.md")
    runs = [(a.split("=", 1)[0], Path(a.split("=", 1)[1])) for a in argv]
    for _, p in runs:
        need_file(p, "report.md of a finished run")
    tables = {name: verdicts(p) for name, p in runs}
    claims = list(dict.fromkeys(c for t in tables.values() for c in t))
    names = [n for n, _ in runs]
    print("| claim | " + " | ".join(names) + " | decided verdicts agree | intervals overlap |")
    print("|---|" + "---|" * len(names) + "---|---|")
    n_dis = n_apart = 0
    for c in claims:
        cells, decided, raw = [], set(), []
        for n in names:
            word, ours = tables[n].get(c, ("-", ""))
            cells.append(f"**{word}**" + (f": {ours}" if ours and ours != "-" else ""))
            raw.append(ours)
            if word in DECIDED:
                decided.add(word)
        agree = "yes" if len(decided) <= 1 else "**no**"
        ov = overlap(raw)
        n_dis += agree != "yes"
        n_apart += ov.startswith("**no")
        print(f"| `{c}` | " + " | ".join(cells) + f" | {agree} | {ov} |")
    print(
        f"\n{len(claims)} claims, {n_dis} with disagreeing decided verdicts, "
        f"{n_apart} whose intervals do not overlap."
    )
    return 0


if __name__ == "__main__":
    script_exit(lambda: main(sys.argv[1:]), "compare_verdicts.py")
