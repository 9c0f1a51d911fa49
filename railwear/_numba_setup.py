"""Where Numba keeps railwear's compiled kernels: a per-user cache folder keyed on the sources.

Imported first by ``railwear/__init__.py``, before any kernel module is compiled.

- Location: ``$NUMBA_CACHE_DIR/railwear`` when the user set ``NUMBA_CACHE_DIR``, otherwise the per-user
  cache folder of the platform (``platformdirs.user_cache_dir("railwear")``, e.g. ``~/.cache/railwear``)
  under ``numba/``. Never inside the installed package: cache files left in ``site-packages/railwear``
  by an uninstall made Python import that folder as an empty namespace package (issue 15, item 9).
- Below it: one folder per installation (the package folder's name and a hash of its path, so that two
  checkouts or virtual environments do not overwrite each other's index files), then one folder per
  :func:`railwear._cache_guard.cache_key` (version + hash of every kernel source). A change of any kernel
  source, including an inlined helper in another module, gives a new folder: every kernel compiles
  afresh. Folders of other keys of the same installation unused for ``PRUNE_AGE_S`` are removed.
- Only railwear's own functions are placed there (a Numba cache locator that answers for files inside
  the package); other packages' Numba caches are left where Numba puts them.

Numba is not imported here: the locator is installed when Numba's import completes (a one-shot import
hook), so ``import railwear`` stays light. When the locator cannot be installed or the folder is not
writable, Numba caches beside the sources and :func:`railwear._cache_guard.sweep_in_tree` removes
stale files there instead.
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.util
import os
import shutil
import sys
import time
from pathlib import Path

from railwear._cache_guard import PACKAGE_DIR, cache_key, sweep_in_tree

#: a cache folder of another key of this installation unused for this long is removed [s]
PRUNE_AGE_S = 3600.0
#: the kernel modules a wear run compiles (railwear run); used by :func:`kernels_cold`
RUN_KERNEL_MODULES = ("railwear.dynamics._kernels", "railwear.geometry._search_kernels",
                      "railwear.geometry._prune_kernels", "railwear.geometry._rail_table_kernels",
                      "railwear.evolution._graph_kernels", "railwear.contact._kernels",
                      "railwear.dynamics._irregularity_kernels")

_state = {"installed": False, "error": None}


def cache_root() -> Path:
    """Root of railwear's kernel cache: ``$NUMBA_CACHE_DIR/railwear`` or the per-user cache folder."""
    user = os.environ.get("NUMBA_CACHE_DIR", "").strip()
    if user:
        return Path(user).expanduser() / "railwear"
    import platformdirs

    return Path(platformdirs.user_cache_dir("railwear", appauthor=False)) / "numba"


def installation_dir() -> Path:
    """The folder of this installation below :func:`cache_root` (package location, hashed)."""
    where = hashlib.sha1(str(PACKAGE_DIR).encode()).hexdigest()[:12]
    return cache_root() / f"{PACKAGE_DIR.parent.name}-{where}"


def cache_dir() -> Path:
    """The keyed folder of the current sources: ``installation_dir() / cache_key()``."""
    return installation_dir() / cache_key()


def is_keyed(folder) -> bool:
    """Whether ``folder`` lies in the keyed cache folder of the current sources."""
    try:
        Path(folder).resolve().relative_to(cache_dir().resolve())
        return True
    except (ValueError, OSError):
        return False


def active() -> bool:
    """Whether railwear's kernels are cached in the keyed folder (the locator is installed)."""
    return bool(_state["installed"])


def module_cache_dir(module_name: str) -> Path:
    """Cache folder of a railwear module's kernels (``railwear.evolution._flux`` → …/evolution)."""
    parts = module_name.split(".")
    if parts[0] != "railwear":
        raise ValueError(f"module_name must name a railwear module, got {module_name!r}")
    return cache_dir().joinpath(*parts[1:-1])


def kernels_cold(modules=RUN_KERNEL_MODULES) -> bool:
    """True when some of ``modules`` has no compiled kernel in the cache yet (the first run compiles)."""
    from numba.core import config

    if config.DISABLE_JIT or not active():
        return False
    for name in modules:
        stem = name.rsplit(".", 1)[-1]
        folder = module_cache_dir(name)
        if not folder.is_dir() or not any(folder.glob(f"{stem}.*.nbi")):
            return True
    return False


def _prune(current: Path) -> None:
    now = time.time()
    try:
        siblings = list(current.parent.iterdir())
    except OSError:
        return
    for other in siblings:
        if other == current or not other.is_dir():
            continue
        try:
            if now - other.stat().st_mtime > PRUNE_AGE_S:
                shutil.rmtree(other, ignore_errors=True)
        except OSError:
            continue


def _locator_class():
    from numba.core import caching

    base = getattr(caching, "UserProvidedCacheLocator", None) or getattr(caching, "_UserProvidedCacheLocator")
    mixin = getattr(caching, "_SourceFileBackedLocatorMixin")

    class RailwearCacheLocator(base):
        """Numba cache locator for railwear's own source files: the keyed folder of :func:`cache_dir`."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            rel = Path(py_file).resolve().parent.relative_to(PACKAGE_DIR)
            self._cache_path = str(cache_dir() / rel)

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                Path(py_file).resolve().relative_to(PACKAGE_DIR)
            except (ValueError, OSError):
                return None
            return mixin.from_function.__func__(cls, py_func, py_file)

    return caching, RailwearCacheLocator


def install_locator() -> bool:
    """Put railwear's locator first in Numba's list (idempotent). False, with the reason kept in
    ``_state["error"]``, when that is not possible; stale in-tree caches are then swept."""
    if _state["installed"]:
        return True
    try:
        current = cache_dir()
        fresh = not current.is_dir()
        current.mkdir(parents=True, exist_ok=True)
        os.utime(current)  # in use: not pruned by another process
        caching, locator = _locator_class()
        impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
        impl._locator_classes.insert(0, locator)
        _state["installed"] = True
        if fresh:
            _prune(current)
        return True
    except Exception as exc:  # never break the import of Numba; fall back to the in-tree guard
        _state["error"] = f"{type(exc).__name__}: {exc}"
        sweep_in_tree()
        return False


class _AfterNumbaImport(importlib.abc.MetaPathFinder):
    """One-shot import hook: installs the locator as soon as ``import numba`` has run."""

    def find_spec(self, fullname, path, target=None):
        if fullname != "numba":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec("numba")
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        exec_module = spec.loader.exec_module

        def exec_then_install(module):
            exec_module(module)
            install_locator()

        spec.loader.exec_module = exec_then_install
        return spec


def setup() -> None:
    """Install the locator now if Numba is imported, else when it is."""
    if "numba" in sys.modules:
        install_locator()
    elif not any(isinstance(f, _AfterNumbaImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterNumbaImport())


setup()
