# Steps 6 and 8: phi_c(mu, seed) from the scan (checkpoint) and the fits.
#
# The phi_c checkpoint (jamshear phi-c) analyses results/dataset_scan.nc (App. D,
# noise-aware criterion of jamshear.analysis) into results/analysis/phi_c.csv; the runs defined relative to
# phi_c are read from it (common.smk: relative_files). The final analysis is given
# that same table (--phi-c), so phi_c is computed once.


if not REFINE:

    checkpoint phi_c:
        input:
            dataset=P["dataset_scan"],
            config=P["config_scan"],
        output:
            csv=P["phi_c"],
        log:
            side("logs", P["phi_c"]),
        benchmark:
            side("benchmarks", P["phi_c"])
        localrule: True
        conda:
            "../envs/jamshear.yaml"
        resources:
            runtime=30,
            mem_mb=4000,
        shell:
            "jamshear phi-c --dataset {input.dataset} --config {input.config}"
            " --out {output.csv} > {log} 2>&1"

else:

    # phi_c.refine: per (mu, seed) a bisection of the coarse bracket on the fine
    # compression states (phi_c_bisect, aggregate_scan_fine); the one criterion on the
    # coarse and fine points together gives phi_c to the fine step
    rule phi_c_bisect:
        input:
            comp=P["compress"],
            dataset=P["dataset_scan"],
            config=P["config_scan"],
        output:
            directory(P["bisect"]),
        log:
            side("logs", P["bisect"]),
        benchmark:
            side("benchmarks", P["bisect"])
        conda:
            "../envs/jamshear.yaml"
        threads: 1
        resources:
            runtime=bisect_runtime,
            mem_mb=bisect_mem_mb,
        shell:
            f"{ENV1} jamshear phi-c-bisect --in {{input.comp}} --mu {{wildcards.mu}}"
            " --seed {wildcards.seed} --dataset {input.dataset} --config {input.config}"
            " --out-dir {output} > {log} 2>&1"

    checkpoint phi_c:
        input:
            dataset=P["dataset_scan"],
            fine=P["dataset_scan_fine"],
            config=P["config_scan"],
        output:
            csv=P["phi_c"],
        log:
            side("logs", P["phi_c"]),
        benchmark:
            side("benchmarks", P["phi_c"])
        localrule: True
        conda:
            "../envs/jamshear.yaml"
        resources:
            runtime=30,
            mem_mb=4000,
        shell:
            "jamshear phi-c --dataset {input.dataset} --fine-dataset {input.fine}"
            " --config {input.config} --out {output.csv} > {log} 2>&1"


rule analyze:
    input:
        dataset=P["dataset"],
        config=P["config"],
        phi_c=phi_c_csv(),
    output:
        exponents=P["exponents"],
    log:
        side("logs", P["exponents"]),
    benchmark:
        side("benchmarks", P["exponents"])
    localrule: True
    conda:
        "../envs/jamshear.yaml"
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        outdir=lambda wildcards, output: os.path.dirname(output.exponents),
        phi_c=lambda wildcards, input: (f"--phi-c {input.phi_c}" if input.phi_c else ""),
    shell:
        "jamshear analyze --dataset {input.dataset} --config {input.config}"
        " {params.phi_c} --out-dir {params.outdir} > {log} 2>&1"
