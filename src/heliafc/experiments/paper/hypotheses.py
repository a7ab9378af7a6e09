"""Which truth model and simulation details bring Tables 3 and 4 closest to the paper's?

The paper does not say which truth model it simulated. This module runs
experiments 3 (sine force) and 5 (sine moment) with both controllers
under a list of named variants of the truth model and of the sensor model,
and scores each by the mean |log10(measured / paper)| over the eight entries
of Tables 3 and 4 (0 = exact). Regenerate its table in docs/reproduction.md
with::

    python -m heliafc.experiments.paper.hypotheses docs/reproduction.md

The controller always keeps the nominal helicopter as its design model
(``design=nominal``), so a changed parameter is a model error. The runs go through
:func:`heliafc.sim.batch.simulate_batch` (results bit for bit those of ``simulate``).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from heliafc.experiments.paper.experiments import PAPER_E
from heliafc.experiments.scenario import load_scenario
from heliafc.params import Helicopter, load_helicopter
from heliafc.sim import SimConfig
from heliafc.sim.batch import simulate_batch
from heliafc.sim.result import Result
from heliafc.support.text import stamp_line, update_block

__all__ = [
    "BLOCK",
    "VARIANTS",
    "Variant",
    "render",
    "run_variant",
    "run_variants",
    "score",
    "update",
]

#: Name of the generated block in docs/reproduction.md.
BLOCK = "hypotheses"
COMMAND = "python -m heliafc.experiments.paper.hypotheses docs/reproduction.md"
EXPERIMENTS = ("exp3", "exp5")
CONTROLLERS = ("hinf", "afc_hinf")
CELLS = [(e, c, k) for e in EXPERIMENTS for k in (0, 1) for c in CONTROLLERS]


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


def _runs(v: Variant, nominal: Helicopter) -> list[tuple[Helicopter, SimConfig]]:
    """The four runs of a variant (exp3, exp5 each with H-inf, AFC): truth and config."""
    truth = nominal.replace(**v.truth) if v.truth else nominal
    return [(truth, _config(exp, ctrl, v)) for exp in EXPERIMENTS for ctrl in CONTROLLERS]


def run_variants(variants: Sequence[Variant], nominal: Helicopter) -> list[list[float]]:
    """E for the eight cells of Tables 3-4 (order of :data:`CELLS`) of each variant; nan
    when diverged.

    All the runs go to one :func:`~heliafc.sim.batch.simulate_batch` call, which sends the
    runs that share a configuration through the batched kernel together (the variants that
    change only the truth parameters or the noise variance) and the others one by one; each
    result is :func:`~heliafc.sim.simulate`'s bit for bit.
    """
    runs = [run for v in variants for run in _runs(v, nominal)]
    results = simulate_batch([h for h, _ in runs], [c for _, c in runs], design=nominal)
    per = len(EXPERIMENTS) * len(CONTROLLERS)
    return [_cells(results[i * per : (i + 1) * per]) for i in range(len(variants))]


def run_variant(v: Variant, nominal: Helicopter) -> list[float]:
    """:func:`run_variants` of one variant."""
    return run_variants([v], nominal)[0]


def _cells(results: Sequence[Result]) -> list[float]:
    """The eight cells of a variant from its four results (the order of :func:`_runs`)."""
    out: dict[tuple[str, str], tuple[float, float]] = {}
    keys = [(exp, ctrl) for exp in EXPERIMENTS for ctrl in CONTROLLERS]
    for key, r in zip(keys, results, strict=True):
        ok = r.status.value != "diverged"
        e = r.metrics
        out[key] = (e["E_position_m"] if ok else math.nan, e["E_yaw_rad"] if ok else math.nan)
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
    if progress is not None:
        progress(
            f"{len(VARIANTS)} variants, {len(EXPERIMENTS) * len(CONTROLLERS) * len(VARIANTS)} runs"
        )
    for v, vals in zip(VARIANTS, run_variants(VARIANTS, nominal), strict=True):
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
