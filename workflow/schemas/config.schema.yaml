$schema: "https://json-schema.org/draft/2020-12/schema"
title: jamshear pipeline configuration
description: >
  Configuration of the Snakemake pipeline reproducing Otsuki & Hayakawa, PRE 95,
  062902 (2017). Validated by jamshear.pipeline.config.load_config (the Snakefile calls
  it before any job runs), which also fills the defaults given here. Every key is
  described in config/README.md (generated from this file by
  `python3 -m jamshear.pipeline.schema_doc > config/README.md`); `unit` is an annotation
  for that table. Units: d0 = m0 =
  k_n = tau = 1. Every object rejects unknown keys. Floats are used in file names
  through jamshear.naming.canon (10 significant digits). Besides this schema,
  load_config checks: every absolute phi of a run and every phi of the phi_c scan is
  a saved compression state; save_range/save_phi lie on the compression grid
  phi_init + k dphi; each run block has exactly one of phi / phi_offset; seeds of
  blocks are listed in `seeds`; measure_period <= periods.
type: object
additionalProperties: false
required: [system, seeds, compression, shear, phi_c, figures]

$defs:
  mu:
    description: friction coefficient mu (>= 0; 0 is frictionless)
    type: number
    minimum: 0
  phi:
    description: packing fraction, in (0, 1)
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
  positive:
    type: number
    exclusiveMinimum: 0
  seed:
    description: integer seed of an initial configuration (a "sample")
    type: integer
    minimum: 0
  mu_list:
    description: friction coefficients mu
    type: array
    minItems: 1
    items: {$ref: "#/$defs/mu"}
  phi_list:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/phi"}
  positive_list:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/positive"}
  offset_list:
    description: offsets phi - phi_c(mu, seed), each in (0, 1)
    type: array
    minItems: 1
    items:
      type: number
      exclusiveMinimum: 0
      exclusiveMaximum: 1
  seed_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/seed"}
  phi_range:
    description: the grid start, start + step, ..., stop (stop included)
    type: object
    additionalProperties: false
    required: [start, stop, step]
    properties:
      start: {$ref: "#/$defs/phi"}
      stop: {$ref: "#/$defs/phi"}
      step:
        description: grid step of phi
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
  run_block:
    description: >
      A product of parameter lists: one shear run per (seed, mu, phi or phi_offset,
      gamma0, omega). Give exactly one of `phi` (absolute packing fractions, each a
      saved compression state) or `phi_offset` (phi = phi_c(mu, seed) + offset,
      snapped to the nearest saved state above phi_c; resolved after the phi_c
      checkpoint).
    type: object
    additionalProperties: false
    required: [mu, gamma0]
    properties:
      mu: {$ref: "#/$defs/mu_list"}
      phi: {description: absolute packing fractions, $ref: "#/$defs/phi_list"}
      phi_offset: {$ref: "#/$defs/offset_list"}
      gamma0:
        description: strain amplitudes gamma0 (> 0)
        $ref: "#/$defs/positive_list"
      omega:
        description: angular frequencies omega (> 0); default [shear.omega]
        unit: 1/tau
        $ref: "#/$defs/positive_list"
      seeds:
        description: >
          samples to run; default `figure_seeds`; `first` = the first entry of
          `figure_seeds` (display figures drawn from one sample, which then follow
          `--config figure_seeds=[...]` to another sample)
        oneOf:
          - $ref: "#/$defs/seed_list"
          - {const: first}
      x_window:
        description: >
          keep only the (mu, phi_offset, gamma0) whose scaling variable x = gamma0 /
          (mu^b1 phi_offset^b2) (Eq. 17, nominal exponents) lies in [min, max], so that
          one gamma0 list serves every (mu, phi_offset) of a scaling set without runs
          far outside the crossover; with absolute phi b2 must be 0 (x = gamma0 / mu^b1:
          a gamma0 window that follows gamma_c ~ mu)
        type: object
        additionalProperties: false
        required: [min, max]
        properties:
          min: {type: number, exclusiveMinimum: 0}
          max: {type: number, exclusiveMinimum: 0}
          b1: {type: number, exclusiveMinimum: 0, default: 1.0}
          b2: {type: number, minimum: 0, default: 1.0}
  figure:
    description: >
      What one figure needs. `runs` lists run blocks; `phi_c_mu` lists the friction
      coefficients whose phi_c scan (gamma0 = phi_c.gamma0 at every seed) the figure
      uses (phi_c(mu), G_lin and G0 from the scan); `seeds` the samples the figure
      shows (e.g. the two samples of Fig. 16); `loops: true` puts the stress-strain
      loop of every run of the figure into results/loops.nc.
    type: object
    additionalProperties: false
    properties:
      description: {description: free text, type: string}
      runs:
        description: the run blocks of the figure
        type: array
        items: {$ref: "#/$defs/run_block"}
        default: []
      phi_c_mu: {description: mu whose phi_c scan the figure uses, $ref: "#/$defs/mu_list"}
      seeds: {description: the samples the figure shows, $ref: "#/$defs/seed_list"}
      loops: {description: keep the loops of its runs, type: boolean, default: false}
    default: {}

properties:
  title:
    description: free text stored in the dataset attributes
    type: string
    default: jamshear reproduction of Otsuki & Hayakawa, PRE 95, 062902 (2017)

  system:
    description: the particle system and the contact law (paper Sec. II)
    type: object
    additionalProperties: false
    required: [N]
    properties:
      N:
        description: number of disks (50:50 bidisperse, so even); paper 4000
        type: integer
        minimum: 2
        multipleOf: 2
      phi_init:
        description: packing fraction of the random initial state; paper 0.75
        $ref: "#/$defs/phi"
        default: 0.75
      T_th:
        description: kinetic-temperature threshold of mechanical equilibrium; paper 1e-8
        unit: m0 d0^2 / tau^2
        $ref: "#/$defs/positive"
        default: 1.0e-8
      dt:
        description: leapfrog time step; paper 0.05
        unit: tau
        $ref: "#/$defs/positive"
        default: 0.05
      history:
        description: tangential-spring rule while sliding (docs/physics.md)
        enum: [paper, coulomb-truncate]
        default: paper
      normal:
        description: >
          normal elastic law: hooke (k_n xi, the paper's) or hertz (k_n xi^(3/2));
          a law other than the paper's is part of every path (docs/physics.md,
          "Contact-law sub-models")
        enum: [hooke, hertz]
        default: hooke
      tangential:
        description: >
          tangential stiffness: constant (k_t, the paper's) or mindlin (k_t sqrt(xi),
          energy-conserving rescaling of the history); part of every path if not
          constant
        enum: [constant, mindlin]
        default: constant
      k_n:
        description: normal spring constant (the unit of stiffness)
        unit: k_n
        $ref: "#/$defs/positive"
        default: 1.0
      k_t:
        description: tangential spring constant
        unit: k_n
        $ref: "#/$defs/positive"
        default: 1.0
      eta_n:
        description: normal dashpot coefficient
        unit: m0 / tau
        type: number
        minimum: 0
        default: 1.0
      eta_t:
        description: tangential dashpot coefficient
        unit: m0 / tau
        type: number
        minimum: 0
        default: 1.0

  seeds:
    description: >
      every initial configuration (sample) of the study; the phi_c scan runs each of
      them (unless phi_c.seeds says otherwise)
    $ref: "#/$defs/seed_list"

  figure_seeds:
    description: default `seeds` of a run block; default the first entry of `seeds`
    $ref: "#/$defs/seed_list"

  compression:
    description: >
      One compression per (seed, mu) from the same initial state in steps of dphi
      (Eqs. 12-13), saving the states at save_range and save_phi (and nothing else,
      so that sweep changes inside the saved set do not touch compressions). It stops
      at the largest saved phi.
    type: object
    additionalProperties: false
    required: [dphi]
    properties:
      dphi:
        description: compression increment; paper 1e-4
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      save_range:
        description: states saved at start:stop:step (passed as --save-range)
        $ref: "#/$defs/phi_range"
      save_phi:
        description: further states saved (passed as --save-phi)
        type: array
        items: {$ref: "#/$defs/phi"}
        default: []
      overrides:
        description: >
          per-mu saved sets replacing save_range and save_phi for the listed mu
          (first matching entry wins); e.g. a window near a lower phi_c at large mu
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [mu]
          properties:
            mu: {$ref: "#/$defs/mu_list"}
            save_range: {$ref: "#/$defs/phi_range"}
            save_phi:
              description: further states saved for these mu
              type: array
              items: {$ref: "#/$defs/phi"}
              default: []
      fine:
        description: >
          a finer compression near the transition (App. D: dphi = 1e-4): for every mu
          that needs phi_c, the compression steps by fine.dphi from the start to the
          stop of that mu's phi_c scan window (phi_c.scan or its phi_c.windows entry)
          and saves every state there; elsewhere it steps by dphi. null = dphi
          everywhere (the default)
        oneOf:
          - {type: "null"}
          - type: object
            additionalProperties: false
            required: [dphi]
            properties:
              dphi:
                description: compression increment inside the window; must divide dphi
                type: number
                exclusiveMinimum: 0
                exclusiveMaximum: 1
        default: null

  shear:
    description: oscillatory shear gamma(t) = gamma0 (1 - cos wt) (paper Sec. II)
    type: object
    additionalProperties: false
    required: [omega]
    properties:
      omega:
        description: >
          default angular frequency (paper 1e-4; App. A: G does not depend
          on omega for omega tau < 1e-2, so reduced configurations may use 1e-3)
        unit: 1/tau
        $ref: "#/$defs/positive"
      periods:
        description: >
          number of periods of a run at the base omega (more at a higher omega and at
          a yielding gamma0: same_averaging_time, yield_gamma0)
        type: integer
        minimum: 1
        default: 3
      measure_period:
        description: >
          the first measured period (1-based): G, G'' are the means over it and the
          later periods, their noise the larger of the block and period-to-period
          estimates; null = 2 (the first period is the loading transient), 1 if periods = 1
        type: [integer, "null"]
        minimum: 1
        default: null
      same_averaging_time:
        description: >
          give a run at an omega other than shear.omega as many measured periods as keep
          its measured time at least that of a run at shear.omega (more above it, fewer,
          at least one, below it: comparable noise at the same cost)
        type: boolean
        default: true
      yield_gamma0:
        description: >
          at gamma0 >= this (yielding: G jumps by +-30 % from period to period) a run
          gets at least yield_periods periods; null = never
        unit: "1"
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 1.0e-2
      yield_periods:
        description: number of periods (transient included) of a run at gamma0 >= yield_gamma0
        type: integer
        minimum: 1
        default: 5
      samples_per_period:
        description: time-series samples per period
        type: integer
        minimum: 8
        default: 500
      T_start:
        description: >
          temperature threshold of the state a shear run starts from (a quieter start
          than T_th, docs/physics.md); null = the compression state as saved
        type: ["number", "null"]
        exclusiveMinimum: 0
        default: null

  phi_c:
    description: >
      The jamming point phi_c(mu, seed) (App. D): a scan of shear runs at gamma0 on a
      phi grid for every seed and every mu that needs phi_c (phi_c.mu, the figures'
      phi_c_mu, and the mu of every run block with phi_offset). The criterion
      (G_th, noise) is set in `analysis`.
    type: object
    additionalProperties: false
    required: [scan]
    properties:
      gamma0:
        description: strain amplitude of the scan; paper 1e-7
        $ref: "#/$defs/positive"
        default: 1.0e-7
      omega:
        description: angular frequency of the scan; null = shear.omega
        unit: 1/tau
        type: ["number", "null"]
        exclusiveMinimum: 0
        default: null
      mu:
        description: further mu to scan (besides those the figures ask for)
        type: array
        items: {$ref: "#/$defs/mu"}
        default: []
      seeds:
        description: seeds to scan; null = all `seeds`
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/seed_list"}
        default: null
      scan:
        description: the default phi grid of the scan (each point a saved state)
        $ref: "#/$defs/phi_range"
      windows:
        description: per-mu phi grids replacing `scan` (first matching entry wins)
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [mu, start, stop, step]
          properties:
            mu: {$ref: "#/$defs/mu_list"}
            start: {$ref: "#/$defs/phi"}
            stop: {$ref: "#/$defs/phi"}
            step:
              description: grid step of phi
              type: number
              exclusiveMinimum: 0
              exclusiveMaximum: 1
      on_missing:
        description: >
          what a run block with phi_offset does when phi_c(mu, seed) was not found
          (the scan never jammed): stop with an error, or skip those runs
        enum: [error, skip]
        default: error
      refine:
        description: >
          coarse-to-fine search (opt-in): the coarse scan brackets the jump per
          (mu, seed) (checkpoint phi_c_coarse), then runs at every fine state inside
          the bracket (the fine step is compression.fine.dphi, else compression.dphi;
          each of those states must be saved) give phi_c to the fine step
          (checkpoint phi_c). false = phi_c from the coarse scan alone
        type: boolean
        default: false
      T_start:
        description: >
          with refine: every run of the bisection starts from its state relaxed further
          to T < T_start, and the coarse bracket is first run again with that start (a
          walk down or up the coarse states until it brackets the jump); those reruns
          take the place of the scan's runs of the same states. At T_th the residual
          motion dominates the response to gamma0 = 1e-7 next to phi_c
          (docs/discontinuity_periods.md). null = the runs start as shear.T_start says
        type: ["number", "null"]
        exclusiveMinimum: 0
        default: null
      T_start_max_steps:
        description: >
          with T_start: at most this many relaxation steps before a bisection run (the
          run then starts from the temperature reached, recorded as T_at_start). A
          jammed state relaxes to 1e-11 within 116,000 steps (N = 1000, all 108 jammed
          bisection runs of two default runs), an unjammed one at mu >= 0.1 in
          500,000-1,250,000 (the cost of the quiet start); the cap's effect on phi_c is
          measured in docs/discontinuity_periods.md (last section)
        type: integer
        minimum: 1
        default: 2000000

  analysis:
    description: >
      settings of jamshear.analysis.run_analysis (see its docstring); the defaults are
      jamshear.analysis.ANALYSIS_DEFAULTS (tests/analysis/test_settings.py checks that they agree)
    type: object
    additionalProperties: false
    default: {}
    properties:
      G_th:
        description: App. D threshold of G at the jamming point
        unit: k_n
        $ref: "#/$defs/positive"
        default: 1.0e-3
      noise_factor:
        description: a point counts only if G > noise_factor x its noise estimate
        type: number
        minimum: 0
        default: 3.0
      persist:
        description: phi_c needs this many following scan points to pass too
        type: integer
        minimum: 0
        default: 1
      gamma0_phi_c:
        description: amplitude of the phi_c scan; filled from phi_c.gamma0 (must agree)
        $ref: "#/$defs/positive"
      glin_max_gamma0:
        description: largest gamma0 used for G_lin
        $ref: "#/$defs/positive"
        default: 1.0e-6
      glin_rtol: {description: plateau tolerance of G_lin, $ref: "#/$defs/positive", default: 0.05}
      glin_method:
        description: G_lin estimator, mean over the plateau or its linear extrapolation to 0
        enum: [mean, linear]
        default: mean
      Q_phis:
        description: packing fractions of Q_peak (Fig. 14)
        $ref: "#/$defs/phi_list"
        default: [0.845, 0.87]
      Q_gamma0_min: {description: Q_peak searched above this gamma0, $ref: "#/$defs/positive", default: 1.0e-4}
      Q_smooth: {description: smoothing of ln G before Q, type: integer, minimum: 0, default: 0}
      Q_window:
        description: >
          Q_peak is searched in gamma0 in [gamma_c / Q_window, gamma_c Q_window], gamma_c where
          G/G_lin = 1/2 on that curve; null (or no gamma_c) = gamma0 >= Q_gamma0_min
        type: ["number", "null"]
        exclusiveMinimum: 1
        default: 100.0
      Q_min_log_step:
        description: >
          the smallest spacing in ln gamma0 that Q's second difference is taken over:
          of two gamma0 closer than this (e.g. a display grid's 3e-5 beside a Q grid's
          3.2e-5) the larger is dropped, since the noise of ln G enters Q as 1/h^2
          (0.25 = a factor 1.28, half the spacing of a 4-a-decade grid); 0 keeps all
        type: number
        minimum: 0
        default: 0.25
      scaling_mu:
        description: mu used in the Eq. 17 fit; null = all mu > 0
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/mu_list"}
        default: null
      scaling_dphi_max:
        description: largest phi - phi_c in the Eq. 17 fit; null = all
        type: ["number", "null"]
        exclusiveMinimum: 0
        default: null
      scaling_dphi_min:
        description: smallest phi - phi_c in the Eq. 17 fits; absent or null = all
        type: ["number", "null"]
        exclusiveMinimum: 0
      scaling_x_max:
        description: >
          largest x = gamma0 / (mu dphi) (nominal b1 = b2 = 1, as the run blocks'
          x_window) in the Eq. 17 fits; absent or null = all
        unit: "1"
        type: ["number", "null"]
        exclusiveMinimum: 0
      scaling_residuals:
        description: >
          residuals of the Eq. E1 fit: of ln(G/G_lin) (log, relative errors; absent or
          null = log) or of G/G_lin itself (linear; the paper does not say which)
        enum: [log, linear, null]
      scaling_p0:
        description: start values (b1, b2, A0, A1) of the Eq. 17 fit
        type: array
        minItems: 4
        maxItems: 4
        items: {type: number}
        default: [1.0, 0.9, -1.0, 1.1]
      scaling_gamma0_max:
        description: yielding bound, points at gamma0 >= this are not in the Eq. 17 fits
        $ref: "#/$defs/positive"
        default: 1.0e-2
      scaling_tail_dphi_max:
        description: largest phi - phi_c of the tail that gives the model-free c
        $ref: "#/$defs/positive"
        default: 3.0e-3
      scaling_tail_x_min:
        description: the model-free c uses gamma0 / gamma_c >= this (x >> 1)
        $ref: "#/$defs/positive"
        default: 10.0
      glin_law_min_points:
        description: points above phi_c needed to fit Eq. 24 per mu
        type: integer
        minimum: 2
        default: 4

  figures:
    description: >
      the parameter sets of the paper's Figs. 1-17 (fig01 ... fig17) and of Fig. 18
      beyond it (fig18); a missing figure needs no runs of its own (it is drawn from
      whatever the dataset holds; fig18 without runs draws those of fig10)
    type: object
    additionalProperties: false
    properties:
      fig01: {$ref: "#/$defs/figure", description: "G vs gamma0 at phi = 0.87, several mu"}
      fig02: {$ref: "#/$defs/figure", description: "stress-strain loops, gamma0 = 1e-6, phi = 0.87"}
      fig03: {$ref: "#/$defs/figure", description: "G vs phi, mu = 1e-2, several gamma0"}
      fig04: {$ref: "#/$defs/figure", description: "G vs phi, mu = 1e-5, several gamma0"}
      fig05: {$ref: "#/$defs/figure", description: "scaling collapse (Eq. 17), phi - phi_c offsets"}
      fig06: {$ref: "#/$defs/figure", description: "G0(mu) at phi_c (from the scan)"}
      fig07: {$ref: "#/$defs/figure", description: "G0 vs Z0 - 3 (from the scan)"}
      fig08: {$ref: "#/$defs/figure", description: "Z0(mu) (from the scan)"}
      fig09: {$ref: "#/$defs/figure", description: "G_lin - G0 vs phi - phi_c (Eq. 23)"}
      fig10: {$ref: "#/$defs/figure", description: "G vs omega, mu = 1, gamma0 = 1e-7"}
      fig11: {$ref: "#/$defs/figure", description: "G'' vs omega, mu = 1, gamma0 = 1e-7"}
      fig12: {$ref: "#/$defs/figure", description: "G vs gamma0 at phi = 0.845"}
      fig13: {$ref: "#/$defs/figure", description: "Q vs gamma0 at phi = 0.845"}
      fig14: {$ref: "#/$defs/figure", description: "Q_peak(mu) at phi = 0.845 and 0.870"}
      fig15: {$ref: "#/$defs/figure", description: "loops at mu = 1e-6 (and mu = 0), phi = 0.87"}
      fig16: {$ref: "#/$defs/figure", description: "G vs phi for two samples, mu = 0.01, gamma0 = 1e-7"}
      fig17: {$ref: "#/$defs/figure", description: "phi_c(mu)"}
      fig18:
        $ref: "#/$defs/figure"
        description: >
          beyond the paper (App. A's open question): the modulus and phase angle of G*
          vs omega, dZ^2 marked, for Tighe's G* ~ omega^(1/2) at omega tau > dZ^2;
          without runs of its own the runs of fig10

  select:
    description: >
      restrict the pipeline to a subset (e.g. --config 'select={figures: [fig03]}');
      empty = everything
    type: object
    additionalProperties: false
    default: {}
    properties:
      figures:
        description: build only these figures
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [fig01, fig02, fig03, fig04, fig05, fig06, fig07, fig08, fig09,
                 fig10, fig11, fig12, fig13, fig14, fig15, fig16, fig17, fig18]
      mu: {description: run only these friction coefficients, $ref: "#/$defs/mu_list"}
      seeds: {description: run only these seeds, $ref: "#/$defs/seed_list"}

  systematics:
    description: >
      makes this config a variant (issue 17's systematics, docs/systematics.md; issue
      19's studies beyond the paper, docs/beyond.md): the base config (`base`) with this
      file's keys merged over it (mappings key by key, lists and values replaced). Its
      simulation files stay in the shared results/sim tree (the runs whose paths the
      change leaves alone are the base's), its dataset, analysis, figures and report go
      to results/<group>/<name>/. Absent or null = a plain config
    type: ["object", "null"]
    additionalProperties: false
    required: [name, axis, base]
    properties:
      name:
        description: folder name of the variant under results/<group>/ (unique)
        type: string
        pattern: "^[A-Za-z0-9][A-Za-z0-9._-]*$"
      group:
        description: >
          the folder of the variant's outputs: systematics (results/systematics/<name>/,
          the protocol axes of issue 17, docs/systematics.md) or beyond
          (results/beyond/<name>/, the studies beyond the paper of issue 19: another
          contact law, the omega sweep of App. A; docs/beyond.md) or paper-conditions
          (results/paper-conditions/<name>/, the pieces of issue 31's study at the
          paper's N and omega; docs/paper_conditions.md)
        enum: [systematics, beyond, paper-conditions]
        default: systematics
      axis:
        description: >
          the protocol axis the variant changes (baseline for the reference variant;
          the variants of one axis share a table in docs/systematics.md)
        type: string
        pattern: "^[A-Za-z0-9][A-Za-z0-9._-]*$"
      label:
        description: the change in words, e.g. "omega = 5e-4" (the table's row)
        type: string
        default: ""
      base:
        description: >
          the config this one changes (a path; relative paths are taken from the
          current folder, else from the repository root); itself a plain config
        type: string
      phi_c:
        description: >
          base = the base config's phi_c (its scan, bisections and
          results/analysis/phi_c.csv, reused, not run again: needs the base's system,
          compression and shear protocol); own = a phi_c of this config's own (under
          results/<group>/<name>/: another N, history or contact law)
        enum: [base, own]
        default: base
      paired:
        description: >
          whether the variant's samples are the baseline's (shifts paired seed by seed);
          null = when N and the phi_init packings are the same (same N)
        type: ["boolean", "null"]
        default: null
      paper:
        description: >
          whether this variant's setting is the paper's protocol on its axis (true: its
          shift enters the conclusion's extrapolation to the paper's conditions; null:
          the paper does not state it); an axis with false cannot turn a "does not hold"
          of the report into "inconclusive" (jamshear.report.systematics.can_decide)
        type: ["boolean", "null"]
        default: false
      compare:
        description: >
          analysis settings (keys of `analysis`) applied to both this variant and the
          baseline when their exponents are compared: a subset variant is compared with
          the baseline on the same subset (e.g. scaling_mu: [0.01])
        type: object
        default: {}
      budget_h:
        description: >
          the variant's wall-time budget on 2 cores beyond its base's finished run
          (issue 17: about 1 h; 2.5 h for the paper's N = 4000 and omega = 1e-4 subsets,
          which may run in the background); the cost model's estimate is checked
          against it (tests/pipeline/test_systematics.py)
        unit: h
        $ref: "#/$defs/positive"
        default: 1.0
      description:
        description: what the variant is (docs/systematics.md)
        type: string
        default: ""

  cost:
    description: >
      runtime model of jamshear.pipeline.cost (estimate, and the jobs' runtime
      resources); tune ns_per_particle_step from `jamshear bench`
    type: object
    additionalProperties: false
    default: {}
    properties:
      ns_per_particle_step:
        description: engine time per particle and step (one core)
        unit: ns
        $ref: "#/$defs/positive"
        default: 40.0
      engine_start_s:
        description: fixed start cost of an engine job (prepare, compress, shear)
        unit: s
        type: number
        minimum: 0
        default: 3.0
      job_s:
        description: cost of a non-engine job (moduli, aggregate, analysis, figures)
        unit: s
        type: number
        minimum: 0
        default: 1.5
      prepare_steps:
        description: assumed steps to relax the random initial state
        type: integer
        minimum: 0
        default: 20000
      relax_steps:
        description: assumed mean relaxation steps per compression step
        type: integer
        minimum: 0
        default: 1000
      quiet_start_steps:
        description: >
          assumed mean relaxation steps from T_th to phi_c.T_start of one bisection run,
          the cost model takes at most phi_c.T_start_max_steps (N = 1000, T 1e-8 -> 1e-11
          over the 115 runs of a default run's bisections: mean 197,000 uncapped, 84,500
          under a cap of 150,000; docs/performance.md)
        type: integer
        minimum: 0
        default: 100000
      runtime_factor:
        description: safety factor of the runtime resource (minutes) over the estimate
        type: number
        minimum: 1
        default: 3.0
