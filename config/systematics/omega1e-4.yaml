# Systematics study (issue 17, docs/systematics.md), axis omega at the paper's
# omega = 1e-4, on a subset (a run is 20 default periods long): mu = 0.01 and 0.1, the
# offsets nearest phi_c (5e-4, 2e-3; the tail block's 5e-4, 1e-3, 2e-3), where the
# rate matters most. Compared with the baseline on the same subset (systematics.compare).
# Same samples and phi_c (the default's); 2 periods, the second measured (the
# paper's protocol at this omega).
#   snakemake --cores 2 --configfile config/systematics/omega1e-4.yaml
systematics:
  name: omega1e-4
  axis: omega
  label: "omega = 1e-4 (paper), mu = 0.01, 0.1, dphi <= 2e-3"
  base: config/config.yaml
  budget_h: 2.5
  paper: true
  compare: {scaling_mu: [0.01, 0.1], scaling_dphi_max: 3.0e-3}
  description: >
    The Eq. 17 set near phi_c at the paper's omega = 1e-4: mu = 0.01, 0.1 and
    phi - phi_c <= 2e-3 (the baseline compared on the same subset).
select:
  figures: [fig05, fig09]
  mu: [0.01, 0.1]
figures:
  fig05:
    runs:
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 2.0e-3]
        gamma0: [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0}
        omega: [1.0e-4]
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3]
        gamma0: [1.0e-3, 5.0e-3]
        omega: [1.0e-4]
  fig09:
    runs:
      - {mu: [0.01, 0.1], phi_offset: [5.0e-4, 2.0e-3], gamma0: [1.0e-7], omega: [1.0e-4]}

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
