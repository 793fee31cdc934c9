# Step 4: G and G'' of every period of one run (Eqs. 14, A1) as a small JSON.


rule moduli:
    input:
        P["run"],
    output:
        P["moduli"],
    log:
        side("logs", P["moduli"]),
    benchmark:
        side("benchmarks", P["moduli"])
    conda:
        "../envs/jamshear.yaml"
    threads: 1
    resources:
        runtime=moduli_runtime,
        mem_mb=small_mem_mb,
    shell:
        ENV1 + " jamshear moduli --in {input} --out {output} > {log} 2>&1"
