"""README.md and docs/: the generated blocks are current, every link resolves, the README
stays a front door (at most 260 lines), and its example config is valid.

The blocks between ``<!-- BEGIN name ... -->`` and ``<!-- END name -->`` are written by
docs/refresh_docs.py; ``python3 docs/refresh_docs.py --blocks`` rewrites them from the
committed docs/ when one of these tests says they drifted.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest
import yaml

from jamshear.errors import JamshearError
from jamshear.pipeline import sweep
from jamshear.pipeline.config import load_config

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs"
README = REPO / "README.md"
PAGES = [README, REPO / "CHANGELOG.md", *sorted(DOCS.glob("*.md"))]


def _refresh():
    spec = importlib.util.spec_from_file_location("refresh_docs", DOCS / "refresh_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


R = _refresh()
REPORT = (DOCS / "default_report.md").read_text(encoding="utf-8")


# --------------------------------------------------------------------------- verdicts


@pytest.fixture(scope="module")
def summaries() -> dict:
    """The studies' summaries from the archive (what the results block is made of)."""
    return R.study_summaries(REPO)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("page", "link", "rule"),
    [
        (README, "docs/default_report.md", "docs/verdicts.md"),
        (DOCS / "reproduction.md", "default_report.md", "verdicts.md"),
    ],
)
def test_results_block_is_current(page: Path, link: str, rule: str, summaries: dict) -> None:
    text = page.read_text(encoding="utf-8")
    assert R.extract_block(text, "verdicts") == R.results_block(REPORT, link, rule, summaries), (
        f"{page.name}: the results table differs from docs/default_report.md and the "
        "archived studies: python3 docs/refresh_docs.py --blocks"
    )


def test_readme_results_rows_carry_the_reports_summary_cell_by_cell() -> None:
    """Independent of the generator: every claim of the report's Summary is a row of the
    README's table, in the same order, its default cell the report's own number and
    verdict; the rows after them are claims the studies judge and the report lacks."""
    block = R.extract_block(README.read_text(encoding="utf-8"), "verdicts")
    table = [line for line in block.splitlines() if line.startswith("|")]
    head, rows = R.split_row(table[0]), [R.split_row(t) for t in table[2:]]
    assert head[:3] == ["claim", "paper", "default (N = 1000)"]
    assert head[-1] == "at the best evidence"
    summary = R.summary_rows(REPORT)
    assert len(summary) == 16  # the paper's 15 and App. A's Tighe claim
    for row, s in zip(rows, summary, strict=False):
        assert row[0] == s["claim"] and row[1] == s["paper"]
        verdict = s["verdict"].strip("*")
        verdict = verdict.split(" (")[0] if verdict.startswith("not tested") else verdict
        assert row[2].endswith(f"**{verdict}**"), (row[2], verdict)
        if s["ours (interval, n_samples)"] not in ("-", ""):
            assert row[2].startswith(s["ours (interval, n_samples)"])
    assert [r[0].split("`")[1] for r in rows[16:]] == ["collapse_one_F"]


def test_tally_counts_the_best_evidence_column() -> None:
    block = R.extract_block(README.read_text(encoding="utf-8"), "verdicts")
    m = re.match(
        r"Claims: (\d+); at the best evidence \*\*holds: (\d+), does not hold: (\d+), "
        r"inconclusive at this resolution: (\d+), not tested: (\d+)\*\*",
        block,
    )
    assert m, block[:200]
    n, *counts = (int(x) for x in m.groups())
    table = [line for line in block.splitlines() if line.startswith("|")][2:]
    best = [R.split_row(t)[-1].split("**")[1] for t in table]
    assert len(best) == n
    names = ["holds", "does not hold", "inconclusive at this resolution", "not tested"]
    assert [sum(b == v for b in best) for v in names] == counts
    assert f"commit `{R.report_commit(REPORT)}`" in block
    assert re.fullmatch(r"[0-9a-f]{7}", R.report_commit(REPORT))


def test_fingerprint_block_is_current() -> None:
    text = README.read_text(encoding="utf-8")
    want = R.fingerprint_block(DOCS, R.report_commit(REPORT))
    assert R.extract_block(text, "fingerprints") == want, "python3 docs/refresh_docs.py --blocks"


def test_per_rule_block_has_the_table() -> None:
    block = R.extract_block((DOCS / "performance.md").read_text(encoding="utf-8"), "per-rule")
    table = [line for line in block.splitlines() if line.startswith("|")]
    assert R.split_row(table[0]) == [
        "rule",
        "jobs",
        "wall s (sum)",
        "wall s (mean)",
        "CPU s (sum)",
    ]
    rows = [R.split_row(t) for t in table[2:]]
    jobs = sum(int(r[1]) for r in rows if r[0] != "Snakemake's own process")
    assert f"({jobs} jobs;" in block


def test_rule_table_from_benchmark_files(tmp_path: Path) -> None:
    files = {
        "sim/N64/dphi0.01/runs/seed1/mu0.01/phi0.87/g1e-06_w0.1.tsv": (10.0, 8.0),
        "sim/N64/dphi0.01/runs/seed1/mu0.01/phi0.87/g1e-03_w0.1.tsv": (20.0, 16.0),
        "sim/N64/dphi0.01/compress/seed1/mu0.01.tsv": (5.0, 4.0),
        "sim/N64/initial/seed1.tsv": (3.0, 2.5),
        "figures/fig01.tsv": (2.0, 1.0),
    }
    for rel, (s, cpu) in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(f"s\tcpu_time\n{s}\t{cpu}\n")
    rows = R.rule_rows(tmp_path)
    lines = R.rule_table(rows).splitlines()
    assert lines[2] == "| shear | 2 | 30 | 15.0 | 24 |"
    assert lines[3:] == [
        "| compress | 1 | 5 | 5.0 | 4 |",
        "| prepare | 1 | 3 | 3.0 | 2 |",
        "| fig01 ... fig18 | 1 | 2 | 2.0 | 1 |",
    ]
    assert "(5 jobs;" in R.rule_block(rows, "abc1234")
    # with the run's timing: Snakemake's own CPU and its share of the jobs' (31.5 s)
    block = R.rule_block(rows, "abc1234", {"snakemake_cpu_s": 0.63})
    assert block.splitlines()[-1] == (
        "| Snakemake's own process | - | - | - | 1 (2.00 % of the jobs' CPU) |"
    )
    assert "--timing" in block


def test_per_rule_rows_are_the_default_dags_jobs_only(tmp_path: Path) -> None:
    """A results/ shared with a variant: only the benchmarks of the outputs that
    `snakemake --summary` lists count; a directory output (the bisection's mu0.1) maps to
    its own mu0.1.tsv, not to mu0's (paths.side_path keeps a dotted directory name)."""
    res = tmp_path / "results"
    run = "sim/N64/dphi0.01/runs/seed1/mu0.01/phi0.87/g1e-06_w0.1"
    fine = "sim/N64/dphi0.01/phi_c_fine/seed1"
    for rel in (f"{run}.tsv", f"{fine}/mu0.1.tsv", f"{fine}/mu0.tsv", "sim/N64/other.tsv",
                "systematics/v/dataset.tsv"):  # fmt: skip
        (res / "benchmarks" / rel).parent.mkdir(parents=True, exist_ok=True)
        (res / "benchmarks" / rel).write_text("s\tcpu_time\n1.0\t1.0\n")
    (res / fine / "mu0.1").mkdir(parents=True)  # the bisection's output is a folder
    summary = (
        "output_file\tdate\trule\n"
        f"results/{run}.h5\tx\tshear\n"
        f"results/{run.replace('runs', 'moduli')}.json\tx\tshear\n"
        f"results/{fine}/mu0.1\tx\tphi_c_bisect\n"
    )
    got = R.summary_benchmarks(summary, res)
    assert got == [res / "benchmarks" / f"{fine}/mu0.1.tsv", res / "benchmarks" / f"{run}.tsv"]
    assert R.dag_benchmarks(tmp_path / "elsewhere") is None  # not a results/ folder


# --------------------------------------------------------------------------- block replacement


def _page(content: str = "old\nlines") -> str:
    return (
        "# Title\n\nbefore\n"
        + R.BEGIN.format(name="t")
        + "\n"
        + content
        + "\n"
        + R.END.format(name="t")
        + "\nafter\n"
    )


def test_replace_block_replaces_only_between_the_markers() -> None:
    other = "\n" + R.BEGIN.format(name="u") + "\nkeep me\n" + R.END.format(name="u") + "\ntail\n"
    text = _page() + other
    new = R.replace_block(text, "t", "new\ncontent\n\n")
    begin, end = R.BEGIN.format(name="t"), R.END.format(name="t")
    assert new == text.replace(begin + "\nold\nlines\n" + end, begin + "\nnew\ncontent\n" + end)
    assert R.extract_block(new, "t") == "new\ncontent"
    assert R.extract_block(new, "u") == "keep me"
    assert R.replace_block(new, "t", "new\ncontent") == new  # idempotent


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("no markers at all\n", "found 0 and 0"),
        (_page().replace(R.END.format(name="t"), ""), "found 1 and 0"),
        (_page() + _page(), "found 2 and 2"),
        (R.END.format(name="t") + "\n" + R.BEGIN.format(name="t") + "\n", "comes before"),
    ],
)
def test_replace_block_fails_clearly_without_its_markers(text: str, message: str) -> None:
    with pytest.raises(JamshearError, match="block 't'") as exc:
        R.replace_block(text, "t", "x")
    assert message in str(exc.value)
    with pytest.raises(JamshearError):
        R.extract_block(text, "t")


def test_refresh_file_names_the_page(tmp_path: Path) -> None:
    page = tmp_path / "p.md"
    page.write_text("nothing here\n")
    with pytest.raises(JamshearError, match=r"p\.md: block 'verdicts'"):
        R.refresh_file(page, {"verdicts": "x"})
    assert page.read_text() == "nothing here\n"


def test_summary_parsing_fails_clearly() -> None:
    with pytest.raises(JamshearError, match="no '## Summary'"):
        R.summary_rows("# report\n")
    with pytest.raises(JamshearError, match="not a claim row"):
        from jamshear.report.results_table import default_claims

        default_claims("## Summary\n\n| claim | paper | ours | verdict |\n|---|---|---|---|\n"
                       "| eq16 | x | y | **holds** |\n")  # fmt: skip
    assert R.split_row(r"| a \| b | c |") == [r"a \| b", "c"]


# --------------------------------------------------------------------------- links


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces -> '-'."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip())
    return re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")


def _prose(text: str) -> str:
    """``text`` without fenced code blocks and inline code spans."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            out.append(re.sub(r"`[^`]*`", "", line))
    return "\n".join(out)


def _anchors(page: Path) -> set[str]:
    """The anchors of a page's headings (outside code blocks); a repeated heading gets
    -1, -2, ... as on GitHub."""
    seen: dict[str, int] = {}
    fenced = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        m = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            base = _slug(m.group(1))
            seen[base] = seen.get(base, 0) + 1
    return {f"{b}-{k}" if k else b for b, n in seen.items() for k in range(n)}


def _links(page: Path) -> list[str]:
    text = _prose(page.read_text(encoding="utf-8"))
    return re.findall(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", text)


def test_slug_is_githubs() -> None:
    assert _slug("Where a step goes (per-pass breakdown)") == "where-a-step-goes-per-pass-breakdown"
    assert _slug("The default run, per rule") == "the-default-run-per-rule"
    assert _slug("3b. Restart files (`<run>.restart.h5`)") == "3b-restart-files-runrestarth5"


def test_link_scanner_sees_the_readmes_links() -> None:
    assert len(_links(README)) > 20  # the scanner sees the README's links


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_and_image_resolves(page: Path) -> None:
    bad = []
    for target in _links(page):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(f"{target}: no heading with anchor #{anchor} in {dest.name}")
    assert not bad, f"{page.name}: " + "; ".join(bad)


# --------------------------------------------------------------------------- the README itself


def test_readme_is_a_front_door() -> None:
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 260, f"README.md has {len(lines)} lines (at most 260)"
    text = "\n".join(lines)
    # the commands CI and the quick start rely on, verbatim
    assert "\npython3 -m pytest -q\n" in text
    assert '\npython3 -m pytest -q -m "not slow"\n' in text
    assert (
        "python3 -m venv .venv && . .venv/bin/activate && python3 -m pip install -e "
        '".[dev,slurm]"' in text
    )
    assert "\nsnakemake --cores 2 reproduce-paper\n" in text
    # "exactly what .ci/run runs": the same extras, and the README's command its last line
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert 'python3 -m pip install --quiet -e ".[dev,slurm]"' in ci
    assert ci.strip().splitlines()[-1] == "python3 -m pytest -q"


def test_readme_example_config_is_valid_and_its_counts_current() -> None:
    text = README.read_text(encoding="utf-8")
    m = re.search(r"<!-- example config[^\n]*-->\n```yaml\n(.*?)```", text, re.S)
    assert m, "the README's example config block"
    cfg = load_config(yaml.safe_load(m.group(1)))
    counts = re.search(r"counts (\d+) shear runs \((\d+) of them the phi_c scan\)", text)
    assert counts, "the README's run count of the example"
    assert len(sweep.fixed_runs(cfg)) == int(counts.group(1))
    assert len(sweep.scan_runs(cfg)) == int(counts.group(2))


def test_the_verdict_page_lists_every_tolerance_of_the_rule() -> None:
    """docs/verdicts.md's band table is the rule's own (jamshear.report.verdict)."""
    from jamshear.report.verdict import TOLERANCES

    page = (DOCS / "verdicts.md").read_text(encoding="utf-8")
    rows = [R.split_row(ln) for ln in page.splitlines() if ln.startswith("| ")][1:]
    want = [[c.replace("|", "\\|") for c in row] for row in TOLERANCES]
    assert [r for r in rows if len(r) == 3] == want
