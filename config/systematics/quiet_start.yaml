# Systematics study (issue 17, docs/systematics.md), axis start: every shear run of the
# baseline's Eq. 17 set starts from its state relaxed further to T < 1e-11 (the phi_c
# bisection's quiet start) instead of the saved T < T_th = 1e-8. Same samples and
# phi_c; the runs have their own files (name tag _T1e-11).
#   snakemake --cores 2 --configfile config/systematics/quiet_start.yaml
systematics:
  name: quiet_start
  axis: start
  label: "start relaxed to T < 1e-11"
  base: config/config.yaml
  description: >
    Every run of the Eq. 17 set from its state relaxed to T < 1e-11 (at most 200,000
    steps, jamshear shear --T-start).
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
shear:
  T_start: 1.0e-11

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
