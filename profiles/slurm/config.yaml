# Snakemake 9 profile for SLURM clusters (snakemake-executor-plugin-slurm >= 1.0).
#
#   snakemake --profile profiles/slurm reproduce-paper --configfile config/paper.yaml
#
# Run it on a login/submit node. Docs: docs/slurm.md.
#
# ACCOUNT AND PARTITION: not set here on purpose. Either uncomment the two lines
# under `default-resources` below, or pass them on the command line:
#   snakemake --profile profiles/slurm reproduce-paper --configfile config/paper.yaml \
#       --default-resources slurm_account=myproj slurm_partition=compute \
#       "runtime=30*attempt" "mem_mb=2000*attempt"
# (a --default-resources on the command line replaces the whole list below, hence
# the repeated runtime/mem_mb). Without an account the plugin guesses one from your
# recent jobs (sacct), else submits without -A; without a partition it uses the
# cluster's default partition (the one `sinfo` marks with *).
#
# RESOURCES: runtime (minutes) and mem_mb of the big compute rules (compress,
# shear) are derived from each run's size, N particles x MD steps, by the rules
# themselves (see docs/slurm.md "How resources are derived"); they grow with
# `attempt`, so a job that hit its time or memory limit is retried with more.
# The defaults below only cover rules that declare nothing.

executor: slurm

# At most this many SLURM jobs (group jobs count once) queued or running at a time.
jobs: 100
# Submission rate limit, to be kind to slurmctld.
max-jobs-per-second: 2

# Aggregation, analysis, figures and report are `localrules` in the workflow: they run
# here, on the submit node, with this many cores.
local-cores: 2

# Robustness: retry failed jobs twice (each retry sees attempt = 2, 3 and asks for
# more time and memory), rerun outputs left incomplete by a killed run, keep going
# with independent jobs when one fails, and wait for the shared file system.
retries: 2
rerun-incomplete: true
keep-going: true
latency-wait: 60
printshellcmds: true
show-failed-logs: true

# Status checks: one `sacct` query covers all active jobs. First check 40 s after
# submission; the plugin then backs off by +10 s per quiet round up to 180 s, and
# returns to the initial interval whenever a job finishes.
slurm-init-seconds-before-status-checks: 40
seconds-between-status-checks: 60
max-status-checks-per-second: 0.5
slurm-status-attempts: 5

# SLURM logs: .snakemake/slurm_logs/<rule or group>/<wildcards>/<jobid>.log, removed
# on success, kept for failed jobs (and removed after 10 days).
slurm-delete-logfiles-older-than: 10

# Only for rules that declare nothing themselves (all compute rules do).
default-resources:
  # slurm_account: "myproject"     # <- your SLURM account
  # slurm_partition: "compute"     # <- your partition
  runtime: "30 * attempt"
  mem_mb: "2000 * attempt"
  # CPUs per job: the rule's `threads` (1 unless a rule says otherwise)

# Grouping, so that the queue is not flooded with thousands of minute-long jobs
# (config/paper.yaml: ~1200 shear runs of several minutes, each writing its moduli):
#  * group "run": the shear runs; `group-components: run=2` puts several into one
#    SLURM job (the phi_c bisections, ~35 min each at paper scale, go one by one). Snakemake 9
#    applies group-components once per DAG pass and this workflow's DAG (phi_c
#    checkpoint) has two at start and one more per checkpoint, so run=2 bundles
#    4 runs, at most 8; run=8 would give 64-512 and days-long group jobs.
#  * group "setup": prepare(seed) with its compress(seed, mu) jobs: one job per seed.
# Inside a group job the jobs run side by side on at most `cores` CPUs (below) and one
# after another beyond that; the group's runtime is the sum over those serial layers,
# its mem_mb the sum over one layer. Rules not listed are submitted one job each,
# except the localrules, which never leave the submit node.
groups:
  shear: run
  prepare: setup
  compress: setup
group-components:
  run: 2
# Width of a group job: at most this many CPUs (and jobs side by side) per SLURM job.
cores: 4
