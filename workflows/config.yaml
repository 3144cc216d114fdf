# Pipeline configuration (schema: schemas/config.schema.json).
# `task` is the default task of `make demo`; `tasks` are built by `snakemake all_tasks`.
task: pour_in
tasks:
  - pour_in
