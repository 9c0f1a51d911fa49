"""Benchmark: the track irregularity's sum of cosines, direct against angle addition (issue 13).

Until 2026-12-18 ``sample_irregularity`` evaluated a cosine and a sine of every (sample, component) pair:
four (n, 400) trigonometric matrices, 76 % of a simulation's build. Now each block of 64 samples is one
angle addition away from its anchor (railwear/dynamics/_irregularity_kernels.py). This script times both
in one run, side by side, on the nominal model's track (models/s1002_60e1_tangent.toml, ERRI low, 400
components per direction, dx = 0.125 m):

1. the samples alone, over the horizon a wear step's case samples (settling 0.5 s + at most 8 s + one
   chunk of 1 s at 44.44 m/s, with the builder's margins: ``build_system(duration=9.5)``) and over 10×
   that, least CPU time of ``--repeat`` alternations, and the largest difference between the two methods
   relative to each column's largest value (round-off: ≈ 1e-14);
2. ``build_system`` of that case with its contact table prebuilt, as the wear driver calls it (the whole
   build: profiles, irregularity, packed kernel arrays, Exudyn system), with the direct method patched in
   and as railwear runs;
3. with ``--km KM`` (default 400; 0 skips it): the nominal wear prediction to KM in fresh processes, one
   with the direct method patched into the simulations' builds and one as railwear runs, the CPU time of
   the driver and its workers, and the largest difference of their step results from the direct method's;
   for scale, two controls of a round-off-level change of the track by the direct method itself: its
   components summed in reverse order (a track change of ≈ 1e-15) and its amplitudes scaled by
   1 + 3e-14 (a change of the angle addition's size), each with the size of its track change.

    .venv/bin/python benchmarks/bench_irregularity.py [--repeat N] [--km KM]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from _prediction_runs import NOMINAL_MODEL, nominal_model, process_cpu_s, run_child, step_differences
from _timing import least_cpu_s

from railwear.dynamics.irregularity import DEFAULT_COMPONENTS, SAMPLES_PER_MIN_WAVELENGTH

MODES = ("direct", "angle addition", "direct reversed", "direct scaled")


#: relative change of the amplitudes of the "direct scaled" control: the size of the angle addition's change
#: of the track (part 1: 1-5e-14 of each column's largest value)
SCALE_CONTROL = 3e-14


def direct_samples(spec, x_start, x_end, *, reverse=False, scale=0.0, **kw):
    """``sample_irregularity`` as it was before the angle addition: cos and sin of every argument, each
    sample's sums by einsum (no BLAS); the same grid and margins as railwear's. ``reverse``: the components
    summed in the reverse order (the same sums, another rounding); ``scale``: every amplitude times
    (1 + scale). Both are controls of a track change at round-off level."""
    import math

    from railwear.dynamics.irregularity import IrregularitySamples, irregularity_components, sample_irregularity

    if spec is None or spec.kind != "psd" or kw.get("function") is not None or kw.get("dx") is not None:
        return sample_irregularity(spec, x_start, x_end, **kw)
    dx = spec.min_wavelength_m / SAMPLES_PER_MIN_WAVELENGTH
    margin = 2 * dx  # railwear's margin of two samples on either side
    k0 = int(math.floor((x_start - margin) / dx))
    n = int(math.ceil((x_end + margin - k0 * dx) / dx)) + 1
    x = k0 * dx + dx * np.arange(n)
    c = irregularity_components(spec, seed=kw.get("seed"))
    if reverse:
        c = type(c)(*(np.ascontiguousarray(f[::-1]) for f in c))
    if scale:
        c = c._replace(lateral_amplitude=c.lateral_amplitude * (1.0 + scale),
                       vertical_amplitude=c.vertical_amplitude * (1.0 + scale))
    arg_l = np.outer(x, c.wavenumber) + c.lateral_phase
    arg_v = np.outer(x, c.wavenumber) + c.vertical_phase
    vals = np.empty((n, 4))
    vals[:, 0] = np.einsum("ij,j->i", np.cos(arg_l), c.lateral_amplitude, optimize=False)
    vals[:, 1] = -np.einsum("ij,j->i", np.sin(arg_l), c.lateral_amplitude * c.wavenumber, optimize=False)
    vals[:, 2] = np.einsum("ij,j->i", np.cos(arg_v), c.vertical_amplitude, optimize=False)
    vals[:, 3] = -np.einsum("ij,j->i", np.sin(arg_v), c.vertical_amplitude * c.wavenumber, optimize=False)
    return IrregularitySamples(float(k0 * dx), float(dx), vals)


def patch_direct(reverse: bool = False, scale: float = 0.0) -> None:
    """Every simulation builder of this process samples its track by :func:`direct_samples`."""
    import functools

    import railwear.dynamics.reduced as reduced
    import railwear.dynamics.system as system
    import railwear.vehicle.assembly as assembly

    for mod in (system, reduced, assembly):
        mod.sample_irregularity = functools.partial(direct_samples, reverse=reverse, scale=scale)


def samples_and_builds(repeat: int) -> None:
    import railwear.dynamics.system as system
    from railwear.dynamics.irregularity import sample_irregularity

    model, table, x0, x1 = case_stretch()
    spec = model.track.irregularity
    dx = spec.min_wavelength_m / SAMPLES_PER_MIN_WAVELENGTH
    print(f"1. samples of the nominal track ({spec.psd}, {DEFAULT_COMPONENTS} components per direction, dx {dx} m), "
          f"least CPU of {repeat}:")
    print(f"   {'stretch':>28} {'samples':>8} {'direct [ms]':>12} {'angle addition [ms]':>20} {'ratio':>6} "
          f"{'max difference (rel.)':>22}")
    for label, end in (("one wear-step case", x1), ("10 × that", x0 + 10 * (x1 - x0))):
        new = sample_irregularity(spec, x0, end)
        old = direct_samples(spec, x0, end)
        t_old = least_cpu_s(lambda: direct_samples(spec, x0, end), repeat)
        t_new = least_cpu_s(lambda: sample_irregularity(spec, x0, end), repeat)
        diff = float(np.max(np.abs(new.values - old.values).max(axis=0) / np.abs(old.values).max(axis=0)))
        print(f"   {label:>28} {new.values.shape[0]:>8} {1e3 * t_old:>12.1f} {1e3 * t_new:>20.1f} "
              f"{t_old / t_new:>6.1f} {diff:>22.1e}")
    real = system.sample_irregularity
    rows = {"direct": [], "angle addition": []}
    for _ in range(repeat):
        for mode in rows:
            system.sample_irregularity = direct_samples if mode == "direct" else real
            c = time.process_time()
            system.build_system(model, duration=case_horizon_s(model), table=table)
            rows[mode].append(time.process_time() - c)
    system.sample_irregularity = real
    t_old, t_new = min(rows["direct"]), min(rows["angle addition"])
    print(f"2. build_system(duration={case_horizon_s(model):g} s, table prebuilt) of the nominal model, least CPU of {repeat}: "
          f"direct {1e3 * t_old:.0f} ms, angle addition {1e3 * t_new:.0f} ms, ratio {t_old / t_new:.2f}")


def child(mode: str, km: float, out: str) -> None:
    import railwear.wear

    if mode.startswith("direct"):  # before the fork: the workers inherit it
        patch_direct(reverse=mode == "direct reversed", scale=SCALE_CONTROL if mode == "direct scaled" else 0.0)
    model = nominal_model(km)
    w = time.perf_counter()
    railwear.wear.predict(model, out)
    print(json.dumps({"wall": time.perf_counter() - w, "cpu": process_cpu_s()}))


#: the step arrays compared: the worn profiles and what the steps removed and dissipated, and the conicity
FIELDS = ("points_left", "points_right", "depth", "removed_area", "dissipated_energy", "conicity_curve")


def predictions(km: float) -> None:
    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in MODES:
            res[mode] = run_child(__file__, mode, km, Path(tmp) / mode.replace(" ", "_"))
        diffs = {m: step_differences(Path(tmp) / "direct", Path(tmp) / m.replace(" ", "_"), FIELDS)
                 for m in MODES[1:]}
    a, b = res["direct"], res["angle addition"]
    print(f"3. nominal wear prediction to {km:g} km, fresh processes (driver + workers): CPU direct {a['cpu']:.1f} s, "
          f"angle addition {b['cpu']:.1f} s, ratio {a['cpu'] / b['cpu']:.2f}; wall {a['wall']:.1f} / {b['wall']:.1f} s; "
          "difference of the step results from the direct method's:")
    track = track_changes()
    print(f"   {'run':>16} {'track change':>13} " + " ".join(f"{k:>17}" for k in FIELDS))
    for m, d in diffs.items():
        print(f"   {m:>16} {track[m]:>13.1e} " + " ".join(f"{d[k]:>17.1e}" for k in FIELDS))
    print("   (each figure relative to the field's largest value; track change: the largest over the four columns "
          "of a wear-step case's track, relative to the column's largest value)")


def case_horizon_s(model) -> float:
    """The horizon of a load case's simulation in a wear step [s]: settling, the longest averaging and one
    chunk (railwear/wear/averaging.py, ``average_case``); 9.5 s for the nominal model."""
    w = model.wear
    return w.settle_duration_s + w.max_average_duration_s + w.chunk_duration_s


def case_stretch():
    """(model, its contact table, x0, x1 [m]): the nominal model, and the stretch its builder samples for one
    wear-step case (``build_system`` over :func:`case_horizon_s`, the table prebuilt, as the driver calls it)."""
    import railwear
    import railwear.dynamics.system as system
    from railwear.wear import _adapters

    model = railwear.load_model(NOMINAL_MODEL)
    table = _adapters.build_table(model, _adapters.initial_wheel_profiles(model))
    h = system.build_system(model, duration=case_horizon_s(model), table=table).irregularity
    return model, table, h.x0, h.x0 + h.dx * (h.values.shape[0] - 1)


def track_changes() -> dict:
    """The largest change of a wear-step case's track (over its four columns, relative to each column's
    largest value) of each run of part 3 against the direct method."""
    from railwear.dynamics.irregularity import sample_irregularity

    model, _, x0, x1 = case_stretch()
    spec = model.track.irregularity
    ref = direct_samples(spec, x0, x1).values
    runs = {"angle addition": sample_irregularity(spec, x0, x1).values,
            "direct reversed": direct_samples(spec, x0, x1, reverse=True).values,
            "direct scaled": direct_samples(spec, x0, x1, scale=SCALE_CONTROL).values}
    return {m: float(np.max(np.abs(v - ref).max(axis=0) / np.abs(ref).max(axis=0))) for m, v in runs.items()}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="alternations of each timing (least CPU is printed)")
    ap.add_argument("--km", type=float, default=400.0, help="mileage of the wear predictions (0: skip them)")
    ap.add_argument("--child", choices=MODES, help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child, a.km, a.out)
    else:
        print(f"load average at start: {os.getloadavg()}")
        samples_and_builds(a.repeat)
        if a.km > 0:
            predictions(a.km)
        print(f"load average at end: {os.getloadavg()}")
