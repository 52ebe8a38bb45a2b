"""A zip archive with a binary and no modelDescription.xml (FMI 2.0 section 2.3 requires one at its root)."""
import zipfile


def make(out):
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("binaries/linux64/no_description.so", b"\x7fELF")
        z.writestr("documentation/index.html", "<html><body>A model.</body></html>")
