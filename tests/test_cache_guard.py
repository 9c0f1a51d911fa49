"""The kernel cache: outside the installed package, keyed on the sources of every module that can enter
compiled code, so that an edited inlined helper (evolution/_flux.py) makes the next call compile afresh.

The end-to-end check runs in subprocesses on a copy of the package with its own NUMBA_CACHE_DIR (which
the setup respects), and tells a fresh compile from a cache hit by the result and by Numba's statistics.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import railwear
from railwear import _cache_guard, _numba_setup

PACKAGE = Path(railwear.__file__).resolve().parent

# one WENO5 slope from the graph kernels, which inline weno5_pair_split (and its weights) from evolution/_flux.py
PROBE = r"""
import json, sys
import numpy as np
from railwear.evolution import _graph_kernels as G
from railwear.evolution._flux import WENO5
from railwear import _numba_setup
n = 12
psi = np.sin(np.linspace(0.0, 3.0, n)) ** 3
work, diff, pm, pp = np.empty(n + 6), np.empty(n + 5), np.empty(n + 1), np.empty(n + 1)
G.one_sided_slopes(psi, 0.25, WENO5, False, work, diff, pm, pp)
st = G.one_sided_slopes.stats
print(json.dumps({"slope": float(pm[6]), "hits": sum(st.cache_hits.values()), "misses": sum(st.cache_misses.values()),
                  "cache_path": st.cache_path, "cold_after": _numba_setup.kernels_cold(("railwear.evolution._graph_kernels",)),
                  "active": _numba_setup.active()}))
"""


def _copy_package(dst: Path) -> Path:
    shutil.copytree(PACKAGE, dst / "railwear", ignore=shutil.ignore_patterns("__pycache__"))
    return dst / "railwear"


def _probe(src_root: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(PYTHONPATH=str(src_root), NUMBA_CACHE_DIR=str(cache), PYTHONDONTWRITEBYTECODE="1")
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=src_root, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow  # always two cold compiles of one small kernel in subprocesses (by design)
@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no compiled code without JIT")
def test_an_edited_inlined_helper_compiles_afresh(tmp_path):
    copy = _copy_package(tmp_path / "src")
    cache = tmp_path / "cache"
    first = _probe(tmp_path / "src", cache)
    assert first["active"] and first["misses"] >= 1 and first["hits"] == 0
    assert Path(first["cache_path"]).is_relative_to(cache / "railwear")  # NUMBA_CACHE_DIR is respected
    assert not first["cold_after"]
    again = _probe(tmp_path / "src", cache)
    assert again["hits"] >= 1 and again["misses"] == 0 and again["slope"] == first["slope"]  # warm: a hit
    # edit the inlined helper only (the WENO5 linear weights of _flux.py); the caller's file is untouched,
    # so Numba's own check (the caller's source stamp) would serve the stale machine code
    flux = copy / "evolution" / "_flux.py"
    text = flux.read_text()
    assert "_W1 = 0.1\n_W2 = 0.6\n" in text
    flux.write_text(text.replace("_W1 = 0.1\n_W2 = 0.6\n", "_W1 = 0.3\n_W2 = 0.4\n"))
    edited = _probe(tmp_path / "src", cache)
    assert edited["misses"] >= 1 and edited["hits"] == 0  # compiled afresh
    assert edited["slope"] != first["slope"]  # ... with the edited weights
    assert edited["cache_path"] != first["cache_path"]
    # reverted: the earlier key's cache is served again, with the original result
    flux.write_text(text)
    reverted = _probe(tmp_path / "src", cache)
    assert reverted["slope"] == first["slope"] and reverted["hits"] >= 1
    # nothing was written inside the package (an uninstall would leave it behind: issue 15, item 9)
    assert not [p for p in copy.rglob("*") if p.suffix in (".nbi", ".nbc")]


def test_the_key_covers_every_kernel_module_without_registration(tmp_path):
    sources = {p.relative_to(PACKAGE).as_posix() for p in _cache_guard.kernel_sources()}
    # every module that compiles or is inlined: all files using numba, and the constant tables
    for path in PACKAGE.rglob("*.py"):
        if "numba" in path.read_text(encoding="utf-8"):
            assert path.relative_to(PACKAGE).as_posix() in sources
    for dep in ("evolution/_flux.py", "contact/_kalker_table.py", "geometry/_layout.py", "dynamics/_deposit.py",
                "dynamics/_wear_cells.py", "contact/_kernels.py", "geometry/_kernels.py"):
        assert dep in sources
    # the dynamics guard's list (kept for old callers) is inside the rule
    from railwear.dynamics import _cache_guard as dyn

    for name in dyn.DEPENDENCIES:
        assert name.split(".", 1)[1].replace(".", "/") + ".py" in sources
    assert dyn.dependency_hash() == _cache_guard.source_hash()
    # a new private module added by someone else changes the key; a public module without numba does not
    copy = _copy_package(tmp_path)
    before = _cache_guard.source_hash(copy)
    (copy / "wear" / "report.py").write_text("TEXT = 'a public module without kernels'\n")
    assert _cache_guard.source_hash(copy) == before
    (copy / "wear" / "_new_kernels.py").write_text("SCALE = 2.0\n")
    assert _cache_guard.source_hash(copy) != before


def test_the_cache_lives_outside_the_package():
    if not _numba_setup.active():
        pytest.skip(f"the keyed cache is not in use here: {_numba_setup._state['error']}")
    root = _numba_setup.cache_root()
    assert not Path(root).resolve().is_relative_to(PACKAGE)
    assert _numba_setup.cache_dir().name == _cache_guard.cache_key()
    assert _cache_guard.cache_key().startswith(railwear.__version__ + "-")
    from railwear.evolution import _graph_kernels as G

    path = Path(G.one_sided_slopes._cache._cache_path)
    assert path == _numba_setup.cache_dir() / "evolution"
    assert _numba_setup.is_keyed(path) and not _numba_setup.is_keyed(PACKAGE / "evolution" / "__pycache__")
    # a keyed folder needs no stamp cleaning: the fallback guard leaves it alone
    assert _cache_guard.check(G.one_sided_slopes) is False


def test_fallback_guard_removes_files_of_another_key(tmp_path):
    # the in-tree fallback (read-only cache folder or changed Numba internals): stale files go, a stamp stays
    pkg = tmp_path / "pkg"
    folder = pkg / "evolution" / "__pycache__"
    folder.mkdir(parents=True)
    for name in ("_graph_kernels.f-1.py311.nbi", "_graph_kernels.f-1.py311.1.nbc", "_graph_kernels.cpython-311.pyc"):
        (folder / name).write_bytes(b"x")
    assert _cache_guard.sweep_in_tree(pkg) == 1
    assert sorted(p.name for p in folder.iterdir()) == ["_graph_kernels.cpython-311.pyc", _cache_guard.STAMP_NAME]
    (folder / "_graph_kernels.g-2.py311.nbi").write_bytes(b"x")  # written under the current key: kept
    assert _cache_guard.sweep_in_tree(pkg) == 0 and (folder / "_graph_kernels.g-2.py311.nbi").exists()


def test_cli_first_run_notice(monkeypatch, capsys):
    from railwear import cli

    monkeypatch.setattr(_numba_setup, "kernels_cold", lambda modules=None: True)
    cli._first_run_notice()
    err = capsys.readouterr().err
    assert "compiling the numerical kernels once" in err and "about a minute" in err
    monkeypatch.setattr(_numba_setup, "kernels_cold", lambda modules=None: False)
    cli._first_run_notice()
    assert capsys.readouterr().err == ""
