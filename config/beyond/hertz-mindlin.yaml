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
# in [0.1, 30] (the default's window), plus the x >> 1 tail of mu = 0.01, 0.1; G_lin
# from gamma0 = 1e-9 anchors, the phi_c criterion at gamma0 = 1e-9 (as the constant
# arm, so that phi_c means the same in both). The E1 fit leaves b1, b2, c free.
#   python3 -m jamshear.pipeline.cost config/beyond/hertz-mindlin.yaml --cores 2
#   snakemake --cores 2 --configfile config/beyond/hertz-mindlin.yaml
systematics:
  name: hertz-mindlin
  group: beyond
  axis: law
  label: "Hertz normal force, Mindlin k_t sqrt(xi)"
  base: config/config.yaml
  phi_c: own
  paired: false
  budget_h: 0.8
  description: >
    The Eq. 17 set with F_n = k_n xi^(3/2) and k_t sqrt(xi) (Mindlin): own initial
    states, compressions and phi_c of seeds 1, 2; the run set around x = gamma0 / (mu dphi).
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
system:
  normal: hertz
  tangential: mindlin
phi_c:
  seeds: [1, 2]
  gamma0: 1.0e-9
analysis:
  glin_max_gamma0: 1.0e-9
figures:
  fig05:
    runs:
      - mu: [0.001, 0.01, 0.1]
        phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-9, 2.0e-9, 5.0e-9, 1.0e-8, 2.0e-8, 5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7,
                 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5, 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4,
                 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0, b2: 1.0}
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig09:
    runs:
      - {mu: [0.001, 0.01, 0.1], phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-9]}
cost:
  # jamshear bench at N = 1000 on the 2-core AMD EPYC (docs/performance.md): hooke
  # 54.8, hertz + mindlin 66.3 ns per particle-step -> the default's 45 x 66.3 / 54.8
  ns_per_particle_step: 54.4
