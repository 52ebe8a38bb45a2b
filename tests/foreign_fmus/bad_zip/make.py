"""An "FMU" that is no zip archive: the first bytes of one, then text (a download cut short, a renamed file)."""


def make(out):
    with open(out, "wb") as f:
        f.write(b"PK\x03\x04" + b"this archive was cut short " * 8)
