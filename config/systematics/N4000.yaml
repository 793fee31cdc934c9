# Systematics study (issue 17, docs/systematics.md), axis N at the paper's N = 4000, on a
# subset: mu = 0.01 and 0.1 at the paper's Fig. 5 offsets (1e-4 ... 3e-2), 2 samples, its
# own prepare, compressions and phi_c. Compared with the baseline on mu = 0.01, 0.1 and
# dphi >= 5e-4 (systematics.compare; the baseline has no 1e-4, 2e-4); its full set is the
# exponents at the paper's N and offsets.
#   snakemake --cores 2 --configfile config/systematics/N4000.yaml
systematics:
  name: N4000
  axis: N
  label: "N = 4000 (paper), mu = 0.01, 0.1, paper's offsets"
  base: config/config.yaml
  budget_h: 2.5
  phi_c: own
  paper: true
  compare: {scaling_mu: [0.01, 0.1], scaling_dphi_min: 4.0e-4}
  description: >
    N = 4000, mu = 0.01, 0.1, phi - phi_c = 1e-4 ... 3e-2 (the paper's Fig. 5), own
    initial states, compressions and phi_c of seeds 1, 2.
select:
  figures: [fig05, fig09]
  mu: [0.01, 0.1]
system:
  N: 4000
phi_c:
  seeds: [1, 2]
figures:
  fig05:
    runs:
      - mu: [0.01, 0.1]
        phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0}
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig09:
    runs:
      - {mu: [0.01, 0.1], phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-7]}

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
