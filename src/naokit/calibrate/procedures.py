"""Leg joint-offset calibration procedures of report 4.3, written against the `Robot` port.

Offset convention (naokit, see `naokit.robot.port`): a joint calibration offset `o` is added to
every joint command and subtracted from every measured angle. An encoder that reads
`true + e` is therefore corrected by `o = e`. (The report writes the sensor method as
`offset = -(measured - commanded)` because its framework subtracts offsets from commands; the
physics is the same.)

Procedures (each takes a robot already standing in the calibration template):
- `sensor_method`      - 4.3.3.1 actual vs target: `o = measured - commanded`, seconds.
- `current_method`     - 4.3.3.2: joints one at a time (top first), equidistant angles around
  the current offset, dwell + averaged current, the sequence forward then reversed (gear
  backlash), `iterations` times; the angle with the least mean current wins; after every round
  the range shrinks; stop below a threshold. `mode="sequential"` minimises the joint's own
  current, `mode="summed"` (RoboCup 2012) the sum of all leg currents (equal weights > 0).
- `gyro_calibration`   - 4.3.5: straighten a forward-leaning torso with the two hip pitch offsets
  (secant iteration on the IMU's angleY, no sign convention assumed).
Safety: temperatures are checked at every control cycle; above the limit a `SafetyStop` is
raised after the state was saved, so a run can be resumed (with a warning that conditions
changed) or restarted. NaN or missing currents and a robot that is not in the template
(implausible currents, unloaded feet) stop with a clear message.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from naokit.calibrate.config import CalibrationConfig
from naokit.errors import InputError, SafetyStop
from naokit.fileio import atomic_write_json, read_json
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES, Robot
from naokit.validate import check_choice

# the 11 leg motors (RHipYawPitch is driven by the LHipYawPitch motor)
LEG_MOTORS: tuple[str, ...] = (
    "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
)
LEG_MOTOR_IDX = np.array([JOINT_INDEX[j] for j in LEG_MOTORS])
LEFT_IDX = np.array([JOINT_INDEX[j] for j in LEG_MOTORS if j[0] == "L"])
RIGHT_IDX = np.array([JOINT_INDEX[j] for j in LEG_MOTORS if j[0] == "R"])


@dataclass
class Progress:
    """One live progress event (what the report's JointData/Offsets/Current windows showed)."""

    round: int
    joint: str
    offset: float  # [rad] offset being tried
    current: float  # [A] objective at this offset
    current_left: float  # [A] sum of left leg currents
    current_right: float  # [A] sum of right leg currents
    range: float  # [rad] current half range
    sim_time: float  # [s]


ProgressFn = Callable[[Progress], None]


@dataclass
class Sweep:
    """The measurements of one joint in one round (for the currents-per-joint plot)."""

    round: int
    joint: str
    offsets: list[float]  # [rad] grid
    mean_current: list[float]  # [A] objective averaged over all visits of each grid angle
    chosen: float  # [rad]


@dataclass
class CalibrationState:
    """Everything needed to resume an interrupted run (saved after each joint)."""

    method: str
    offsets: dict[str, float]
    round: int = 0
    range: float = 0.0
    joint_index: int = 0
    sweeps: list[Sweep] = field(default_factory=list)
    finished: bool = False
    interrupted: str | None = None

    def save(self, path: Path) -> None:
        atomic_write_json(path, asdict(self))

    @classmethod
    def load(cls, path: Path) -> CalibrationState:
        d = read_json(path)
        try:
            sweeps = [Sweep(**s) for s in d.pop("sweeps", [])]
            return cls(**d, sweeps=sweeps)
        except TypeError as exc:
            raise InputError(f"{path}: not a naokit calibration state file ({exc})") from None


@dataclass
class CalibrationResult:
    method: str
    offsets: dict[str, float]  # [rad] per leg joint (RHipYawPitch = LHipYawPitch)
    sweeps: list[Sweep]
    sim_seconds: float
    evaluations: int
    resumed: bool = False
    details: dict = field(default_factory=dict)  # method-specific measurements (e.g. the loads method's edges)


class Template:
    """Drives a robot standing in the calibration template: a posture, arms limp (standLC),
    offsets applied to the commands, measurement helpers with the safety checks."""

    def __init__(self, robot: Robot, posture: np.ndarray, config: CalibrationConfig,
                 arm_stiffness: float = 0.0) -> None:
        self.robot = robot
        self.posture = np.asarray(posture, dtype=float).copy()
        self.config = config
        self.stiffness = np.ones(len(JOINT_NAMES))
        for i, n in enumerate(JOINT_NAMES):
            if "Shoulder" in n or "Elbow" in n or "Wrist" in n or "Hand" in n:
                self.stiffness[i] = arm_stiffness
        self.evaluations = 0

    def apply(self, offsets: dict[str, float]) -> None:
        targets = self.posture.copy()
        for j, o in offsets.items():
            targets[JOINT_INDEX[j]] += o
            if j == "LHipYawPitch":  # one motor: keep the mirrored command consistent
                targets[JOINT_INDEX["RHipYawPitch"]] += o
        self.robot.command(targets, self.stiffness)

    def _check_temperature(self) -> None:
        temps = np.asarray(self.robot.temperatures(), dtype=float)
        legs = temps[LEG_MOTOR_IDX]
        if np.any(~np.isfinite(legs)):
            raise SafetyStop("joint temperature reading is NaN - stopping the calibration")
        if np.any(legs > self.config.max_temperature_c):
            j = LEG_MOTORS[int(np.argmax(legs))]
            raise SafetyStop(f"{j} is at {legs.max():.1f} degC (limit {self.config.max_temperature_c:.0f} degC): "
                             "calibration stopped - let the robot cool down, then restart")

    def hold(self, seconds: float) -> None:
        n = max(0, int(round(seconds / self.robot.dt)))
        for _ in range(n):
            self.robot.step(1)
            self._check_temperature()

    def _mean(self, seconds: float, read, what: str) -> np.ndarray:
        """Average of a (26,) reading over `seconds` (sampled every control cycle); a reading
        with the wrong shape or a NaN leg value stops the calibration."""
        n = max(1, int(round(seconds / self.robot.dt)))
        acc = np.zeros(len(JOINT_NAMES))
        for _ in range(n):
            self.robot.step(1)
            self._check_temperature()
            v = np.asarray(read(), dtype=float)
            if v.shape != (len(JOINT_NAMES),) or not np.all(np.isfinite(v[LEG_MOTOR_IDX])):
                raise SafetyStop(f"{what} are missing or NaN - calibration stopped")
            acc += v
        return acc / n

    def mean_currents(self, seconds: float) -> np.ndarray:
        """Average of the 26 motor currents [A] (absolute values) over `seconds`."""
        out = self._mean(seconds, lambda: np.abs(np.asarray(self.robot.currents(), dtype=float)),
                         "motor current readings")
        self.evaluations += 1
        return out

    def mean_angles(self, seconds: float) -> np.ndarray:
        return self._mean(seconds, self.robot.joint_angles, "joint angle readings")

    def check_in_template(self) -> None:
        """Refuse to calibrate a robot that is not (correctly) in the template."""
        c = self.mean_currents(0.2)[LEG_MOTOR_IDX].sum()
        if not (self.config.min_plausible_sum_a <= c <= self.config.max_plausible_sum_a):
            raise NotInTemplate(f"summed leg current {c:.3f} A is implausible for a robot in the template "
                             f"(expected {self.config.min_plausible_sum_a}..{self.config.max_plausible_sum_a} A)"
                             " - is the robot strapped in and powered?")
        f = self.robot.fsr()
        load_l, load_r = float(np.sum(f.left)), float(np.sum(f.right))
        if not (np.isfinite(load_l) and np.isfinite(load_r)) or min(load_l, load_r) < 1.0:
            raise NotInTemplate(f"feet not loaded (FSR left {load_l:.1f} N, right {load_r:.1f} N)"
                             " - the robot is not standing in the template")


class NotInTemplate(SafetyStop):
    """The robot is not (correctly) in the template: checked before any sweep, so nothing has moved."""


def zero_offsets() -> dict[str, float]:
    """`init`: all leg offsets zero."""
    return {j: 0.0 for j in LEG_MOTORS}


def sensor_method(template: Template, settle_s: float = 1.0, average_s: float = 0.5) -> dict[str, float]:
    """Report 4.3.3.1 - actual vs target in the template: offset = measured - commanded."""
    template.apply(zero_offsets())
    template.hold(settle_s)
    q = template.mean_angles(average_s)
    return {j: float(q[JOINT_INDEX[j]] - template.posture[JOINT_INDEX[j]]) for j in LEG_MOTORS}


def _objective(currents: np.ndarray, joint: str, mode: str, expected: np.ndarray | None) -> float:
    if mode == "summed":
        return float(currents[LEG_MOTOR_IDX].sum())
    if mode == "matched":
        return float(np.abs(currents[LEG_MOTOR_IDX] - expected[LEG_MOTOR_IDX]).sum())
    return float(currents[JOINT_INDEX[joint]])


def current_method(template: Template, mode: str = "sequential", state: CalibrationState | None = None,
                   state_file: Path | None = None, progress: ProgressFn | None = None,
                   expected_currents: np.ndarray | None = None,
                   initial: dict[str, float] | None = None) -> CalibrationResult:
    """Report 4.3.3.2 (sequential) and its RoboCup-2012 variant (summed).

    `initial` warm-starts the offsets (e.g. from `sensor_method`): the chain is then strained
    less from the first sweep on, which keeps large factory errors from overheating the motors.

    `mode="matched"` (naokit, beyond the report) minimises the summed absolute difference
    between the measured currents and `expected_currents` (26,) [A], the currents a perfectly
    calibrated robot draws in the same fixture (from the robot model, e.g. the simulator with
    zero offsets). Plain minimisation drifts along the weakly observable directions towards the
    posture of least gravity load; matching removes that bias."""
    check_choice(mode, ("sequential", "summed", "matched"), "current-method mode")
    if mode == "matched":
        if expected_currents is None or np.asarray(expected_currents).shape != (len(JOINT_NAMES),):
            raise InputError("matched mode needs the expected currents (26,) of a calibrated robot")
        expected_currents = np.asarray(expected_currents, dtype=float)
    cfg = template.config
    order = cfg.order or list(LEG_MOTORS)
    for j in order:
        if j not in LEG_MOTORS:
            raise InputError(f"config order: {j} is not a calibratable leg motor ({', '.join(LEG_MOTORS)})")
    resumed = state is not None
    if state is None:
        start = zero_offsets()
        if initial:
            start.update({j: float(v) for j, v in initial.items() if j in start})
        state = CalibrationState(method=mode, offsets=start, round=0, range=cfg.range)
    elif state.method != mode:
        raise InputError(f"state file is from a {state.method!r} run, not {mode!r}")
    if resumed:
        warnings.warn("resuming an interrupted calibration: the joints have cooled and conditions changed "
                      "(report 4.3.5) - restarting is the safer choice", stacklevel=2)
    robot = template.robot
    t_start = robot.time()
    template.apply(state.offsets)
    template.hold(0.5)
    template.check_in_template()
    try:
        while state.range >= cfg.min_range and state.round < cfg.max_rounds:
            while state.joint_index < len(order):
                joint = order[state.joint_index]
                center = state.offsets[joint]
                grid = center + np.linspace(-state.range, state.range, cfg.points)
                sums = np.zeros(cfg.points)
                counts = np.zeros(cfg.points)
                for _ in range(cfg.iterations):
                    for idx in list(range(cfg.points)) + list(range(cfg.points - 1, -1, -1)):
                        trial = dict(state.offsets, **{joint: float(grid[idx])})
                        template.apply(trial)
                        template.hold(cfg.dwell_s)
                        c = template.mean_currents(cfg.average_s)
                        val = _objective(c, joint, mode, expected_currents)
                        sums[idx] += val
                        counts[idx] += 1
                        if progress:
                            progress(Progress(state.round, joint, float(grid[idx]), val,
                                              float(c[LEFT_IDX].sum()), float(c[RIGHT_IDX].sum()),
                                              state.range, robot.time()))
                mean = sums / counts
                best = float(grid[int(np.argmin(mean))])
                state.offsets[joint] = best
                state.sweeps.append(Sweep(state.round, joint, grid.tolist(), mean.tolist(), best))
                template.apply(state.offsets)
                state.joint_index += 1
                if state_file:
                    state.save(state_file)
            state.joint_index = 0
            state.round += 1
            state.range *= cfg.shrink
        state.finished = True
    except SafetyStop as exc:
        state.interrupted = str(exc)
        if state_file:
            state.save(state_file)
        raise
    if state_file:
        state.save(state_file)
    return CalibrationResult(mode, with_mirror(state.offsets), state.sweeps, robot.time() - t_start,
                             template.evaluations, resumed)


def knee_bend_patterns() -> dict[str, dict[str, float]]:
    """Per leg the knee-bend pattern (hip pitch -a, knee +2a, ankle pitch -a), unit length:
    the direction the straight template cannot observe (`naokit.calibrate.observability`)."""
    w = 1.0 / math.sqrt(6.0)
    return {f"{s}KneeBend": {f"{s}HipPitch": -w, f"{s}KneePitch": 2 * w, f"{s}AnklePitch": -w} for s in "LR"}


def pattern_method(template: Template, start: dict[str, float], patterns: dict[str, dict[str, float]],
                   mode: str = "matched", expected_currents: np.ndarray | None = None,
                   progress: ProgressFn | None = None) -> CalibrationResult:
    """The current method along offset patterns instead of single joints: for each pattern `u`
    the offsets `start + s u` are visited on a grid of `s` (forward and back, `iterations`
    times, the template's config), the `s` with the least objective is kept (`mode`: "matched"
    = the summed squared difference to `expected_currents`, else `_objective`), the range shrinks
    after every round. Used in a second posture
    for the directions the first one did not observe."""
    cfg = template.config
    if mode == "matched" and (expected_currents is None or np.asarray(expected_currents).shape != (len(JOINT_NAMES),)):
        raise InputError("matched mode needs the expected currents (26,) of a calibrated robot")
    offsets = {j: float(start.get(j, 0.0)) for j in LEG_MOTORS}
    robot = template.robot
    t0 = robot.time()
    template.apply(offsets)
    template.hold(0.5)
    template.check_in_template()
    sweeps: list[Sweep] = []
    rng_ = cfg.range
    rnd = 0
    while rng_ >= cfg.min_range and rnd < cfg.max_rounds:
        for name, u in patterns.items():
            grid = np.linspace(-rng_, rng_, cfg.points)
            sums, counts = np.zeros(cfg.points), np.zeros(cfg.points)
            for _ in range(cfg.iterations):
                for idx in list(range(cfg.points)) + list(range(cfg.points - 1, -1, -1)):
                    trial = dict(offsets)
                    for j, w in u.items():
                        trial[j] += w * float(grid[idx])
                    template.apply(trial)
                    template.hold(cfg.dwell_s)
                    c = template.mean_currents(cfg.average_s)
                    if mode == "matched":  # squares: a smooth bowl whose floor (noise) does not flatten it
                        val = float(np.sum((c[LEG_MOTOR_IDX] - expected_currents[LEG_MOTOR_IDX]) ** 2))
                    else:
                        val = _objective(c, name, mode, expected_currents)
                    sums[idx] += val
                    counts[idx] += 1
                    if progress:
                        progress(Progress(rnd, name, float(grid[idx]), val, float(c[LEFT_IDX].sum()),
                                          float(c[RIGHT_IDX].sum()), rng_, robot.time()))
            mean = sums / counts
            best = float(grid[int(np.argmin(mean))])
            for j, w in u.items():
                offsets[j] += w * best
            sweeps.append(Sweep(rnd, name, grid.tolist(), mean.tolist(), best))
            template.apply(offsets)
        rnd += 1
        rng_ *= cfg.shrink
    return CalibrationResult(f"pattern-{mode}", with_mirror(offsets), sweeps, robot.time() - t0, template.evaluations)


def gyro_calibration(template: Template, offsets: dict[str, float]) -> dict[str, float]:
    """Report 4.3.5: make the torso upright (IMU angleY -> 0) by adding the same correction to
    both hip pitch offsets. Secant iteration, so no sign convention of angleY is assumed."""
    cfg = template.config.gyro
    out = dict(offsets)

    def pitch(delta: float) -> float:
        trial = dict(out)
        trial["LHipPitch"] = out["LHipPitch"] + delta
        trial["RHipPitch"] = out["RHipPitch"] + delta
        template.apply(trial)
        template.hold(cfg.settle_s)
        vals = []
        for _ in range(max(1, int(0.2 / template.robot.dt))):
            template.robot.step(1)
            vals.append(template.robot.imu().angle_y)
        v = float(np.mean(vals))
        if not math.isfinite(v):
            raise SafetyStop("IMU angleY is NaN - gyro calibration stopped")
        return v

    d0, p0 = 0.0, pitch(0.0)
    d1 = -math.copysign(min(abs(p0), math.radians(2.0)) or math.radians(0.5), p0)
    p1 = pitch(d1)
    for _ in range(cfg.max_steps):
        if abs(p1) < cfg.tolerance or p1 == p0:
            break
        d2 = d1 - p1 * (d1 - d0) / (p1 - p0)
        d2 = float(np.clip(d2, d1 - math.radians(3), d1 + math.radians(3)))
        d0, p0, d1, p1 = d1, p1, d2, pitch(d2)
    best = d1 if abs(p1) <= abs(p0) else d0
    out["LHipPitch"] += best
    out["RHipPitch"] += best
    template.apply(out)
    return with_mirror(out)


def with_mirror(offsets: dict[str, float]) -> dict[str, float]:
    out = dict(offsets)
    out["RHipYawPitch"] = out.get("LHipYawPitch", 0.0)
    return out


def rms_error(estimated: dict[str, float], true: dict[str, float], joints: Sequence[str]) -> float:
    """RMS of (estimated - true) over `joints` [rad]."""
    if not joints:
        return math.nan
    return float(np.sqrt(np.mean([(estimated[j] - true[j]) ** 2 for j in joints])))
