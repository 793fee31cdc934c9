# Step 2: one compression per (seed, mu) from the seed's initial state (Eqs. 12-13).
#
# It saves exactly the states config.compression declares for this mu (save_range,
# save_phi, or a per-mu override), so adding runs inside that set never recompresses.


rule compress:
    input:
        P["initial"],
    output:
        P["compress"],
    log:
        side("logs", P["compress"]),
    benchmark:
        side("benchmarks", P["compress"])
    conda:
        "../envs/jamshear.yaml"
    threads: 1
    resources:
        runtime=compress_runtime,
        mem_mb=compress_mem_mb,
    params:
        dphi=canon(config["compression"]["dphi"]),
        T_th=canon(config["system"]["T_th"]),
        phi_stop=compress_stop,
        save=compress_args,
    shell:
        ENV1 + " jamshear compress --in {input} --mu {wildcards.mu}"
        " --phi-stop {params.phi_stop} --dphi {params.dphi} --T-th {params.T_th}"
        " {params.save} --out {output} > {log} 2>&1"
