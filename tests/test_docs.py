"""The documentation stands on its own: no path outside the repository, every repository path the
Markdown pages name exists, every citation of the paper's reading names an anchor that exists, and every
Markdown table has as many separators as header cells."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEXT_SUFFIXES = {".py", ".md", ".c", ".h", ".toml", ".txt", ".cfg", ".ini", ".json"}
SKIP_DIRS = {"fmus", "results", "build", "dist", "node_modules", "__pycache__"}
# assembled so that this file does not match itself
# the folder beside the checkout that holds the paper and its reading (users have neither)
OUTSIDE = ("/".join(("", "work", "shared")), "/".join(("shared", "paper")), "INTERPRETATION" + ".md")


def _repo_files():
    for path in ROOT.rglob("*"):
        rel = path.relative_to(ROOT)
        if any(part.startswith(".") or part in SKIP_DIRS or part.endswith(".egg-info") for part in rel.parts):
            continue
        if path.is_file() and path.suffix in TEXT_SUFFIXES:
            yield path


def test_no_file_refers_to_a_path_outside_the_repository():
    hits = [f"{p.relative_to(ROOT)}: {needle}" for p in _repo_files()
            for needle in OUTSIDE if needle in p.read_text(errors="replace")]
    assert not hits, hits


# a path the pages name starts with one of the repository's top-level folders; paths inside the package
# may be written from the package (`fmikit/spec.py` for toolkit/fmikit/spec.py)
REPO_PATH = re.compile(r"(?<![\w./:$-])(?:armcore|cosim|docs|tests|bench|examples|toolkit|fmikit|plant_fmu"
                       r"|reference_fmu|controller_fmu|\.ci)/[\w./-]*")


def _markdown_pages():
    return [p for p in _repo_files() if p.suffix == ".md"]


def test_every_repository_path_the_pages_name_exists():
    missing = []
    for p in _markdown_pages():
        text = p.read_text()
        for m in REPO_PATH.finditer(text):
            if text[m.end():m.end() + 1] in "<*{":        # a pattern such as controller_fmu/<ModelIdentifier>.py
                continue
            path = m.group(0).rstrip(".")
            if not any((base / path).exists() for base in (ROOT, ROOT / "toolkit")):
                missing.append(f"{p.relative_to(ROOT)}: {path}")
    assert not missing, missing


def test_every_cited_reading_anchor_exists():
    anchors = set(re.findall(r"^## (R\d+)\. ", (ROOT / "docs" / "PAPER_READING.md").read_text(), re.M))
    assert anchors >= {f"R{i}" for i in range(1, 16)}
    cited = set()
    for p in _repo_files():
        for m in re.finditer(r"PAPER_READING\.md,?\s+((?:R\d+(?:-R\d+)?(?:,\s*|\s+)?)+)", p.read_text(errors="replace")):
            for a, b in re.findall(r"R(\d+)(?:-R(\d+))?", m.group(1)):
                cited.update(f"R{i}" for i in range(int(a), int(b or a) + 1))
    assert cited, "no file cites docs/PAPER_READING.md"
    assert cited <= anchors, sorted(cited - anchors)


def _cells(line):
    return len(re.split(r"(?<!\\)\|", line.strip().strip("|")))


def test_markdown_tables_are_well_formed():
    bad = []
    for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        lines = p.read_text().splitlines()
        for i in range(1, len(lines)):
            if re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[i].strip()) and lines[i - 1].lstrip().startswith("|"):
                if _cells(lines[i]) != _cells(lines[i - 1]):
                    bad.append(f"{p.name}:{i + 1}: {_cells(lines[i - 1])} header cells, {_cells(lines[i])} separators")
    assert not bad, bad
