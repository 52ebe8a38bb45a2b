# fmikit bundle loader: the builder copies this text into every generated FMU entry script.
#
# Every FMU bundles the Python packages it needs under resources/. Several FMUs (and the host itself)
# may bundle or import packages of the same name in one process, in different versions. So each FMU's
# packages are loaded under a prefix unique to that FMU ("<entry module>__bundle.armcore", ...), and the
# absolute imports written inside them ("from armcore.arm import Arm") are redirected to that prefix by
# the modules' own __import__. Nothing is added to sys.path, and the host's modules are never shadowed.
# Constraint for bundled code: import bundled packages with import statements (absolute or relative);
# importlib.import_module("armcore...") would bypass the redirection and reach the host's packages.
import builtins as _builtins
import importlib.abc as _abc
import importlib.machinery as _machinery
import importlib.util as _util
import os as _os
import sys as _sys
import types as _types


class _BundleLoader(_machinery.SourceFileLoader):
    def __init__(self, fullname, path, module_builtins):
        super().__init__(fullname, path)
        self._module_builtins = module_builtins

    def exec_module(self, module):
        module.__builtins__ = self._module_builtins   # exec() keeps a __builtins__ already present
        super().exec_module(module)


class _BundleFinder(_abc.MetaPathFinder):
    """Finds "<prefix>.<bundled module>" in the FMU's resources folder, and nothing else."""

    def __init__(self, prefix, folder, roots):
        self.prefix, self.folder, self.roots = prefix, folder, frozenset(roots)
        real_import = _builtins.__import__

        def bundle_import(name, globals=None, locals=None, fromlist=(), level=0):
            if level == 0 and name.partition(".")[0] in self.roots:
                full = prefix + "." + name
                module = real_import(full, globals, locals, fromlist, 0)
                return module if fromlist else _sys.modules[prefix + "." + name.partition(".")[0]]
            return real_import(name, globals, locals, fromlist, level)

        self.module_builtins = dict(_builtins.__dict__, __import__=bundle_import)

    def find_spec(self, fullname, path=None, target=None):
        head = self.prefix + "."
        if not fullname.startswith(head):
            return None
        parts = fullname[len(head):].split(".")
        if parts[0] not in self.roots:
            return None
        base = _os.path.join(self.folder, *parts)
        init = _os.path.join(base, "__init__.py")
        if _os.path.isfile(init):
            return _util.spec_from_file_location(fullname, init, submodule_search_locations=[base],
                                                 loader=_BundleLoader(fullname, init, self.module_builtins))
        if _os.path.isfile(base + ".py"):
            return _util.spec_from_file_location(fullname, base + ".py",
                                                 loader=_BundleLoader(fullname, base + ".py", self.module_builtins))
        return None


def _load_bundle(entry_name, entry_file, roots):
    """The bundle of the FMU whose entry module is ``entry_name``: ``.load("pkg.mod")`` imports from it."""
    prefix = entry_name + "__bundle"
    package = _sys.modules.get(prefix)
    if package is None:
        folder = _os.path.dirname(_os.path.abspath(entry_file))
        package = _types.ModuleType(prefix, "fmikit bundle of " + entry_name)
        package.__path__ = []
        package.__fmikit_finder__ = _BundleFinder(prefix, folder, roots)
        _sys.meta_path.insert(0, package.__fmikit_finder__)
        _sys.modules[prefix] = package
    finder = package.__fmikit_finder__
    return lambda name: finder.module_builtins["__import__"](name, None, None, ("__name__",), 0)
