# Beyond the paper (issue 19, docs/beyond.md): Hertzian contacts with Mindlin's
# tangential stiffness k_t sqrt(xi) -- the arm where the Sec. V argument gives b2 = 1
# (delta_c = mu F_n / k_t ~ xi ~ dphi), against b2 = 3/2 for a constant k_t
# (config/beyond/hertz.yaml). Normal force k_n xi^(3/2) (units d0 = 1; the dashpot
# unchanged), the tangential spring rescaled when k_t changes so that no energy is
# created, the Coulomb cap on the elastic normal force (docs/engine.md). Everything
# else is the default's Eq. 17 study (N = 1000, omega = 2e-3, 3 periods, seeds 1, 2),
# with its own prepare, compressions and phi_c.
#
# The run set is laid out around this arm's predicted crossover, x = gamma0 / (mu dphi)
# in [0.1, 30], and it is set by what a Hertzian packing lets one measure. Next to phi_c a
# Hertzian contact is soft (stiffness (3/2) k_n xi^(1/2)), so at T_th = 1e-8 the thermal
# stress noise is ~1e2-1e4 times G gamma0 at gamma0 = 1e-9 (the first version of this
# config, whose phi_c scan found nothing: results/beyond/hertz at e262ac2). Hence:
# * every run starts from its state relaxed to T < 1e-11 (shear.T_start), as the phi_c
#   bisection does, and no amplitude is below gamma0 = 5e-8 (G noise <= ~3e-3 there
#   against G_lin >= 0.01);
# * the G_lin anchors are the gamma0 = 5e-8 runs (glin_max_gamma0), which keeps them in
#   the linear regime (x <= 0.06) only where mu dphi^(3/2) >= ~1e-6: mu = 0.01 from
#   dphi = 2e-3, mu = 0.1 and 1 from 5e-4. mu = 1e-3 (the default's) is left out: its
#   crossover, gamma0 ~ 1e-3 dphi^(3/2) <= 5e-6, would need anchors at gamma0 <= 1e-9;
# * phi_c by the paper's App. D criterion at the paper's gamma0 = 1e-7 (G_th = 1e-3:
#   with G_lin ~ 0.5 dphi^(1/2) the criterion is met within ~1e-4 of the onset), on
#   windows around the onset seen in that first scan's pressures (P ~ dphi^(3/2): phi_c
#   ~ 0.838 at mu = 0.01, 0.824-0.827 at mu = 0.1, i.e. 0.004-0.007 below the hooke
#   default's).
# The E1 fit leaves b1, b2, c free: the window only decides which runs exist.
#   jamshear cost config/beyond/hertz-mindlin.yaml --cores 2
#   snakemake --cores 2 --configfile config/beyond/hertz-mindlin.yaml
systematics:
  name: hertz-mindlin
  group: beyond
  axis: law
  label: "Hertz normal force, Mindlin k_t sqrt(xi)"
  base: config/config.yaml
  phi_c: own
  paired: false
  budget_h: 1.0
  description: >
    The Eq. 17 set with F_n = k_n xi^(3/2) and k_t sqrt(xi) (Mindlin): own initial
    states, compressions and phi_c of seeds 1, 2; the run set around x = gamma0 / (mu dphi).
select:
  figures: [fig05, fig09]
  mu: [0.01, 0.1, 1.0]
system:
  normal: hertz
  tangential: mindlin
shear:
  T_start: 1.0e-11
phi_c:
  seeds: [1, 2]
  gamma0: 1.0e-7
  windows:
    # centred on the phi_c these windows' wider first version found (both arms: 0.838-0.840,
    # 0.8265, 0.798): an unjammed point never reaches T_start and relaxes to the cap, the
    # scan's largest cost. The fine (1e-4) compression follows the window, so narrowing it
    # gave other packings of the same seeds: a second sample set (CHANGELOG 2026-12-22)
    - {mu: [0.01], start: 0.834, stop: 0.846, step: 0.002}
    - {mu: [0.1], start: 0.82, stop: 0.834, step: 0.002}
    - {mu: [1.0], start: 0.785, stop: 0.805, step: 0.005}
analysis:
  glin_max_gamma0: 5.0e-8
  scaling_mu: [0.01, 0.1, 1.0]
figures:
  fig05:
    runs:
      - mu: [0.01]
        phi_offset: [2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: &g_hertz [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5,
                 2.0e-5, 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0, b2: 1.0}
      - mu: [0.1, 1.0]
        phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: *g_hertz
        x_window: {min: 0.1, max: 30.0, b2: 1.0}
      # the x >> 1 tail, as the default's (mu = 0.01, 0.1; gamma0 = 1e-3, 5e-3)
      - {mu: [0.01], phi_offset: [2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2], gamma0: [1.0e-3, 5.0e-3]}
      - {mu: [0.1], phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2], gamma0: [1.0e-3, 5.0e-3]}
  fig09:
    runs:
      - {mu: [0.01], phi_offset: [2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2], gamma0: [5.0e-8]}
      - {mu: [0.1, 1.0], phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2], gamma0: [5.0e-8]}
cost:
  # jamshear bench at N = 1000 on the 2-core AMD EPYC (docs/performance.md): hooke
  # 54.8, hertz + mindlin 66.3 ns per particle-step -> the default's 45 x 66.3 / 54.8
  ns_per_particle_step: 54.4

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
