# jamshear -- smoke configuration: the whole DAG (prepare ... 18 figures + report) on
# a tiny system in a few minutes on 2 cores. The numbers mean nothing physically
# (N = 64, omega = 0.1 > the omega-independent range of App. A, two periods, coarse
# grids); they exist so that every rule runs and every figure has data. The largest
# friction is mu = 0.1 (the paper's mu = 1 in Figs. 5-11, 17): at N = 64, mu = 1
# does not relax below T_th = 1e-8 above phi ~ 0.83 within the engine's step limit
# (~3 min per compression).
#   snakemake --cores 2 reproduce-paper --configfile config/smoke.yaml

title: jamshear smoke test (not physics)

system:
  N: 64
  phi_init: 0.75
  T_th: 1.0e-8
  dt: 0.05
  history: paper

seeds: [1, 2]
figure_seeds: [1]

compression:
  dphi: 0.01
  save_range: {start: 0.78, stop: 0.9, step: 0.01}
  save_phi: []
  # a finer step inside each phi_c mu's scan window (every state there saved): the
  # coarse-to-fine phi_c search below runs on it (a real config uses 1e-4, App. D)
  fine: {dphi: 0.005}

shear:
  omega: 0.1
  periods: 2          # period 1 is a transient: G of period 2 (phi_c is found)
  measure_period: null
  same_averaging_time: true
  yield_gamma0: 1.0e-2   # gamma0 >= 1e-2: 5 periods (4 measured)
  yield_periods: 5
  samples_per_period: 100
  T_start: null

phi_c:
  gamma0: 1.0e-7
  omega: null
  mu: []
  seeds: null
  scan: {start: 0.82, stop: 0.88, step: 0.02}
  windows:
    - {mu: [0.1], start: 0.78, stop: 0.84, step: 0.02}
  on_missing: skip      # N = 64 may not jam inside the window: skip, do not fail
  refine: true          # coarse scan (step 0.02) -> fine scan in the bracket (0.005)
  T_start: 1.0e-11       # the bisection's runs start quieter (as the default config)
  T_start_max_steps: 100000  # below what the unjammed states need at N = 64 (up to 1.7e6):
                             # the end-to-end test sees both ends of the relaxation

analysis:
  G_th: 1.0e-3
  Q_phis: [0.85, 0.87]

figures:
  fig01:
    runs:
      - {mu: [0.01, 0.0], phi: [0.87], gamma0: [1.0e-6, 1.0e-3]}
  fig02:
    loops: true
    runs:
      - {mu: [1.0e-6, 0.0], phi: [0.87], gamma0: [1.0e-6]}
  fig03:
    runs:
      - {mu: [0.01], phi: [0.84, 0.88], gamma0: [1.0e-6]}
  fig04:
    runs:
      - {mu: [1.0e-5], phi: [0.84, 0.88], gamma0: [1.0e-6]}
  fig05:
    runs:
      - {mu: [0.01, 0.1], phi_offset: [0.02], gamma0: [1.0e-6, 1.0e-4]}
  fig06:
    phi_c_mu: [0.01, 0.1]
  fig07:
    phi_c_mu: [0.01, 0.1]
  fig08:
    phi_c_mu: [0.01, 0.1]
  fig09:
    runs:
      - {mu: [0.01, 0.1], phi_offset: [0.02], gamma0: [1.0e-7]}
  fig10:
    runs:
      - &omega_sweep {mu: [0.1], phi_offset: [0.02], gamma0: [1.0e-7], omega: [0.05, 0.1]}
  fig11:
    runs:
      - *omega_sweep
  fig12:
    runs:
      - {mu: [0.004], phi: [0.85], gamma0: &g_q [1.0e-6, 1.0e-4, 1.0e-2]}
  fig13:
    runs:
      - {mu: [0.004], phi: [0.85], gamma0: *g_q}
  fig14:
    runs:
      - {mu: [0.004], phi: [0.85, 0.87], gamma0: *g_q}
  fig15:
    loops: true
    runs:
      - {mu: [1.0e-6], phi: [0.87], gamma0: [1.0e-6, 1.0e-7]}
      - {mu: [0.0], phi: [0.87], gamma0: [3.0e-6]}
  fig16:
    phi_c_mu: [0.01]
    seeds: [1, 2]
  fig17:
    phi_c_mu: [0.01, 0.1]

cost:
  engine_start_s: 3.0
  job_s: 1.5
  prepare_steps: 5000
  relax_steps: 500
