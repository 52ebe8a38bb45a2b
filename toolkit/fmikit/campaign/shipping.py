"""Files a campaign ships to its workers by content: the FMUs and the modules of the scenario's folder.

Workers share nothing with the client but the scheduler. The client reads every file a campaign uses,
names it by its SHA-256 and registers one worker plugin holding them (:mod:`fmikit.campaign.plugin`); Dask gives a
registered plugin to every worker, also to a worker that joins later, and each worker writes each file
once into its local directory (``<local_directory>/fmikit-files/<sha256>/<name>``), where the runs find it
by hash. A worker given the same plugin again (another campaign with the same files) keeps its files.
"""
from __future__ import annotations

import hashlib
import io
import os
import zipfile
from pathlib import Path

FILES_DIR = "fmikit-files"
MODULES = "modules.zip"


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_hash(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def scenario_modules(base_dir) -> bytes | None:
    """The Python modules of the scenario's folder (``*.py`` and packages of ``*.py``) as one zip, or None.

    Entries are sorted and dated 1980-01-01, so the same sources give the same bytes (and hash)."""
    base = Path(base_dir)
    files = sorted(p for p in base.glob("*.py") if p.is_file())
    for pkg in sorted(p.parent for p in base.glob("*/__init__.py")):
        files += sorted(q for q in pkg.rglob("*.py") if "__pycache__" not in q.parts)
    if not files:
        return None
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in files:
            info = zipfile.ZipInfo(p.relative_to(base).as_posix(), date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            z.writestr(info, p.read_bytes())
    return buf.getvalue()


class Manifest:
    """What a campaign ships: {sha256: (file name, bytes)}; ``sources`` maps each hash to the client's path."""

    def __init__(self):
        self.blobs: dict[str, tuple[str, bytes]] = {}
        self.sources: dict[str, str] = {}

    def add_file(self, path) -> str:
        path = str(path)
        data = Path(path).read_bytes()
        digest = sha256(data)
        self.blobs.setdefault(digest, (Path(path).name, data))
        self.sources.setdefault(digest, path)
        return digest

    def add_bytes(self, name, data) -> str:
        digest = sha256(data)
        self.blobs.setdefault(digest, (name, data))
        return digest

    @property
    def name(self) -> str:
        """The plugin's name: one per set of files, so registering it again changes nothing."""
        return "fmikit-files-" + sha256("".join(sorted(self.blobs)).encode())[:16]


def local_path(root, digest, name) -> Path:
    return Path(root) / FILES_DIR / digest / name


def write_blobs(root, blobs) -> None:
    """Write each {sha256: (name, bytes)} under ``root`` once (checked by hash); modules zips are unpacked."""
    for digest, (name, data) in blobs.items():
        target = local_path(root, digest, name)
        if target.exists() and file_hash(target) == digest:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{name}.{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, target)
        if name == MODULES:
            with zipfile.ZipFile(target) as z:
                z.extractall(target.parent / "modules")

