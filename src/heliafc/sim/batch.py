"""``simulate_batch``: many runs in one call, each result equal to :func:`simulate`'s.

The runs of a campaign differ only in their seed and in the parameters of the
plant; this is the entry point campaigns, ``compare`` and the studies use for
them.
"""

from __future__ import annotations

from collections.abc import Sequence

from heliafc.params import Helicopter
from heliafc.sim.config import SimConfig
from heliafc.sim.result import Result
from heliafc.sim.simulate import simulate

__all__ = ["simulate_batch"]


def simulate_batch(
    helicopters: Sequence[Helicopter],
    configs: Sequence[SimConfig],
    design: Helicopter | None = None,
) -> list[Result]:
    """Simulate the runs ``(helicopters[i], configs[i])``, all with the design model
    ``design``; ``result[i]`` equals ``simulate(helicopters[i], configs[i], design)``.

    Parameters
    ----------
    helicopters : sequence of Helicopter
        The plant of each run (truth).
    configs : sequence of SimConfig
        The configuration of each run, as long as ``helicopters``.
    design : Helicopter, optional
        The model every run's controller believes; default: each run's own plant.

    Returns
    -------
    list of Result
        In the order of the runs; a run that diverges has its status, as with
        :func:`simulate`.
    """
    if len(helicopters) != len(configs):
        raise ValueError(
            f"simulate_batch: {len(helicopters)} helicopters for {len(configs)} configs"
        )
    return [simulate(h, c, design) for h, c in zip(helicopters, configs, strict=True)]
