# Systematics study (issue 17, docs/systematics.md): the baseline every variant is
# compared with -- the default config restricted to its Eq. 17 set: the fig05 blocks
# (the x <= 30 window and the x >> 1 tail of mu = 0.01, 0.1) and fig09's G_lin anchors
# (gamma0 = 1e-7) at mu = 1e-3, 1e-2, 0.1, seeds 1 and 2, with the default's phi_c.
# Every run of it is a run of the default: after `snakemake --cores 2 reproduce-paper`
# only the aggregate, analysis, two figures and the report are new (seconds).
#   snakemake --cores 2 --configfile config/systematics/baseline.yaml
systematics:
  name: baseline
  axis: baseline
  label: "default protocol (N = 1000, omega = 2e-3, 3 periods, T_th = 1e-8)"
  base: config/config.yaml
  description: >
    The default's Eq. 17 set as the default runs it; the variants change one axis of it.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
