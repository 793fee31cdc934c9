# jamshear -- the paper's study (N = 4000, the paper's grids, dphi = 1e-4, phi_c
# to 1e-4) with omega and periods per run set from measurements instead of the
# paper's omega = 1e-4 everywhere (config/paper.yaml keeps that protocol). Sibling of
# paper.yaml: everything but the shear block and the title is the same.
#
# The rules (docs/periods.md, measured at N = 1000, seed 1, mu = 1e-3, phi = 0.87):
#   * omega = 1e-3 (paper 1e-4): G at omega = 2e-3 and 1e-4 differ by 1-2 % up to
#     gamma0 = 1e-2 and by ~13 % at 0.1 (G'' more); at 1e-3, about half of that
#     (App. A: G is flat in omega for omega tau < 1e-2). The yielding runs
#     (gamma0 >= 5e-2: Figs. 1, 4) carry that bias; the omega sweep of Figs. 10-11
#     keeps its own omegas;
#   * 3 periods: the first (the loading transient, G off by up to 100 %) is dropped,
#     the mean of the other two is G and their spread checks its error;
#   * omega != 1e-3: as many periods as keep the measured time at that of 2 periods
#     at 1e-3 (more at 1e-2, 1e-1; one measured period at 1e-4);
#   * gamma0 >= 1e-2 (yielding, G jumps by +-30 % from period to period): 5 periods.
# Cost: 27.7 core-hours at cost.ns_per_particle_step = 40, 31.0 at 45 (docs/performance.md);
#   jamshear cost config/paper-fast.yaml
#   snakemake --profile profiles/slurm reproduce-paper --configfile config/paper-fast.yaml

title: jamshear paper-scale reproduction of Otsuki & Hayakawa, PRE 95, 062902 (2017), omega and periods per run

system:
  N: 4000
  phi_init: 0.75
  T_th: 1.0e-8
  dt: 0.05
  history: paper
  k_n: 1.0
  k_t: 1.0
  eta_n: 1.0
  eta_t: 1.0

seeds: [1, 2, 3, 4]
figure_seeds: [1]

compression:
  dphi: 1.0e-4
  # mu without a phi_c scan: the states of Figs. 1-4, 12-15 (0.845, 0.87 and the
  # phi grid of Figs. 3-4 are all on this grid)
  save_range: {start: 0.835, stop: 0.9, step: 0.0025}
  save_phi: []
  # mu with a phi_c scan: every 1e-4 from the window start to start + 0.045 (the
  # window plus the largest offset phi - phi_c = 0.03), plus the other states the
  # figures ask for at that mu
  overrides:
    - {mu: [0.0, 0.01], save_range: {start: 0.837, stop: 0.882, step: 0.0001},
       save_phi: [0.835, 0.89, 0.9]}
    - {mu: [0.05], save_range: {start: 0.832, stop: 0.877, step: 0.0001}}
    - {mu: [0.1], save_range: {start: 0.829, stop: 0.874, step: 0.0001}}
    - {mu: [0.2], save_range: {start: 0.824, stop: 0.869, step: 0.0001}}
    - {mu: [0.3], save_range: {start: 0.82, stop: 0.865, step: 0.0001}}
    - {mu: [0.5], save_range: {start: 0.815, stop: 0.86, step: 0.0001}}
    - {mu: [0.7], save_range: {start: 0.812, stop: 0.857, step: 0.0001}}
    - {mu: [1.0], save_range: {start: 0.81, stop: 0.855, step: 0.0001}}

shear:
  omega: 1.0e-3
  periods: 3
  measure_period: null
  same_averaging_time: true
  yield_gamma0: 1.0e-2
  yield_periods: 5
  samples_per_period: 1000
  T_start: null

phi_c:
  gamma0: 1.0e-7
  omega: null
  mu: []
  seeds: null
  scan: {start: 0.837, stop: 0.847, step: 0.001}     # mu = 0, 0.01
  windows:
    - {mu: [0.05], start: 0.832, stop: 0.842, step: 0.001}
    - {mu: [0.1], start: 0.829, stop: 0.839, step: 0.001}
    - {mu: [0.2], start: 0.824, stop: 0.834, step: 0.001}
    - {mu: [0.3], start: 0.82, stop: 0.83, step: 0.001}
    - {mu: [0.5], start: 0.815, stop: 0.825, step: 0.001}
    - {mu: [0.7], start: 0.812, stop: 0.822, step: 0.001}
    - {mu: [1.0], start: 0.81, stop: 0.82, step: 0.001}
  on_missing: error
  # coarse-to-fine (App. D's 1e-4 at a tenth of the runs): the coarse scan (step 1e-3)
  # brackets the jump per (mu, seed), then every saved 1e-4 state inside the bracket
  refine: true

analysis:
  G_th: 1.0e-3          # App. D
  noise_factor: 3.0
  persist: 1
  glin_max_gamma0: 1.0e-6
  Q_phis: [0.845, 0.87]

figures:
  fig01:
    description: G vs gamma0 for mu = 1e-2, 1e-3, 1e-4, 1e-5, 0 at phi = 0.87
    runs:
      - mu: [0.01, 0.001, 1.0e-4, 1.0e-5, 0.0]
        phi: [0.87]
        gamma0: &g125 [1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                       5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2,
                       2.0e-2, 5.0e-2, 1.0e-1]
  fig02:
    description: sigma - sigma(0) vs gamma, mu = 1e-4, 1e-5, 1e-6, 0, gamma0 = 1e-6, phi = 0.87
    loops: true
    runs:
      - {mu: [1.0e-4, 1.0e-5, 1.0e-6, 0.0], phi: [0.87], gamma0: [1.0e-6]}
  fig03:
    description: G vs phi for gamma0 = 1e-6, 1e-5, 1e-4, 1e-3 at mu = 1e-2
    runs:
      - mu: [0.01]
        phi: &phi_grid [0.835, 0.8375, 0.84, 0.8425, 0.845, 0.8475, 0.85, 0.855, 0.86,
                        0.865, 0.87, 0.88, 0.89, 0.9]
        gamma0: [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3]
  fig04:
    description: G vs phi for gamma0 = 1e-8 ... 1e-1 at mu = 1e-5
    runs:
      - mu: [1.0e-5]
        phi: *phi_grid
        gamma0: [1.0e-8, 1.0e-7, 1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2, 1.0e-1]
  fig05:
    description: scaling plot of Eq. 17, phi - phi_c = 1e-4, 2e-4, 5e-4, 1e-3, 1e-2, 3e-2
    runs:
      - mu: [0.01, 0.05, 0.1, 0.5, 1.0]
        phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-7, 1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3]
  fig06:
    description: G0(mu) for mu = 0.01 ... 1 (open circle mu = 0)
    phi_c_mu: &pc_mu [0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
  fig07:
    description: G0 vs Z0 - Z_iso for mu = 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0
    phi_c_mu: [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
  fig08:
    description: Z0(mu)
    phi_c_mu: *pc_mu
  fig09:
    description: G_lin - G0 vs phi - phi_c for mu = 0.01, 0.05, 0.1, 0.5, 1.0
    runs:
      - mu: [0.01, 0.05, 0.1, 0.5, 1.0]
        phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 2.0e-2, 3.0e-2]
        gamma0: [1.0e-7]
  fig10:
    description: G vs omega for phi - phi_c = 0.03, 0.003, 0.0003 at mu = 1, gamma0 = 1e-7
    runs:
      - &omega_sweep
        mu: [1.0]
        phi_offset: [3.0e-4, 3.0e-3, 3.0e-2]
        gamma0: [1.0e-7]
        omega: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 2.0e-2, 5.0e-2, 1.0e-1]
  fig11:
    description: G'' vs omega (the runs of Fig. 10)
    runs:
      - *omega_sweep
  fig12:
    description: G vs gamma0 for mu = 0.007, 0.004, 0.001, 1e-4, 1e-5, 0 at phi = 0.845
    runs:
      - {mu: [0.007, 0.004, 0.001, 1.0e-4, 1.0e-5, 0.0], phi: [0.845], gamma0: *g125}
  fig13:
    description: Q vs gamma0 for mu = 0.001, 0.007 at phi = 0.845
    runs:
      - {mu: [0.001, 0.007], phi: [0.845], gamma0: *g125}
  fig14:
    description: Q_peak(mu) at phi = 0.845 and 0.870
    runs:
      - mu: [0.001, 0.002, 0.003, 0.004, 0.005, 0.007, 0.01, 0.02]
        phi: [0.845, 0.87]
        gamma0: *g125
  fig15:
    description: loops for gamma0 = 3e-6, 1e-6, 1e-7 at mu = 1e-6, phi = 0.87; mu = 0 at 3e-6
    loops: true
    runs:
      - {mu: [1.0e-6], phi: [0.87], gamma0: [3.0e-6, 1.0e-6, 1.0e-7]}
      - {mu: [0.0], phi: [0.87], gamma0: [3.0e-6]}
  fig16:
    description: G vs phi for samples 1 and 2 at mu = 0.01, gamma0 = 1e-7
    phi_c_mu: [0.01]
    seeds: [1, 2]
  fig17:
    description: phi_c(mu)
    phi_c_mu: *pc_mu

cost:
  ns_per_particle_step: 40.0
  engine_start_s: 3.0
  job_s: 1.5
  prepare_steps: 20000
  relax_steps: 1000
  runtime_factor: 3.0
