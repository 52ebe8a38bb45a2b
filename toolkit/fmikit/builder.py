"""Build FMUs from specs: ``build_fmu("package.module:SPEC", out_dir)``.

For one spec the builder

1. imports the spec module and finds, with :mod:`modulefinder`, every module it needs that is neither in
   the standard library nor pythonfmu: those packages (and only those) are bundled under ``resources/``;
2. generates the entry script ``resources/<ModelIdentifier>.py`` (the bundle loader of
   ``fmikit/_bootstrap.py`` and ``class <ModelIdentifier>(fmikit.slave.Slave)``), and bundles pythonfmu's
   Python files, which the slave base derives from;
3. writes modelDescription.xml from the spec (:func:`fmikit.modeldescription.write`, FMI 2.0 or 3.0, with
   the Python binary's capabilities; the GUID or instantiationToken hashes every other file of the archive)
   and the binaries and runtime files given by ``runtime`` (default: the toolkit's FMU binary of that FMI
   version, :mod:`fmikit.pyfmu`, which records nothing of the building machine);
4. zips it reproducibly: sorted entries, fixed timestamps and permissions. The same sources and pinned
   dependencies give the same bytes whichever interpreter (path, installation) runs the build.

FMI 2.0 and FMI 3.0 builds of one spec run the same slave on the same bundle; an FMI 3.0 FMU is written to
``<out_dir>/fmi3/<ModelIdentifier>.fmu`` (:func:`fmu_path`), so both builds of a model sit side by side under
the model identifier as their file name.

A model whose code imports a compiled package (numpy, ...) is refused unless that package is listed in
``requires``: it is then not bundled, and must be installed in the interpreter that runs the FMU.
"""

import importlib
import modulefinder
import sys
from pathlib import Path

from . import modeldescription
from .archive import write_fmu
from .pyfmu import RuntimeBuildError, python_runtime, runtime_sources
from .spec import FmuSpec, SpecError

_HERE = Path(__file__).resolve().parent
_NEVER_BUNDLED = frozenset(sys.stdlib_module_names) | {"pythonfmu", "__main__"}


class BuildError(RuntimeError):
    """The FMU cannot be built (bad spec reference, unbundlable import, compiler failure)."""


def load_spec(ref, fmi_version=None):
    """The FmuSpec named by ``"package.module:ATTRIBUTE"`` (attribute default ``SPEC``); with
    ``fmi_version``, a BuildError unless that FMI version has every variable's type
    (:meth:`fmikit.spec.FmuSpec.require_fmi_version`: FMI 2.0 has none of FMI 3.0's Float32, Int8 ...)."""
    module_name, _, attr = ref.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise BuildError(f"spec {ref!r}: cannot import {module_name!r}: {e}") from e
    except SyntaxError as e:
        raise BuildError(f"spec {ref!r}: {e.filename}:{e.lineno}: {e.msg}") from None
    except Exception as e:  # noqa: BLE001 - whatever the module raises on import, in one line
        raise BuildError(f"spec {ref!r}: importing {module_name!r} raised {type(e).__name__}: {e}") from e
    spec = getattr(module, attr or "SPEC", None)
    if not isinstance(spec, FmuSpec):
        raise BuildError(f"spec {ref!r}: {module_name}.{attr or 'SPEC'} is not an fmikit.spec.FmuSpec "
                         f"(got {type(spec).__name__})")
    if fmi_version is not None:
        try:
            spec.require_fmi_version(fmi_version)
        except SpecError as e:
            raise BuildError(str(e)) from None
    return module, spec


def _package_root(module):
    """Folder that holds the top-level package (or module) of ``module``."""
    top = module.__name__.partition(".")[0]
    path = Path(sys.modules.get(top, module).__file__).resolve()
    return path.parent.parent if path.name == "__init__.py" else path.parent


def bundled_sources(spec_module, requires=()):
    """[(archive name under resources/, source path)] of every module the FMU's Python code needs."""
    excludes = sorted(_NEVER_BUNDLED | set(requires))
    top = spec_module.__name__.partition(".")[0]
    if getattr(sys.modules.get(top), "__file__", None) is None:
        # modulefinder, which finds what to bundle, does not follow namespace packages
        raise BuildError(f"{spec_module.__name__}: {top!r} is a namespace package (a folder without "
                         "__init__.py), whose modules cannot be bundled: add an __init__.py to it, or build "
                         "from inside it")
    # the spec's own folder first: the files are those Python imported it from, even when another folder
    # holds a module of that name (a Python FMU run in this process imports its copy of the model from its
    # extraction folder); then the folders of the packages already imported (an editable install is found
    # by a meta-path hook, which modulefinder does not consult), then sys.path
    search = [str(_package_root(spec_module))]
    for name, mod in list(sys.modules.items()):
        if "." not in name and name not in _NEVER_BUNDLED and getattr(mod, "__file__", None):
            folder = str(_package_root(mod))
            if folder not in search:
                search.append(folder)
    finder = modulefinder.ModuleFinder(path=search + sys.path, excludes=excludes)
    for name in (spec_module.__name__, "fmikit.slave"):
        finder.import_hook(name)
    roots = {}
    for name, mod in finder.modules.items():
        top = name.partition(".")[0]
        if top in _NEVER_BUNDLED or top in requires:
            continue
        if mod.__file__ is None:
            continue
        if not mod.__file__.endswith(".py"):
            raise BuildError(f"{spec_module.__name__} needs {name} ({mod.__file__}), a compiled module: it cannot "
                             "be bundled; list its package in requires=(...) and install it where the FMU runs")
        roots.setdefault(top, set()).add(Path(mod.__file__).resolve())
    out = []
    for top, files in roots.items():
        importlib.import_module(top)
        base = _package_root(sys.modules[top])
        for f in sorted(files):
            rel = f.relative_to(base)
            for parent in list(rel.parents)[:-1]:   # every package __init__ on the way
                init = base / parent / "__init__.py"
                if init.is_file():
                    out.append(((parent / "__init__.py").as_posix(), init))
            out.append((rel.as_posix(), f))
    return sorted(set(out))


def entry_script(spec, spec_ref, roots):
    """Source of the generated entry module ``resources/<ModelIdentifier>.py``."""
    module_name, _, attr = spec_ref.partition(":")
    bootstrap = (_HERE / "_bootstrap.py").read_text()
    return (f'"""FMU entry point of {spec.model_identifier}: generated by fmikit.builder from {spec_ref}; '
            'do not edit."""\n'
            + bootstrap
            + "\n\n_load = _load_bundle(__name__, __file__, " + repr(tuple(sorted(roots))) + ")\n"
            + f"_spec = getattr(_load({module_name!r}), {attr or 'SPEC'!r})\n"
            + "_Slave = _load('fmikit.slave').Slave\n\n\n"
            + f"class {spec.model_identifier}(_Slave):\n"
            + f"    {spec.description!r}\n"
            + "    SPEC = _spec\n")


def _pythonfmu_sources():
    import pythonfmu
    base = Path(pythonfmu.__file__).resolve().parent
    return [(f"pythonfmu/{p.name}", p) for p in sorted(base.glob("*.py"))]


#: the FMI versions the builder writes
FMI_VERSIONS = (2, 3)


def fmi_versions(text):
    """The FMI versions of a ``--fmi`` value: "2", "3", "2,3" -> (2,), (3,), (2, 3)."""
    try:
        versions = tuple(dict.fromkeys(int(v) for v in str(text).split(",") if v.strip()))
    except ValueError:
        versions = ()
    if not versions or any(v not in FMI_VERSIONS for v in versions):
        raise BuildError(f"--fmi {text!r}: expected 2, 3 or 2,3")
    return versions


#: ``--interfaces`` words -> the interfaces of the model description (fmikit.modeldescription)
INTERFACES = {"cs": modeldescription.CS, "me": modeldescription.ME}


def interfaces_of(text):
    """The interfaces of an ``--interfaces`` value: "cs", "me", "me,cs" -> (CS,), (ME,), (ME, CS) (the
    model description's order)."""
    words = [w.strip().lower() for w in str(text).split(",") if w.strip()]
    if not words or any(w not in INTERFACES for w in words):
        raise BuildError(f"--interfaces {text!r}: expected cs, me or me,cs")
    chosen = {INTERFACES[w] for w in words}
    return tuple(i for i in (modeldescription.ME, modeldescription.CS) if i in chosen)


def fmu_path(out_dir, model_identifier, fmi_version=2):
    """Where the FMU of ``model_identifier`` goes: ``<out_dir>/<id>.fmu`` (FMI 2.0) or
    ``<out_dir>/fmi3/<id>.fmu`` (FMI 3.0)."""
    out_dir = Path(out_dir)
    return (out_dir if fmi_version == 2 else out_dir / f"fmi{fmi_version}") / f"{model_identifier}.fmu"


def fmu_entries(spec_ref, runtime=None, requires=(), fmi_version=2):
    """{archive name: bytes} of the FMU of ``spec_ref`` (the whole archive but modelDescription.xml) and
    the spec. ``runtime(model_identifier) -> {archive name: bytes}`` gives the binaries and runtime files
    (default: the toolkit's binary of FMI ``fmi_version`` for every platform)."""
    module, spec = load_spec(spec_ref, fmi_version)
    sources = bundled_sources(module, requires)
    # top-level names the bundle loader redirects: packages ("armcore/...") and single modules ("mod.py")
    roots = {name.partition("/")[0].removesuffix(".py") for name, _ in sources}
    entries = {f"resources/{name}": path.read_bytes() for name, path in sources}
    entries.update({f"resources/{name}": path.read_bytes() for name, path in _pythonfmu_sources()})
    entries[f"resources/{spec.model_identifier}.py"] = entry_script(spec, spec_ref, roots).encode()
    entries["resources/slavemodule.txt"] = spec.model_identifier.encode()
    if runtime is None:
        entries.update(_python_runtime(spec.model_identifier, fmi_version=fmi_version))
    else:
        entries.update(runtime(spec.model_identifier))
    return entries, spec


def _python_runtime(model_identifier, platforms=None, fmi_version=2):
    """The toolkit's FMU binary and its resources (:mod:`fmikit.pyfmu`), a compiler failure as BuildError."""
    try:
        return python_runtime(model_identifier, platforms, fmi_version=fmi_version)
    except RuntimeBuildError as e:
        raise BuildError(f"the FMU binary could not be compiled: {e}") from e


def build_fmu(spec_ref, out_dir, runtime=None, requires=(), generation_tool="fmikit", fmi_version=2,
              interfaces=(modeldescription.CS,)):
    """Build the FMI ``fmi_version`` (2 or 3) FMU of ``spec_ref`` at :func:`fmu_path`; returns its path.

    ``runtime`` must give the binaries of that version (e.g. ``functools.partial(python_runtime,
    platforms=..., fmi_version=3)``); default: the toolkit's, every platform. ``interfaces``: Co-Simulation
    and/or Model Exchange (:func:`interfaces_of`; Model Exchange from the spec's continuous part)."""
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"fmi_version={fmi_version!r}: expected 2 or 3")
    entries, spec = fmu_entries(spec_ref, runtime, requires, fmi_version)
    try:
        entries["modelDescription.xml"] = modeldescription.write(
            spec, fmi_version, modeldescription.PYTHON, generation_tool, files=entries.items(),
            interfaces=interfaces)
    except modeldescription.DescriptionError as e:
        raise BuildError(f"{spec_ref}: {e}") from None
    path = fmu_path(out_dir, spec.model_identifier, fmi_version)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_fmu(path, entries)


def source_files(spec_ref, requires=(), fmi_version=2):
    """Every file whose change changes the FMI ``fmi_version`` FMU of ``spec_ref`` (for staleness checks)."""
    module, _spec = load_spec(spec_ref)
    files = [p for _n, p in bundled_sources(module, requires)]
    files += [_HERE / name for name in ("_bootstrap.py", "builder.py", "modeldescription.py", "types.py", "units.py",
                                        "continuous.py", "slave_me.py")]
    return sorted(set(files) | set(runtime_sources(fmi_version)))
