# Step 5: the resolved configs, the scan dataset (for phi_c) and the full dataset.
#
# `jamshear aggregate --runs-of-config` lists the run files of the given (resolved)
# config itself, with phi_c.csv for the runs placed relative to phi_c: the same files as
# these rules' inputs (both from jamshear.pipeline.sweep), without a command line of
# thousands of paths.


rule resolved_config:
    output:
        f"{sweep.RESULTS}/{{name}}.yaml",
    log:
        f"{P['logs']}/{{name}}.log",
    benchmark:
        f"{P['benchmarks']}/{{name}}.tsv"
    wildcard_constraints:
        # results/config and results/config_scan (a variant's own under systematics/)
        name="|".join(re.escape(n) for n in CONFIG_TEXT),
    localrule: True
    params:
        text=lambda wildcards: CONFIG_TEXT[wildcards.name],
    run:
        write_text(output[0], params.text, log[0])


rule aggregate_scan:
    input:
        # the scan's own files (a variant with phi_c: base: its base's)
        runs=files(SCAN, cfg=SCAN_CFG),
        moduli=files(SCAN, "moduli", cfg=SCAN_CFG),
        config=P["config_scan"],
    output:
        dataset=P["dataset_scan"],
    log:
        side("logs", P["dataset_scan"]),
    benchmark:
        side("benchmarks", P["dataset_scan"])
    localrule: True
    conda:
        "../envs/jamshear.yaml"
    resources:
        runtime=30,
        mem_mb=4000,
    shell:
        "jamshear aggregate --runs-of-config --config {input.config}"
        " --out {output.dataset} > {log} 2>&1"


if REFINE:

    # the runs of the phi_c bisections (phi_c.refine): the phi_c checkpoint's input
    rule aggregate_scan_fine:
        input:
            dirs=BISECT_DIRS,
            config=P["config_scan"],
        output:
            dataset=P["dataset_scan_fine"],
        log:
            side("logs", P["dataset_scan_fine"]),
        benchmark:
            side("benchmarks", P["dataset_scan_fine"])
        localrule: True
        conda:
            "../envs/jamshear.yaml"
        resources:
            runtime=30,
            mem_mb=4000,
        shell:
            "jamshear aggregate --config {input.config} --fine-dirs {input.dirs}"
            " --out {output.dataset} > {log} 2>&1"


rule aggregate:
    input:
        runs=files(FIXED),
        relative=relative_files("run") if HAS_RELATIVE else [],
        moduli=files(FIXED, "moduli"),
        relative_moduli=relative_files("moduli") if HAS_RELATIVE else [],
        # the bisection runs are in the dataset of a config with its own phi_c (a
        # variant with systematics.phi_c: base has its base's phi_c, not its runs)
        fine=BISECT_DIRS if REFINE and SCAN_CFG is config else [],
        phi_c=phi_c_csv(),
        config=P["config"],
    output:
        dataset=P["dataset"],
        loops=P["loops"],
    log:
        side("logs", P["dataset"]),
    benchmark:
        side("benchmarks", P["dataset"])
    localrule: True
    conda:
        "../envs/jamshear.yaml"
    resources:
        runtime=60,
        mem_mb=8000,
    params:
        # --phi-c, and with phi_c.refine --fine-dirs (the bisection runs)
        phi_c=lambda wildcards, input: " ".join(
            [f"--phi-c {input.phi_c}"] * bool(input.phi_c)
            + ([f"--fine-dirs {' '.join(input.fine)}"] if input.fine else [])
        ),
    shell:
        "jamshear aggregate --runs-of-config --config {input.config} {params.phi_c}"
        " --out {output.dataset} --loops-out {output.loops} > {log} 2>&1"
