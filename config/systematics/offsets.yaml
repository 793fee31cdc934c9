# Systematics study (issue 17, docs/systematics.md), axis offsets: the baseline's Eq. 17
# set with the paper's Fig. 5 offsets phi - phi_c = 1e-4 and 2e-4 added and the window
# of the main block widened to x = gamma0 / (mu dphi) <= 300 (the tail that fixes c);
# gamma0 from 1e-8 (x = 0.1 at mu = 1e-3, dphi = 1e-4), the yielding runs (gamma0 >= 1e-2)
# still left out. Same samples and phi_c; the baseline's runs are reused.
#   snakemake --cores 2 --configfile config/systematics/offsets.yaml
systematics:
  name: offsets
  axis: offsets
  label: "dphi from 1e-4 (paper's Fig. 5), x <= 300"
  base: config/config.yaml
  paper: true
  description: >
    phi - phi_c = 1e-4, 2e-4 added to the main block and its x window widened to 300.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
figures:
  fig05:
    runs:
      - mu: [0.001, 0.01, 0.1]
        phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-8, 2.0e-8, 5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6,
                 1.0e-5, 2.0e-5, 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 300.0}
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig09:
    runs:
      - {mu: [0.001, 0.01, 0.1], phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-7]}

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
