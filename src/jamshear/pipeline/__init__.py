"""The parameter sweep: configuration, run keys and paths, cost model, dataset.

Used by the Snakefile and the CLI; imports the engine's file readers, never Snakemake.
"""
