# Systematics study (issue 17, docs/systematics.md), axis omega: the baseline's Eq. 17
# set (config/systematics/baseline.yaml) at omega = 5e-4 instead of 2e-3 (the paper's is
# 1e-4). Same samples and phi_c (the default's); the runs get the periods of
# jamshear.pipeline.periods.run_periods at the default's base omega: 2 (period 2
# measured, 4 default periods long).
#   snakemake --cores 2 --configfile config/systematics/omega5e-4.yaml
systematics:
  name: omega5e-4
  axis: omega
  label: "omega = 5e-4"
  base: config/config.yaml
  description: >
    The whole Eq. 17 set (fig05 blocks and fig09's G_lin anchors) at omega = 5e-4.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
figures:
  fig05:
    runs:
      - mu: [0.001, 0.01, 0.1]
        phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0}
        omega: [5.0e-4]
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
        omega: [5.0e-4]
  fig09:
    runs:
      - {mu: [0.001, 0.01, 0.1], phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-7], omega: [5.0e-4]}

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
