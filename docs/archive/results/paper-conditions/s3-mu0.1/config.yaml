analysis:
  G_th: 0.001
  Q_gamma0_min: 0.0001
  Q_min_log_step: 0.25
  Q_phis: [0.845, 0.87]
  Q_smooth: 0
  Q_window: 100.0
  gamma0_phi_c: 1.0e-07
  glin_law_min_points: 4
  glin_max_gamma0: 1.0e-06
  glin_method: mean
  glin_rtol: 0.05
  noise_factor: 3.0
  persist: 1
  scaling_dphi_max: null
  scaling_gamma0_max: 0.01
  scaling_mu: [0.1]
  scaling_p0: [1.0, 0.9, -1.0, 1.1]
  scaling_tail_dphi_max: 0.003
  scaling_tail_x_min: 10.0
compression:
  dphi: 0.001
  fine: {dphi: 0.0001}
  overrides: []
  save_phi: []
  save_range: {start: 0.78, step: 0.001, stop: 0.9}
cost: {engine_start_s: 2.0, job_s: 1.5, ns_per_particle_step: 25.0, prepare_steps: 2700000,
  quiet_start_steps: 85000, relax_steps: 2000, runtime_factor: 3.0}
figure_seeds: [3]
figures:
  fig01:
    description: G vs gamma0 at phi = 0.87
    loops: false
    runs:
    - gamma0: [1.0e-07, 1.0e-06, 1.0e-05, 0.0001, 0.001, 0.01, 0.1]
      mu: [0.01, 0.001, 0.0001, 1.0e-05, 0.0]
      phi: [0.87]
  fig02:
    description: stress-strain loops at gamma0 = 1e-6, phi = 0.87
    loops: true
    runs:
    - gamma0: [1.0e-06]
      mu: [0.0001, 1.0e-05, 1.0e-06, 0.0]
      phi: [0.87]
      seeds: [3]
  fig03:
    description: G vs phi at mu = 1e-2 (display, sample 1; the claims use the scan)
    loops: false
    runs:
    - gamma0: [1.0e-06, 1.0e-05, 0.0001, 0.001]
      mu: [0.01]
      phi: [0.836, 0.84, 0.844, 0.85, 0.86, 0.87]
      seeds: [3]
  fig04:
    description: G vs phi at mu = 1e-5 (display, sample 1)
    loops: false
    runs:
    - gamma0: [1.0e-07, 1.0e-05, 0.0001, 0.01]
      mu: [1.0e-05]
      phi: [0.836, 0.84, 0.844, 0.85, 0.86, 0.87]
      seeds: [3]
  fig05:
    description: scaling collapse of Eq. 17 (a run set laid out around the crossover)
    loops: false
    runs:
    - gamma0: [5.0e-08, 1.0e-07, 2.0e-07, 5.0e-07, 1.0e-06, 2.0e-06, 5.0e-06, 1.0e-05,
        2.0e-05, 5.0e-05, 0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005]
      mu: [0.1]
      phi_offset: [0.0001, 0.0002, 0.0005, 0.001, 0.01, 0.03]
      x_window: {b1: 1.0, b2: 1.0, max: 30.0, min: 0.1}
    - gamma0: [0.001, 0.005]
      mu: [0.1]
      phi_offset: [0.0005, 0.001, 0.002, 0.005, 0.01, 0.03]
  fig06:
    description: G0(mu) from the phi_c scan (mu = 0 is the open circle)
    loops: false
    phi_c_mu: [0.0, 0.01, 0.1, 1.0]
    runs: []
  fig07:
    description: G0 vs Z0 - 3 from the phi_c scan
    loops: false
    phi_c_mu: [0.01, 0.1, 1.0]
    runs: []
  fig08:
    description: Z0(mu) from the phi_c scan
    loops: false
    phi_c_mu: [0.0, 0.01, 0.1, 1.0]
    runs: []
  fig09:
    description: G_lin - G0 vs phi - phi_c (plus the scan points above phi_c)
    loops: false
    runs:
    - gamma0: [1.0e-07]
      mu: [0.1]
      phi_offset: [0.0001, 0.0002, 0.0005, 0.001, 0.01, 0.03]
  fig10:
    description: G vs omega, mu = 1, gamma0 = 1e-7
    loops: false
    runs:
    - gamma0: [1.0e-07]
      mu: [1.0]
      omega: [0.0001, 0.001, 0.01, 0.1]
      phi_offset: [0.003, 0.03]
  fig11:
    description: G'' vs omega (same runs as fig10)
    loops: false
    runs:
    - gamma0: [1.0e-07]
      mu: [1.0]
      omega: [0.0001, 0.001, 0.01, 0.1]
      phi_offset: [0.003, 0.03]
  fig12:
    description: G vs gamma0 at phi = 0.845 (display, sample 1; Q uses figs 13-14)
    loops: false
    runs:
    - gamma0: [1.0e-06, 1.0e-05, 3.0e-05, 0.0001, 0.0003, 0.001, 0.01]
      mu: [0.007, 0.004, 0.001, 0.0001, 1.0e-05, 0.0]
      phi: [0.845]
      seeds: [3]
  fig13:
    description: Q vs gamma0 at phi = 0.845 (4 points a decade around gamma_c ~ mu)
    loops: false
    runs:
    - gamma0: [1.0e-07, 1.8e-07, 3.2e-07, 5.6e-07, 1.0e-06, 1.8e-06, 3.2e-06, 5.6e-06,
        1.0e-05, 1.8e-05, 3.2e-05, 5.6e-05, 0.0001, 0.00018, 0.00032, 0.00056, 0.001,
        0.0018, 0.0032, 0.0056]
      mu: [0.001, 0.007]
      phi: [0.845]
      x_window: {b1: 1.0, b2: 0.0, max: 0.03, min: 0.0001}
  fig14:
    description: Q_peak(mu) at phi = 0.845 and 0.870 (4 points a decade around gamma_c)
    loops: false
    runs:
    - gamma0: [1.0e-07, 1.8e-07, 3.2e-07, 5.6e-07, 1.0e-06, 1.8e-06, 3.2e-06, 5.6e-06,
        1.0e-05, 1.8e-05, 3.2e-05, 5.6e-05, 0.0001, 0.00018, 0.00032, 0.00056, 0.001,
        0.0018, 0.0032, 0.0056]
      mu: [0.001, 0.004, 0.01]
      phi: [0.845]
      x_window: {b1: 1.0, b2: 0.0, max: 0.03, min: 0.0001}
    - gamma0: [1.0e-07, 1.8e-07, 3.2e-07, 5.6e-07, 1.0e-06, 1.8e-06, 3.2e-06, 5.6e-06,
        1.0e-05, 1.8e-05, 3.2e-05, 5.6e-05, 0.0001, 0.00018, 0.00032, 0.00056, 0.001,
        0.0018, 0.0032, 0.0056]
      mu: [0.001, 0.004, 0.01, 0.02]
      phi: [0.87]
      x_window: {b1: 1.0, b2: 0.0, max: 0.3, min: 0.001}
    - gamma0: [1.0e-07, 1.0e-06]
      mu: [0.02]
      phi: [0.87]
  fig15:
    description: loops at mu = 1e-6, phi = 0.87 (dotted line mu = 0, gamma0 = 3e-6)
    loops: true
    runs:
    - gamma0: [3.0e-06, 1.0e-06, 1.0e-07]
      mu: [1.0e-06]
      phi: [0.87]
      seeds: [3]
    - gamma0: [3.0e-06]
      mu: [0.0]
      phi: [0.87]
      seeds: [3]
  fig16:
    description: G vs phi for two samples at mu = 0.01, gamma0 = 1e-7 (the scan)
    loops: false
    phi_c_mu: [0.01]
    runs: []
  fig17:
    description: phi_c(mu)
    loops: false
    phi_c_mu: [0.0, 0.01, 0.1, 1.0]
    runs: []
  fig18:
    loops: false
    runs: []
phi_c:
  T_start: 1.0e-11
  T_start_max_steps: 150000
  gamma0: 1.0e-07
  mu: []
  omega: 0.002
  on_missing: error
  refine: true
  scan: {start: 0.836, step: 0.002, stop: 0.85}
  seeds: [3]
  windows:
  - mu: [0.0, 0.001]
    start: 0.84
    step: 0.002
    stop: 0.856
  - mu: [0.05, 0.1]
    start: 0.826
    step: 0.002
    stop: 0.84
  - mu: [0.3, 1.0]
    start: 0.795
    step: 0.005
    stop: 0.83
seeds: [3]
select:
  figures: [fig05, fig09]
  mu: [0.1]
shear: {T_start: null, measure_period: null, omega: 0.0001, periods: 2, same_averaging_time: true,
  samples_per_period: 500, yield_gamma0: 0.01, yield_periods: 5}
system: {N: 4000, T_th: 1.0e-08, dt: 0.05, eta_n: 1.0, eta_t: 1.0, history: paper,
  k_n: 1.0, k_t: 1.0, normal: hooke, phi_init: 0.75, tangential: constant}
systematics:
  axis: paper-conditions
  base: config/config.yaml
  budget_h: 5.0
  compare:
    scaling_mu: [0.1]
  description: 'N = 4000, omega = 1e-4 on the Eq. 17 set at the paper''s offsets,
    sample 3, mu = 0.1: one piece of issue 31''s study.

    '
  group: paper-conditions
  label: paper's conditions (N = 4000, omega = 1e-4), sample 3, mu = 0.1
  name: s3-mu0.1
  paired: null
  paper: true
  phi_c: own
title: jamshear default (reduced) reproduction of Otsuki & Hayakawa, PRE 95, 062902
  (2017)
