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
        **STUDY_SUMMARIES,
        figures=[P["figure_png"].format(fig=f) for f in FIGS]
        + [P["figure_pdf"].format(fig=f) for f in FIGS],
        # the study summaries (rule study_summaries: the systematics' "systematics:"
        # lines and verdicts, the section "Beyond the paper"), for a plain config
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
        # " --systematics FILE" / " --beyond FILE" where the report has that input
        systematics=lambda wildcards, input: option_of(input, "systematics"),
        beyond=lambda wildcards, input: option_of(input, "beyond"),
        paper_conditions=lambda wildcards, input: option_of(input, "paper-conditions"),
    shell:
        "jamshear report --dataset {input.dataset} --analysis-dir {params.adir}"
        " --config {input.config} --figures-dir {params.figdir}"
        " --benchmarks-dir {params.benchdir}{params.systematics}{params.beyond}"
        "{params.paper_conditions}"
        " --out {output}"
        " > {log} 2>&1"


# The study summaries of a plain config's report: `jamshear systematics` and `jamshear
# beyond` over the studies of config/systematics and config/beyond, each read from
# results/ where it ran here, else from its archived outputs (docs/archive; never a mix
# of the two within one study). Their pages go beside them (results/studies/*.md);
# docs/systematics.md and docs/beyond.md are the committed copies of the same pages.


rule study_summaries:
    input:
        STUDY_INPUTS,
    output:
        **{k.group: k.summary for k in SUMMARY_KINDS},
    log:
        side("logs", SUMMARY_KINDS[0].summary),
    benchmark:
        side("benchmarks", SUMMARY_KINDS[0].summary)
    localrule: True
    conda:
        "../envs/jamshear.yaml"
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        # one `jamshear <group>` per kind: its page beside its summary JSON
        commands=" && ".join(
            f"jamshear {k.group} --root . --out {k.summary[:-5]}.md --json {k.summary}"
            for k in SUMMARY_KINDS
        ),
    shell:
        "({params.commands}) > {log} 2>&1"
