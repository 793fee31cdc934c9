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
        runtime=5,
        mem_mb=1000,
    shell:
        ENV1 + " jamshear moduli --in {input} --out {output} > {log} 2>&1"
