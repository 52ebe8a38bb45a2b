"""docs/ARCHITECTURE.md's tree matches the repository: every path it names exists, and every package is named.

The tree is the first fenced block of the page. A line of it is an entry when its indentation is a level
(two spaces) at most one deeper than the entry above; the entry's names are the text before its first run
of two spaces, separated by ", " (a folder ends in "/"); deeper lines continue the description above.
An entry's path is its names joined under the folders that enclose it.

The packages that must be named: every folder holding an ``__init__.py`` in the repository (the toolkit
``toolkit/fmikit`` and its subpackages, armcore and its controllers, the three spec packages, cosim,
examples), except under ``tests/`` (the suite's helper packages belong to docs/TESTING.md, the tree names
``tests/`` as one entry) and outside what the repository commits (hidden folders such as ``.venv``, build
output).
"""
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "ARCHITECTURE.md"


def tree_paths(text):
    """The repository paths the page's tree names, in order."""
    block = re.search(r"^```\n(.*?)^```", text, re.S | re.M).group(1)
    folders, paths = [], []          # folders: the enclosing folder of each level
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip(" "))
        level = indent // 2
        if indent % 2 or level > len(folders):
            continue                 # a description's continuation
        names = re.split(r"\s{2,}", line.strip(), maxsplit=1)[0].split(", ")
        del folders[level:]
        assert None not in folders, f"an entry nested under a file: {line!r}"
        parent = "/".join(folders)
        for name in names:
            paths.append(f"{parent}/{name}" if parent else name)
        if len(names) == 1 and names[0].endswith("/"):
            folders.append(names[0].rstrip("/"))
        else:
            folders.append(None)     # files (or several folders): nothing can be nested under them
    return paths


def packages():
    """The folders of the committed ``__init__.py`` files (git's list: no build output, no .venv), but
    under ``tests/``."""
    listed = subprocess.run(["git", "ls-files", "-z", "--", "*__init__.py"], cwd=ROOT, capture_output=True,
                            check=True).stdout.decode().split("\0")
    return {Path(f).parent.as_posix() for f in listed if f and Path(f).parts[0] != "tests"}


def test_the_tree_parses_into_entries_at_every_level():
    paths = tree_paths(PAGE.read_text())
    assert len(paths) >= 100, len(paths)
    assert "toolkit/fmikit/native/cs/fmi3_cs.c" in paths
    assert max(p.count("/") for p in paths) >= 4          # toolkit/fmikit/native/cs/<file>


def test_every_path_the_tree_names_exists():
    paths = tree_paths(PAGE.read_text())
    missing = [p for p in paths if not (ROOT / p.rstrip("/")).exists()]
    assert not missing, f"docs/ARCHITECTURE.md's tree names paths that do not exist: {missing}"
    folders = [p for p in paths if p.endswith("/")]
    not_folders = [p for p in folders if not (ROOT / p.rstrip("/")).is_dir()]
    assert not not_folders, not_folders


def test_every_package_is_named_in_the_tree():
    named = {p.rstrip("/") for p in tree_paths(PAGE.read_text()) if p.endswith("/")}
    expected = packages()
    assert len(expected) >= 15, sorted(expected)           # the set the docstring describes was found
    unnamed = sorted(expected - named)
    assert not unnamed, f"packages missing from docs/ARCHITECTURE.md's tree: {unnamed}"
