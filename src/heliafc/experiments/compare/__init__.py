"""``heliafc compare``: every controller on every scenario over seeds, with intervals.

Modules: ``runner`` (the runs, in parallel, paired by seed), ``metrics``
(peak error, settling time, input rates, time at a limit), ``stats``
(means and Student-t intervals over seeds), ``verdict`` (the rule that says
whether AFC beats a baseline), ``report`` (compare.json, compare.md,
manifest.json), ``figure`` (compare.png), ``cli`` (the command),
``paper_tables`` and ``record`` (the generated blocks of docs/baselines.md).
"""

from heliafc.experiments.compare.runner import load_scenarios, run_compare
from heliafc.experiments.compare.verdict import Verdict, verdict

__all__ = ["Verdict", "load_scenarios", "run_compare", "verdict"]
