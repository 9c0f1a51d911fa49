"""Study: one simulation of the reduced and the elastic wheelset model side by side (issue 13 item 2).

The nominal model (models/s1002_60e1_tangent.toml), ``simulate`` of 4 s with the contact table prebuilt, for
the model's ERRI-low track and variations of it (irregularity split, seeds, the reduced model's step, the
table's resolution) and a lateral sine 2 mm / 25 m of 1.5 s. Prints per case the mean frictional power over
the last 2/3 of the run for both models and the ratios reduced / elastic of that power and of the removed
volume, with the lateral RMS. docs/dynamics.md ("Elastic against reduced on the nominal case") quotes it.

    .venv/bin/python benchmarks/study_reduced_vs_elastic.py [--duration S]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

import railwear
from railwear.dynamics import simulate
from railwear.dynamics.inputs import build_table, wheel_rail_profiles

MODEL = Path(__file__).resolve().parents[1] / "models" / "s1002_60e1_tangent.toml"
SINE_AMPLITUDE_M = 2e-3  # the lateral sine of docs/dynamics.md [m]
SINE_WAVELENGTH_M = 25.0
SINE_DURATION_S = 1.5


def _variant(m, *, lateral=1.0, vertical=1.0, seed=None, table_points=None):
    irr = dataclasses.replace(m.track.irregularity, lateral_scale=lateral, vertical_scale=vertical,
                              seed=m.track.irregularity.seed if seed is None else seed)
    contact = m.contact if table_points is None else dataclasses.replace(m.contact, table_points=table_points)
    return dataclasses.replace(m, track=dataclasses.replace(m.track, irregularity=irr), contact=contact)


def _kind(m, kind, time_step=None):
    sim = dataclasses.replace(m.simulation, wheelset_model=kind)
    if time_step is not None:
        sim = dataclasses.replace(sim, time_step_s=time_step)
    return dataclasses.replace(m, simulation=sim)


def _run(m, duration, table, irregularity=None):
    r = simulate(m, duration, table=table, irregularity=irregularity)
    n = len(r.t) // 3
    return (float(np.mean(r.dissipated_power[n:])), r.wear_volume_total,
            float(np.sqrt(np.mean(r.lateral_shift[n:] ** 2))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=4.0, help="simulated seconds per ERRI case (default 4)")
    a = ap.parse_args()
    base = railwear.load_model(MODEL)
    wheels, rails = wheel_rail_profiles(base)
    tables = {}

    def table(points):
        if points not in tables:
            tables[points] = build_table(_variant(base, table_points=points), wheels, rails)[0]
        return tables[points]

    seed = base.track.irregularity.seed
    sine = lambda x: (SINE_AMPLITUDE_M * np.sin(2 * np.pi * x / SINE_WAVELENGTH_M), 0.0 * x)  # noqa: E731
    cases = [  # (name, model variant, reduced step, table points, duration, irregularity function)
        (f"ERRI low, seed {seed} (the model's track)", {}, None, None, a.duration, None),
        ("the same, lateral irregularity only", {"vertical": 0.0}, None, None, a.duration, None),
        ("the same, vertical irregularity only", {"lateral": 0.0}, None, None, a.duration, None),
        ("ERRI low, seed 7", {"seed": 7}, None, None, a.duration, None),
        ("ERRI low, seed 99", {"seed": 99}, None, None, a.duration, None),
        (f"seed {seed}, reduced at 1 ms", {}, 1e-3, None, a.duration, None),
        (f"seed {seed}, table of 481 points", {}, None, 481, a.duration, None),
        (f"seed {seed}, table of 961 points", {}, None, 961, a.duration, None),
        ("lateral sine 2 mm / 25 m", {}, None, None, SINE_DURATION_S, sine),
    ]
    print(f"{MODEL.name}, simulate with the table prebuilt, means over the last 2/3; load {os.getloadavg()}")
    print(f"{'case':42s} {'elastic W':>10s} {'reduced W':>10s} {'P ratio':>8s} {'wear ratio':>10s} "
          f"{'y RMS e/r mm':>14s}")
    t0 = time.perf_counter()
    for name, var, step, points, duration, irr in cases:
        m = _variant(base, **var)
        tab = table(points or base.contact.table_points)
        pe, we, ye = _run(_kind(m, "elastic"), duration, tab, irr)
        pr, wr, yr = _run(_kind(m, "reduced", step), duration, tab, irr)
        print(f"{name:42s} {pe:10.2f} {pr:10.2f} {pr / pe:8.4f} {wr / we:10.4f} {ye * 1e3:6.3f}/{yr * 1e3:.3f}",
              flush=True)
    print(f"wall {time.perf_counter() - t0:.1f} s; load {os.getloadavg()}")


if __name__ == "__main__":
    main()
