"""Two source trees' ``jamshear bench``, interleaved in one run (the machines drift).

    python3 docs/bench_compare.py OLD_TREE NEW_TREE [--n 1000 4000] [--rounds 3]

OLD_TREE and NEW_TREE are checkouts (``git worktree add /tmp/old <commit>``); each bench
runs in its own process with ``PYTHONPATH=<tree>/src`` and one numba thread, the two
trees alternating, ``--rounds`` times per N. Prints, per N, the best ns per
particle-step of each tree, their ratio, and each tree's per-pass figures of its best
run (``jamshear bench --json``'s breakdown; a pass that a tree fused into another is
absent from its column), plus the start-up time each bench printed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from jamshear.cli.args import Parser
from jamshear.errors import JamshearError, script_exit


def _bench(tree: Path, n: int, phi: float, mu: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), NUMBA_NUM_THREADS="1")
    cmd = [
        sys.executable,
        "-c",
        "import sys; from jamshear.cli import main; sys.exit(main())",
        "bench",
        "--n",
        str(n),
        "--phi",
        str(phi),
    ]
    cmd += ["--mu", str(mu), "--json"]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise JamshearError(f"bench in {tree} failed: {res.stderr.strip().splitlines()[-1:]}")
    return json.loads(res.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = Parser(prog="bench_compare.py", description=__doc__.split("\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 4000])
    ap.add_argument("--phi", type=float, default=0.87)
    ap.add_argument("--mu", type=float, default=0.01)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    for tree in (args.old, args.new):
        if not (tree / "src" / "jamshear").is_dir():
            raise JamshearError(f"{tree}: not a jamshear checkout (no src/jamshear)")
    if args.rounds < 1:
        raise JamshearError(f"--rounds {args.rounds}: must be >= 1")
    for n in args.n:
        runs: dict[str, list[dict]] = {"old": [], "new": []}
        for _ in range(args.rounds):
            runs["old"].append(_bench(args.old, n, args.phi, args.mu))
            runs["new"].append(_bench(args.new, n, args.phi, args.mu))
        best = {k: min(v, key=lambda r: r["ns_per_particle_step"]) for k, v in runs.items()}
        o, w = best["old"], best["new"]
        print(f"N = {n}, phi = {args.phi}, mu = {args.mu}, {o['machine']}")
        print(
            f"  step: old {o['ns_per_particle_step']:.1f} ns, new {w['ns_per_particle_step']:.1f}"
            f" ns per particle-step (best of {args.rounds}; all old "
            + ", ".join(f"{r['ns_per_particle_step']:.1f}" for r in runs["old"])
            + "; all new "
            + ", ".join(f"{r['ns_per_particle_step']:.1f}" for r in runs["new"])
            + f"), new/old {w['ns_per_particle_step'] / o['ns_per_particle_step']:.3f}"
        )
        print(f"  start-up s: old {o['startup_s']:.2f}, new {w['startup_s']:.2f}")
        names = list(o["passes_ns_per_particle"])
        names += [k for k in w["passes_ns_per_particle"] if k not in names]
        for name in names:
            a = o["passes_ns_per_particle"].get(name)
            b = w["passes_ns_per_particle"].get(name)
            fa = f"{a:.1f}" if a is not None else "-"
            fb = f"{b:.1f}" if b is not None else "-"
            print(f"  {name:16s} old {fa:>6s}  new {fb:>6s} ns per particle")
    return 0


if __name__ == "__main__":
    script_exit(main, "bench_compare.py")
