# Beyond the paper (issue 19, docs/beyond.md): App. A's open question, Tighe's
# G* ~ omega^(1/2) for omega tau > dZ^2 (dZ = Z - Z_iso, Z_iso = 3). The paper's omega
# range (up to 0.1 at dphi >= 3e-3) did not reach the condition; it suggests large
# friction and large omega tau. This sweep: mu = 1 (and mu = 0.01 as the contrast,
# where dZ ~ 1 keeps dZ^2 out of reach), the states closest to phi_c the default's
# compressions save (phi - phi_c = 2e-4, 1e-3, 3e-3), omega tau from 1e-3 to 1 (tau =
# sqrt(m / k_n) = 1), gamma0 in the linear regime (x = gamma0 / (mu dphi) <= 0.05), the
# same-averaging-time rule (omega > 2e-3: more periods, the same measured time; below:
# 3 periods, G of periods 2-3). The states, compressions and phi_c are the default's
# (systematics.phi_c: base): after `snakemake --cores 2 reproduce-paper` only the 84
# sweep runs are new (and the 6 of mu = 0.01 at
# gamma0 = 1e-7 below omega = 1e-2 that the default has). |G*| = hypot(G, G''), the phase angle atan(G''/G), the local
# slope d ln |G*| / d ln omega above dZ^2 against 1/2: the report's App. A claims and
# Fig. 18.
#   jamshear cost config/beyond/omega.yaml --cores 2
#   snakemake --cores 2 --configfile config/beyond/omega.yaml
systematics:
  name: omega
  group: beyond
  axis: omega
  label: "omega tau 1e-3 ... 1 at mu = 1, 0.01 next to phi_c"
  base: config/config.yaml
  phi_c: base
  paired: true
  budget_h: 0.5
  description: >
    The omega sweep of App. A extended to omega tau = 1 at mu = 1 and 0.01,
    phi - phi_c = 2e-4, 1e-3, 3e-3: G* ~ omega^(1/2) above omega = dZ^2?
select:
  figures: [fig10, fig11, fig18]
  mu: [0.01, 1.0]
figures:
  fig10:
    runs: &tighe
      # mu = 1: gamma0 = 1e-5, x = gamma0 / (mu dphi) <= 0.05 (linear), 100x the signal
      # of the paper's 1e-7, which next to phi_c is below 3x its noise at most omegas
      # (from T_th = 1e-8 starts: docs/beyond.md, first run)
      - mu: [1.0]
        phi_offset: &tighe_offsets [2.0e-4, 1.0e-3, 3.0e-3]
        gamma0: [1.0e-5]
        omega: &tighe_omegas [1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 0.1, 0.3, 1.0]
      # mu = 0.01: gamma_c ~ mu dphi = 2e-6 at dphi = 2e-4: gamma0 = 1e-7 (x = 0.05)
      - mu: [0.01]
        phi_offset: *tighe_offsets
        gamma0: [1.0e-7]
        omega: *tighe_omegas
  fig11:
    runs: *tighe

# the samples this study ran on: the default's until issue 31 (the default now has 4)
seeds: [1, 2, 3]
figure_seeds: [1, 2]
