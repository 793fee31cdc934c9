"""The parameter sweep of the Snakemake workflow (``workflow/Snakefile``).

From the bottom up (each module imports only those above it in this list, and none
imports Snakemake or a layer above the pipeline; tests/test_layers.py holds it):

* :mod:`~jamshear.pipeline.repo` -- where the checkout keeps the schema, configs, docs.
* :mod:`~jamshear.pipeline.periods` -- the period and measurement rules of a run.
* :mod:`~jamshear.pipeline.paths` -- the file layout under ``results/`` (one pattern
  per output, run keys, log and benchmark paths).
* :mod:`~jamshear.pipeline.benchmarks` -- a job's measured cost (its benchmark file and
  the warm worker child's CPU from its log).
* :mod:`~jamshear.pipeline.archive` -- finished studies kept in docs/archive, and where
  a study's files are read (live or archived, per study).
* :mod:`~jamshear.pipeline.sweep` -- the phi grids a config declares and the run lists.
* :mod:`~jamshear.pipeline.bisect` -- the runs of the phi_c bisection.
* :mod:`~jamshear.pipeline.config` -- read and check a config (schema, defaults,
  cross checks; one-line errors).
* :mod:`~jamshear.pipeline.cost` -- job counts, runtime and memory of every job
  (``jamshear cost CONFIG``).
* :mod:`~jamshear.pipeline.systematics` -- the systematics variants: configs, costs,
  measured cost, their summary (``jamshear studies``, ``jamshear systematics``).
* :mod:`~jamshear.pipeline.dataset` -- run files -> ``results/dataset.nc`` / ``loops.nc``.
* :mod:`~jamshear.pipeline.fingerprint` -- checksums of a results folder.
* :mod:`~jamshear.pipeline.schema_doc` -- ``config/README.md`` from the schema.
"""
