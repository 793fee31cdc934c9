# Default (laptop-safe) Snakemake profile. Snakemake picks it up automatically as the
# workflow-specific profile (profiles/default next to the Snakefile); any option here
# can be overridden on the command line (e.g. --cores 8). Cluster: profiles/slurm.
cores: 2                 # engine jobs are single-threaded (threads: 1, NUMBA_NUM_THREADS=1)
resources:
  - mem_mb=6000          # never schedule more than ~6 GB of jobs at once
rerun-incomplete: true   # a job killed mid-way is rerun, not trusted
rerun-triggers:          # the defaults, spelled out: a changed param/code/input reruns a job
  - mtime
  - params
  - input
  - software-env
  - code
keep-going: true      # independent jobs go on when one fails (as on a cluster)
show-failed-logs: true
latency-wait: 60      # harmless locally; cluster file systems need it
printshellcmds: false
# the greedy job selector instead of the ILP (PuLP + CBC per scheduling pass): no
# priorities or temp files here for the ILP to weigh, and 2.4 s instead of 3.8 s of
# Snakemake's own CPU per 400 jobs (docs/snakemake_timers.md). The rate limiter's
# timers are removed by the workflow itself for a local run (workflow/Snakefile onstart).
scheduler: greedy
