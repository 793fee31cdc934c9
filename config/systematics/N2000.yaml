# Systematics study (issue 17, docs/systematics.md), axis N: the baseline's Eq. 17 set
# at N = 2000 (paper 4000): its own prepare, compressions and phi_c (seeds 1, 2: the
# samples of the Eq. 17 set). Other packings: the shift is unpaired.
#   snakemake --cores 2 --configfile config/systematics/N2000.yaml
systematics:
  name: N2000
  axis: N
  label: "N = 2000"
  base: config/config.yaml
  # about 60 min: the cost model gives 1.01 h on 2 cores (relative runs unresolved,
  # an upper bound), most of it the N = 2000 runs; its own phi_c adds 0.2 h of it
  budget_h: 1.1
  phi_c: own
  description: >
    The Eq. 17 set at N = 2000 with its own initial states, compressions and phi_c.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
system:
  N: 2000
phi_c:
  seeds: [1, 2]

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
