"""Monte Carlo campaigns: many seeded runs of a scenario, in parallel, resumable, extendable.

A campaign runs one scenario ``runs`` times. Run ``i`` gets its own noise seed
and, optionally, helicopter parameters drawn uniformly within relative ranges
(``--vary mass=10%``); every controller of the scenario runs on the same seed
and the same draw, so controllers are compared on common random numbers. A
run's inputs depend only on ``(seed, i)`` (:mod:`.seeding`), so a resumed or
extended campaign gives the same table as an uninterrupted one.

Modules: :mod:`.seeding` (ranges, seeds, draws), :mod:`.worker` (one run, a batch
of runs, the unit of work), :mod:`.entries` (a controller's record entry), :mod:`.store` (the campaign directory, atomic run files,
resume and extension), :mod:`.executors` (serial, process pool with crash
isolation, Dask), :mod:`.outputs` and :mod:`.figures` (table, summary,
envelope, PNGs), :mod:`.runner` (:func:`run_campaign`), :mod:`.cli` (``heliafc
montecarlo``), :mod:`.record` (the measured numbers of docs/montecarlo.md).

See ``docs/montecarlo.md`` for the user documentation.
"""

from __future__ import annotations

from heliafc.experiments.campaign.cli import add_montecarlo_arguments, main_montecarlo
from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.executors import EXECUTORS
from heliafc.experiments.campaign.runner import (
    CampaignSummary,
    as_scenario,
    inert_parameters,
    run_campaign,
)
from heliafc.experiments.campaign.seeding import (
    ALIASES,
    VarySpec,
    draw_parameters,
    get_parameter,
    parse_vary,
    run_seed,
)
from heliafc.experiments.campaign.store import load_records
from heliafc.experiments.campaign.worker import BatchFn, RunFn

__all__ = [
    "ALIASES",
    "EXECUTORS",
    "BatchFn",
    "CampaignError",
    "CampaignSummary",
    "RunFn",
    "VarySpec",
    "add_montecarlo_arguments",
    "as_scenario",
    "draw_parameters",
    "get_parameter",
    "inert_parameters",
    "load_records",
    "main_montecarlo",
    "parse_vary",
    "run_campaign",
    "run_seed",
]
