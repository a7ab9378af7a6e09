"""Scenario files: the public TOML format of a closed-loop experiment.

A scenario fixes everything of a run except the controller: duration, step,
controller sample rate, plant and rotor model, helicopter, initial state,
set-point, noise, saturation, the controllers to compare, the helicopter they
are designed on and the disturbances (Eq. 70-74). The format is documented
field by field in ``docs/scenarios.md``, and is the pydantic model
:class:`ScenarioFile` (``ScenarioFile.model_json_schema()``); the paper's
scenarios (Table 2) ship in ``heliafc/data/scenarios``.

Every problem with a file raises :class:`ScenarioError`, whose message is one
line: ``"<file>: field '<dotted.field>': <what is wrong and what is allowed>"``.

Modules: ``schema`` (the file format), ``load`` (reading files and building
the :class:`Scenario`), ``checks`` (what the simulation can run), ``core``
(the :class:`Scenario` object), ``defaults``.
"""

from heliafc.experiments.scenario.core import Scenario, ScenarioError
from heliafc.experiments.scenario.load import (
    list_scenarios,
    load_scenario,
    parse_scenario,
    scenario_path,
)
from heliafc.experiments.scenario.schema import GAINS, ScenarioFile

__all__ = [
    "GAINS",
    "Scenario",
    "ScenarioError",
    "ScenarioFile",
    "list_scenarios",
    "load_scenario",
    "parse_scenario",
    "scenario_path",
]
