#!/usr/bin/env bash
# Time representative jobs of the default run with two source trees, interleaved.
#
#   bash docs/time_jobs.sh OLD_TREE NEW_TREE [WORKDIR] [REPEATS]
#
# OLD_TREE, NEW_TREE: two checkouts of jamshear (e.g. `git worktree add /tmp/old f2832d2`
# and this one); each job runs with PYTHONPATH=<tree>/src, so each tree's own numba cache
# is used (warm it by running this once before the timed call). WORKDIR (default
# /tmp/jamshear-time-jobs) receives an N = 1000 packing of the default protocol (seed 1,
# prepared and compressed at mu = 0.01 to phi = 0.87 with the OLD tree, ~3 minutes, kept
# for later calls), then, REPEATS (default 3) times, old and new in turn:
#   shear A: phi = 0.87, gamma0 = 1e-4, omega = 2e-3, 3 periods, 500 samples per period
#   shear B: phi = 0.85, gamma0 = 1e-7, the same (the phi_c scan's kind of run)
#   compress: mu = 0.1 from the initial state to phi = 0.86
# Prints one line per job: tree, job, wall s, user s, sys s (GNU time). Quote the minimum
# CPU (user + sys) per tree and job: machines here are noisy. Also checks that the two
# trees' shear outputs are bit-identical (jamshear.engine.io.compare_files, provenance
# and the source path ignored) and says so.
set -euo pipefail
old=${1:?usage: time_jobs.sh OLD_TREE NEW_TREE [WORKDIR] [REPEATS]}
new=${2:?usage: time_jobs.sh OLD_TREE NEW_TREE [WORKDIR] [REPEATS]}
work=${3:-/tmp/jamshear-time-jobs}
repeats=${4:-3}
for t in "$old" "$new"; do
  [ -d "$t/src/jamshear" ] || { echo "time_jobs.sh: error: $t/src/jamshear: no such folder" >&2; exit 2; }
done
mkdir -p "$work" && cd "$work"
js() { local tree=$1; shift; PYTHONPATH="$tree/src" jamshear "$@"; }
if [ ! -f comp.h5 ]; then
  js "$old" prepare --n 1000 --phi 0.75 --seed 1 --out init.h5 --quiet
  js "$old" compress --in init.h5 --mu 0.01 --phi-stop 0.87 --dphi 1e-3 \
    --save-range 0.84:0.87:0.01 --out comp.h5 --quiet
fi
shear_args() {
  case $1 in
    A) echo "--phi 0.87 --gamma0 1e-4" ;;
    B) echo "--phi 0.85 --gamma0 1e-7" ;;
  esac
}
for _ in $(seq "$repeats"); do
  for tree in "$old" "$new"; do
    tag=$(basename "$tree")
    for job in A B; do
      # shellcheck disable=SC2046
      /usr/bin/time -f "$tag shear$job %e wall %U user %S sys" env PYTHONPATH="$tree/src" \
        jamshear shear --in comp.h5 $(shear_args $job) --omega 2e-3 --mu 0.01 --periods 3 \
        --samples-per-period 500 --out "shear$job.$tag.h5" --quiet
    done
    /usr/bin/time -f "$tag compress %e wall %U user %S sys" env PYTHONPATH="$tree/src" \
      jamshear compress --in init.h5 --mu 0.1 --phi-stop 0.86 --dphi 1e-3 \
      --save-range 0.84:0.86:0.01 --out "comp01.$tag.h5" --quiet
  done
done
for f in shearA shearB comp01; do
  python3 - "$f.$(basename "$old").h5" "$f.$(basename "$new").h5" <<'EOF'
import sys
from jamshear.engine.io import compare_files
from jamshear.provenance import VOLATILE_ATTRS
d = compare_files(sys.argv[1], sys.argv[2], VOLATILE_ATTRS | {"source"})
print(f"{sys.argv[1]} vs {sys.argv[2]}:", "bit-identical" if not d else "DIFFER: " + d[0])
EOF
done
