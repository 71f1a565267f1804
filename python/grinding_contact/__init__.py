"""The Python around GrindingContact.fmu.

- `driver`: one FMU driver (the model description, instances, values set and read by
  variable name, the host's logger) that the sweep, the machine coupling, the validation run
  and the fmpy tests share;
- `validation`: the validation cases stepped through the FMU (scripts/validate_fmu.py);
- `sweep`: parameter studies of the FMU on Dask (scripts/sweep);
- `paths`: where the repository keeps the FMU, the data and the build.
"""
