"""Studies of ankle.fmu: parameter sweeps and global sensitivity on Dask.

A study is a TOML file (see studies/ and README's "Studies"): a scenario,
the parameters to vary, a design, the quantities to record. The pieces:

- spec:     reading and checking the study file against modelDescription.xml
- design:   the design points (grid, Latin hypercube, Monte Carlo, Saltelli)
- plan:     what every run does, as plain data sent to the workers
- runner:   one reused FMU instance per worker thread, FMI called directly
- store:    the Parquet result directory, written batch by batch, resumable
- execute:  serial and Dask execution with a progress bar
- sobol:    Sobol indices from a Saltelli study (SALib)
"""

from .spec import StudyError, load_study  # noqa: F401
