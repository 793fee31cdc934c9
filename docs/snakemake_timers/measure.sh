#!/usr/bin/env bash
# Run the reproducer once in a scratch folder and print its wall time, the snakemake
# process's own CPU (user + system of its threads, /proc/<pid>/stat, sampled every
# 0.5 s; its children, the jobs, not included) and its largest thread count.
#   bash measure.sh LABEL [snakemake options...]      (e.g. --config njobs=100 tsleep=4)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
label=${1:?usage: measure.sh LABEL [snakemake options...]}; shift
work=$(mktemp -d)
cd "$work"
start=$(date +%s.%N)
snakemake -s "$here/Snakefile" --cores 2 "$@" > snakemake.log 2>&1 &
pid=$!
cpu=0; threads=0
while kill -0 "$pid" 2>/dev/null; do
  if stat=$(cat "/proc/$pid/stat" 2>/dev/null); then
    read -r -a f <<< "${stat##*) }"
    cpu=$(( f[11] + f[12] ))
    (( f[17] > threads )) && threads=${f[17]}
  fi
  sleep 0.5
done
wait "$pid" || { echo "$label: snakemake failed, see $work/snakemake.log" >&2; exit 1; }
end=$(date +%s.%N)
tick=$(getconf CLK_TCK)
printf '%s: wall %.1f s, snakemake CPU %.2f s, max threads %d\n' "$label" \
  "$(echo "$end - $start" | bc)" "$(echo "scale=2; $cpu / $tick" | bc)" "$threads"
rm -rf "$work"
