"""The Dask worker plugin that writes a campaign's shipped files (:mod:`fmikit.campaign.shipping`) into each
worker's local directory. Apart from shipping so that only the client that registers it and the workers
that run it import Dask."""
from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from .shipping import write_blobs


class ShippedFiles(WorkerPlugin):
    """Writes the campaign's files into the worker's local directory at setup."""

    def __init__(self, blobs, name):
        self.blobs = blobs
        self.name = name

    def setup(self, worker):
        write_blobs(worker.local_directory, self.blobs)
