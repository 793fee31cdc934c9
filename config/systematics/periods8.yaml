# Systematics study (issue 17, docs/systematics.md), axis periods: the baseline's Eq. 17
# set run for 8 periods and measured over periods 4-8 (past the 1-5 % drift of
# docs/periods.md) instead of 3 periods measured over 2-3. Same samples and phi_c; the
# runs have their own files (name tag _p8m4).
#   snakemake --cores 2 --configfile config/systematics/periods8.yaml
systematics:
  name: periods8
  axis: periods
  label: "8 periods, mean of 4-8"
  base: config/config.yaml
  paper: null   # the paper does not say how many periods it runs and measures
  description: >
    Every run of the Eq. 17 set 8 periods long, G the mean of periods 4-8.
select:
  figures: [fig05, fig09]
  mu: [0.001, 0.01, 0.1]
shear:
  periods: 8
  measure_period: 4

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
