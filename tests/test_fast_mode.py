"""The fast mode (docs/architecture.md, "The fast mode").

The polynomial trigonometry of :mod:`heliafc._trig` against the C library's (an independent
implementation), over the arguments the kernels meet and far beyond; the mode end to end in
subprocesses (it is fixed when heliafc is imported), as plain Python so that no compilation
is paid: the fast mode's runs differ from the default ones by rounding only, and its campaigns
are marked and kept apart from default-mode ones. The compiled fast mode's differences over a
10000-run campaign are measured by ``make montecarlo-record`` (docs/montecarlo.md).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from heliafc._trig import poly_atan2, poly_sin_cos
from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.store import new_manifest, prepare_dir
from heliafc.experiments.campaign.worker import check_mode

ULP1 = math.ulp(1.0)


def _ulps(approx: float, exact: float) -> float:
    return abs(approx - exact) / math.ulp(abs(exact)) if exact != 0.0 else abs(approx) / ULP1


def test_sin_cos_against_the_c_library() -> None:
    """Within half an epsilon absolute on [-2 pi, 2 pi] (the angles of the kernels), and
    within one epsilon absolute up to 1e5 rad (references and disturbances at large times)."""
    rng = np.random.default_rng(11)
    near = np.concatenate([np.linspace(-2 * math.pi, 2 * math.pi, 20001), rng.normal(0, 1, 5000)])
    far = rng.uniform(-1e5, 1e5, 20000)
    for xs, bound in ((near, 0.5 * ULP1), (far, ULP1)):
        for x in xs:
            s, c = poly_sin_cos(float(x))
            assert abs(s - math.sin(x)) <= bound, x
            assert abs(c - math.cos(x)) <= bound, x


def test_sin_near_zero_is_relative() -> None:
    """Small arguments keep their relative accuracy (no absolute floor)."""
    for x in np.geomspace(1e-300, 1e-2, 400):
        for v in (x, -x):
            assert _ulps(poly_sin_cos(float(v))[0], math.sin(v)) <= 1.0


def test_quadrant_boundaries() -> None:
    """At multiples of pi/2 (where the quadrant changes) sin and cos are exact to rounding."""
    for k in range(-8, 9):
        x = k * math.pi / 2
        for v in (x, math.nextafter(x, math.inf), math.nextafter(x, -math.inf)):
            s, c = poly_sin_cos(v)
            assert abs(s - math.sin(v)) <= 0.5 * ULP1 and abs(c - math.cos(v)) <= 0.5 * ULP1


def test_atan2_against_the_c_library() -> None:
    """Within 2 units in the last place over every octant, and exact on the axes."""
    rng = np.random.default_rng(12)
    pts = rng.normal(size=(40000, 2)) * np.exp(rng.uniform(-20, 20, size=(40000, 1)))
    worst = max(_ulps(poly_atan2(float(y), float(x)), math.atan2(y, x)) for y, x in pts)
    assert worst <= 2.0
    for y, x in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0), (-2.0, -2.0)]:
        assert poly_atan2(y, x) == pytest.approx(math.atan2(y, x), abs=ULP1)
    assert poly_atan2(0.0, 0.0) == 0.0


def test_tan_and_asin_against_the_c_library() -> None:
    """tan (sin / cos of one reduction) within 3 units in the last place over the pitch
    range of the kernels (|theta| < 85 deg) and beyond; asin (by atan2) within 3."""
    from heliafc._trig import _fast_asin, _fast_tan

    for v in np.linspace(-1.5, 1.5, 30001):
        assert _ulps(_fast_tan(float(v)), math.tan(v)) <= 3.0, v
    for v in np.linspace(-1.0, 1.0, 30001):
        assert _ulps(_fast_asin(float(v)), math.asin(v)) <= 3.0, v


_RUN = """
import json, math, sys
import numpy as np
from heliafc import _trig
from heliafc._jit import FAST
from heliafc.params import load_helicopter
from heliafc.sim import SimConfig, simulate
cfg = SimConfig(controller=sys.argv[2], duration=0.3, accel_noise_variance=0.0231, seed=3,
                initial_position=(1.0, 1.0, 1.0), initial_yaw=0.1)
r = simulate(load_helicopter("paper"), cfg)
np.savez(sys.argv[1], state=r.state, inputs=r.inputs)
print(json.dumps({"fast": FAST, "poly": _trig.sin is not math.sin, "status": r.status.value}))
"""


def _python(args: list[str], fast: str, tmp: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, HELIAFC_FAST=fast, NUMBA_DISABLE_JIT="1")
    return subprocess.run(
        [sys.executable, *args], env=env, cwd=tmp, capture_output=True, text=True, timeout=600
    )


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["afc_hinf", "indi"])
def test_fast_mode_differs_from_the_default_by_rounding(tmp_path: Path, controller: str) -> None:
    runs = {}
    for fast in ("0", "1"):
        path = tmp_path / f"{fast}.npz"
        done = _python(["-c", _RUN, str(path), controller], fast, tmp_path)
        assert done.returncode == 0, done.stderr
        info = json.loads(done.stdout.splitlines()[-1])
        assert info["fast"] == (fast == "1") and info["poly"] == (fast == "1")
        assert info["status"] == "ok"
        runs[fast] = np.load(path)
    for key in ("state", "inputs"):
        a, b = runs["0"][key], runs["1"][key]
        assert not np.array_equal(a, b), key  # the mode is on
        assert np.max(np.abs(a - b) / np.maximum(np.abs(a), 1.0)) < 1e-10, key


def _tiny_scenario(tmp: Path) -> Path:
    text = Path(__file__).parents[1].joinpath("src/heliafc/data/scenarios/exp1.toml").read_text()
    path = tmp / "tiny.toml"
    path.write_text(text.replace("duration = 100.0", "duration = 0.05"))
    return path


@pytest.mark.slow
def test_fast_flag_marks_the_campaign_and_resume_keeps_the_mode(tmp_path: Path) -> None:
    """``--fast`` restarts the command in the fast mode; the campaign's manifest says so and
    resuming it in the default mode is refused in one line; a comparison's document says so."""
    scen, out = _tiny_scenario(tmp_path), tmp_path / "camp"
    base = ["-m", "heliafc.cli", "montecarlo", str(scen), "--runs", "2", "--out", str(out)]
    base += ["--executor", "serial", "--no-progress"]
    done = _python([*base, "--fast"], "0", tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "campaign.json").read_text())["fast_mode"] is True
    again = _python([*base, "--resume"], "0", tmp_path)
    assert again.returncode == 2
    assert again.stderr.count("\n") == 1 and "fast_mode: true there, null here" in again.stderr
    cmp_out = tmp_path / "cmp"
    cmp = ["-m", "heliafc.cli", "compare", str(scen), "--controllers", "hinf", "--seeds", "1"]
    done = _python([*cmp, "--out", str(cmp_out), "--no-progress", "--fast"], "0", tmp_path)
    assert done.returncode == 0, done.stderr
    doc = json.loads((cmp_out / "compare.json").read_text())
    assert doc["fast_mode"] is True and doc["command"].endswith(f"--fast --out {cmp_out}")


def test_fast_flag_in_a_default_process_is_a_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from heliafc.cli.main import main

    code = main(["montecarlo", "exp1", "--runs", "1", "--out", "unused", "--fast"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "HELIAFC_FAST=1" in err


def test_a_bad_mode_variable_is_one_line(tmp_path: Path) -> None:
    done = _python(["-m", "heliafc.cli", "run", "exp1"], "yes", tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip() == (
        "heliafc: error: environment variable HELIAFC_FAST='yes': allowed are 0 and 1"
    )


def test_a_default_campaign_is_not_resumed_in_the_fast_mode(tmp_path: Path) -> None:
    identity = {"scenario": "s", "fingerprint": "f", "controllers": ["hinf"], "seed": 0, "vary": []}
    prepare_dir(tmp_path, new_manifest(identity, 4, 0), False, 0)
    fast = new_manifest({**identity, "fast_mode": True}, 4, 0)
    with pytest.raises(CampaignError, match="fast_mode: null there, true here"):
        prepare_dir(tmp_path, fast, True, 0)


def test_a_worker_of_the_other_mode_refuses_its_runs() -> None:
    from types import SimpleNamespace

    with pytest.raises(CampaignError, match="start the workers with HELIAFC_FAST=1"):
        check_mode(SimpleNamespace(fast_mode=True))  # type: ignore[arg-type]
    check_mode(SimpleNamespace(fast_mode=False))  # type: ignore[arg-type]


def _write_runs(out: Path, values: dict[int, tuple[str, float, float]]) -> None:
    runs = out / "runs"
    runs.mkdir(parents=True)
    for i, (status, e_pos, e_yaw) in values.items():
        entry = {"status": status, "metrics": {"E_position_m": e_pos, "E_yaw_rad": e_yaw}}
        (runs / f"run_{i:06d}.json").write_text(
            json.dumps({"run": i, "controllers": {"hinf": entry}})
        )


def test_mode_differences_of_two_campaigns(tmp_path: Path) -> None:
    from heliafc.experiments.campaign.record import mode_differences

    _write_runs(tmp_path / "a", {0: ("ok", 1.0, 0.5), 1: ("ok", 2.0, 0.25), 2: ("ok", 3.0, 1.0)})
    _write_runs(
        tmp_path / "b",
        {0: ("ok", 1.0, 0.5), 1: ("ok", 2.0 * (1 + 3e-15), 0.25), 2: ("diverged", 3.0, 1.5)},
    )
    d = mode_differences(tmp_path / "a", tmp_path / "b", 3)
    assert d["entries"] == 3 and d["status_differ"] == 1
    assert d["max_rel_E_position_m"] == pytest.approx(3e-15, rel=1e-3)
    assert d["max_rel_E_yaw_rad"] == pytest.approx(0.5) and d["max_rel_any"] == pytest.approx(0.5)
    assert d["identical"] == pytest.approx(4 / 6)
