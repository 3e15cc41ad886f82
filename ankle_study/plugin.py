"""The worker plugin that brings the FMU to every Dask worker: it carries
the FMU's bytes, and each worker (also one that joins or is restarted
later) extracts them once into its local directory at start."""

from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from . import runner


class FMUPlugin(WorkerPlugin):
    def __init__(self, data: bytes, sha256: str):
        self.data = data
        self.sha256 = sha256
        # One plugin per FMU: registering the same FMU again replaces it.
        self.name = f"ankle-study-fmu-{sha256[:16]}"

    def setup(self, worker):
        runner.register_fmu(self.sha256, runner.extract_fmu_bytes(self.data, self.sha256,
                                                                   worker.local_directory))
