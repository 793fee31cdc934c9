# Issue 31 (docs/paper_conditions.md): the study at the paper's own conditions, one
# piece per sample and mu so that each finishes in a few hours on 2 cores. This piece:
# sample 3, mu = 0.01. N = 4000 and omega = 1e-4 on every block of the Eq. 17 set
# (the paper's Fig. 5 offsets 1e-4 ... 3e-2 and its x range 0.1 ... 30, the x >> 1 tail,
# and Fig. 9's gamma0 = 1e-7); 2 periods, the second measured (docs/periods.md at this
# omega: the paper's protocol); its own prepare, compression and phi_c (the scan at the
# default's omega = 2e-3, gamma0 = 1e-7: phi_c is a property of the packing, and G is
# flat in omega below 1e-2, App. A). `jamshear paper-conditions` combines the pieces,
# live or archived.
#   snakemake --cores 2 results/paper-conditions/s3-mu0.01/dataset.nc --configfile config/paper-conditions/s3-mu0.01.yaml
systematics:
  name: s3-mu0.01
  group: paper-conditions
  axis: paper-conditions
  label: "paper's conditions (N = 4000, omega = 1e-4), sample 3, mu = 0.01"
  base: config/config.yaml
  budget_h: 5.0
  phi_c: own
  paper: true
  compare: {scaling_mu: [0.01]}
  description: >
    N = 4000, omega = 1e-4 on the Eq. 17 set at the paper's offsets, sample 3,
    mu = 0.01: one piece of issue 31's study.
select:
  figures: [fig05, fig09]
  mu: [0.01]
system:
  N: 4000
seeds: [3]
figure_seeds: [3]
shear:
  omega: 1.0e-4
  periods: 2
phi_c:
  seeds: [3]
  omega: 2.0e-3
cost:
  # the kernel of issue 29 (13.6 ns at N = 4000 on the Zen 5 VM, ~24 ns on Zen 3 by the
  # same ratio): a bound for the slower of the two CPUs, so that SLURM runtimes hold
  ns_per_particle_step: 25.0
analysis:
  scaling_mu: [0.01]
figures:
  fig05:
    runs:
      - mu: [0.01]
        phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [5.0e-8, 1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6, 5.0e-6, 1.0e-5, 2.0e-5,
                 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3]
        x_window: {min: 0.1, max: 30.0}
      - mu: [0.01]
        phi_offset: [5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-3, 5.0e-3]
  fig09:
    runs:
      - {mu: [0.01], phi_offset: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 1.0e-2, 3.0e-2],
         gamma0: [1.0e-7]}
