# Step 5: the resolved configs, the scan dataset (for phi_c) and the full dataset.


rule resolved_config:
    output:
        f"{sweep.RESULTS}/{{name}}.yaml",
    log:
        f"{P['logs']}/{{name}}.log",
    benchmark:
        f"{P['benchmarks']}/{{name}}.tsv"
    wildcard_constraints:
        name="config|config_scan",
    localrule: True
    params:
        text=lambda wildcards: CONFIG_TEXT[wildcards.name],
    run:
        write_text(output[0], params.text, log[0])


rule aggregate_scan:
    input:
        runs=files(SCAN),
        moduli=files(SCAN, "moduli"),
        config=P["config_scan"],
    output:
        dataset=P["dataset_scan"],
    log:
        side("logs", P["dataset_scan"]),
    benchmark:
        side("benchmarks", P["dataset_scan"])
    localrule: True
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        loop_keys=[],
    run:
        aggregate_job(input, output, params, log)


rule aggregate:
    input:
        runs=files(FIXED),
        relative=relative_files("run") if HAS_RELATIVE else [],
        moduli=files(FIXED, "moduli"),
        relative_moduli=relative_files("moduli") if HAS_RELATIVE else [],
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
    resources:
        runtime=60,
        mem_mb=8000,
    params:
        loop_keys=[k._asdict() for k in LOOPS],
    run:
        aggregate_job(input, output, params, log)
