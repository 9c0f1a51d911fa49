"""Wear predictions in fresh processes and the comparison of their results, shared by the benchmark scripts
that A/B a change end to end (bench_step_overheads.py, bench_irregularity.py; not part of the package).

A script runs itself as a child (``SCRIPT --child MODE --km KM --out DIR``) so that every variant starts
from a fresh process (no kernels, caches or imports left by the other); the child prints one JSON line last,
which :func:`run_child` returns.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NOMINAL_MODEL = ROOT / "models" / "s1002_60e1_tangent.toml"
_TINY = 1e-300  # floor of a field's scale (a field that is all zero: its differences are absolute)


def run_child(script: str, mode: str, km: float, out: Path) -> dict:
    """Run ``script --child mode --km km --out out`` with this tree first on the path; its last stdout line
    as a dict. SystemExit with the end of its stderr when it fails."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, script, "--child", mode, "--km", str(km), "--out", str(out)],
                       capture_output=True, text=True, env=env, check=False)
    if p.returncode != 0:
        raise SystemExit(f"{mode} run failed:\n{p.stderr[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def nominal_model(km: float):
    """The nominal model (models/s1002_60e1_tangent.toml) predicting to ``km`` [km]."""
    import dataclasses

    import railwear

    model = railwear.load_model(NOMINAL_MODEL)
    return dataclasses.replace(model, wear=dataclasses.replace(model.wear, target_distance_km=float(km)))


def process_cpu_s() -> float:
    """CPU seconds of this process and its finished children (the fork pool's workers) [s]."""
    ru_s, ru_c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru_s.ru_utime + ru_s.ru_stime + ru_c.ru_utime + ru_c.ru_stime


def step_differences(a: Path, b: Path, fields) -> dict:
    """Per field of ``fields``: the largest difference between the step arrays (steps/step_NNNN.npz) of two
    results folders over every step, relative to the field's largest value (0.0: bit for bit the same). inf
    when the folders hold other steps, or a field differs in shape or in where it is finite."""
    worst = dict.fromkeys(fields, 0.0)
    steps = sorted(p.name for p in (a / "steps").glob("*.npz"))
    if steps != sorted(p.name for p in (b / "steps").glob("*.npz")):
        return dict.fromkeys(fields, float("inf"))
    for name in steps:
        x, y = np.load(a / "steps" / name), np.load(b / "steps" / name)
        for k in fields:
            if k not in x.files:
                continue
            u, v = np.asarray(x[k], dtype=float), np.asarray(y[k], dtype=float)
            if u.shape != v.shape or not np.array_equal(np.isfinite(u), np.isfinite(v)):
                worst[k] = float("inf")
                continue
            ok = np.isfinite(u)
            if ok.any():
                scale = max(float(np.max(np.abs(u[ok]))), _TINY)
                worst[k] = max(worst[k], float(np.max(np.abs(u[ok] - v[ok]))) / scale)
    return worst
