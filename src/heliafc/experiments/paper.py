"""Reproduction of the paper's Sec. V: Tables 3-4, Figures 5-14 and the text's claims.

For each requested rotor model of the truth plant, :func:`reproduce` runs

* experiments 1-5 of Table 2 with ``hinf`` and ``afc_hinf`` (scenarios
  ``exp1`` ... ``exp5``), and
* experiments 2-5 with the input limits (75) for ``afc_hinf`` (``exp2-sat`` ...),

then writes into the output directory ``tables.md``, ``tables.json``,
``report.md`` and, per rotor model, ``<rotor>/fig05.png`` ... ``fig14.png``
and ``<rotor>/<scenario>/summary.json``.

The paper's numbers appear here only as the reference the measured ones are
compared with (:data:`PAPER_E`); every measured number comes from a run.
Claims (NOTES.md item 13, issue 4) are checked by the rules in :data:`CLAIM_RULES`.
"""

from __future__ import annotations

import json
import math
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.experiments.runs import (
    Trace,
    git_revision,
    package_version,
    summary_entry,
    write_json,
    write_text,
)
from heliafc.experiments.scenario import Scenario, load_scenario

__all__ = ["CLAIM_RULES", "EXPERIMENTS", "PAPER_E", "reproduce", "run_job", "steady_stats"]


@dataclass(frozen=True)
class Experiment:
    """One row of Table 2 and where it appears in the paper."""

    key: str  # "exp1" ... "exp5"
    title: str
    figures: tuple[str, ...]  # response figure(s)
    inputs_figure: str | None  # figure of the saturated run's inputs


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("exp1", "Experiment 1: model uncertainty only", ("fig05", "fig06"), None),
    Experiment("exp2", "Experiment 2: step forces, Eq. (70)", ("fig07",), "fig11"),
    Experiment("exp3", "Experiment 3: sine forces, Eq. (71)", ("fig08",), "fig12"),
    Experiment("exp4", "Experiment 4: step moments, Eq. (73)", ("fig09",), "fig13"),
    Experiment("exp5", "Experiment 5: sine moments, Eq. (74)", ("fig10",), "fig14"),
)

#: Reference values of Tables 3 and 4 (index E, Eq. 72): (experiment, controller) ->
#: (position m, yaw rad). Only for comparison, never as a result.
PAPER_E: dict[tuple[str, str], tuple[float, float]] = {
    ("exp3", "hinf"): (0.1872, 0.0066),
    ("exp3", "afc_hinf"): (0.0240, 0.0095),
    ("exp5", "hinf"): (0.1957, 1.0444),
    ("exp5", "afc_hinf"): (0.0355, 0.0554),
}

#: Human-readable rules by which each claim is judged.
CLAIM_RULES = {
    "steady": "steady error = mean over the last 10 s of |position error| (m) and |yaw error| "
    "(rad); H-inf leaves a steady error when it exceeds 0.01 m (0.01 rad); AFC removes it when "
    "its own steady error is below 20 % of H-inf's, for each of position and yaw where H-inf "
    "leaves one",
    "exp3": "E_pos(H-inf)/E_pos(AFC) >= 3 ('several times', paper 6.8) and "
    "E_yaw ratio within [0.5, 2] ('almost the same')",
    "exp5": "E_pos ratio >= 2.25 and E_yaw ratio >= 8.9 (at least half the paper's 4.5x and 17.8x)",
    "tilt": "mean |roll| and mean |pitch| over 50-60 s of experiment 2 (the x and y 50 N steps "
    "on, the z step not yet: holding them needs a pitch of atan(50/(m g)) = 0.49 rad and a roll "
    "of about 0.43 rad) within [0.35, 0.65] rad for both controllers",
    "saturation": "each saturated AFC run (exp2-5) stays ok, its steady position error is at "
    "most 2x the unsaturated AFC run's + 0.01 m and its steady yaw error at most 2x + 0.01 rad",
}

_NOTABLE = 0.01
_REMOVED = 0.2


# ---------------------------------------------------------------------------
# Runs


@dataclass(frozen=True)
class Job:
    """One simulation of the reproduction."""

    rotor: str
    scenario: str  # shipped short name, "exp3" or "exp3-sat"
    controller: str
    duration: float | None = None

    @property
    def label(self) -> str:
        return f"{self.rotor}/{self.scenario}/{self.controller}"


def jobs_for(rotors: Sequence[str], duration: float | None = None) -> list[Job]:
    """All runs of the reproduction, in a fixed order."""
    out: list[Job] = []
    for rotor in rotors:
        for exp in EXPERIMENTS:
            for ctrl in ("hinf", "afc_hinf"):
                out.append(Job(rotor, exp.key, ctrl, duration))
        for exp in EXPERIMENTS[1:]:
            out.append(Job(rotor, f"{exp.key}-sat", "afc_hinf", duration))
    return out


def job_scenario(job: Job) -> Scenario:
    """The scenario of a job (shipped scenario with rotor and duration overridden)."""
    changes: dict[str, Any] = {"rotor": job.rotor}
    if job.duration is not None:
        changes["duration"] = job.duration
    return load_scenario(job.scenario).replace(**changes)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def steady_stats(trace: Trace, window: float, limits: tuple[np.ndarray, np.ndarray]) -> dict:
    """Statistics over the last ``window`` seconds of a run (nan when diverged/empty).

    Keys: ``ss_position_m``, ``ss_yaw_rad`` (mean error norms), ``ss_abs_roll_rad``,
    ``ss_abs_pitch_rad`` (mean |angle|), ``at_limit_fraction`` (share of samples
    with an input within 1e-6 rad of a limit (75)).
    """
    nan = {
        "ss_position_m": math.nan,
        "ss_yaw_rad": math.nan,
        "ss_abs_roll_rad": math.nan,
        "ss_abs_pitch_rad": math.nan,
        "at_limit_fraction": math.nan,
        "at_limit_fraction_run": math.nan,
    }
    if trace.status != "ok" or len(trace.t) == 0:
        return nan
    sel = trace.t >= trace.t[-1] - window
    pos_err = trace.state[sel, :3] - trace.reference[sel, :3]
    yaw_err = _wrap(trace.euler[sel, 2] - trace.reference[sel, 3])
    lo, hi = limits
    u = trace.inputs[sel]
    at = np.any((u <= lo + 1e-6) | (u >= hi - 1e-6), axis=1)
    at_all = np.any((trace.inputs <= lo + 1e-6) | (trace.inputs >= hi - 1e-6), axis=1)
    return {
        "ss_position_m": float(np.mean(np.linalg.norm(pos_err, axis=1))),
        "ss_yaw_rad": float(np.mean(np.abs(yaw_err))),
        "ss_abs_roll_rad": float(np.mean(np.abs(trace.euler[sel, 0]))),
        "ss_abs_pitch_rad": float(np.mean(np.abs(trace.euler[sel, 1]))),
        "at_limit_fraction": float(np.mean(at)),
        "at_limit_fraction_run": float(np.mean(at_all)),
    }


#: Window of experiment 2 with the x and y steps of Eq. (70) on and the z step not yet, s.
TILT_WINDOW = (50.0, 60.0)


def tilt_stats(trace: Trace, window: tuple[float, float]) -> dict:
    """Mean |roll| and |pitch| (rad) over ``window`` (nan when the run does not cover it)."""
    sel = (trace.t >= window[0]) & (trace.t < window[1])
    if trace.status != "ok" or not np.any(sel):
        return {"tilt_abs_roll_rad": math.nan, "tilt_abs_pitch_rad": math.nan}
    return {
        "tilt_abs_roll_rad": float(np.mean(np.abs(trace.euler[sel, 0]))),
        "tilt_abs_pitch_rad": float(np.mean(np.abs(trace.euler[sel, 1]))),
    }


def _thin(trace: Trace, points: int = 20000) -> Trace:
    stride = max(1, int(math.ceil(len(trace.t) / points)))
    if stride == 1:
        return trace
    return Trace(
        controller=trace.controller,
        status=trace.status,
        reason=trace.reason,
        t_end=trace.t_end,
        metrics=trace.metrics,
        t=trace.t[::stride].copy(),
        state=trace.state[::stride].copy(),
        euler=trace.euler[::stride].copy(),
        inputs=trace.inputs[::stride].copy(),
        reference=trace.reference[::stride].copy(),
        accel_measured=trace.accel_measured[::stride].copy(),
    )


def run_job(job: Job) -> tuple[Job, Trace, dict]:
    """Run one job; return it with a thinned trace (for figures) and its steady statistics."""
    from heliafc.experiments.runs import simulate_controller

    scenario = job_scenario(job)
    heli = scenario.load_helicopter()
    trace = simulate_controller(scenario, job.controller, heli)
    window = min(10.0, scenario.duration / 4.0)
    stats = steady_stats(trace, window, (heli.limits.lower, heli.limits.upper))
    stats["window_s"] = window
    stats.update(tilt_stats(trace, TILT_WINDOW))
    return job, _thin(trace), stats


def _run_all(jobs: list[Job], workers: int, progress: bool) -> dict[Job, tuple[Trace, dict]]:
    results: dict[Job, tuple[Trace, dict]] = {}
    advance: Callable[[str], None]
    if progress:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TextColumn("{task.completed}/{task.total}"),
            TimeElapsedColumn(),
            console=Console(stderr=True),
        )
        bar.start()
        task = bar.add_task("reproduce", total=len(jobs))

        def advance(label: str) -> None:
            bar.update(task, advance=1, description=f"reproduce: {label}")

    else:
        bar = None

        def advance(label: str) -> None:
            return None

    try:
        if workers <= 1:
            for job in jobs:
                j, tr, st = run_job(job)
                results[j] = (tr, st)
                advance(j.label)
        else:
            ctx = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                for j, tr, st in pool.map(run_job, jobs):
                    results[j] = (tr, st)
                    advance(j.label)
    finally:
        if bar is not None:
            bar.stop()
    return results


# ---------------------------------------------------------------------------
# Tables, claims, report


def _ratio(a: float | None, b: float | None) -> float:
    if a is None or b is None or not math.isfinite(a) or not math.isfinite(b) or b == 0.0:
        return math.nan
    return a / b


def _f(x: Any, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def _rows(results: dict[Job, tuple[Trace, dict]]) -> list[dict[str, Any]]:
    rows = []
    for job, (trace, stats) in results.items():
        exp = job.scenario.removesuffix("-sat")
        saturated = job.scenario.endswith("-sat")
        entry = summary_entry(trace)
        paper = PAPER_E.get((exp, job.controller)) if not saturated else None
        rows.append(
            {
                "experiment": exp,
                "scenario": job.scenario,
                "controller": job.controller,
                "saturated": saturated,
                "rotor": job.rotor,
                "status": trace.status,
                "reason": trace.reason if trace.status != "ok" else "",
                "time": trace.t_end,
                "E_position_m": entry["E_position_m"],
                "E_yaw_rad": entry["E_yaw_rad"],
                "paper_E_position_m": paper[0] if paper else None,
                "paper_E_yaw_rad": paper[1] if paper else None,
                "steady": stats,
                "summary": entry,
            }
        )
    return rows


def _get(rows: list[dict], rotor: str, scenario: str, controller: str) -> dict | None:
    for r in rows:
        if r["rotor"] == rotor and r["scenario"] == scenario and r["controller"] == controller:
            return r
    return None


def _ok(r: dict | None) -> bool:
    return r is not None and r["status"] == "ok"


def _claim_steady(rows: list[dict], rotor: str, exp: str, text: str) -> dict[str, Any]:
    h, a = _get(rows, rotor, exp, "hinf"), _get(rows, rotor, exp, "afc_hinf")
    if not (_ok(h) and _ok(a)):
        return _claim(text, None, "a run diverged", rotor)
    assert h is not None and a is not None
    parts, verdicts = [], []
    for key, label, unit in (("ss_position_m", "position", "m"), ("ss_yaw_rad", "yaw", "rad")):
        hv, av = h["steady"][key], a["steady"][key]
        parts.append(f"steady {label}: H-inf {_f(hv)} {unit}, AFC {_f(av)} {unit}")
        if hv > _NOTABLE:
            verdicts.append(av < _REMOVED * hv)
    if not verdicts:
        return _claim(text, False, "; ".join(parts) + " (H-inf leaves no steady error)", rotor)
    return _claim(text, all(verdicts), "; ".join(parts), rotor)


def _claim(text: str, ok: bool | None, measured: str, rotor: str) -> dict[str, Any]:
    verdict = "n/a" if ok is None else ("reproduced" if ok else "not reproduced")
    return {"rotor": rotor, "claim": text, "verdict": verdict, "measured": measured}


def check_claims(rows: list[dict], rotor: str) -> list[dict[str, Any]]:
    """Check each claim of the paper's text (NOTES item 13) on one rotor model's runs."""
    claims = [
        _claim_steady(
            rows, rotor, "exp1", "Exp. 1: AFC removes the steady error H-inf leaves (model error)"
        ),
        _claim_steady(rows, rotor, "exp2", "Exp. 2: AFC removes the steady error of step forces"),
        _claim_steady(rows, rotor, "exp4", "Exp. 4: AFC removes the steady error of step moments"),
    ]
    for exp, text, pos_ok, yaw_ok in (
        (
            "exp3",
            "Exp. 3 (Table 3): AFC position E several times smaller (paper 6.8x), yaw about equal",
            lambda r: r >= 3.0,
            lambda r: 0.5 <= r <= 2.0,
        ),
        (
            "exp5",
            "Exp. 5 (Table 4): AFC position E ~4.5x and yaw E ~17.8x smaller",
            lambda r: r >= 4.5 / 2,
            lambda r: r >= 17.8 / 2,
        ),
    ):
        h, a = _get(rows, rotor, exp, "hinf"), _get(rows, rotor, exp, "afc_hinf")
        if not (_ok(h) and _ok(a)):
            claims.append(_claim(text, None, "a run diverged", rotor))
            continue
        assert h is not None and a is not None
        rp = _ratio(h["E_position_m"], a["E_position_m"])
        ry = _ratio(h["E_yaw_rad"], a["E_yaw_rad"])
        ok = bool(math.isfinite(rp) and math.isfinite(ry) and pos_ok(rp) and yaw_ok(ry))
        claims.append(
            _claim(
                text,
                ok,
                f"position ratio {_f(rp, 2)}x (E {_f(h['E_position_m'])} vs "
                f"{_f(a['E_position_m'])} m), yaw ratio {_f(ry, 2)}x (E {_f(h['E_yaw_rad'])} "
                f"vs {_f(a['E_yaw_rad'])} rad)",
                rotor,
            )
        )
    text = "Exp. 2: roll and pitch near 0.5 rad under the 50 N step forces"
    rs = [_get(rows, rotor, "exp2", c) for c in ("hinf", "afc_hinf")]
    if not all(_ok(r) for r in rs):
        claims.append(_claim(text, None, "a run diverged", rotor))
    else:
        parts, ok = [], True
        for r in rs:
            assert r is not None
            roll, pitch = r["steady"]["tilt_abs_roll_rad"], r["steady"]["tilt_abs_pitch_rad"]
            parts.append(
                f"{r['controller']}: mean |roll| {_f(roll, 3)}, |pitch| {_f(pitch, 3)} rad "
                "over 50-60 s"
            )
            ok = ok and 0.35 <= roll <= 0.65 and 0.35 <= pitch <= 0.65
        claims.append(_claim(text, ok, "; ".join(parts), rotor))
    text = "Figs. 11-14: with the limits (75) the inputs suffice (exp. 2-5)"
    parts, ok_all, any_missing = [], True, False
    for exp in ("exp2", "exp3", "exp4", "exp5"):
        s, u = _get(rows, rotor, f"{exp}-sat", "afc_hinf"), _get(rows, rotor, exp, "afc_hinf")
        if s is None or u is None:
            any_missing = True
            continue
        if not _ok(s):
            parts.append(f"{exp}: diverged at {_f(s['time'], 2)} s")
            ok_all = False
            continue
        if not _ok(u):
            parts.append(f"{exp}: unsaturated run diverged")
            any_missing = True
            continue
        sp, up = s["steady"]["ss_position_m"], u["steady"]["ss_position_m"]
        sy, uy = s["steady"]["ss_yaw_rad"], u["steady"]["ss_yaw_rad"]
        good = sp <= 2 * up + 0.01 and sy <= 2 * uy + 0.01
        ok_all = ok_all and good
        parts.append(
            f"{exp}: steady pos {_f(sp)} m (unsat. {_f(up)}), yaw {_f(sy)} rad "
            f"(unsat. {_f(uy)}), an input at a limit in "
            f"{_f(100 * s['steady']['at_limit_fraction_run'], 1)} % of the samples "
            f"({_f(100 * s['steady']['at_limit_fraction'], 1)} % of the last 10 s)"
        )
    claims.append(_claim(text, None if any_missing and ok_all else ok_all, "; ".join(parts), rotor))
    return claims


def _tables_md(rows: list[dict], rotors: Sequence[str]) -> str:
    lines = ["# Tracking performance index E (Eq. 72), measured and paper", ""]
    for rotor in rotors:
        lines += [f"## Rotor model `{rotor}`", ""]
        for exp, table in (
            ("exp3", "Table 3 (sine forces, exp. 3)"),
            ("exp5", "Table 4 (sine moments, exp. 5)"),
        ):
            lines += [
                f"### {table}",
                "",
                "| | H-inf measured | H-inf paper | measured/paper | AFC measured | AFC paper "
                "| measured/paper |",
                "|---|---|---|---|---|---|---|",
            ]
            h, a = _get(rows, rotor, exp, "hinf"), _get(rows, rotor, exp, "afc_hinf")
            for key, label in (("E_position_m", "Position, m"), ("E_yaw_rad", "Yaw angle, rad")):
                pk = "paper_" + key
                cells = []
                for r in (h, a):
                    m, p = (r[key], r[pk]) if r else (None, None)
                    cells.append(f"{_f(m)} | {_f(p)} | {_f(_ratio(m, p), 2)}")
                lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
            lines.append("")
        lines += [
            "### All experiments",
            "",
            "| experiment | controller | limits (75) | status | E position m | E yaw rad "
            "| steady pos m (last 10 s) | steady yaw rad |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            if r["rotor"] != rotor:
                continue
            status = r["status"] if r["status"] == "ok" else f"diverged at {_f(r['time'], 2)} s"
            lines.append(
                f"| {r['experiment']} | {r['controller']} | {'yes' if r['saturated'] else 'no'} "
                f"| {status} | {_f(r['E_position_m'])} | {_f(r['E_yaw_rad'])} "
                f"| {_f(r['steady']['ss_position_m'])} | {_f(r['steady']['ss_yaw_rad'])} |"
            )
        lines.append("")
    return "\n".join(lines)


def _report_md(
    rows: list[dict],
    claims: list[dict],
    rotors: Sequence[str],
    tables_md: str,
    meta: dict[str, Any],
) -> str:
    lines = [
        "# Reproduction report: He & Han (2010), Sec. V",
        "",
        f"Generated by `{meta['command']}`, heliafc {meta['version']}, "
        f"git {meta['git_revision'] or 'unknown'}, {meta['runs']} runs.",
        "",
        "Scenarios: the shipped `exp1` ... `exp5` and `exp2-sat` ... `exp5-sat` "
        f"(docs/scenarios.md), duration {meta['duration']:g} s, dt 1 ms, controller sampled at "
        "1 kHz, accelerometer noise variance 0.0231 per axis per sample, seed 0.",
        "",
    ]
    if meta["duration"] < 100.0:
        lines += [
            f"**Quick run ({meta['duration']:g} s instead of 100 s):** the disturbances of "
            "Eq. (70)-(74) start at 20 s or later, so the numbers below are not comparable with "
            "the paper's and the claim checks are not meaningful.",
            "",
        ]
    lines += ["## Claims of the paper's text", "", "Rules:", ""]
    lines += [f"- {k}: {v}" for k, v in CLAIM_RULES.items()]
    lines += ["", "| rotor | claim | verdict | measured |", "|---|---|---|---|"]
    for c in claims:
        lines.append(f"| {c['rotor']} | {c['claim']} | **{c['verdict']}** | {c['measured']} |")
    lines += ["", tables_md.replace("# Tracking", "## Tracking", 1), "", "## Figures", ""]
    for rotor in rotors:
        figs = ", ".join(f"[{n}]({rotor}/{n}.png)" for n in _figure_names())
        lines.append(f"- `{rotor}`: {figs}")
    lines.append("")
    return "\n".join(lines)


def _figure_names() -> list[str]:
    names: list[str] = []
    for exp in EXPERIMENTS:
        names += list(exp.figures)
    names += [e.inputs_figure for e in EXPERIMENTS if e.inputs_figure]
    return sorted(names)


def _figures(results: dict[Job, tuple[Trace, dict]], rotor: str, out: Path) -> None:
    from heliafc.experiments.plots import inputs_figure, response_figure
    from heliafc.params import load_helicopter

    limits = load_helicopter("paper").limits

    def trace(scenario: str, ctrl: str) -> Trace | None:
        for job, (tr, _) in results.items():
            if job.rotor == rotor and job.scenario == scenario and job.controller == ctrl:
                return tr
        return None

    for exp in EXPERIMENTS:
        traces = [t for t in (trace(exp.key, "hinf"), trace(exp.key, "afc_hinf")) if t]
        for k, name in enumerate(exp.figures):
            fig_no = int(name[3:])
            magnified = k == 1
            title = f"Fig. {fig_no} ({rotor} rotor): {exp.title}"
            if magnified:
                title += ", magnified (t >= 10 s)"
            response_figure(
                traces, out / f"{name}.png", title=title, magnify_after=10.0 if magnified else None
            )
        if exp.inputs_figure:
            sat = trace(f"{exp.key}-sat", "afc_hinf")
            fig_no = int(exp.inputs_figure[3:])
            inputs_figure(
                [sat] if sat else [],
                out / f"{exp.inputs_figure}.png",
                limits=limits,
                title=f"Fig. {fig_no} ({rotor} rotor): AFC-enhanced H-inf inputs, "
                f"{exp.title.split(': ')[1]}, limits (75) dashed",
            )


def reproduce(
    out_dir: str | Path,
    rotors: Sequence[str] = ("bemt", "printed", "linear"),
    duration: float | None = None,
    workers: int = 2,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the paper's experiments for each rotor model and write tables, figures, report.

    Returns ``{"rows": [...], "claims": [...], "tables_md": str}``. All
    scenarios are validated before anything runs or is written.
    """
    jobs = jobs_for(rotors, duration)
    for job in jobs:  # validate everything first (raises ScenarioError)
        job_scenario(job)
    results = _run_all(jobs, workers, progress)
    rows = _rows(results)
    claims = [c for rotor in rotors for c in check_claims(rows, rotor)]
    out = Path(out_dir)
    dur = duration if duration is not None else job_scenario(jobs[0]).duration
    meta = {
        "command": "heliafc reproduce"
        + (f" --rotor {rotors[0]}" if len(rotors) == 1 else "")
        + (f" --duration {duration:g}" if duration is not None else ""),
        "version": package_version(),
        "git_revision": git_revision(),
        "runs": len(jobs),
        "duration": dur,
    }
    for rotor in rotors:
        _figures(results, rotor, out / rotor)
        for job, (trace, _) in results.items():
            if job.rotor == rotor and job.controller in ("hinf", "afc_hinf"):
                path = out / rotor / job.scenario / f"summary_{job.controller}.json"
                write_json(path, summary_entry(trace))
    tables_md = _tables_md(rows, rotors)
    write_text(out / "tables.md", tables_md)
    table_rows = [{k: v for k, v in r.items() if k != "summary"} for r in rows]
    write_json(
        out / "tables.json",
        {"meta": meta, "paper_reference": _paper_json(), "rows": table_rows, "claims": claims},
    )
    write_text(out / "report.md", _report_md(rows, claims, rotors, tables_md, meta))
    return {"rows": rows, "claims": claims, "tables_md": tables_md, "meta": meta}


def _paper_json() -> list[dict[str, Any]]:
    return [
        {"experiment": e, "controller": c, "E_position_m": p, "E_yaw_rad": y}
        for (e, c), (p, y) in PAPER_E.items()
    ]


def load_tables(path: str | Path) -> dict[str, Any]:
    """Read a ``tables.json`` written by :func:`reproduce`."""
    return dict(json.loads(Path(path).read_text()))
