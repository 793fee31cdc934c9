# Systematics study (issue 17, docs/systematics.md), axis history: the baseline's Eq. 17
# set with the tangential-history rule coulomb-truncate (the spring is cut back to the
# Coulomb cone) instead of the paper's (frozen while sliding, Eq. 7). The history is
# part of the particle system: its own prepare, compressions and phi_c (seeds 1, 2:
# the samples of the Eq. 17 set), from the same seeds.
#   snakemake --cores 2 --configfile config/systematics/history.yaml
systematics:
  name: history
  axis: history
  label: "history rule coulomb-truncate"
  base: config/config.yaml
  phi_c: own
  paired: true
  description: >
    The Eq. 17 set with system.history = coulomb-truncate: own initial states,
    compressions and phi_c of seeds 1, 2.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
system:
  history: coulomb-truncate
phi_c:
  seeds: [1, 2]

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
