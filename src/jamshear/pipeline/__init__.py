"""The parameter sweep of the Snakemake workflow (``workflow/Snakefile``).

* :mod:`~jamshear.pipeline.config` -- read and check a config (schema, defaults,
  cross checks; one-line errors).
* :mod:`~jamshear.pipeline.sweep` -- run keys, the phi grids a config declares, run
  expansion and the file layout under ``results/``.
* :mod:`~jamshear.pipeline.cost` -- job counts, runtime and memory of every job
  (``python3 -m jamshear.pipeline.cost CONFIG``).
* :mod:`~jamshear.pipeline.dataset` -- run files -> ``results/dataset.nc`` / ``loops.nc``.
* :mod:`~jamshear.pipeline.fingerprint` -- checksums of a results folder.
* :mod:`~jamshear.pipeline.schema_doc` -- ``config/README.md`` from the schema.

Imports point one way: cost -> config -> sweep; none of them imports Snakemake.
"""
