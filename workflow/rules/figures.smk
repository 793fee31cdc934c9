# Step 9: one rule per figure (fig01 ... fig18; `jamshear figures` writes the PNG and
# the PDF beside it) and the reproduction report. `snakemake --report report.html` shows
# every figure with its caption workflow/report/figNN.rst (generated from the figure
# registry by `jamshear captions --out workflow/report`; a test checks they are current).


for _fig in sweep.FIGURES:

    rule:
        name:
            _fig
        input:
            **figure_inputs(),
        output:
            png=report(
                P["figure_png"].format(fig=_fig),
                caption=f"../report/{_fig}.rst",
                category="Figures",
                labels={"figure": _fig},
            ),
            pdf=P["figure_pdf"].format(fig=_fig),
        log:
            side("logs", P["figure_png"].format(fig=_fig)),
        benchmark:
            side("benchmarks", P["figure_png"].format(fig=_fig))
        localrule: True
        conda:
            "../envs/jamshear.yaml"
        resources:
            runtime=15,
            mem_mb=4000,
        params:
            number=int(_fig[3:]),
            adir=lambda wildcards, input: os.path.dirname(input.exponents),
        shell:
            "jamshear figures --dataset {input.dataset} --loops {input.loops}"
            " --analysis-dir {params.adir} --config {input.config}"
            " --fig {params.number} --out {output.png} > {log} 2>&1"


rule report:
    input:
        **figure_inputs(),
        figures=[P["figure_png"].format(fig=f) for f in FIGS]
        + [P["figure_pdf"].format(fig=f) for f in FIGS],
        # the systematics summary (jamshear systematics, docs/systematics.md), once it
        # exists: its "systematics:" lines and verdicts go into the report
        systematics=SYSTEMATICS_INPUT,
        # the same for the studies beyond the paper (jamshear beyond, docs/beyond.md)
        beyond=BEYOND_INPUT,
    output:
        report(P["report"], category="Report"),
    log:
        side("logs", P["report"]),
    benchmark:
        side("benchmarks", P["report"])
    localrule: True
    conda:
        "../envs/jamshear.yaml"
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        adir=lambda wildcards, input: os.path.dirname(input.exponents),
        figdir=lambda wildcards, input: os.path.dirname(input.figures[0]),
        benchdir=P["benchmarks"],
        systematics=lambda wildcards, input: "".join(
            f" --systematics {p}" for p in input.systematics
        ),
        beyond=lambda wildcards, input: "".join(f" --beyond {p}" for p in input.beyond),
    shell:
        "jamshear report --dataset {input.dataset} --analysis-dir {params.adir}"
        " --config {input.config} --figures-dir {params.figdir}"
        " --benchmarks-dir {params.benchdir}{params.systematics}{params.beyond}"
        " --out {output}"
        " > {log} 2>&1"
