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
