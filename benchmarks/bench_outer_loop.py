"""Benchmark: the outer loop of issue 12 against today's loop on the nominal model, side by side.

Runs models/s1002_60e1_tangent.toml to ``--target-km`` (default the model's 100,000 km; the shared
machine's study used 10,000 km) twice:

- today's loop: ``step_scheme = "explicit"``, pointwise Hertz curvature, the model file's step limits
  (≤ 0.025 mm and ≤ 0.375 δ̄ per step);
- the new loop: ``step_scheme = "heun"`` at ``--tolerance`` (default 5 µm) with the Hertz curvature over the
  patch (``contact_curvature = "patch"``), the controller as the step limit (max 0.1 mm per step, the
  stability limit off).

and prints per loop: wall time, steps, simulations (every load case once = 1), simulated seconds of the
dynamics (Σ ΔT + settle over every simulation), and both per 1,000 km, then the ratios new/today. Record
``uptime`` with the figures: the machine is shared.

    .venv/bin/python benchmarks/bench_outer_loop.py [--target-km KM] [--tolerance M]

``--acceptance`` (issue 12's criterion, docs/wear_outer_loop_study.md Part 3): on ``--model`` (default
models/quick.toml, the case this shared machine can afford) to ``--target-km`` with the Hertz curvature over
the patch, the stability limit off and a fixed averaging window per simulation (``--window`` s, so every
simulation costs the same), for each of ``--seeds`` track seeds: the reference (Heun at τ/4), Heun at τ and
the explicit loop at each ``--explicit-depth`` (µm per step); prints per run the simulations, simulated
seconds, conicity and volume against the reference of the same seed, and the ratio of the simulations of
the cheapest explicit run that meets 0.005 / 2 % to Heun's. ``--ideal`` runs on the ideal track (no
irregularity: no averaging noise), which separates the truncation error from the noise.

``--noise``: the noise per simulated second of F_ΔT on the model's new profiles, one realisation in 1-s
chunks (batch means over chunks) against independent realisations (``average_realisations``, batch means
over realisations, each with its settle), and the start transient (ensemble-mean frictional power in 0.1-s
bins from the start).

``--band`` (``[wear].error_band``): Heun at τ on ``--model`` to ``--target-km`` (default 2,000 km) with the
acceptance settings above, first seed of ``--seeds``, once with the node-wise and once with the simultaneous
noise band; prints per run the steps, simulations, rejections, the band's quantile, est/τ and the step
lengths.

    .venv/bin/python benchmarks/bench_outer_loop.py --acceptance [--ideal] [--seeds 0 1 2] [--target-km KM]
    .venv/bin/python benchmarks/bench_outer_loop.py --noise
    .venv/bin/python benchmarks/bench_outer_loop.py --band [--target-km KM] [--tolerance M]

``--all`` (issue 10 item 5, ``[wear].wear_wheelset = "all"``): models/manchester_tangent_wear.toml (the car,
its forward and reverse cases, the nominal numerics) with every wheelset wearing, to ``--target-km``
(default 700 km), once explicit and once Heun at ``--tolerance``; prints per run the wall time (the CPU of
the load-case workers is not this process's: measure it with /usr/bin/time), steps, simulations, rejections, the step lengths, est/τ and tan γe(3 mm) per wheelset at the end.

    .venv/bin/python benchmarks/bench_outer_loop.py --all [--target-km KM] [--tolerance M]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import railwear
import railwear.wear
from railwear.wear import results as io

MODEL = Path(__file__).resolve().parents[1] / "models" / "s1002_60e1_tangent.toml"
PER_KM = 1000.0  # figures per 1,000 km


def _run(model, out):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        hist = railwear.wear.predict(model, out)
        wall = time.perf_counter() - t0
    simulated = 0.0
    n_cases = len(model.load_cases)
    for row in hist.rows[1:]:
        data = io.read_step_arrays(out, int(row["step"]))
        sims = int(row.get("simulations", 1) or 1)
        # the base evaluation's durations are stored; the corrector's are of the same length (same rules)
        simulated += sims * (float(np.sum(data["case_duration_s"])) + n_cases * model.wear.settle_duration_s)
    sims = sum(int(r.get("simulations", 1) or 1) for r in hist.rows[1:])
    return {"wall": wall, "steps": len(hist.rows) - 1, "simulations": sims, "simulated": simulated,
            "conicity": hist.rows[-1]["conicity_3mm"],
            "volume": sum(r["removed_volume_left_m3"] for r in hist.rows) * 1e6}


QUICK = Path(__file__).resolve().parents[1] / "models" / "quick.toml"
CONICITY_AGREEMENT = 0.005  # issue 12's acceptance: conicity within 0.005 of the reference ...
VOLUME_AGREEMENT = 0.02  # ... and removed volume within 2 %


def _variant(model, km, seed_offset, ideal, window, **wear):
    """The model with the study's common settings, a seed offset on every load case and ``wear`` overrides."""
    spec = dataclasses.replace(model.wear, target_distance_km=km, contact_curvature="patch",
                               stability_depth_fraction=0.0, max_step_distance_km=20000.0,
                               min_average_duration_s=window,
                               max_average_duration_s=window, **wear)
    out = dataclasses.replace(model, wear=spec, load_cases=tuple(
        dataclasses.replace(c, seed=(c.seed if c.seed is not None else model.track.irregularity.seed) + seed_offset)
        for c in model.load_cases))
    if ideal:
        irr = dataclasses.replace(model.track.irregularity, kind="none")
        out = dataclasses.replace(out, track=dataclasses.replace(model.track, irregularity=irr))
    return out


def acceptance(args) -> None:
    model = railwear.load_model(args.model)
    km = args.target_km
    tol = args.tolerance
    print(f"acceptance, {Path(args.model).name} to {km:,.0f} km, {'ideal' if args.ideal else 'random'} track, "
          f"window {args.window} s per simulation, τ = {tol * 1e6:g} µm, reference Heun τ/4")
    print(f"{'seed':>4s} {'run':14s}{'sims':>6s}{'sim. s':>8s}{'conicity':>10s}{'Δ con':>9s}{'vol [cm³]':>11s}"
          f"{'Δ vol':>8s}  meets")
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            runs = {"reference": dict(step_scheme="heun", step_tolerance_m=tol / 4, max_depth_per_step_m=1e-4),
                    "heun": dict(step_scheme="heun", step_tolerance_m=tol, max_depth_per_step_m=1e-4)}
            for d in args.explicit_depth:
                runs[f"explicit {d:g}µm"] = dict(max_depth_per_step_m=d * 1e-6)
            got = {name: _run(_variant(model, km, seed, args.ideal, args.window, **wear),
                              Path(tmp) / f"{seed}_{name.replace(' ', '_')}") for name, wear in runs.items()}
            ref = got["reference"]
            meeting = []
            for name, r in got.items():
                dc = r["conicity"] - ref["conicity"]
                dv = r["volume"] / ref["volume"] - 1.0
                ok = abs(dc) <= CONICITY_AGREEMENT and abs(dv) <= VOLUME_AGREEMENT
                if name.startswith("explicit") and ok:
                    meeting.append(r["simulations"])
                print(f"{seed:4d} {name:14s}{r['simulations']:6d}{r['simulated']:8.1f}{r['conicity']:10.4f}"
                      f"{dc:+9.4f}{r['volume']:11.4f}{dv:+8.1%}  {'yes' if ok else 'no'}")
            heun_ok = abs(got["heun"]["conicity"] - ref["conicity"]) <= CONICITY_AGREEMENT and \
                abs(got["heun"]["volume"] / ref["volume"] - 1.0) <= VOLUME_AGREEMENT
            if meeting and heun_ok:
                ratios.append(min(meeting) / got["heun"]["simulations"])
                print(f"     simulations: cheapest explicit run that meets the criterion / Heun = {ratios[-1]:.2f} "
                      f"(target ≥ 3)")
            else:
                print(f"     Heun meets the criterion: {heun_ok}; explicit runs that meet it: {len(meeting)}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}; ratios {', '.join(f'{r:.2f}' for r in ratios)}")


def band(args) -> None:
    """Heun with the node-wise against the simultaneous noise band (``[wear].error_band``)."""
    from railwear.wear.band_spec import with_error_band

    model = railwear.load_model(args.model)
    km, tol, seed = args.target_km, args.tolerance, args.seeds[0]
    print(f"error band, {Path(args.model).name} to {km:,.0f} km, seed offset {seed}, window {args.window} s per "
          f"simulation, Heun τ = {tol * 1e6:g} µm")
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("node", "simultaneous"):
            m = _variant(model, km, seed, args.ideal, args.window, step_scheme="heun", step_tolerance_m=tol,
                         max_depth_per_step_m=1e-4)
            m = dataclasses.replace(m, wear=with_error_band(m.wear, name))
            r = _run(m, Path(tmp) / name)
            rows = io.read_summary(Path(tmp) / name)[1:]
            est = [float(x["error_estimate_mm"]) * 1e-3 / tol for x in rows]
            raw = [float(x["error_raw_mm"]) * 1e-3 / tol for x in rows]
            q = sorted({round(float(x["error_band_quantile"]), 3) for x in rows})
            steps = [float(x["step_distance_km"]) for x in rows]
            print(f"{name:13s} steps {r['steps']:3d}, simulations {r['simulations']:3d}, rejected "
                  f"{sum(int(x['rejected_steps']) for x in rows):3d}, quantile {q}, est/τ max {max(est):.2f} "
                  f"(zero in {sum(e == 0.0 for e in est)}/{len(est)}), raw/τ median {np.median(raw):.2f}, step "
                  f"{min(steps):.0f}–{max(steps):.0f} km, conicity {r['conicity']:.4f}, volume {r['volume']:.3f} cm³, "
                  f"wall {r['wall']:.0f} s")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


CAR = Path(__file__).resolve().parents[1] / "models" / "manchester_tangent_wear.toml"


def every_wheelset(args) -> None:
    """``wear_wheelset = "all"``: the explicit loop against Heun on the car (module docstring, ``--all``)."""
    model = railwear.load_model(CAR)
    km, tol = args.target_km, args.tolerance
    nw = model.vehicle.n_wheelsets
    print(f"every wheelset wears, {CAR.name} to {km:,.0f} km, Heun τ = {tol * 1e6:g} µm "
          f"(load average at the start {os.getloadavg()[0]:.1f})")
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in ("explicit", "heun"):
            m = dataclasses.replace(model, wear=dataclasses.replace(
                model.wear, wear_wheelset="all", target_distance_km=km, step_scheme=scheme, step_tolerance_m=tol))
            r = _run(m, Path(tmp) / scheme)
            rows = io.read_summary(Path(tmp) / scheme)
            steps = ", ".join(f"{float(x['step_distance_km']):.1f}" for x in rows[1:])
            est = [float(x["error_estimate_mm"]) * 1e-3 / tol for x in rows[1:]]
            est_text = f", est/τ max {max(est):.2f}" if scheme != "explicit" else ""
            cone = ", ".join(f"{rows[-1][f'conicity_3mm_ws{j}']:.4f}" for j in range(nw))
            print(f"{scheme:9s} wall {r['wall']:.0f} s, steps {r['steps']} ({steps} km), "
                  f"simulations {r['simulations']}, rejected {sum(int(x['rejected_steps']) for x in rows[1:])}"
                  f"{est_text}, tan γe(3 mm) per wheelset {cone}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


def noise(args) -> None:
    """SE of F_ΔT per simulated second: chunks of one realisation against independent realisations."""
    import math

    from railwear.wear import _adapters as adapters
    from railwear.wear.averaging import average_case, batch_standard_error, trapezoid

    model = railwear.load_model(MODEL)
    profiles = adapters.initial_wheel_profiles(model)
    table = adapters.build_table(model, profiles)
    tables = {"forward": table, "reverse": table}
    case = model.load_cases[0]
    nodes = np.stack([p.s_nodes for p in profiles])

    def relative_se(batches):
        mean, se = batches.mean(axis=0), batch_standard_error(batches)
        return max(trapezoid(se[w], nodes[w]) / trapezoid(np.abs(mean[w]), nodes[w]) for w in range(2))

    print(f"noise of F_ΔT, {MODEL.name}, new profiles, load case '{case.name}': relative SE (L1) × sqrt(simulated s)")
    window = float(args.chunks)
    for label, wear, settle_total in (
            (f"1 realisation, {args.chunks} chunks of 1 s", dict(chunk_duration_s=1.0, min_average_duration_s=window,
                                                            max_average_duration_s=window), None),
            (f"{args.chunks} realisations of 1 s, settle 0.5 s", dict(
                chunk_duration_s=1.0, max_average_duration_s=window, average_realisations=args.chunks), 0.5),
            (f"{args.chunks} realisations of 1 s, settle 0.2 s", dict(
                chunk_duration_s=1.0, max_average_duration_s=window, average_realisations=args.chunks,
                settle_duration_s=0.2), 0.2)):
        values = []
        for g in range(args.groups):
            m = dataclasses.replace(model, wear=dataclasses.replace(model.wear, **wear))
            a = average_case(m, case, 1 + 1000 * g, profiles, tables)
            simulated = a.duration_s + (m.wear.settle_duration_s if settle_total is None
                                        else args.chunks * settle_total)
            values.append(relative_se(a.chunk_line_wear) * math.sqrt(simulated))
        print(f"  {label:40s}" + " ".join(f"{v:6.3f}" for v in values) + f"   mean {np.mean(values):.3f}")
    from railwear.dynamics import simulate

    powers = []
    for j in range(args.transient_seeds):
        r = simulate(model, 2.0, load_case=dataclasses.replace(case, seed=12345 + 7919 * j), wheel_profiles=profiles,
                     table=table)
        t = np.asarray(r.t) - float(r.t[0])
        powers.append(np.asarray(r.dissipated_power).reshape(len(t), -1).sum(axis=1))
    p = np.stack(powers)
    print(f"start transient: frictional power [kW], mean over {len(powers)} seeds ± SE, 0.1-s bins")
    for a in np.arange(0.0, 2.0 - 1e-9, 0.1):
        sel = (t >= a) & (t < a + 0.1)
        b = p[:, sel].mean(axis=1) / 1e3
        print(f"  {a:.1f}–{a + 0.1:.1f} s  {b.mean():7.3f} ± {b.std(ddof=1) / math.sqrt(len(b)):.3f}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target-km", type=float, default=None)
    parser.add_argument("--tolerance", type=float, default=5e-6, help="step_tolerance_m of the new loop [m]")
    parser.add_argument("--acceptance", action="store_true", help="issue 12's step-size criterion (see above)")
    parser.add_argument("--noise", action="store_true", help="noise per simulated second and the start transient")
    parser.add_argument("--band", action="store_true", help="Heun with the node-wise and the simultaneous band")
    parser.add_argument("--all", action="store_true", help='wear_wheelset = "all": explicit against Heun on the car')
    parser.add_argument("--model", default=str(QUICK))
    parser.add_argument("--ideal", action="store_true", help="ideal track (no irregularity)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--explicit-depth", type=float, nargs="+", default=[25.0, 12.5, 6.25])
    parser.add_argument("--window", type=float, default=0.8, help="averaging window per simulation [s]")
    parser.add_argument("--chunks", type=int, default=6)
    parser.add_argument("--groups", type=int, default=3)
    parser.add_argument("--transient-seeds", type=int, default=8)
    args = parser.parse_args()
    if args.acceptance:
        args.target_km = 10000.0 if args.target_km is None else args.target_km
        return acceptance(args)
    if args.noise:
        return noise(args)
    if args.band:
        args.target_km = 2000.0 if args.target_km is None else args.target_km
        return band(args)
    if args.all:
        args.target_km = 700.0 if args.target_km is None else args.target_km
        return every_wheelset(args)
    model = railwear.load_model(MODEL)
    km = args.target_km if args.target_km is not None else model.wear.target_distance_km
    today = dataclasses.replace(model, wear=dataclasses.replace(model.wear, target_distance_km=km))
    new = dataclasses.replace(model, wear=dataclasses.replace(
        model.wear, target_distance_km=km, step_scheme="heun", step_tolerance_m=args.tolerance,
        contact_curvature="patch", max_depth_per_step_m=1e-4, stability_depth_fraction=0.0))
    with tempfile.TemporaryDirectory() as tmp:
        a = _run(today, Path(tmp) / "today")
        b = _run(new, Path(tmp) / "new")
    scale = PER_KM / km
    print(f"outer loop, nominal model to {km:,.0f} km ({os.getloadavg()[0]:.1f} load average at the end)")
    print(f"{'figure':42s}{'today':>12s}{'new':>12s}{'ratio':>9s}")
    for label, key, per in (("wall time [s]", "wall", False), ("  per 1,000 km [s]", "wall", True),
                            ("steps", "steps", False), ("simulations (all load cases)", "simulations", False),
                            ("simulated time [s]", "simulated", False),
                            ("  per 1,000 km [s]", "simulated", True),
                            ("conicity 3 mm at the end", "conicity", False),
                            ("removed volume, left wheel [cm³]", "volume", False)):
        x, y = a[key] * (scale if per else 1.0), b[key] * (scale if per else 1.0)
        print(f"{label:42s}{x:12.4g}{y:12.4g}{(y / x if x else float('nan')):9.2f}")


if __name__ == "__main__":
    main()
