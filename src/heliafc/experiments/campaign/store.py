"""The campaign directory: its identity file, one atomic JSON file per run, resume, extend.

Layout of a campaign directory ``DIR``:

* ``campaign.json``: the manifest (scenario, content fingerprint, controllers,
  runs, seed, ranges, traced runs, provenance);
* ``runs/run_NNNNNN.json``: one finished run, written with
  :func:`heliafc.support.files.write_text` (temporary file, fsync, rename), so
  a file is either complete or absent, whatever kills the writer;
* ``.inflight/<id>``: an empty marker that a worker holds while it runs ``id``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.params import Helicopter
from heliafc.sim.config import SimConfig
from heliafc.support.files import write_text
from heliafc.support.provenance import git_revision, package_version

__all__ = [
    "FORMAT_VERSION",
    "INFLIGHT_DIR",
    "RUNS_DIR",
    "done_ids",
    "fingerprint",
    "load_records",
    "new_manifest",
    "prepare_dir",
    "remove_temporary",
    "run_file",
    "write_record",
]

FORMAT_VERSION = 1
RUNS_DIR = "runs"
INFLIGHT_DIR = ".inflight"
MANIFEST = "campaign.json"
#: Manifest entries that must match for ``--resume``; ``runs`` may grow (an extension).
_IDENTITY_KEYS = ("scenario", "fingerprint", "controllers", "seed", "vary", "fast_mode")


def fingerprint(helicopter: Helicopter, configs: Sequence[tuple[str, SimConfig]]) -> str:
    """Hash of the helicopter and every controller's configuration (16 hex digits)."""
    heli = dataclasses.replace(helicopter, source="")
    text = repr(heli) + repr(tuple(configs))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _provenance() -> dict[str, Any]:
    return {"heliafc_version": package_version(), "git_revision": git_revision()}


def new_manifest(identity: dict[str, Any], runs: int, trace_runs: int) -> dict[str, Any]:
    """The manifest of a new campaign: ``identity`` (the keys of a resume check besides
    runs), ``runs``, ``trace_runs`` (at most ``runs``), provenance and creation time."""
    return {
        "format": FORMAT_VERSION,
        **identity,
        "runs": int(runs),
        "trace_runs": min(int(trace_runs), int(runs)),
        **_provenance(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def _check_same_campaign(out: Path, old: dict[str, Any], new: dict[str, Any], traced: int) -> None:
    """Refuse ``--resume`` on ``out`` unless ``new`` is ``old``, possibly with more runs."""
    for key in _IDENTITY_KEYS:
        if old.get(key) != new.get(key):
            what = "scenario content" if key == "fingerprint" else key
            raise CampaignError(
                f"--resume: {out} holds a different campaign ({what}: "
                f"{json.dumps(old.get(key))} there, {json.dumps(new.get(key))} here); "
                "use the original arguments or another --out"
            )
    old_runs = old.get("runs")
    if not isinstance(old_runs, int) or new["runs"] < old_runs:
        raise CampaignError(
            f"--runs {new['runs']}: {out} holds a campaign of {old_runs} runs and a campaign "
            f"cannot shrink; use --runs {old_runs} or more"
        )
    # The first `trace_runs` runs are traced: kept runs must have been traced as they
    # would be now, with the requested number of traced runs.
    if old.get("trace_runs") != min(traced, old_runs):
        raise CampaignError(
            f"--resume: {out} holds a different campaign (trace_runs: "
            f"{json.dumps(old.get('trace_runs'))} there, {min(traced, old_runs)} here); "
            "use the original arguments or another --out"
        )


def prepare_dir(out: Path, manifest: dict[str, Any], resume: bool, traced: int) -> None:
    """Make ``out`` ready for ``manifest``'s campaign; clear stale markers and temporary files.

    A new or empty directory gets the manifest. With ``resume``, a directory that
    holds the same campaign with as many or fewer runs is accepted; fewer runs
    extend it to ``manifest["runs"]`` (its manifest is rewritten, kept runs are
    untouched).

    Parameters
    ----------
    out : Path
        Campaign directory.
    manifest : dict
        From :func:`new_manifest`.
    resume : bool
        Accept a directory that already holds this campaign.
    traced : int
        The requested number of traced runs (before it is capped at ``runs``).

    Raises
    ------
    CampaignError
        A directory that holds another campaign, or this one without ``resume``,
        a campaign with more runs (no shrinking) or a non-empty directory without
        a manifest.
    """
    path = out / MANIFEST
    if path.exists():
        if not resume:
            raise CampaignError(
                f"--out {out}: already holds a campaign; add --resume to finish or extend it "
                "or choose another directory"
            )
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise CampaignError(f"--resume: cannot read {path} ({exc})") from None
        if not isinstance(old, dict):
            raise CampaignError(f"--resume: {path} holds no campaign manifest (a JSON object)")
        _check_same_campaign(out, old, manifest, traced)
        if manifest["runs"] > old["runs"]:
            extension = {"from_runs": old["runs"], "to_runs": manifest["runs"], **_provenance()}
            extension["date"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
            old["extended"] = [*old.get("extended", []), extension]
            old["runs"], old["trace_runs"] = manifest["runs"], manifest["trace_runs"]
            write_text(path, json.dumps(old, indent=2, sort_keys=True) + "\n")
    else:
        if out.exists() and any(out.iterdir()):
            raise CampaignError(
                f"--out {out}: directory is not empty and holds no {MANIFEST}; "
                "choose a new or empty directory"
            )
        write_text(path, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    (out / RUNS_DIR).mkdir(exist_ok=True)
    inflight = out / INFLIGHT_DIR
    inflight.mkdir(exist_ok=True)
    for stale in inflight.iterdir():
        stale.unlink(missing_ok=True)
    remove_temporary(out / RUNS_DIR)


def remove_temporary(runs_dir: Path) -> None:
    """Delete the temporary files that a killed writer left in ``runs_dir`` (never a run)."""
    for tmp in runs_dir.glob(".*.tmp"):
        tmp.unlink(missing_ok=True)


def run_file(runs_dir: Path, run_id: int) -> Path:
    """The file of run ``run_id``."""
    return runs_dir / f"run_{run_id:06d}.json"


def write_record(runs_dir: Path, record: dict[str, Any]) -> None:
    """Write one run's record atomically (sorted keys, so equal runs give equal bytes)."""
    write_text(run_file(runs_dir, record["run"]), json.dumps(record, sort_keys=True) + "\n")


def load_records(out_dir: str | Path, runs: int | None = None) -> dict[int, dict[str, Any]]:
    """Finished runs of a campaign directory, ``{run id: record}``.

    Unreadable files (which atomic writes should never leave) are ignored and
    their runs count as missing. ``runs`` limits the ids to ``range(runs)``.
    """
    records: dict[int, dict[str, Any]] = {}
    rdir = Path(out_dir) / RUNS_DIR
    if not rdir.is_dir():
        return records
    for path in rdir.glob("run_*.json"):
        try:
            rec = json.loads(path.read_text(encoding="utf-8"))
            run_id = int(rec["run"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if path.name == run_file(rdir, run_id).name and (runs is None or run_id < runs):
            records[run_id] = rec
    return records


def done_ids(runs_dir: Path, ids: Iterable[int]) -> set[int]:
    """The ids among ``ids`` whose run file exists."""
    return {i for i in ids if run_file(runs_dir, i).exists()}
