"""Realism profiles: how much a simulated NAO varies like a real one.

A `Realism` names a profile and optionally switches sources off:

* ``ideal`` - today's simulator exactly (the sensor model of `SensorParams()`, no physical
  variation). Unit tests that need determinism use it; it is the default of `SimRobot`.
* ``realistic`` - every modelled source of run-to-run variation is on (`SOURCES`, each with
  its cited magnitude or stated assumption in `naokit.sim.realism_physics` and
  `naokit.sim.sensors`). Benchmarks and the day default to it.

Each source can be switched off by name (``Realism("realistic", off=("floor",))``), so its
share of a spread can be measured by switching sources off one at a time. `noise_scale`
multiplies every sensor noise figure (e.g. 3 to show a calibration under three times the
noise) in either profile. Every draw comes from the robot's seed, so runs stay reproducible.

Plumbing: `SimRobot(realism=...)` takes one explicitly; without one it uses `current()`, the
profile of the running command, set by `use(realism)` (a context manager). The command line
gets ``--realism ideal|realistic``, ``--realism-off SOURCE...`` and ``--noise-scale X`` with
`add_arguments(parser, default)`; `naokit.cli` applies them around the command
(`context_from_args`). Scripts that build robots through the API follow the environment
(`NAOKIT_REALISM`, `NAOKIT_REALISM_OFF`, `NAOKIT_NOISE_SCALE`, see `current`) unless a `use`
block or an explicit `realism=` says otherwise. An unknown profile or source is an
`InputError` naming the choices.
"""

from __future__ import annotations

import contextlib
import math
import os
from contextvars import ContextVar
from dataclasses import dataclass

from naokit import cli_common as cc
from naokit.errors import InputError

PROFILES = ("ideal", "realistic")

# name -> one-line description (the physics and figures are documented in realism_physics / sensors)
SOURCES: dict[str, str] = {
    "sensors": "sensor noise, bias and quantisation from data sheets / LoLA readings (naokit.sim.sensors)",
    "backlash": "joint play taken up in the direction of the load (walking loads reverse every step)",
    "friction": "gear friction per joint and run, falling as the motor warms",
    "battery": "motor torque and servo gain scaled with the battery voltage (state of charge, sag under load)",
    "floor": "artificial turf: friction and compliance varying over the field and between runs",
    "placement": "small differences in where a foot lands (servo setpoint jitter while walking)",
    "temperature": "per-run motor temperatures: winding resistance and magnet strength, so servo stiffness, follow them",
    "stance": "the robot set down a little differently each run (initial leg posture)",
    "soles": "left and right sole friction differ per run (wear, dust on the rubber)",
    "nap": "turf pile direction: friction of a sliding sole depends on its direction against the nap",
}
PHYSICAL = tuple(s for s in SOURCES if s != "sensors")


@dataclass(frozen=True)
class Realism:
    profile: str = "ideal"
    off: tuple[str, ...] = ()
    noise_scale: float = 1.0

    def __post_init__(self) -> None:
        if self.profile not in PROFILES:
            raise InputError(f"--realism: unknown profile {self.profile!r}; expected one of {', '.join(PROFILES)}")
        off = tuple(self.off)
        bad = [s for s in off if s not in SOURCES]
        if bad:
            raise InputError(f"--realism-off: unknown source {', '.join(map(repr, bad))}; "
                             f"expected some of {', '.join(SOURCES)}")
        object.__setattr__(self, "off", tuple(s for s in SOURCES if s in off))
        scale = float(self.noise_scale)
        if not math.isfinite(scale) or scale < 0:
            raise InputError(f"--noise-scale: expected a finite number >= 0, got {self.noise_scale}")
        object.__setattr__(self, "noise_scale", scale)

    @classmethod
    def ideal(cls) -> Realism:
        return cls("ideal")

    @classmethod
    def realistic(cls, off=(), noise_scale: float = 1.0) -> Realism:
        return cls("realistic", tuple(off), noise_scale)

    @property
    def sources(self) -> tuple[str, ...]:
        """The sources that are on."""
        if self.profile == "ideal":
            return ()
        return tuple(s for s in SOURCES if s not in self.off)

    def enabled(self, source: str) -> bool:
        if source not in SOURCES:
            raise InputError(f"unknown realism source {source!r}; expected one of {', '.join(SOURCES)}")
        return source in self.sources

    @property
    def is_ideal(self) -> bool:
        """True when the robot behaves exactly as today's simulator (no source on, noise x1)."""
        return not self.sources and self.noise_scale == 1.0

    def without(self, source: str) -> Realism:
        return Realism(self.profile, (*self.off, source), self.noise_scale)

    def to_json(self) -> dict:
        return {"profile": self.profile, "sources": list(self.sources), "off": list(self.off),
                "noise_scale": self.noise_scale}

    def label(self) -> str:
        s = self.profile
        if self.off:
            s += " without " + ", ".join(self.off)
        if self.noise_scale != 1.0:
            s += f", noise x{self.noise_scale:g}"
        return s


_CURRENT: ContextVar[Realism | None] = ContextVar("naokit_realism", default=None)
_IDEAL = Realism()


def current() -> Realism:
    """The realism of the running command: the innermost `use(...)`, else the environment
    (`NAOKIT_REALISM=realistic`, optional `NAOKIT_REALISM_OFF=floor,battery`,
    `NAOKIT_NOISE_SCALE=3` - how benchmark scripts that build robots through the API run
    realistic), else ideal."""
    r = _CURRENT.get()
    if r is not None:
        return r
    env = os.environ.get("NAOKIT_REALISM", "").strip()
    if not env:
        return _IDEAL
    off = os.environ.get("NAOKIT_REALISM_OFF", "").strip()
    try:
        scale = float(os.environ.get("NAOKIT_NOISE_SCALE", "1") or 1)
    except ValueError:
        raise InputError(f"NAOKIT_NOISE_SCALE: expected a number, got {os.environ['NAOKIT_NOISE_SCALE']!r}") from None
    return parse(env, [off] if off else None, scale)


ENV_VARS = ("NAOKIT_REALISM", "NAOKIT_REALISM_OFF", "NAOKIT_NOISE_SCALE")


def environment(realism: Realism) -> dict[str, str]:
    """The environment variables that make a child process follow `realism` (see `current`)."""
    return {"NAOKIT_REALISM": realism.profile, "NAOKIT_REALISM_OFF": ",".join(realism.off),
            "NAOKIT_NOISE_SCALE": repr(realism.noise_scale)}


@contextlib.contextmanager
def use(realism: Realism):
    """Make `realism` the default of every `SimRobot` created inside the block - in this process
    and in the processes started inside it (executor workers, subprocesses), which inherit it
    through the environment (`environment`); both are restored when the block ends."""
    if not isinstance(realism, Realism):
        raise TypeError("use() expects a Realism")
    token = _CURRENT.set(realism)
    saved = {k: os.environ.get(k) for k in ENV_VARS}
    os.environ.update(environment(realism))
    try:
        yield realism
    finally:
        _CURRENT.reset(token)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def parse(profile: str = "ideal", off=None, noise_scale: float = 1.0) -> Realism:
    """A `Realism` from command-line values (validated, `InputError` on bad input)."""
    items: list[str] = []
    for v in off or ():
        items.extend(x.strip() for x in str(v).split(",") if x.strip())
    if items and profile == "ideal":
        raise InputError("--realism-off: the ideal profile has no sources to switch off (use --realism realistic)")
    return Realism(str(profile), tuple(items), noise_scale)


def add_arguments(parser, default: str = "ideal") -> None:
    """Add --realism / --realism-off / --noise-scale to an argparse (sub)parser."""
    parser.add_argument("--realism", default=default, metavar="PROFILE",
                        help=f"simulated robot's realism: {' or '.join(PROFILES)} (default: {default}; "
                             "realistic adds the modelled run-to-run variation, see docs/realism.md)")
    parser.add_argument("--realism-off", nargs="+", default=None, metavar="SOURCE",
                        help=f"switch realism sources off: {', '.join(SOURCES)}")
    parser.add_argument("--noise-scale", type=cc.nonneg_float(hi=100), default=1.0, metavar="X",
                        help="multiply every simulated sensor noise figure by X (default: 1; e.g. 3)")
    parser.set_defaults(_realism_args=True)


def from_args(args) -> Realism:
    return parse(getattr(args, "realism", "ideal"), getattr(args, "realism_off", None),
                 getattr(args, "noise_scale", 1.0))


def context_from_args(args):
    """A context manager applying the command's realism options (a no-op without them)."""
    if not getattr(args, "_realism_args", False):
        return contextlib.nullcontext()
    return use(from_args(args))
