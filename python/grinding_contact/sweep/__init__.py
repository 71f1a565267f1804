"""Parameter studies of GrindingContact.fmu on Dask (scripts/sweep, docs/SWEEP.md), by concern:
`study` (the study file, checked against the FMU), `worker` (one group of points, one FMU
instance), `cluster` (the groups on a Dask client, the resume), `table` (the output CSV and
Parquet), `report` (the summary table, the plot), `cli` (the command line)."""
