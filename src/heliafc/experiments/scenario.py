"""Scenario files: the public TOML format of a closed-loop experiment.

A scenario fixes everything of a run except the controller: duration, step,
controller sample rate, plant and rotor model, helicopter, initial state,
set-point, noise, saturation, the controllers to compare and the disturbances
(Eq. 70-74). The schema is documented field by field in ``docs/scenarios.md``;
the paper's scenarios (Table 2) ship in ``heliafc/data/scenarios``.

Every problem with a file raises :class:`ScenarioError`, whose message is one
line: ``"<file>: field '<dotted.field>': <what is allowed>, got <what was given>"``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from heliafc.model.disturbance import (
    FRAMES,
    KINDS,
    MAX_GUST_SAMPLES,
    DisturbanceSpec,
    gust_step,
)
from heliafc.params import Helicopter, ParameterError, load_helicopter, read_toml
from heliafc.sim.config import CONTROLLERS, PLANTS, ROTORS, SimConfig
from heliafc.sim.kernel import POSITION_LIMIT
from heliafc.sim.reference import AXES, ReferenceSine
from heliafc.sim.simulate import MAX_RECORDED_ROWS, MAX_STEPS

__all__ = [
    "GAINS",
    "Scenario",
    "ScenarioError",
    "list_scenarios",
    "load_scenario",
    "parse_scenario",
    "scenario_path",
]

GAINS = ("paper", "synthesized")
#: Relative tolerance for "dt divides the duration / control period into whole steps".
STEP_RTOL = 1e-9
#: The step the duration is blamed on when a run has too many steps (the default dt).
_DEFAULT_DT = 0.001


class ScenarioError(ValueError):
    """A scenario file is invalid; ``str(exc)`` is one line naming file and field."""


# ---------------------------------------------------------------------------
# The scenario object


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario. Units: s, Hz, m, rad, N, N m.

    ``control_rate`` is ``None`` for a continuous controller. ``helicopter`` is
    ``"paper"`` or an absolute path to a parameter TOML file. ``source`` is the
    file the scenario came from (for messages and the manifest).
    """

    name: str = "scenario"
    duration: float = 100.0
    seed: int = 0
    dt: float = 0.001
    control_rate: float | None = 1000.0
    record_every: int = 1
    plant: str = "full"
    rotor: str = "bemt"
    helicopter: str = "paper"
    initial_position: tuple[float, float, float] = (1.0, 1.0, 1.0)
    initial_yaw: float = 0.1
    reference_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    reference_yaw: float = 0.0
    reference_sines: tuple[ReferenceSine, ...] = ()
    accel_noise_variance: float = 0.0231
    accel_noise_rate: float | None = None
    saturate: bool = False
    controllers: tuple[str, ...] = ("hinf", "afc_hinf")
    gains: str = "paper"
    afc_cutoffs: tuple[float, float, float] = (5.0, 10.0, 10.0)
    disturbances: tuple[DisturbanceSpec, ...] = ()
    source: str = "<scenario>"

    def sim_config(self, controller: str) -> SimConfig:
        """The :class:`~heliafc.sim.config.SimConfig` of one controller on this scenario."""
        if controller not in CONTROLLERS:
            raise ScenarioError(
                f"{self.source}: field 'controllers.names': allowed {_names(CONTROLLERS)}, "
                f"got {controller!r}"
            )
        return SimConfig(
            controller=controller,
            plant=self.plant,
            rotor=self.rotor,
            duration=self.duration,
            dt=self.dt,
            control_rate=self.control_rate,
            initial_position=self.initial_position,
            initial_yaw=self.initial_yaw,
            reference_position=self.reference_position,
            reference_yaw=self.reference_yaw,
            reference_sines=self.reference_sines,
            disturbances=self.disturbances,
            accel_noise_variance=self.accel_noise_variance,
            accel_noise_rate=self.accel_noise_rate,
            seed=self.seed,
            saturate=self.saturate,
            gains=self.gains,
            afc_cutoffs=self.afc_cutoffs,
            record_every=self.record_every,
        )

    def load_helicopter(self) -> Helicopter:
        """The helicopter of ``[model] helicopter`` (already checked at load time)."""
        try:
            return load_helicopter(self.helicopter)
        except ParameterError as exc:
            raise ScenarioError(f"{self.source}: field 'model.helicopter': {exc}") from None

    def replace(self, **changes: Any) -> Scenario:
        """A copy with fields changed, validated again like a file would be.

        Used for quick runs (``duration=5.0``), other seeds and rotor models.
        """
        new = dataclasses.replace(self, **changes)
        return parse_scenario(new.to_dict(), self.source, base_dir=None)

    def to_dict(self) -> dict[str, Any]:
        """The scenario as a TOML-shaped dict (what the manifest records).

        ``parse_scenario(s.to_dict(), ...)`` gives back ``s``. Infinite ``end``
        times are left out (TOML has ``inf`` but JSON does not).
        """
        dist: list[dict[str, Any]] = []
        for d in self.disturbances:
            entry: dict[str, Any] = {
                "type": d.kind,
                "start": d.start,
                "amplitude": list(d.amplitude),
            }
            if d.kind.endswith("sine"):
                entry["omega"] = d.omega
                entry["phase"] = d.phase
            if d.kind.endswith("gust"):
                entry["tau"] = d.tau
            if math.isfinite(d.end):
                entry["end"] = d.end
            if d.kind.startswith("force"):
                entry["frame"] = d.frame
            dist.append(entry)
        return {
            "name": self.name,
            "duration": self.duration,
            "seed": self.seed,
            "simulation": {
                "dt": self.dt,
                "control_rate": "continuous" if self.control_rate is None else self.control_rate,
                "record_every": self.record_every,
            },
            "model": {"plant": self.plant, "rotor": self.rotor, "helicopter": self.helicopter},
            "initial": {"position": list(self.initial_position), "yaw": self.initial_yaw},
            "reference": {
                "position": list(self.reference_position),
                "yaw": self.reference_yaw,
                **(
                    {"sines": [dataclasses.asdict(r) for r in self.reference_sines]}
                    if self.reference_sines
                    else {}
                ),
            },
            "sensors": {
                "accel_noise_variance": self.accel_noise_variance,
                **(
                    {}
                    if self.accel_noise_rate is None
                    else {"accel_noise_rate": self.accel_noise_rate}
                ),
            },
            "actuators": {"saturate": self.saturate},
            "controllers": {
                "names": list(self.controllers),
                "gains": self.gains,
                "afc_cutoffs": list(self.afc_cutoffs),
            },
            "disturbances": dist,
        }


# ---------------------------------------------------------------------------
# Loading


def _scenario_dir() -> Any:
    return resources.files("heliafc").joinpath("data/scenarios")


def list_scenarios() -> list[str]:
    """Short names of the shipped scenarios (``exp1`` ... ``exp5``, ``exp2-sat`` ...)."""
    names = [p.name[:-5] for p in _scenario_dir().iterdir() if p.name.endswith(".toml")]
    return sorted(names)


def scenario_path(name: str) -> Path:
    """Path of a shipped scenario by short name."""
    return Path(str(_scenario_dir().joinpath(f"{name}.toml")))


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a TOML file, or a shipped one by short name (``"exp3"``).

    Raises
    ------
    ScenarioError
        One line naming the file, the field and what is allowed.
    """
    text_source = str(source)
    path = Path(source)
    if not path.exists() and "/" not in text_source and not text_source.endswith(".toml"):
        if text_source in list_scenarios():
            path = scenario_path(text_source)
        else:
            raise ScenarioError(
                f"{text_source}: no such file, and not a shipped scenario "
                f"(shipped: {', '.join(list_scenarios())})"
            )
    src = str(path)
    data = read_toml(path, src, ScenarioError)
    return parse_scenario(data, src, base_dir=path.parent)


# ---------------------------------------------------------------------------
# Validation

_TOP = {
    "name",
    "duration",
    "seed",
    "simulation",
    "model",
    "initial",
    "reference",
    "sensors",
    "actuators",
    "controllers",
    "disturbances",
}
_TABLES: dict[str, set[str]] = {
    "simulation": {"dt", "control_rate", "record_every"},
    "model": {"plant", "rotor", "helicopter"},
    "initial": {"position", "yaw"},
    "reference": {"position", "yaw", "sines"},
    "sensors": {"accel_noise_variance", "accel_noise_rate"},
    "actuators": {"saturate"},
    "controllers": {"names", "gains", "afc_cutoffs"},
}
_DIST_KEYS = {"type", "start", "end", "amplitude", "omega", "phase", "frame", "tau"}


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _count(n: int) -> str:
    """A large count the short way: 100000000 -> "1e8"."""
    return f"{n:.0e}".replace("e+0", "e").replace("e+", "e")


def _names(options: tuple[str, ...] | list[str] | set[str]) -> str:
    return " | ".join(f'"{o}"' for o in options)


def _fmt(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "[" + ", ".join(_fmt(v) for v in value) + "]" if len(value) <= 6 else "an array"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


class _Checker:
    def __init__(self, src: str) -> None:
        self.src = src

    def fail(self, key: str, message: str) -> ScenarioError:
        return ScenarioError(f"{self.src}: field '{key}': {message}")

    def table(self, data: dict[str, Any], key: str) -> dict[str, Any]:
        value = data.get(key, {})
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table [{key}], got {_fmt(value)}")
        unknown = sorted(set(value) - _TABLES[key])
        if unknown:
            raise self.fail(
                f"{key}.{unknown[0]}",
                f"unknown key (allowed in [{key}]: {', '.join(sorted(_TABLES[key]))})",
            )
        return value

    def number(
        self,
        table: dict[str, Any],
        name: str,
        key: str,
        default: float | None,
        *,
        positive: bool = False,
        nonnegative: bool = False,
    ) -> float:
        if name not in table:
            if default is None:
                raise self.fail(key, "is required")
            return default
        value = table[name]
        return self._num(value, key, positive=positive, nonnegative=nonnegative)

    def _num(
        self, value: Any, key: str, *, positive: bool = False, nonnegative: bool = False
    ) -> float:
        what = "a number > 0" if positive else "a number >= 0" if nonnegative else "a number"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"must be {what}, got {_fmt(value)}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(key, f"must be a finite number, got {x}")
        if positive and x <= 0.0:
            raise self.fail(key, f"must be {what}, got {_fmt(value)}")
        if nonnegative and x < 0.0:
            raise self.fail(key, f"must be {what}, got {_fmt(value)}")
        return x

    def vector(
        self,
        table: dict[str, Any],
        name: str,
        key: str,
        default: tuple[float, float, float] | None,
        *,
        limit: float | None = None,
    ) -> tuple[float, float, float]:
        if name not in table:
            if default is None:
                raise self.fail(key, "is required (an array of 3 numbers)")
            return default
        value = table[name]
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array of 3 numbers, got {_fmt(value)}")
        if len(value) != 3:
            raise self.fail(key, f"must be an array of 3 numbers, got {len(value)} elements")
        x, y, z = (self._num(v, f"{key}[{i}]") for i, v in enumerate(value))
        if limit is not None:
            for i, v in enumerate((x, y, z)):
                if not abs(v) < limit:
                    raise self.fail(
                        f"{key}[{i}]",
                        f"must be within +-{limit:g} m (a run stops as diverged beyond "
                        f"|x|, |y| or |z| = {limit:g} m), got {v:g}",
                    )
        return (x, y, z)

    def choice(
        self, table: dict[str, Any], name: str, key: str, default: str, options: tuple[str, ...]
    ) -> str:
        value = table.get(name, default)
        if not isinstance(value, str) or value not in options:
            raise self.fail(key, f"allowed {_names(options)}, got {_fmt(value)}")
        return value

    def boolean(self, table: dict[str, Any], name: str, key: str, default: bool) -> bool:
        value = table.get(name, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"must be true or false, got {_fmt(value)}")
        return value

    def integer(
        self, table: dict[str, Any], name: str, key: str, default: int, *, minimum: int
    ) -> int:
        value = table.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"must be an integer >= {minimum}, got {_fmt(value)}")
        if value < minimum or value >= 2**63:
            raise self.fail(key, f"must be an integer >= {minimum} (and < 2^63), got {value}")
        return value


def _whole_steps(total: float, step: float) -> bool:
    """``total / step`` is a whole number >= 1, to the relative tolerance STEP_RTOL.

    False (never OverflowError) when the ratio overflows to inf.
    """
    n = total / step
    if not math.isfinite(n):
        return False
    return n >= 1.0 - STEP_RTOL and abs(n - round(n)) <= STEP_RTOL * max(1.0, n)


def _resolve(path: str, base_dir: Path | None) -> str:
    """Absolute form of a path from a scenario file: ``~`` expanded, a relative path
    taken against ``base_dir`` (the file's directory; ``None``: the current one)."""
    p = Path(path).expanduser()
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    return str(p.resolve())


def _check_steps(c: _Checker, duration: float, dt: float) -> None:
    """At most MAX_STEPS steps (the limit of :func:`heliafc.sim.simulate.steps`)."""
    n = duration / dt  # may be inf
    if not n <= MAX_STEPS:
        if duration > MAX_STEPS * _DEFAULT_DT:
            raise c.fail(
                "duration",
                f"must be at most {_count(MAX_STEPS)} steps of dt = {dt:g} s, i.e. <= "
                f"{MAX_STEPS * dt:g} s, got {duration:g} s",
            )
        raise c.fail(
            "simulation.dt",
            f"must be at least duration / {_count(MAX_STEPS)} = {duration / MAX_STEPS:g} s "
            f"(at most {_count(MAX_STEPS)} steps), got {dt:g} s",
        )


def _check_rows(c: _Checker, duration: float, dt: float, record_every: int) -> None:
    """At most MAX_RECORDED_ROWS recorded rows (the limit of ``steps()``); after
    :func:`_check_steps`, so ``duration / dt`` is finite."""
    if record_every > 0:
        n = round(duration / dt)
        rows = n // record_every + 1
        if rows > MAX_RECORDED_ROWS:
            least = n // MAX_RECORDED_ROWS + 1
            raise c.fail(
                "simulation.record_every",
                f"would record {rows} rows, more than {_count(MAX_RECORDED_ROWS)}: use "
                f"record_every >= {least}, or 0 to record none, got {record_every}",
            )


def parse_scenario(data: dict[str, Any], src: str, base_dir: Path | None = None) -> Scenario:
    """Validate TOML-shaped ``data`` and build a :class:`Scenario`.

    ``base_dir``: directory against which a relative ``model.helicopter`` path
    is resolved (the scenario file's directory); ``None``: current directory.
    """
    c = _Checker(src)
    if not isinstance(data, dict):
        raise ScenarioError(f"{src}: a scenario must be a TOML table")
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise c.fail(unknown[0], f"unknown key (allowed: {', '.join(sorted(_TOP))})")

    name = data.get("name", Path(src).stem)
    if not isinstance(name, str) or not name.strip():
        raise c.fail("name", f"must be a non-empty string, got {_fmt(name)}")
    duration = c.number(data, "duration", "duration", 100.0, positive=True)
    seed = c.integer(data, "seed", "seed", 0, minimum=0)

    sim = c.table(data, "simulation")
    dt = c.number(sim, "dt", "simulation.dt", 0.001, positive=True)
    _check_steps(c, duration, dt)
    rate_raw = sim.get("control_rate", 1000.0)
    control_rate: float | None
    if isinstance(rate_raw, str):
        if rate_raw != "continuous":
            raise c.fail(
                "simulation.control_rate",
                f'must be a rate in Hz (> 0, at most 1/dt) or "continuous", got {_fmt(rate_raw)}',
            )
        control_rate = None
    else:
        if isinstance(rate_raw, bool) or not isinstance(rate_raw, int | float):
            raise c.fail(
                "simulation.control_rate",
                f'must be a rate in Hz (> 0, at most 1/dt) or "continuous", got {_fmt(rate_raw)}',
            )
        control_rate = c._num(rate_raw, "simulation.control_rate", positive=True)
        if control_rate * dt > 1.0 + STEP_RTOL:
            raise c.fail(
                "simulation.control_rate",
                f"must be at most 1/dt = {1.0 / dt:g} Hz, got {control_rate:g}",
            )
        if not (1.0 / control_rate) / dt <= MAX_STEPS:
            raise c.fail(
                "simulation.control_rate",
                f"must be at least {1.0 / (MAX_STEPS * dt):g} Hz (a control period of at most "
                f"{_count(MAX_STEPS)} steps dt = {dt:g} s), got {control_rate:g}",
            )
        if not _whole_steps(1.0 / control_rate, dt):
            raise c.fail(
                "simulation.control_rate",
                f"the control period 1/rate = {1.0 / control_rate:g} s must be a whole number "
                f"of steps dt = {dt:g} s",
            )
    if not _whole_steps(duration, dt):
        raise c.fail(
            "simulation.dt",
            f"must divide duration = {duration:g} s into whole steps, got {dt:g} s",
        )
    record_every = c.integer(sim, "record_every", "simulation.record_every", 1, minimum=0)
    _check_rows(c, duration, dt, record_every)

    model = c.table(data, "model")
    plant = c.choice(model, "plant", "model.plant", "full", PLANTS)
    rotor = c.choice(model, "rotor", "model.rotor", "bemt", ROTORS)
    heli_raw = model.get("helicopter", "paper")
    if not isinstance(heli_raw, str) or not heli_raw:
        raise c.fail(
            "model.helicopter", f'must be "paper" or a path to a TOML file, got {_fmt(heli_raw)}'
        )
    helicopter = heli_raw if heli_raw == "paper" else _resolve(heli_raw, base_dir)
    try:
        load_helicopter(helicopter)
    except ParameterError as exc:
        raise c.fail("model.helicopter", _one_line(str(exc))) from None

    initial = c.table(data, "initial")
    initial_position = c.vector(
        initial, "position", "initial.position", (1.0, 1.0, 1.0), limit=POSITION_LIMIT
    )
    initial_yaw = c.number(initial, "yaw", "initial.yaw", 0.1)
    reference = c.table(data, "reference")
    reference_position = c.vector(
        reference, "position", "reference.position", (0.0, 0.0, 0.0), limit=POSITION_LIMIT
    )
    reference_yaw = c.number(reference, "yaw", "reference.yaw", 0.0)
    sines_raw = reference.get("sines", [])
    if not isinstance(sines_raw, list) or not all(isinstance(r, dict) for r in sines_raw):
        raise c.fail(
            "reference.sines",
            f"must be an array of tables ([[reference.sines]]), got {_fmt(sines_raw)}",
        )
    reference_sines = tuple(
        _reference_sine(c, r, f"reference.sines[{i}]") for i, r in enumerate(sines_raw)
    )
    for i, axis in enumerate(AXES[:3]):
        reach = abs(reference_position[i]) + sum(
            abs(r.amplitude) for r in reference_sines if r.axis == axis
        )
        if not reach < POSITION_LIMIT:
            raise c.fail(
                "reference.sines",
                f"the {axis} reference reaches {reach:g} m, beyond the {POSITION_LIMIT:g} m "
                "envelope in which a run counts as not diverged",
            )

    sensors = c.table(data, "sensors")
    noise = c.number(
        sensors, "accel_noise_variance", "sensors.accel_noise_variance", 0.0231, nonnegative=True
    )
    noise_rate = (
        c.number(sensors, "accel_noise_rate", "sensors.accel_noise_rate", None, positive=True)
        if "accel_noise_rate" in sensors
        else None
    )
    if noise_rate is not None:
        # the measurement rate as simulate() computes it: 1 / (dt * steps per sample)
        sps = 1 if control_rate is None else max(1, round(1.0 / (control_rate * dt)))
        meas_rate = 1.0 / (dt * sps)
        if noise_rate > meas_rate * (1.0 + STEP_RTOL):
            where = "1/dt (continuous controller)" if control_rate is None else "control_rate"
            raise c.fail(
                "sensors.accel_noise_rate",
                f"must be at most the measurement rate {where} = {meas_rate:g} Hz "
                f"(faster draws would never be seen), got {noise_rate:g}",
            )
    actuators = c.table(data, "actuators")
    saturate = c.boolean(actuators, "saturate", "actuators.saturate", False)

    ctrl = c.table(data, "controllers")
    names_raw = ctrl.get("names", ["hinf", "afc_hinf"])
    if not isinstance(names_raw, list) or not names_raw:
        raise c.fail(
            "controllers.names",
            f"must be a non-empty array of {_names(CONTROLLERS)}, got {_fmt(names_raw)}",
        )
    for i, n in enumerate(names_raw):
        if not isinstance(n, str) or n not in CONTROLLERS:
            raise c.fail(f"controllers.names[{i}]", f"allowed {_names(CONTROLLERS)}, got {_fmt(n)}")
    if len(set(names_raw)) != len(names_raw):
        raise c.fail("controllers.names", f"must not repeat a controller, got {_fmt(names_raw)}")
    gains = ctrl.get("gains", "paper")
    if (
        not isinstance(gains, str)
        or not gains
        or (gains not in GAINS and Path(gains).suffix not in (".json", ".npz"))
    ):
        raise c.fail(
            "controllers.gains",
            f"allowed {_names(GAINS)} or a path to a gains file (.json/.npz), got {_fmt(gains)}",
        )
    if gains not in GAINS:
        gains = _resolve(gains, base_dir)
        from heliafc.control.gains import GainFileError, load_gains

        try:
            load_gains(gains)
        except GainFileError as exc:
            raise c.fail("controllers.gains", _one_line(str(exc))) from None

    afc_cutoffs = c.vector(ctrl, "afc_cutoffs", "controllers.afc_cutoffs", (5.0, 10.0, 10.0))
    for i, v in enumerate(afc_cutoffs):
        if not v > 0.0:
            raise c.fail(f"controllers.afc_cutoffs[{i}]", f"must be > 0 rad/s, got {v:g}")

    dist_raw = data.get("disturbances", [])
    if not isinstance(dist_raw, list) or not all(isinstance(d, dict) for d in dist_raw):
        raise c.fail(
            "disturbances",
            f"must be an array of tables ([[disturbances]]), got {_fmt(dist_raw)}",
        )
    disturbances = tuple(
        _disturbance(c, d, f"disturbances[{i}]", duration) for i, d in enumerate(dist_raw)
    )

    return Scenario(
        name=name,
        duration=duration,
        seed=seed,
        dt=dt,
        control_rate=control_rate,
        record_every=record_every,
        plant=plant,
        rotor=rotor,
        helicopter=helicopter,
        initial_position=initial_position,
        initial_yaw=initial_yaw,
        reference_position=reference_position,
        reference_yaw=reference_yaw,
        reference_sines=reference_sines,
        accel_noise_variance=noise,
        accel_noise_rate=noise_rate,
        saturate=saturate,
        controllers=tuple(names_raw),
        gains=gains,
        afc_cutoffs=afc_cutoffs,
        disturbances=disturbances,
        source=src,
    )


_SINE_KEYS = {"axis", "amplitude", "omega", "phase"}


def _reference_sine(c: _Checker, d: dict[str, Any], key: str) -> ReferenceSine:
    unknown = sorted(set(d) - _SINE_KEYS)
    if unknown:
        raise c.fail(
            f"{key}.{unknown[0]}",
            f"unknown key (allowed in [[reference.sines]]: {', '.join(sorted(_SINE_KEYS))})",
        )
    if "axis" not in d:
        raise c.fail(f"{key}.axis", f"is required, one of {_names(AXES)}")
    axis = c.choice(d, "axis", f"{key}.axis", "", AXES)
    amplitude = c.number(d, "amplitude", f"{key}.amplitude", None)
    omega = c.number(d, "omega", f"{key}.omega", None, positive=True)
    phase = c.number(d, "phase", f"{key}.phase", 0.0)
    return ReferenceSine(axis=axis, amplitude=amplitude, omega=omega, phase=phase)


def _disturbance(c: _Checker, d: dict[str, Any], key: str, duration: float) -> DisturbanceSpec:
    unknown = sorted(set(d) - _DIST_KEYS)
    if unknown:
        raise c.fail(
            f"{key}.{unknown[0]}",
            f"unknown key (allowed in [[disturbances]]: {', '.join(sorted(_DIST_KEYS))})",
        )
    if "type" not in d:
        raise c.fail(f"{key}.type", f"is required, one of {_names(KINDS)}")
    kind = c.choice(d, "type", f"{key}.type", "", KINDS)
    start = c.number(d, "start", f"{key}.start", 0.0, nonnegative=True)
    end = math.inf
    if "end" in d:
        end = c.number(d, "end", f"{key}.end", None)
        if end <= start:
            raise c.fail(f"{key}.end", f"must be later than start = {start:g} s, got {end:g}")
    amplitude = c.vector(d, "amplitude", f"{key}.amplitude", None)
    sine = kind.endswith("sine")
    omega = phase = 0.0
    if sine:
        omega = c.number(d, "omega", f"{key}.omega", None)
        phase = c.number(d, "phase", f"{key}.phase", 0.0)
    else:
        for extra in ("omega", "phase"):
            if extra in d:
                raise c.fail(f"{key}.{extra}", f"applies to sines only, not to {kind!r}")
    tau = 1.0
    if kind.endswith("gust"):
        tau = c.number(d, "tau", f"{key}.tau", 1.0, positive=True)
        span = min(end, duration) - start
        if span / gust_step(tau) > MAX_GUST_SAMPLES - 2:
            raise c.fail(
                f"{key}.tau",
                f"a gust of {span:g} s at a sample step of {gust_step(tau):g} s needs more than "
                f"{MAX_GUST_SAMPLES} samples; shorten it (start/end) or raise tau",
            )
        for i, v in enumerate(amplitude):
            if v < 0.0:
                raise c.fail(
                    f"{key}.amplitude[{i}]",
                    f"a gust's amplitude is its standard deviation, >= 0, got {v:g}",
                )
    elif "tau" in d:
        raise c.fail(f"{key}.tau", f"applies to gusts only, not to {kind!r}")
    if kind.startswith("force"):
        frame = c.choice(d, "frame", f"{key}.frame", "inertial", FRAMES)
    else:
        frame = c.choice(d, "frame", f"{key}.frame", "body", ("body",))
    return DisturbanceSpec(
        kind=kind,
        start=start,
        amplitude=amplitude,
        omega=omega,
        phase=phase,
        end=end,
        frame=frame,
        tau=tau,
    )
