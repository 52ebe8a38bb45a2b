"""The toolkit installs on its own: `pip install ./toolkit` into a fresh venv (no study, no dask, pandas or
matplotlib) brings every file of the package, and the README's "Make your own FMU" guide, followed literally
(tests/test_readme_guide.py's extraction), passes with it. The guide's checks need the toolkit's `check`
extra (hypothesis, fmutool) and pytest, which the venv gets; nothing else.

Also here, because it is about the package's shape: no import cycle between the toolkit's modules, counting
the imports inside functions (which hide a cycle from Python but not from a reader).
"""
import ast
import subprocess
from pathlib import Path

import pytest

from fresh_install import ROOT, clean_env, installed, toolkit_venv

PACKAGE = ROOT / "toolkit" / "fmikit"
STUDY_ONLY = ("dask", "distributed", "pandas", "matplotlib", "armcore", "cosim", "plant_fmu")


def module_name(path):
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def toolkit_imports():
    """{module: {fmikit modules it imports, at any level}} from the sources."""
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                while t and t not in modules:   # "fmikit.pyfmu.binary.RuntimeBuildError" -> the module
                    t = t.rpartition(".")[0]
                if t and t != name and t.startswith("fmikit"):
                    found.add(t)
        graph[name] = found
    return graph


def cycles(graph):
    """Every import cycle, each as a list of module names (depth-first search)."""
    out, state = [], {}

    def visit(node, stack):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                out.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    return out


def test_the_import_graph_is_read_from_the_sources():
    graph = toolkit_imports()
    assert "fmikit.pyfmu" in graph["fmikit.builder"], graph["fmikit.builder"]
    assert "fmikit.archive" in graph["fmikit.native.cs.build"], graph["fmikit.native.cs.build"]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]


def test_no_import_cycle_in_the_toolkit():
    """A package imported by a module it imports (a package's __init__ importing its own submodules
    excepted: that is the package's interface, not a cycle between jobs)."""
    graph = toolkit_imports()
    for name, deps in graph.items():   # a submodule importing its package's __init__ is not a cycle
        graph[name] = {d for d in deps if not name.startswith(d + ".")}
    assert cycles(graph) == []


def test_pip_install_of_the_toolkit_alone_brings_the_whole_package_and_no_study_dependency():
    python = toolkit_venv()
    where = subprocess.run([str(python), "-I", "-c", "import fmikit, os; print(os.path.dirname(fmikit.__file__))"],
                           capture_output=True, text=True, check=True).stdout.strip()
    site = Path(where)
    assert site.is_relative_to(Path(python).parent.parent), f"fmikit imported from {site}, not from the venv"
    assert installed(python, STUDY_ONLY) == [], "the toolkit's install brought the study's dependencies"
    tracked = subprocess.run(["git", "ls-files", "-z", "toolkit/fmikit"], cwd=ROOT, capture_output=True,
                             check=True).stdout.decode().split("\0")
    files = [ROOT / f for f in tracked if f]
    assert len(files) > 40, files
    missing = [str(f.relative_to(PACKAGE)) for f in files
               if not (site / f.relative_to(PACKAGE)).is_file()
               or (site / f.relative_to(PACKAGE)).read_bytes() != f.read_bytes()]
    assert missing == [], f"files of toolkit/fmikit missing from (or different in) the installed package: {missing}"


def test_the_study_s_main_job_needs_no_campaign_extra():
    """The README's study command installs the study without the campaign extra: what `cosim/run.py`
    imports to build the FMUs and run the study must import without Dask, pyarrow and pandas."""
    python = toolkit_venv()
    assert installed(python, ("distributed", "pyarrow", "pandas")) == []
    modules = ["cosim.run", "cosim.study", "cosim.metrics", "cosim.build", "cosim.native_build"]
    r = subprocess.run([str(python), "-c", f"import {', '.join(modules)}; print('imported', len({modules!r}))"],
                       cwd=ROOT, env=clean_env(python, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-4000:]
    assert r.stdout.split() == ["imported", str(len(modules))]


def test_the_study_and_a_worker_s_child_import_no_dask_where_it_is_installed():
    """Dask's import is most of a short process's start: the study's progress line (fmikit.campaign.progress), a
    campaign worker's child process (fmikit.campaign.worker) and the store's merge process import none of
    it, nor pyarrow or pandas, here where all three are installed; the package's public names are there."""
    import sys
    code = ("import sys; import cosim.run, fmikit.campaign.worker, fmikit.campaign.store; "
            "print(sorted(m for m in ('distributed', 'dask', 'pyarrow', 'pandas') if m in sys.modules)); "
            "from fmikit.campaign import run_campaign, Progress; print(run_campaign.__module__, Progress.__module__)")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-4000:]
    assert r.stdout.split("\n")[:2] == ["[]", "fmikit.campaign.runner fmikit.campaign.progress"], r.stdout


def test_the_readme_guide_passes_with_the_toolkit_alone(tmp_path):
    from test_readme_guide import guide_script
    python = toolkit_venv()
    assert installed(python, STUDY_ONLY) == []
    script = guide_script((ROOT / "README.md").read_text())
    assert "cat > room.py" in script and "fmikit.build" in script
    r = subprocess.run(["bash", "-c", script], cwd=tmp_path, env=clean_env(python), capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    built = sorted(p.name for p in tmp_path.rglob("*.fmu"))
    assert len(built) >= 2, built
    assert "No problems found." in r.stdout
