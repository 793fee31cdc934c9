"""Compare the verdicts of several reproduction reports (issue 10, item 8: robustness).

    python3 docs/compare_verdicts.py NAME=results/report.md NAME2=other/report.md ...

Reads the claims table of each report (rows ``| `claim` (...) | paper | ours |
criterion | **verdict** |``) and prints a Markdown table: one row per claim, the
verdict and our number in each report, and whether the decided verdicts agree (a claim
that is "holds" in one report and "does not hold" in another disagrees; "inconclusive"
or "not tested" in either counts as undecided there, never as a disagreement).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

CELL = re.compile(r"(?<!\\)\|")  # a table cell border (escaped \| is text)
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


def main(argv: list[str]) -> int:
    runs = [(a.split("=", 1)[0], Path(a.split("=", 1)[1])) for a in argv]
    tables = {name: verdicts(p) for name, p in runs}
    claims = list(dict.fromkeys(c for t in tables.values() for c in t))
    names = [n for n, _ in runs]
    print("| claim | " + " | ".join(names) + " | decided verdicts agree |")
    print("|---|" + "---|" * len(names) + "---|")
    n_dis = 0
    for c in claims:
        cells, decided = [], set()
        for n in names:
            word, ours = tables[n].get(c, ("-", ""))
            cells.append(f"**{word}**" + (f": {ours}" if ours and ours != "-" else ""))
            if word in DECIDED:
                decided.add(word)
        agree = "yes" if len(decided) <= 1 else "**no**"
        n_dis += agree != "yes"
        print(f"| `{c}` | " + " | ".join(cells) + f" | {agree} |")
    print(f"\n{len(claims)} claims, {n_dis} with disagreeing decided verdicts.")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
