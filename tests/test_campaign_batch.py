"""Campaigns on batches: a unit of work runs as one batch call per controller, and its
records equal those of the runs executed one by one.

The batch stand-in (tests/campaign_fakes.py ``FakeBatch``) runs ``FakeSim`` on each
run of the batch, so a batched campaign must give exactly the table of the per-run
campaign with ``FakeSim``; what differs is the path through the worker (grouping,
fallback, markers, crash isolation). One test runs the real ``simulate_batch``.
"""

from __future__ import annotations

import csv
import functools
from pathlib import Path
from typing import Any

import pytest

from campaign_fakes import FakeBatch, FakeSim
from heliafc.experiments.campaign import CampaignError, VarySpec, run_campaign, run_seed
from heliafc.experiments.campaign.runner import BATCH_CHUNK, default_chunk_size
from heliafc.experiments.campaign.worker import Plan, run_batched, run_chunk, run_one
from heliafc.experiments.scenario import load_scenario
from heliafc.params import load_helicopter
from heliafc.sim import simulate
from heliafc.sim.batch import LANES

RUNS = 12


@pytest.fixture(scope="module")
def scenario() -> Any:
    return load_scenario("exp1")


def _csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _campaign(scenario: Any, out: Path, **kw: Any) -> Any:
    kw.setdefault("progress", False)
    kw.setdefault("vary", ["mass=10%", "Ixx=20%"])
    kw.setdefault("seed", 7)
    kw.setdefault("trace_runs", 5)
    if "run_fn" not in kw:
        kw.setdefault("batch_fn", FakeBatch())
    return run_campaign(scenario, kw.pop("runs", RUNS), out, **kw)


@pytest.fixture(scope="module")
def per_run(scenario: Any, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The campaign with ``FakeSim`` one run at a time: the reference table."""
    out = tmp_path_factory.mktemp("per_run") / "camp"
    _campaign(scenario, out, run_fn=FakeSim(), executor="serial")
    return out


def _plan(vary: tuple[VarySpec, ...], trace_runs: int) -> Plan:
    heli = load_helicopter("paper")
    scen = load_scenario("exp1")
    configs = tuple((c, scen.sim_config(c)) for c in scen.controllers)
    return Plan(heli, configs, vary, (("m", heli.body.m),), 7, trace_runs, 21)


def test_batched_records_equal_per_run_records_and_group_by_recording() -> None:
    # a range over 100 % draws negative masses for some runs: invalid draws
    plan = _plan((VarySpec("m", 1.5),), trace_runs=2)
    fake = FakeBatch()
    ids = list(range(10))
    batched = run_batched(plan, ids, fake)
    alone = [run_one(plan, i, FakeSim()) for i in ids]
    assert batched == alone
    invalid = [r["run"] for r in alone if r["controllers"]["hinf"]["status"] == "failed"]
    assert (
        invalid and "parameter draw invalid" in alone[invalid[0]]["controllers"]["hinf"]["reason"]
    )
    assert "trace" in batched[0] and "trace" not in batched[5]
    # eight runs at a time, through every controller: one batch of the traced runs, one of
    # the others; invalid draws left out
    sizes = []
    for lo in range(0, len(ids), LANES):
        valid = [i for i in ids[lo : lo + LANES] if i not in invalid]
        part = [
            s for s in (len([i for i in valid if i < 2]), len([i for i in valid if i >= 2])) if s
        ]
        sizes += part * len(plan.configs)
    assert fake.sizes == sizes and len(ids) > LANES


def test_batched_campaign_gives_the_per_run_table(
    per_run: Path, scenario: Any, tmp_path: Path
) -> None:
    cs = _campaign(scenario, tmp_path / "b", workers=2, chunk_size=5)
    assert cs.files["csv"].read_bytes() == (per_run / "runs.csv").read_bytes()
    assert (cs.out_dir / "envelope.npz").read_bytes() == (per_run / "envelope.npz").read_bytes()
    serial = _campaign(scenario, tmp_path / "s", executor="serial")
    assert serial.files["csv"].read_bytes() == (per_run / "runs.csv").read_bytes()


def test_a_failing_batch_falls_back_to_its_runs_alone(
    per_run: Path, scenario: Any, tmp_path: Path
) -> None:
    bad = run_seed(7, 4)
    cs = _campaign(
        scenario, tmp_path / "c", workers=2, chunk_size=6, batch_fn=FakeBatch(fail=frozenset({bad}))
    )
    rows, ref = _csv(cs.files["csv"]), _csv(per_run / "runs.csv")
    for i, (row, want) in enumerate(zip(rows, ref, strict=True)):
        if i == 4:
            assert row["hinf.status"] == row["afc_hinf.status"] == "failed"
            assert row["hinf.reason"] == f"RuntimeError: batch kernel failed on seed {bad}"
            assert row["m"] == want["m"]
        else:  # its chunk-mates ran alone and got their own results
            assert row == want, i


def test_a_crash_inside_a_batch_costs_only_the_crashing_run(
    per_run: Path, scenario: Any, tmp_path: Path
) -> None:
    flags = tmp_path / "flags"
    flags.mkdir()
    sim = FakeSim(
        crash=frozenset({run_seed(7, 3)}),
        crash_once=frozenset({run_seed(7, 8)}),
        flag_dir=str(flags),
    )
    cs = _campaign(scenario, tmp_path / "c", workers=2, chunk_size=4, batch_fn=FakeBatch(sim))
    rows, ref = _csv(cs.files["csv"]), _csv(per_run / "runs.csv")
    for i, (row, want) in enumerate(zip(rows, ref, strict=True)):
        if i == 3:
            assert row["hinf.status"] == "failed" and "died" in row["hinf.reason"]
        else:  # the chunk-mates of runs 3 and 8 were in flight, retried alone
            assert row == want, i


def test_every_run_of_a_chunk_is_marked_in_flight_while_its_batch_runs(
    scenario: Any, tmp_path: Path
) -> None:
    runs_dir = tmp_path / "runs"
    runs_dir.mkdir()
    (tmp_path / ".inflight").mkdir()
    seen: list[list[str]] = []

    def spy(helicopters: Any, configs: Any) -> Any:
        seen.append(sorted(p.name for p in (tmp_path / ".inflight").iterdir()))
        return FakeBatch()(helicopters, configs)

    plan = _plan((), trace_runs=0)
    records = run_chunk(plan, [3, 4, 5], None, str(runs_dir), spy)
    assert seen == [["3", "4", "5"]] * len(plan.configs)
    assert [r["run"] for r in records] == [3, 4, 5]
    assert sorted(p.name for p in runs_dir.iterdir()) == [f"run_{i:06d}.json" for i in (3, 4, 5)]
    assert not list((tmp_path / ".inflight").iterdir())


def test_default_chunk_size_fills_batches_and_keeps_workers_busy() -> None:
    assert default_chunk_size(10000, 2, batched=True) == BATCH_CHUNK
    assert default_chunk_size(10000, 2, batched=False) == 8
    for todo in (1, 3, 20, 100, 300):
        size = default_chunk_size(todo, 2, batched=True)
        chunks = -(-todo // size)
        assert 1 <= size <= BATCH_CHUNK and chunks >= min(todo, 4)


def test_run_fn_and_batch_fn_together_are_refused(scenario: Any, tmp_path: Path) -> None:
    with pytest.raises(CampaignError, match="not both"):
        _campaign(scenario, tmp_path / "c", run_fn=FakeSim(), batch_fn=FakeBatch())
    assert not (tmp_path / "c").exists()


def test_real_simulate_batch_gives_the_table_of_simulate(scenario: Any, tmp_path: Path) -> None:
    short = scenario.replace(duration=1.0)
    kw: dict[str, Any] = {"vary": ["mass=10%"], "seed": 1, "trace_runs": 2, "executor": "serial"}
    design = short.load_design() or short.load_helicopter()
    one = functools.partial(simulate, design=design)
    a = run_campaign(short, 5, tmp_path / "batch", progress=False, figures=False, **kw)
    b = run_campaign(short, 5, tmp_path / "one", progress=False, figures=False, run_fn=one, **kw)
    assert a.files["csv"].read_bytes() == b.files["csv"].read_bytes()
    assert (tmp_path / "batch" / "envelope.npz").read_bytes() == (
        tmp_path / "one" / "envelope.npz"
    ).read_bytes()


def test_run_files_written_by_threads_keep_the_umask(tmp_path: Path) -> None:
    """The records of a batched chunk are written by several threads at once; each file
    gets the permissions of the umask, and the process keeps its umask."""
    import os

    old = os.umask(0o027)
    try:
        runs_dir = tmp_path / "runs"
        runs_dir.mkdir()
        (tmp_path / ".inflight").mkdir()
        plan = _plan((), trace_runs=0)
        for _ in range(3):
            run_chunk(plan, list(range(40)), None, str(runs_dir), FakeBatch())
        modes = {p.stat().st_mode & 0o777 for p in runs_dir.iterdir()}
        assert modes == {0o640} and len(list(runs_dir.iterdir())) == 40
        assert os.umask(0o027) == 0o027
    finally:
        os.umask(old)


def test_umask_read_by_many_threads_at_once_is_never_zero() -> None:
    """Reading the umask sets it to 0 for a moment; threads that write files at once must
    not see that 0 (their files would be world-writable) nor leave it behind. Tiny
    switch intervals make the threads interleave between the two ``os.umask`` calls."""
    import os
    import sys
    from concurrent.futures import ThreadPoolExecutor

    from heliafc.support.files import umask

    old_mask, old_switch = os.umask(0o027), sys.getswitchinterval()
    seen: set[int] = set()

    def read(_: int) -> None:
        for _ in range(2000):
            seen.add(umask())

    try:
        sys.setswitchinterval(1e-6)
        with ThreadPoolExecutor(8) as pool:
            list(pool.map(read, range(8)))
        assert seen == {0o027}
        assert os.umask(0o027) == 0o027
    finally:
        sys.setswitchinterval(old_switch)
        os.umask(old_mask)
