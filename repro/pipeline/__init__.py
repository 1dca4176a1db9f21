"""The pipeline: a protocol (parsed once, at the edge) through trials (pure functions of their
identity) to rows, run by the runner (process pool or Dask, resume, atomic files).

Imports the learning core, the worlds and ``repro.analysis`` (for the tables a run writes); never
``repro.studies`` or the CLI."""
