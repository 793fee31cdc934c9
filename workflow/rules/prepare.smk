# Step 1: one relaxed random initial state per seed (phi_init, paper Sec. II).
# The contact law's options are part of the command only for a law other than the
# paper's (whose command, and so Snakemake's rerun triggers, stay as they were).
from jamshear.pipeline.paths import law_options


rule prepare:
    output:
        P["initial"],
    log:
        side("logs", P["initial"]),
    benchmark:
        side("benchmarks", P["initial"])
    conda:
        "../envs/jamshear.yaml"
    threads: 1
    resources:
        runtime=engine_runtime("prepare", config["cost"]["prepare_steps"]),
        mem_mb=small_mem_mb,
    params:
        n=config["system"]["N"],
        phi_init=canon(config["system"]["phi_init"]),
        T_th=canon(config["system"]["T_th"]),
        dt=canon(config["system"]["dt"]),
        k_n=canon(config["system"]["k_n"]),
        k_t=canon(config["system"]["k_t"]),
        eta_n=canon(config["system"]["eta_n"]),
        eta_t=canon(config["system"]["eta_t"]),
        history=config["system"]["history"],
    shell:
        ENV1 + " jamshear prepare --n {params.n} --phi {params.phi_init}"
        " --seed {wildcards.seed} --T-th {params.T_th} --dt {params.dt}"
        " --k-n {params.k_n} --k-t {params.k_t} --eta-n {params.eta_n}"
        " --eta-t {params.eta_t} --history {params.history}"
        + law_options(config)
        + " --out {output} > {log} 2>&1"
