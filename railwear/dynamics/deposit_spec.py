"""The ``[simulation].deposit_quadrature`` key: the time rule of the node deposits (docs/wear.md, "Deposit quadrature").

``[simulation]``  deposit_quadrature ("stages" | "step"; default "stages")

- ``"stages"`` (the default, today's results bit for bit): the kernels book the node deposits (wheel line
  energy, wheel line wear, rail line energy, rail line wear, and the cell wear law that feeds them) at every
  RK44 stage with the integrator's weight b_i·h.
- ``"step"``: the node deposits are booked only at the first stage of each step, at the accepted state
  (t_n, y_n), with weight h, and skipped at stages 1-3: the composite left-rectangle rule in time. The
  ledger's scalar power integrals (towing, patch, damper, normal-contact, frame powers: the energy balance;
  the vehicle's per-wheel patch energy) keep the stage weights at every stage; the ledger's wear volume
  ``L_V_WEAR`` follows the deposit (weight h at stage 0), so that Σ line_wear·Δs = ``wear_volume_total``
  still holds to round-off. About 3/4 of the deposit's cost goes (docs/performance.md).

The kernels read the choice from the stage ledger's slot ``L_DEPOSIT_STEP`` (railwear.dynamics._kernels;
docs/interfaces.md), set by the recorders of the elastic wheelset, the reduced wheelset and the vehicle.
The wheel-surface mode (``[roundness].mode = "surface"``, the (s, τ) deposit of issue 11) keeps "stages":
"step" is refused there with a ValueError naming the key.

The key is taken out of the ``[simulation]`` table here and the rest is built by the model's own ``_build``
(one hook in railwear/model.py); without the key the model's ``SimulationSpec`` is returned unchanged, with
it a :class:`DepositSimulationSpec` (a ``SimulationSpec`` with the field ``deposit_quadrature``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from railwear.model import SimulationSpec

KEY = "[simulation].deposit_quadrature"
MODES = ("stages", "step")
DEFAULT = "stages"


@dataclass(frozen=True)
class DepositSimulationSpec(SimulationSpec):
    """SimulationSpec plus the time rule of the node deposits (module docstring). A module-level class, so
    that a model holding it pickles (the wear driver's fork pool sends the model to its workers)."""

    deposit_quadrature: str = DEFAULT


def _deposit_class(base_cls):
    """The SimulationSpec subclass with the deposit_quadrature field."""
    if not issubclass(base_cls, SimulationSpec):
        raise ValueError(f"{KEY}: expected a SimulationSpec to extend, got {base_cls.__name__}")
    return DepositSimulationSpec


def simulation_spec(data: dict, where: str, build, base_cls):
    """The model's simulation spec from the parsed model file ``data`` (module docstring); ``build`` is the
    model's ``_build(cls, table, section, where)``. ValueError naming the key on bad input."""
    section = data["simulation"]
    if not isinstance(section, dict) or "deposit_quadrature" not in section:
        return build(base_cls, section, "simulation", where)
    base = build(base_cls, {k: v for k, v in section.items() if k != "deposit_quadrature"}, "simulation", where)
    mode = section["deposit_quadrature"]
    if mode not in MODES:
        raise ValueError(f"{where}: {KEY}: expected one of {', '.join(map(repr, MODES))}, got {mode!r}")
    roundness = data.get("roundness")
    if mode == "step" and isinstance(roundness, dict) and roundness.get("mode") == "surface":
        raise ValueError(f"{where}: {KEY} = 'step' is not available with [roundness].mode = 'surface': the wheel "
                         "surface's (s, τ) deposit keeps the stage weights (use 'stages')")
    cls = _deposit_class(base_cls)
    return cls(**{f.name: getattr(base, f.name) for f in fields(SimulationSpec)}, deposit_quadrature=mode)


def with_deposit_quadrature(model, mode: str):
    """A copy of ``model`` with ``[simulation].deposit_quadrature = mode`` (ValueError naming the key for an
    unknown mode; the surface mode's refusal comes when the system is built)."""
    import dataclasses

    ledger_flag(mode)  # checks the mode
    sim = model.simulation
    values = {f.name: getattr(sim, f.name) for f in fields(SimulationSpec)}
    return dataclasses.replace(model, simulation=DepositSimulationSpec(**values, deposit_quadrature=mode))


def deposit_quadrature(model) -> str:
    """The model's ``[simulation].deposit_quadrature`` ("stages" when absent); ValueError naming the key for
    any other value (a model built in code)."""
    value = getattr(getattr(model, "simulation", None), "deposit_quadrature", DEFAULT)
    if value not in MODES:
        raise ValueError(f"{KEY}: expected one of {', '.join(map(repr, MODES))}, got {value!r}")
    return value


def ledger_flag(mode: str) -> float:
    """The stage ledger's ``L_DEPOSIT_STEP`` entry of a quadrature: 1.0 for "step", 0.0 for "stages"."""
    if mode not in MODES:
        raise ValueError(f"{KEY}: expected one of {', '.join(map(repr, MODES))}, got {mode!r}")
    return 1.0 if mode == "step" else 0.0


def activate_ledger(ledger, time_step: float, mode: str):
    """Start a run's stage ledger (railwear.dynamics._kernels L_*): every entry zeroed, the stage booking on,
    the RK44 step ``time_step`` [s] and the deposit quadrature ``mode`` set. Returns ``ledger`` (written in
    place; the recorders of the wheelset, the reduced wheelset and the vehicle call it per run)."""
    from . import _kernels as K

    flag = ledger_flag(mode)  # [simulation].deposit_quadrature; ValueError before the ledger is touched
    ledger[:] = 0.0
    ledger[K.L_ACTIVE] = 1.0
    ledger[K.L_H] = time_step
    ledger[K.L_DEPOSIT_STEP] = flag
    return ledger


def refuse_step(mode: str, what: str) -> None:
    """ValueError naming the key when ``mode`` is "step" for a path that keeps the stage weights (``what``)."""
    if mode == "step":
        raise ValueError(f"{KEY} = 'step' is not available for {what}: it keeps the stage weights "
                         "(use 'stages')")
