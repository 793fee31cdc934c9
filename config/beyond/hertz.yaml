# Beyond the paper (issue 19, docs/beyond.md): Hertzian contacts with a constant
# tangential stiffness -- the arm of the paper's Sec. V conjecture b2 = 3/2
# (gamma_c ~ delta_c ~ mu F_n / k_t with F_n ~ dphi^(3/2)).
# Normal force k_n xi^(3/2) (units d0 = 1; the dashpot unchanged), k_t constant, the
# Coulomb cap on the elastic normal force (docs/engine.md). Everything else is the
# default's Eq. 17 study (config/config.yaml: N = 1000, omega = 2e-3, 3 periods, seeds
# 1, 2), with its own prepare, compressions and phi_c (another law, another packing).
#
# The run set is laid out around the conjectured crossover: gamma0 on a 1-2-5 grid kept
# where x = gamma0 / (mu dphi^(3/2)) is in [0.1, 30]; the x >> 1 tail of mu = 0.01, 0.1
# as in the default; G_lin from gamma0 = 1e-9 anchors (x <= 0.09 everywhere), and the
# phi_c criterion at gamma0 = 1e-9 (at 1e-7, the default's, dphi = 1e-4 and mu = 1e-3
# would be at x = 100, far past the crossover). The E1 fit leaves b1, b2, c free: the
# window only decides which runs exist.
#   python3 -m jamshear.pipeline.systematics cost config/beyond/hertz.yaml
#   snakemake --cores 2 --configfile config/beyond/hertz.yaml
systematics:
  name: hertz
  group: beyond
  axis: law
  label: "Hertz normal force, constant k_t"
  base: config/config.yaml
  phi_c: own
  paired: false
  budget_h: 0.75
  description: >
    The Eq. 17 set with F_n = k_n xi^(3/2) and a constant k_t: own initial states,
    compressions and phi_c of seeds 1, 2; the run set around x = gamma0 / (mu dphi^(3/2)).
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
system:
  normal: hertz
  tangential: constant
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
        x_window: {min: 0.1, max: 30.0, b2: 1.5}
      - mu: [0.01, 0.1]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig09:
    runs:
      - {mu: [0.001, 0.01, 0.1], phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-9]}
cost:
  # jamshear bench at N = 1000 on the 2-core AMD EPYC (docs/performance.md): hooke
  # 54.8, hertz 56.8 ns per particle-step -> the default's 45 x 56.8 / 54.8
  ns_per_particle_step: 46.6
