"""A campaign killed by SIGTERM or SIGKILL keeps every finished run, and --resume then
gives the table of an uninterrupted campaign, byte for byte.

The campaign runs in a subprocess (``heliafc montecarlo`` with a slow fake run
function from tests/campaign_fakes.py, on 2 worker processes) in its own
process group, so that SIGKILL can hit the parent and its workers at once. Each
test runs twice: runs one at a time (a run function) and runs in batches (a batch
function, the default path of a real campaign); both give the same table.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from heliafc.experiments.campaign import load_records

RUNS = 40
TESTS = Path(__file__).resolve().parent
DRIVER = """
import argparse, sys
sys.path.insert(0, {tests!r})
from campaign_fakes import SlowBatch, SlowSim
from heliafc.experiments.campaign import add_montecarlo_arguments, main_montecarlo

if __name__ == "__main__":
    parser = add_montecarlo_arguments(argparse.ArgumentParser(prog="heliafc montecarlo"))
    sys.exit(main_montecarlo(parser.parse_args(sys.argv[1:]), {fake}))
"""
FAKES = {"per_run": "run_fn=SlowSim(0.03)", "batched": "batch_fn=SlowBatch(0.03)"}


@pytest.fixture(scope="module", params=sorted(FAKES))
def driver(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("driver") / "drive.py"
    path.write_text(DRIVER.format(tests=str(TESTS), fake=FAKES[request.param]))
    return path


def _argv(driver: Path, out: Path, *extra: str) -> list[str]:
    return [
        sys.executable,
        str(driver),
        "exp1",
        "--runs",
        str(RUNS),
        "--out",
        str(out),
        "--vary",
        "mass=10%",
        "--seed",
        "3",
        "--no-progress",
        *extra,
    ]


@pytest.fixture(scope="module")
def uninterrupted(driver: Path, tmp_path_factory: pytest.TempPathFactory) -> bytes:
    out = tmp_path_factory.mktemp("whole") / "camp"
    done = subprocess.run(
        _argv(driver, out, "--executor", "serial"), capture_output=True, timeout=120
    )
    assert done.returncode == 0, done.stderr.decode()
    return (out / "runs.csv").read_bytes()


def _start_and_wait_for_runs(driver: Path, out: Path, n: int) -> subprocess.Popen[bytes]:
    proc = subprocess.Popen(
        _argv(driver, out, "--workers", "2"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.monotonic() + 90.0
    while len(list((out / "runs").glob("run_*.json"))) < n:
        assert proc.poll() is None, proc.communicate()[1].decode()
        assert time.monotonic() < deadline, "no runs finished in time"
        time.sleep(0.05)
    return proc


def _group_gone(pgid: int, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def _resume(driver: Path, out: Path) -> subprocess.CompletedProcess[bytes]:
    done = subprocess.run(
        _argv(driver, out, "--workers", "2", "--resume"), capture_output=True, timeout=120
    )
    assert done.returncode == 0, done.stderr.decode()
    return done


def test_sigterm_stops_workers_keeps_runs_and_resume_gives_the_same_table(
    driver: Path, uninterrupted: bytes, tmp_path: Path
) -> None:
    out = tmp_path / "camp"
    proc = _start_and_wait_for_runs(driver, out, 4)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()
    text = err.decode()
    assert "Traceback" not in text
    assert "interrupted;" in text.splitlines()[-1] and "--resume" in text
    assert _group_gone(proc.pid), "worker processes outlived the campaign"
    kept = load_records(out)
    assert 4 <= len(kept) < RUNS
    assert f"{len(kept)} of {RUNS} runs are saved" in text
    assert not list((out / "runs").glob(".*.tmp")) and not (out / "runs.csv").exists()
    done = _resume(driver, out)
    assert f"{RUNS} runs ({RUNS - len(kept)} new)" in done.stdout.decode()
    assert (out / "runs.csv").read_bytes() == uninterrupted


def test_sigkill_of_parent_and_workers_loses_no_finished_run(
    driver: Path, uninterrupted: bytes, tmp_path: Path
) -> None:
    out = tmp_path / "camp"
    proc = _start_and_wait_for_runs(driver, out, 6)
    os.killpg(proc.pid, signal.SIGKILL)  # parent and workers at once, mid-write or not
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert _group_gone(proc.pid)
    files = list((out / "runs").glob("run_*.json"))
    for path in files:  # complete or absent: every run file that exists parses
        json.loads(path.read_text())
    assert len(load_records(out)) == len(files) >= 6
    _resume(driver, out)
    assert not list((out / "runs").glob(".*.tmp"))
    assert (out / "runs.csv").read_bytes() == uninterrupted
