"""Which truth model and simulation details bring Tables 3 and 4 closest to the paper's?

The paper does not say which truth model it simulated. This module runs
experiments 3 (sine force) and 5 (sine moment) with both controllers
under a list of named variants of the truth model and of the sensor model,
and scores each by the mean |log10(measured / paper)| over the eight entries
of Tables 3 and 4 (0 = exact). Regenerate its table in docs/reproduction.md
with::

    python -m heliafc.experiments.paper.hypotheses docs/reproduction.md

The controller always keeps the nominal helicopter as its design model
(``simulate(..., design=nominal)``), so a changed parameter is a model error.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from heliafc.experiments.paper.experiments import PAPER_E
from heliafc.experiments.scenario import load_scenario
from heliafc.params import Helicopter, load_helicopter
from heliafc.sim import SimConfig, simulate
from heliafc.support.text import stamp_line, update_block

__all__ = ["BLOCK", "VARIANTS", "Variant", "render", "run_variant", "score", "update"]

#: Name of the generated block in docs/reproduction.md.
BLOCK = "hypotheses"
COMMAND = "python -m heliafc.experiments.paper.hypotheses docs/reproduction.md"
CELLS = [(e, c, k) for e in ("exp3", "exp5") for k in (0, 1) for c in ("hinf", "afc_hinf")]


@dataclass(frozen=True)
class Variant:
    """A change to the paper scenarios: config fields, truth parameters, force frame."""

    label: str
    config: dict[str, object] = field(default_factory=dict)
    truth: dict[str, float] = field(default_factory=dict)
    body_forces: bool = False
    sine_phase_from_start: bool = False


def _offset(name: str, delta: float) -> dict[str, float]:
    """The nominal value of an S constant plus ``delta``, for the truth only."""
    nominal: float = getattr(load_helicopter("paper").simplified_aero, name)
    return {name: nominal + delta}


def _thrust(dN: float) -> dict[str, float]:
    """Truth thrust offset of dN newtons at every collective, through S_TM2 of the `linear`
    rotor or the design plant (the controller keeps the nominal S_TM2)."""
    return _offset("S_TM2", dN)


VARIANTS: tuple[Variant, ...] = (
    Variant("bemt rotor (shipped scenarios)", {"rotor": "bemt"}),
    Variant("printed rotor", {"rotor": "printed"}),
    Variant("linear rotor", {"rotor": "linear"}),
    Variant("design plant as truth", {"plant": "design"}),
    Variant("linear, forces in the body frame", {"rotor": "linear"}, body_forces=True),
    Variant(
        "linear, sines start at zero phase (sin(omega (t - start)))",
        {"rotor": "linear"},
        sine_phase_from_start=True,
    ),
    Variant("linear, continuous controller", {"rotor": "linear", "control_rate": None}),
    Variant("linear, controller (and noise) at 500 Hz", {"rotor": "linear", "control_rate": 500.0}),
    Variant(
        "linear, truth main-rotor torque +0.05 N m", {"rotor": "linear"}, _offset("S_QM2", 0.05)
    ),
    Variant(
        "linear, noise variance 0.0231 read as a std",
        {"rotor": "linear", "accel_noise_variance": 0.0231**2},
    ),
    Variant("linear, noise drawn at 100 Hz", {"rotor": "linear", "accel_noise_rate": 100.0}),
    Variant("linear, noise drawn at 20 Hz", {"rotor": "linear", "accel_noise_rate": 20.0}),
    Variant("linear, truth thrust +19 N", {"rotor": "linear"}, _thrust(+19.0)),
    Variant("linear, truth thrust -19 N", {"rotor": "linear"}, _thrust(-19.0)),
    Variant("linear, truth mass 11.44 kg", {"rotor": "linear"}, {"m": 11.44}),
    Variant(
        "linear, thrust +19 N, noise 20 Hz",
        {"rotor": "linear", "accel_noise_rate": 20.0},
        _thrust(+19.0),
    ),
    Variant(
        "design plant, thrust -19 N, noise 20 Hz",
        {"plant": "design", "accel_noise_rate": 20.0},
        _thrust(-19.0),
    ),
)


def _config(exp: str, controller: str, v: Variant) -> SimConfig:
    cfg = dataclasses.replace(load_scenario(exp).sim_config(controller), record_every=0)
    cfg = dataclasses.replace(cfg, **v.config)  # type: ignore[arg-type]
    if v.body_forces:
        cfg = dataclasses.replace(
            cfg,
            disturbances=tuple(
                dataclasses.replace(d, frame="body") if d.kind.startswith("force") else d
                for d in cfg.disturbances
            ),
        )
    if v.sine_phase_from_start:
        cfg = dataclasses.replace(
            cfg,
            disturbances=tuple(
                dataclasses.replace(d, phase=-d.omega * d.start) if d.kind.endswith("sine") else d
                for d in cfg.disturbances
            ),
        )
    return cfg


def run_variant(v: Variant, nominal: Helicopter) -> list[float]:
    """E for the eight cells of Tables 3-4 (order of :data:`CELLS`); nan when diverged."""
    truth = nominal.replace(**v.truth) if v.truth else nominal
    out: dict[tuple[str, str], tuple[float, float]] = {}
    for exp in ("exp3", "exp5"):
        for ctrl in ("hinf", "afc_hinf"):
            r = simulate(truth, _config(exp, ctrl, v), design=nominal)
            ok = r.status.value != "diverged"
            e = r.metrics
            out[(exp, ctrl)] = (
                e["E_position_m"] if ok else math.nan,
                e["E_yaw_rad"] if ok else math.nan,
            )
    return [out[(e, c)][k] for e, c, k in CELLS]


def score(values: list[float]) -> float:
    """Mean |log10(measured / paper)| over the eight cells (inf if any is missing)."""
    paper = [PAPER_E[(e, c)][k] for e, c, k in CELLS]
    if not all(v > 0.0 for v in values):
        return math.inf
    return sum(abs(math.log10(v / p)) for v, p in zip(values, paper, strict=True)) / len(paper)


def render(progress: Callable[[str], None] | None = None) -> str:
    """Markdown table of every variant, paper row first."""
    nominal = load_helicopter("paper")
    head = (
        "| variant | exp3 H-inf pos | exp3 AFC pos | exp3 H-inf yaw | exp3 AFC yaw "
        "| exp5 H-inf pos | exp5 AFC pos | exp5 H-inf yaw | exp5 AFC yaw | score |"
    )
    rows = [head, "|" + "---|" * 10]
    paper = [PAPER_E[(e, c)][k] for e, c, k in CELLS]
    rows.append("| **paper, Tables 3-4** | " + " | ".join(f"{p:.4f}" for p in paper) + " | 0 |")
    for v in VARIANTS:
        if progress is not None:
            progress(v.label)
        vals = run_variant(v, nominal)
        cells = " | ".join("-" if math.isnan(x) else f"{x:.4f}" for x in vals)
        rows.append(f"| {v.label} | {cells} | {score(vals):.3f} |")
    return "\n".join(rows)


def update(doc: Path) -> None:
    """Rewrite the hypotheses block of ``doc`` (stamp line, then the table)."""
    table = render(progress=lambda label: print(f"  {label}", file=sys.stderr))
    update_block(doc, BLOCK, stamp_line(COMMAND) + "\n\n" + table)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        update(Path(sys.argv[1]))
    else:
        print(render())
