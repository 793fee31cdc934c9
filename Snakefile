# jamshear: reproduce Otsuki & Hayakawa, PRE 95, 062902 (2017).
#
#     snakemake --cores 2 reproduce-paper                      # default config (reduced)
#     snakemake --cores 2 reproduce-paper --configfile config/smoke.yaml
#     snakemake --cores 2 fig03                                # one figure
#     snakemake -n reproduce-paper                             # what would run
#
# DAG: prepare(seed) -> compress(seed, mu) -> shear(run) -> moduli(run) ->
# aggregate_scan -> checkpoint phi_c -> (runs at phi_c + offset) -> aggregate ->
# analyze -> fig01 ... fig17 -> report. See docs/pipeline.md.

import sys

try:
    import jamshear
except ImportError:  # not installed: use the source tree next to this Snakefile
    sys.path.insert(0, f"{workflow.basedir}/src")

from jamshear.errors import JamshearError
from jamshear.pipeline.sweep import load_config

if not workflow.overwrite_configfiles:

    configfile: f"{workflow.basedir}/config/config.yaml"


# validate (schema + cross checks) and fill the defaults before any job is scheduled;
# a bad config stops here with one line "config error: <key path>: <problem>"
try:
    config.update(
        load_config(
            config, schema=f"{workflow.basedir}/workflow/schemas/config.schema.yaml"
        )
    )
except JamshearError as err:
    sys.exit(str(err))


include: "workflow/rules/common.smk"
include: "workflow/rules/prepare.smk"
include: "workflow/rules/compress.smk"
include: "workflow/rules/shear.smk"
include: "workflow/rules/moduli.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"


# the users' command is `snakemake --cores 2 reproduce-paper`: a rule name may carry a
# '-' when it is given with the name directive; `reproduce_paper` is the same target
rule:
    name:
        "reproduce-paper"
    default_target: True
    input:
        TARGETS,
    localrule: True


rule reproduce_paper:
    input:
        TARGETS,
    localrule: True
