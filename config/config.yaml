# jamshear -- default configuration: a reduced-cost reproduction of all 17 figures of
# Otsuki & Hayakawa, PRE 95, 062902 (2017) on a laptop (2 cores; measured wall time:
# README.md and docs/performance.md).
# Layout and every key: workflow/schemas/config.schema.yaml and docs/pipeline.md.
# The paper's own parameters and grids are in config/paper.yaml.
#
# Reductions with respect to the paper (and why they are safe):
#   N = 1000 (paper 4000): the paper checked N-independence for N >= 4000; N = 1000
#     keeps the qualitative picture (PHYSICS.md quotes N = 1000 reference values).
#   omega = 2e-3 (paper 1e-4): App. A / Fig. 10: G does not depend on omega for
#     omega tau < 1e-2 (checked by tests/test_physics.py and by Fig. 10 of this run);
#     G'' ~ omega is shown by the omega sweep (Figs. 10-11), which keeps omega from the
#     paper's 1e-4 to 1e-1. (1e-3 was the first choice; at the measured engine speed,
#     ~58 ns per particle-step on the 2-core machine, the cost model gives 0.88 h on
#     2 cores with perfect packing, too close to 60 min; 2e-3 gives 0.59 h.)
#   dphi = 1e-3 (paper 1e-4): the compression costs ~1/dphi relaxations, so 10x
#     fewer; phi_c is then known to 1e-3 instead of 1e-4, the phi grids below are
#     multiples of 1e-3, and the smallest phi - phi_c offsets of Figs. 5 and 9-11
#     (1e-4, 2e-4, 5e-4, 3e-4) are replaced by 1e-3 multiples.
#   coarser gamma0 and phi grids; 4 samples (the paper averages phi_c over 10).
# Check the cost with:  jamshear cost config/config.yaml --cores 2
# (numbers written as 1.0e-3, not 1e-3: YAML 1.1 reads 1e-3 as a string; the loader
# converts such strings back, but the explicit form is clearer.)

title: jamshear default (reduced) reproduction of Otsuki & Hayakawa, PRE 95, 062902 (2017)

system:
  N: 1000
  phi_init: 0.75
  T_th: 1.0e-8
  dt: 0.05
  history: paper

seeds: [1, 2, 3, 4]        # phi_c(mu) is averaged over these (App. D)
figure_seeds: [1, 2, 3, 4] # the figure runs use all four samples (intervals over seeds);
                           # display blocks (`seeds: first`) use the first of them.
                           # 3 and 2 samples until issue 31: with the kernel's savings the
                           # claims whose verdict waited on the sample count (eq22,
                           # nonlinear_merge, appA_G_omega, fig14's Q_peak) get 4.
                           # The studies (config/systematics, config/beyond) keep 3 and 2

compression:
  dphi: 1.0e-3
  # every state a run may start from; runs inside this set never force a
  # recompression (the set depends only on this block)
  save_range: {start: 0.78, stop: 0.9, step: 0.001}
  save_phi: []
  # App. D's 1e-4 inside every phi_c scan window (all states there saved): the
  # bisection of the coarse bracket runs on them, and the runs at phi_c + 5e-4 of the
  # Eq. 17 set start from them
  fine: {dphi: 1.0e-4}

shear:
  omega: 2.0e-3        # App. A: G is flat in omega below 1e-2 (see the header)
  periods: 3            # period 1 (the loading transient) is dropped; G, G'' are the
                        # means of periods 2-3, their error the larger of the block and
                        # period-to-period estimates (docs/periods.md)
  measure_period: null  # null = from period 2 on
  same_averaging_time: true  # omega > 2e-3: more periods, the same measured time
  yield_gamma0: 1.0e-2  # gamma0 >= 1e-2 (yielding, +-30 % period to period): 5 periods
  yield_periods: 5
  samples_per_period: 500
  T_start: null

phi_c:
  gamma0: 1.0e-7        # App. D
  omega: null           # = shear.omega
  mu: []                # the figures below ask for the mu they need
  seeds: null           # = all seeds
  scan: {start: 0.836, stop: 0.85, step: 0.002}      # mu = 0.01 (phi_c ~ 0.843)
  windows:              # phi_c decreases with mu (Fig. 17); from the last default run
    - {mu: [0.0, 0.001], start: 0.84, stop: 0.856, step: 0.002}  # mu = 0 seed 1 > 0.848
    - {mu: [0.05, 0.1], start: 0.826, stop: 0.84, step: 0.002}
    - {mu: [0.3, 1.0], start: 0.795, stop: 0.83, step: 0.005}
  on_missing: error
  refine: true          # coarse scan -> bisection of its bracket on the 1e-4 states
  # the bisection's runs (and a recheck of the scan's bracket ends) start from their
  # state relaxed to T < 1e-11: at T_th = 1e-8 the residual motion dominates the
  # response to gamma0 = 1e-7 next to phi_c (docs/discontinuity_periods.md)
  T_start: 1.0e-11
  # at most 150,000 relaxation steps: every jammed state of two default runs' bisections
  # (108 runs) got to 1e-11 within 116,000; the unjammed ones at mu >= 0.1 took up to
  # 1,250,000 (most of the 12 min the quiet start cost); those start from the T reached
  # (dataset variable T_at_start; effect on phi_c: docs/discontinuity_periods.md)
  T_start_max_steps: 150000

analysis:
  G_th: 1.0e-3
  noise_factor: 3.0
  persist: 1
  glin_max_gamma0: 1.0e-6
  Q_phis: [0.845, 0.87]
  scaling_mu: [0.001, 0.01, 0.1]   # Eq. 17 fits on the set designed for them (fig05)

figures:
  fig01:
    description: G vs gamma0 at phi = 0.87
    runs:
      - mu: [0.01, 0.001, 1.0e-4, 1.0e-5, 0.0]
        phi: [0.87]
        gamma0: &g_decades [1.0e-7, 1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2, 1.0e-1]
  fig02:
    description: stress-strain loops at gamma0 = 1e-6, phi = 0.87
    loops: true
    runs:
      - {mu: [1.0e-4, 1.0e-5, 1.0e-6, 0.0], phi: [0.87], gamma0: [1.0e-6], seeds: first}
  fig03:
    description: "G vs phi at mu = 1e-2 (display, sample 1; the claims use the scan)"
    runs:
      - seeds: first
        mu: [0.01]
        phi: &phi_grid [0.836, 0.84, 0.844, 0.85, 0.86, 0.87]
        gamma0: [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3]
  fig04:
    description: "G vs phi at mu = 1e-5 (display, sample 1)"
    runs:
      - seeds: first
        mu: [1.0e-5]
        phi: *phi_grid
        gamma0: [1.0e-7, 1.0e-5, 1.0e-4, 1.0e-2]
  fig05:
    description: scaling collapse of Eq. 17 (a run set laid out around the crossover)
    runs:
      # per sample, phi - phi_c from 5e-4 to 3e-2; gamma0 on a 1-2-5 grid, kept where
      # x = gamma0 / (mu dphi) (nominal b1 = b2 = 1) is in [0.1, 30]; below the
      # yielding bound 1e-2; G_lin from the gamma0 = 1e-7 anchors of fig09
      - mu: &mu_scaling [0.001, 0.01, 0.1]
        phi_offset: &off_scaling [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0}
      # the x >> 1 tail near phi_c, per sample: the continuous onset G ~ dphi^(b2 c) at
      # large gamma0 (Eq. 25, Figs. 3-4) and the tail that fixes c (App. E); the x
      # window above stops at 30, the first default run had one sample here
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig06:
    description: G0(mu) from the phi_c scan (mu = 0 is the open circle)
    phi_c_mu: &pc_mu [0.0, 0.01, 0.1, 1.0]
  fig07:
    description: G0 vs Z0 - 3 from the phi_c scan
    phi_c_mu: [0.01, 0.1, 1.0]
  fig08:
    description: Z0(mu) from the phi_c scan
    phi_c_mu: *pc_mu
  fig09:
    description: G_lin - G0 vs phi - phi_c (plus the scan points above phi_c)
    runs:
      - mu: [0.001, 0.01, 0.1, 1.0]
        phi_offset: *off_scaling
        gamma0: [1.0e-7]
  fig10:
    description: G vs omega, mu = 1, gamma0 = 1e-7
    runs:
      - &omega_sweep
        mu: [1.0]
        phi_offset: [0.003, 0.03]
        gamma0: [1.0e-7]
        omega: [1.0e-4, 1.0e-3, 1.0e-2, 1.0e-1]
  fig11:
    description: G'' vs omega (same runs as fig10)
    runs:
      - *omega_sweep
  fig12:
    description: "G vs gamma0 at phi = 0.845 (display, sample 1; Q uses figs 13-14)"
    runs:
      - seeds: first
        mu: [0.007, 0.004, 0.001, 1.0e-4, 1.0e-5, 0.0]
        phi: [0.845]
        gamma0: &g_q [1.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 1.0e-2]
  fig13:
    description: Q vs gamma0 at phi = 0.845 (4 points a decade around gamma_c ~ mu)
    runs:
      # gamma_c (G/G_lin = 1/2) ~ mu (phi - phi_c): gamma0 / mu in [1e-4, 3e-2] at
      # phi = 0.845 (phi - phi_c ~ 2e-3), in [1e-3, 0.3] at 0.87 (~ 3e-2)
      - &q_845
        mu: [0.001, 0.007]
        phi: [0.845]
        gamma0: &g_dense [1.0e-7, 1.8e-7, 3.2e-7, 5.6e-7, 1.0e-6, 1.8e-6, 3.2e-6, 5.6e-6,
                          1.0e-5, 1.8e-5, 3.2e-5, 5.6e-5, 1.0e-4, 1.8e-4, 3.2e-4, 5.6e-4,
                          1.0e-3, 1.8e-3, 3.2e-3, 5.6e-3]
        x_window: {min: 1.0e-4, max: 3.0e-2, b2: 0.0}
  fig14:
    description: Q_peak(mu) at phi = 0.845 and 0.870 (4 points a decade around gamma_c)
    runs:
      - {<<: *q_845, mu: [0.001, 0.004, 0.01]}
      # at 0.87 the paper's mu* ~ 0.009 (band 0.0045-0.018): mu = 0.001 .. 0.02 brackets the
      # band, which is what the crossing claim needs (claims._crossing_outcome); mu = 0.05
      # (22 runs, 4 min of the 90) decided nothing and was dropped (Q_peak(0.01) > 0 in the
      # first default run); gamma0 = 1e-7, 1e-6 anchor G_lin, hence the window
      - {mu: [0.001, 0.004, 0.01, 0.02], phi: [0.87], gamma0: *g_dense,
         x_window: {min: 1.0e-3, max: 0.3, b2: 0.0}}
      - {mu: [0.02], phi: [0.87], gamma0: [1.0e-7, 1.0e-6]}
  fig15:
    description: loops at mu = 1e-6, phi = 0.87 (dotted line mu = 0, gamma0 = 3e-6)
    loops: true
    runs:
      - {mu: [1.0e-6], phi: [0.87], gamma0: [3.0e-6, 1.0e-6, 1.0e-7], seeds: first}
      - {mu: [0.0], phi: [0.87], gamma0: [3.0e-6], seeds: first}
  fig16:
    description: G vs phi for two samples at mu = 0.01, gamma0 = 1e-7 (the scan)
    phi_c_mu: [0.01]
    # seeds: the first two figure_seeds (default: the first two scanned samples)
  fig17:
    description: phi_c(mu)
    phi_c_mu: *pc_mu

cost:                   # measured on the 2-core dev machine (docs/performance.md)
  ns_per_particle_step: 14.0  # jamshear bench, N = 1000: 13.0 ns on the 2-core Zen 5 EPYC
                              # (issue 29's kernel; 23.3 before it, 45 on the old Intel Xeon)
  engine_start_s: 2.0
  job_s: 1.5
  prepare_steps: 2700000  # cooling of the random gas at phi_init (Haff's law); seeds
                          # 1-3 took 2.2e6, 2.4e6, 3.5e6 steps at N = 1000
  relax_steps: 2000      # mean relaxation per compression step at N = 1000: 1877
                         # measured over the 28 compressions of the default run (seeds
                         # 1-3; 344 (mu = 1) to 4170 (mu = 1e-5) per file)
  quiet_start_steps: 85000  # T_th -> phi_c.T_start = 1e-11 over the 115 runs of the default
                            # run's bisections: mean 197,000 uncapped (jammed states
                            # 19,000-116,000; unjammed at mu >= 0.1 up to 875,000), 84,500
                            # under phi_c.T_start_max_steps = 150,000
  runtime_factor: 3.0
