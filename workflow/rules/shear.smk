# Step 3: one oscillatory-shear run per (seed, mu, phi, gamma0, omega).
#
# phi must be a state saved in the (seed, mu) compression file (the config loader and
# the phi_c snapping guarantee it).


rule shear:
    input:
        P["compress"],
    output:
        P["run"],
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
        periods=config["shear"]["periods"],
        samples=config["shear"]["samples_per_period"],
        extra=shear_extra(),
    shell:
        ENV1 + " jamshear shear --in {input} --phi {wildcards.phi}"
        " --gamma0 {wildcards.gamma0} --omega {wildcards.omega} --mu {wildcards.mu}"
        " --periods {params.periods} --samples-per-period {params.samples}"
        " {params.extra} --out {output} > {log} 2>&1"
