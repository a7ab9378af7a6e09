"""When does acceleration feedback help? Parameter studies beyond the paper.

Regenerate the tables of docs/studies.md with::

    python -m heliafc.experiments.paper.studies docs/studies.md

1. *Disturbance frequency*: a 10 N sine force on every axis (Eq. 71 shape) at
   frequencies from 0.05 to 20 rad/s. AFC cancels what its prefilters (63) pass:
   by Eq. (64) the residual is the high-pass (Theta + Delta)/Delta, so the
   benefit should fall off above the prefilter cutoff.
2. *Prefilter bandwidth and noise*: the position cutoff of Eq. (68) against the
   accelerometer noise variance, under the 0.2 rad/s sine force of Eq. (71). A
   wider prefilter rejects more of the disturbance and passes more noise.

Both start at the set-point (no initial step) with the force on from t = 0, and
use the `linear` rotor, whose aerodynamics equal the design model's, so
that the disturbance rather than the rotor model error sets the indices.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path

from heliafc.experiments.scenario import load_scenario
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.params import load_helicopter
from heliafc.sim import SimConfig
from heliafc.sim.batch import simulate_batch
from heliafc.support.text import stamp_line, update_block

__all__ = ["COMMAND", "bandwidth_table", "frequency_table", "update"]

FREQUENCIES = (0.05, 0.2, 1.0, 3.0, 10.0, 20.0)  # rad/s
CUTOFFS = (1.0, 2.5, 5.0, 10.0, 20.0)  # rad/s, position prefilter; Delta2 and yaw at 2x
NOISE = (0.0, 0.0231, 0.231, 2.31)  # variance per sample

#: The command that writes the blocks ``study: frequency`` and ``study: bandwidth``.
COMMAND = "python -m heliafc.experiments.paper.studies docs/studies.md"


def _base(controller: str, omega: float = 0.2) -> SimConfig:
    """Experiment 3 started at the set-point (no initial step) with the sine force on from
    t = 0, so that E measures the disturbance response (plus noise) alone."""
    cfg = load_scenario("exp3").sim_config(controller)
    return dataclasses.replace(
        cfg,
        rotor="linear",
        record_every=0,
        initial_position=(0.0, 0.0, 0.0),
        initial_yaw=0.0,
        disturbances=(DisturbanceSpec("force_sine", 0.0, (10.0, 10.0, 10.0), omega=omega),),
    )


def _E(configs: Sequence[SimConfig]) -> list[tuple[float, float]]:
    """(E position, E yaw) of each run on the paper's helicopter, nan when diverged; the
    runs through :func:`~heliafc.sim.batch.simulate_batch` (those that differ only in the
    noise go through the batched kernel together), bit for bit ``simulate``'s."""
    heli = load_helicopter("paper")
    out = []
    for r in simulate_batch([heli] * len(configs), configs):
        if r.status.value == "diverged":
            out.append((float("nan"), float("nan")))
        else:
            out.append((r.metrics["E_position_m"], r.metrics["E_yaw_rad"]))
    return out


def frequency_table() -> str:
    """E of both controllers against the frequency of a 10 N sine force."""
    rows = [
        "| omega rad/s | H-inf E pos m | AFC E pos m | ratio H-inf/AFC "
        "| AFC residual by (64), \\|1 - 125/(jw+5)^3\\| |",
        "|---|---|---|---|---|",
    ]
    ctrls = ("hinf", "afc_hinf")
    cases: list[float | None] = [None, *FREQUENCIES]
    configs = [
        dataclasses.replace(_base(c), disturbances=()) if w is None else _base(c, w)
        for w in cases
        for c in ctrls
    ]
    Es = iter(_E(configs))
    by_case = [{c: next(Es) for c in ctrls} for _ in cases]
    none = by_case[0]
    rows.append(
        f"| no force | {none['hinf'][0]:.4f} | {none['afc_hinf'][0]:.4f} | "
        f"{none['hinf'][0] / none['afc_hinf'][0]:.2f} | - |"
    )
    for w, e in zip(FREQUENCIES, by_case[1:], strict=True):
        residual = abs(1.0 - 125.0 / (1j * w + 5.0) ** 3)
        rows.append(
            f"| {w:g} | {e['hinf'][0]:.4f} | {e['afc_hinf'][0]:.4f} | "
            f"{e['hinf'][0] / e['afc_hinf'][0]:.2f} | {residual:.3g} |"
        )
    return "\n".join(rows)


def bandwidth_table() -> str:
    """AFC E (position, yaw) against the prefilter cutoff and the noise variance (exp3)."""
    head = "| position cutoff rad/s | " + " | ".join(f"noise {v:g}" for v in NOISE) + " |"
    rows = [head, "|---|" + "---|" * len(NOISE)]
    configs = [
        dataclasses.replace(
            _base("afc_hinf"), afc_cutoffs=(c, 2.0 * c, 2.0 * c), accel_noise_variance=v
        )
        for c in CUTOFFS
        for v in NOISE
    ]
    *Es, hinf = _E([*configs, _base("hinf")])
    for i, c in enumerate(CUTOFFS):
        cells = [f"{p:.4f} m / {y:.4f} rad" for p, y in Es[i * len(NOISE) : (i + 1) * len(NOISE)]]
        rows.append(f"| {c:g} | " + " | ".join(cells) + " |")
    rows.append(
        f"| H-inf alone | {hinf[0]:.4f} m / {hinf[1]:.4f} rad (any noise) |"
        + " |" * (len(NOISE) - 1)
    )
    return "\n".join(rows)


def update(doc: Path) -> None:
    """Rewrite both study blocks of ``doc`` (stamp line, then the table)."""
    stamp = stamp_line(COMMAND)
    update_block(doc, "study: frequency", f"{stamp}\n\n{frequency_table()}")
    update_block(doc, "study: bandwidth", f"{stamp}\n\n{bandwidth_table()}")


if __name__ == "__main__":
    if len(sys.argv) > 1:
        update(Path(sys.argv[1]))
    else:
        print(frequency_table())
        print()
        print(bandwidth_table())
