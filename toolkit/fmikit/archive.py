"""The FMU archive: a zip whose bytes depend on its members alone (one writer for Python and native FMUs)."""
import os
import zipfile
from pathlib import Path

#: every member's time stamp (the earliest a zip can hold): the build's date never enters the bytes
ZIP_DATE = (1980, 1, 1, 0, 0, 0)


def write_fmu(path, entries):
    """Write a reproducible zip archive of {archive name: bytes} to ``path`` (atomically): members sorted,
    deflated, dated :data:`ZIP_DATE`, binaries executable."""
    path = Path(path)
    tmp = path.with_suffix(".fmu.part")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
            z.writestr(info, entries[name])
    os.replace(tmp, path)
    return path
