# Steps 3 and 4: one oscillatory-shear run per (seed, mu, phi, gamma0, omega) and
# protocol (the file name's tag: empty, or _p{periods}m{first} / _T{T_start}), and its
# storage and loss moduli per period (Eqs. 14, A1) as a small JSON, written by the same
# job (a separate job per run cost ~1.5 s of interpreter start each, a fifth of the
# default run's shear time).
#
# phi must be a state saved in the (seed, mu) compression file (the config loader and
# the phi_c snapping guarantee it).


rule shear:
    input:
        P["compress"],
    output:
        run=P["run"],
        moduli=P["moduli"],
    log:
        side("logs", P["run"]),
    benchmark:
        side("benchmarks", P["run"])
    conda:
        "../envs/jamshear.yaml"
    threads: 1
    resources:
        runtime=shear_runtime,
        mem_mb=shear_mem_mb,
    params:
        # from the file name: its protocol tag, or the periods of the untagged runs
        periods=shear_periods,
        samples=config["shear"]["samples_per_period"],
        extra=shear_extra,
    shell:
        ENV1 + " jamshear shear --in {input} --phi {wildcards.phi}"
        " --gamma0 {wildcards.gamma0} --omega {wildcards.omega} --mu {wildcards.mu}"
        " --periods {params.periods} --samples-per-period {params.samples}"
        " {params.extra} --out {output.run} --moduli-out {output.moduli} > {log} 2>&1"
