"""``jamshear steady``: the paper-conditions tails remade to steady state.

* ``jamshear steady targets PIECE_CONFIG`` -- print the moduli files of the piece's
  x >= 3 runs with the 6-period protocol (Snakemake targets of the ``shear`` rule);
* ``jamshear steady archive PIECE_CONFIG [--root DIR]`` -- check the remade runs (period
  2 equal to the archive's G, bit for bit) and archive their per-period moduli
  (docs/archive/results/paper-conditions/steady/<piece>.json);
* ``jamshear steady report [--out docs/steady_tails.md]`` -- the page, from the archive
  and whatever has been remade under ``--root``.

Bad input (an unknown piece, a piece not finished, a remade run missing or not the
archived one) is one line and exit 2, and nothing is written.
"""

from __future__ import annotations

import sys
from pathlib import Path

from jamshear.cli.args import Entry, Parser
from jamshear.errors import JamshearError


def _piece(config: str, root: str):
    from jamshear.pipeline.archive import default_archive
    from jamshear.pipeline.paper_conditions import pieces

    archive = default_archive()
    all_pieces = pieces(root, archive)
    want = Path(config).resolve()
    for p in all_pieces:
        if Path(p.path).resolve() == want:
            return p, all_pieces, archive
    names = ", ".join(Path(p.path).name for p in all_pieces)
    raise JamshearError(f"{config} is not a paper-conditions piece (the pieces: {names})")


def main(argv: list[str], entry: Entry | None = None) -> int:
    ap = Parser(prog="jamshear steady", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser)
    for name in ("targets", "archive"):
        p = sub.add_parser(name)
        p.add_argument("piece", help="a config of config/paper-conditions/")
        p.add_argument("--root", default=".", help="where the runs were made (.)")
        if name == "archive":
            p.add_argument(
                "--partial",
                action="store_true",
                help="archive the runs made so far of a piece a session could not finish",
            )
    p = sub.add_parser("report")
    p.add_argument("--root", default=".")
    p.add_argument("--out", default="docs/steady_tails.md")
    a = ap.parse_args(argv)
    try:
        return _run(a)
    except JamshearError as exc:
        print(f"jamshear steady {a.cmd}: error: {exc}", file=sys.stderr)
        return 2


def _run(a) -> int:
    from jamshear.pipeline import steady

    if a.cmd in ("targets", "archive"):
        piece, all_pieces, archive = _piece(a.piece, a.root)
        rows = steady.tail_runs(piece, all_pieces, a.root, archive)
        if a.cmd == "targets":
            print("\n".join(steady.targets(piece.cfg, rows)))
            return 0
        out = steady.archive_piece(piece, rows, a.root, archive, partial=a.partial)
        print(f"wrote {out}")
        return 0
    from jamshear.pipeline.archive import default_archive
    from jamshear.pipeline.paper_conditions import pieces
    from jamshear.provenance import atomic_path
    from jamshear.report.steady import build_summary, render_markdown

    archive = default_archive()
    all_pieces = pieces(a.root, archive)
    docs = steady.load_rows(archive)
    text = render_markdown(build_summary(all_pieces, docs, a.root, archive))
    with atomic_path(a.out) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    print(f"wrote {a.out}")
    return 0
