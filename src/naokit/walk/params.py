"""Walking-engine parameters, named and grouped as in report 4.2, with documented defaults.

The first group is the report's optimisation subset (the names the walk-tuning issue
optimises); the others are naokit's own. All values are SI (m, rad, s) except where a
field says otherwise. `load_params(path)` reads a TOML file whose tables mirror the groups;
missing keys keep their defaults, unknown keys and out-of-range values raise `InputError`
naming the file and field. `params_toml(params)` writes a commented TOML file
(`naokit walk params --write FILE`).

Choices where the report is silent (written down here, as the report's engine is not public):
- `heightPolygon` are the swing-foot heights (as fractions of `stepHeight`) at 1/6 .. 5/6 of
  the single-support phase; the height is 0 at lift-off and touch-down and interpolated
  monotonically (PCHIP) in between.
- `polygonLeft` are the lateral ZMP shifts [m] (+ = towards the robot's left) in the left
  foot's frame at the start, 1/3, 2/3 and end of its single support; linear in between.
  `polygonRight` is `polygonLeft` mirrored (x -1), as in the report.
- `legJointHardness` are the stiffness values in [0, 1] of HipYawPitch, HipRoll, HipPitch,
  KneePitch, AnklePitch, AnkleRoll (the report optimised the first five of six).
- `xOffset` [m] moves the ZMP reference forward of the ankle in the foot frame.
- `gait.strideScaleX` scales the planned forward step length: with 1.0 the simulated robot
  walked 10-13 % faster than requested at 150-300 mm/s, because the position servos lag
  during the swing and overshoot at touch-down (measured with `naokit walk run`); 0.91
  brought the achieved speed within a few percent then; at 350 mm/s with 0.22 s steps realistic
  robots walked +7..+19 % fast with it, which the stride feedback (`strideFeedback`,
  `naokit.walk.stride_feedback`) now corrects per robot. With the swing timing the overshoot falls
  with speed, so speed requests use `strideScaleSpeeds` / `strideScaleValues` (a line fitted on the
  ideal-profile robot, `benchmarks/walk_stride_fit.py`); `strideScaleX` stays the queued
  footsteps' scale. Sideways: the trailing (inward) step is planned to `strideScaleYInward` of its
  travel (the swing leg overshoots inwards at touch-down); turning steps are not scaled.
- `stepDuration` [s] is one step (single + double support); the report's engine used
  0.4 .. 1.0 s, this engine defaults to 0.22 s: with 0.25 s the simulated NAO saturated at
  ~345 mm/s however fast it was asked to walk (10 cm steps slip), with 0.22 s it walks
  400 mm/s (measured with `naokit walk run --vx 400`; 0.20 s overshoots 11 % at 400 mm/s).
  Report's variant: `stepDuration = 0.25` and `limits.maxSpeedX = 0.32` in a `--params` file.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from naokit.errors import InputError
from naokit.fileio import atomic_write_text, read_toml
from naokit.validate import table_values


@dataclass
class ReportParams:
    """The report's optimisation subset (report 4.2)."""

    legJointHardness: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    heightPolygon: list[float] = field(default_factory=lambda: [0.45, 0.85, 0.99, 0.85, 0.45])
    polygonLeft: list[float] = field(default_factory=lambda: [0.0, -0.004, -0.004, 0.0])
    footYDistance: float = 0.100
    doubleSupportRatio: float = 0.30
    xOffset: float = 0.0
    stepDuration: float = 0.22

    @property
    def polygonRight(self) -> list[float]:
        return [-v for v in self.polygonLeft]


@dataclass
class GaitParams:
    """Body height, swing height and preview control."""

    comHeight: float = 0.26  # CoM height above the floor for the LIPM [m]
    stepHeight: float = 0.020  # peak swing-foot height [m]
    torsoPitch: float = 0.0  # forward lean of the torso [rad]
    strideScaleX: float = 0.91  # queued footsteps (and speed requests without a table below): planned forward
    # step = request x this (the servos overshoot each step, see docs)
    # speed requests: the scale at walked forward speeds `strideScaleSpeeds` [m/s], linear in between and
    # constant beyond (naokit.walk.footsteps.stride_scale_x); a least-squares line through the walked/planned
    # step ratio of the ideal-profile robot with the swing timing at 100-400 mm/s (docs/walk.md); empty lists:
    # `strideScaleX` at every speed (the previous engine)
    strideScaleSpeeds: list[float] = field(default_factory=lambda: [0.20, 0.40])
    strideScaleValues: list[float] = field(default_factory=lambda: [0.864, 0.975])
    strideScaleYInward: float = 0.89  # sideways speed requests: the trailing (inward) step's planned travel
    # = wanted x this (the swing leg overshoots inward at touch-down; docs/walk.md "sideways overshoot")
    queuedStrideGainX: float = 0.986  # queued footsteps: a forward step d [m] is planned as strideScaleX x
    queuedStrideOffsetX: float = 0.0041  # (d - offset) / gain (linear to 0 below 2 x offset); measured: 3 and
    # 6 cm queued steps walk 0.986 d + 4.1 mm with strideScaleX alone (realistic robot seeds 21-24, with the
    # swing timing; 0.965 d + 3.4 mm with the plan's swing, swingSpeedLimit = 0)
    swingStart: float = 0.0  # fraction of single support when the swing foot starts moving forward
    # stride feedback (naokit.walk.stride_feedback): the forward stride gain follows the measured
    # (leg odometry) against the commanded progress over `strideFeedbackSteps` steady steps
    strideFeedback: bool = True
    strideFeedbackSteps: int = 6  # steps per measurement window
    strideFeedbackGain: float = 0.5  # fraction of the measured ratio (log space) applied per window
    swingEnd: float = 1.0  # fraction of single support when it has arrived (servo lag overshoots otherwise)
    # swing timing (naokit.walk.swing_timing): the swing leg's command uses at most this fraction of
    # the URDF joint velocity, moving the foot along its planned path (later if need be); 0 = off
    swingSpeedLimit: float = 1.0
    previewHorizon: float = 1.6  # [s]
    previewQe: float = 1.0  # weight of the ZMP error
    previewR: float = 1e-6  # weight of the jerk increment
    startRampTime: float = 0.3  # ZMP reference ramp from the measured CoM to the first support [s] (0.6 before:
    # the start from standing cost ~1 s against walking at the request; 0.3 s crossed tuning seeds 6000-6009 without a fall)
    stopSteps: int = 2  # steps to bring the feet together when stopping


@dataclass
class LimitParams:
    """Speed and acceleration limits of omnidirectional requests and step feasibility."""

    maxSpeedX: float = 0.40  # forward [m/s] (0.32 before the 2026 speed work)
    maxSpeedXBack: float = 0.15  # backward [m/s]
    maxSpeedY: float = 0.20  # sideways [m/s] (0.15 before; raised with maxSpeedX, x 4/3)
    maxSpeedTheta: float = 1.4  # [rad/s] (80 deg/s; 1.2 before)
    maxAccX: float = 0.6  # [m/s^2]
    maxAccY: float = 0.6  # [m/s^2]
    maxAccTheta: float = 3.0  # [rad/s^2]
    maxStepX: float = 0.10  # swing foot forward of the stance foot [m]
    maxStepXBack: float = 0.06  # swing foot behind the stance foot [m]
    minFootSeparation: float = 0.085  # lateral distance between the feet, minimum [m]
    maxFootSeparation: float = 0.16  # lateral distance between the feet, maximum [m]
    maxStepTheta: float = 0.8  # yaw between the feet [rad] (0.6 capped turning at ~64 deg/s)


@dataclass
class BalanceParams:
    """Sensor feedback (switchable) and push recovery."""

    gyroFeedback: bool = True  # filtered gyro on the stance ankle (roll and pitch)
    gyroGainPitch: float = 0.08  # ankle pitch [rad] per torso pitch rate [rad/s]
    gyroGainRoll: float = 0.10  # ankle roll [rad] per torso roll rate [rad/s]
    gyroFilterTime: float = 0.02  # low-pass time constant of the gyro [s]
    swingTiltCompensation: bool = True  # place the swing foot from the measured (tilted) torso
    maxTiltCompensation: float = 0.06  # largest tilt deviation used for it [rad] (more over-steps: 25 N pushes 10/10 with 0.06, 2/10 unclipped)
    stepAdjustment: bool = True  # capture-point step adjustment (push recovery)
    captureGain: float = 1.0  # fraction of the capture-point error moved into the next step
    captureThreshold: float = 0.025  # sideways capture-point error that counts as a push [m] (forward: 2x)
    maxStepAdjustment: float = 0.06  # maximum lateral/forward change of a footstep [m]
    # step timing on frontal pushes: a backward torso acceleration beyond `earlyTouchdownAccel`
    # [m/s^2] (the accelerometer sees a push within ~0.03 s) puts the swing foot down where it
    # is, then `earlyTouchdownHoldSteps` steps go backward at `earlyTouchdownBackSpeed` before
    # walking on. Off by default (0): 3 m/s^2 (tuned on realistic robot seeds 301-312) saves some
    # frontal pushes but did not raise the held-out total (docs/walk.md, walk_push)
    earlyTouchdownAccel: float = 0.0
    earlyTouchdownUntil: float = 0.6  # ... while the swing is at most this far (single-support fraction)
    earlyTouchdownTime: float = 0.04  # [s] from that decision to touch-down
    earlyTouchdownHoldSteps: int = 3  # steps after it before walking on: backward at
    earlyTouchdownBackSpeed: float = 0.15  # ... this speed [m/s] (0: closing steps)
    accelFilterTime: float = 0.03  # low-pass of the acceleration for it [s]
    # impulse push recovery (naokit.walk.push_recovery): a push's velocity change, measured by the
    # accelerometer, enters the planned CoM state and the walked speed, and the swing foot (or the
    # next step) goes to the LIPM capture point at its touch-down
    impulseRecovery: bool = True
    impulseAccel: float = 2.5  # |forward acceleration| against its mean that starts a push [m/s^2]
    impulseAccelEnd: float = 1.0  # ... and below which the push has ended [m/s^2]
    impulseMaxSpeed: float = 0.31  # only while walking at most this fast [m/s] (faster, the gait's own
    # decelerations reach 3-5 m/s^2: 12 false pushes in 12 s at 400 mm/s, tuning seeds 2100-2103; at
    # 0.36 a false push felled 1 of the 20 walk_falls runs at 350 mm/s (seed 1000), at 0.31 those 20
    # runs walk exactly as with the recovery off, and the 300 mm/s push trials are unchanged)
    impulseLateralGate: bool = True  # no new push while the lateral recovery slows the walk (its own deceleration)
    impulseForwardDv: float = 0.15  # a forward window of this velocity change [m/s] also starts the refractory time (0: off)
    impulseMinDv: float = 0.15  # a push is acted on once its velocity change exceeds this [m/s]
    captureStepMaxX: float = 0.10  # capture step: at most this far ahead of the stance foot [m]
    captureStepMaxBack: float = 0.08  # ... and this far behind it (beyond limits.maxStepXBack) [m]
    captureMinRemaining: float = 0.04  # redirect a swing only with this much of it left [s]
    captureSteps: int = 2  # steps after a push that hold the walked speed and place capture steps
    impulseTouchdown: bool = True  # a push early in a swing puts the swing foot down at once (Gait.touch_down_now)
    captureMaxDelay: float = 0.3  # longest lift-off delay while the capture point is behind the new stance sole [s]
    captureMeasuredVelocity: bool = True  # capture point from the measured CoM velocity (else the plan's)
    captureFollow: bool = False  # ... and set the planned CoM state to the measured one every cycle
    captureZmpBack: float = 0.04  # the stance sole holds the ZMP up to this far behind its ankle [m]
    captureZmpFront: float = 0.07  # ... and this far ahead (NAO sole: heel ~5 cm, toe ~10 cm) [m]
    # lateral push recovery (naokit.walk.lateral_recovery): a sideways capture-point error beyond the
    # threshold slows the walk at once and holds it slow for a few steps (tuned on lateral pushes,
    # robot seeds 2000-2019, 3000-3019, 4000-4019: survived 47/60 without, 52/60 at 0.10 m/s, 53/60 at 0.15)
    lateralRecovery: bool = True
    lateralPushThreshold: float = 0.03  # lateral capture-point error (IMU) that marks a push [m]
    lateralPushSpeed: float = 0.15  # walked forward speed right after it [m/s]
    lateralHoldSteps: int = 4  # steps held at that speed before ramping back (limits.maxAccX)
    # the LIPM capture step for the swing foot or the next step (needs impulseRecovery: its measured
    # CoM); off: on the same 60 tuning pushes it survived 36/60 (the step adjustment's 6 cm steps: 53/60)
    lateralMaxDelay: float = 0.3  # step timing: longest lift-off delay of the foot that still carries the body [s] (0: off)
    lateralDelayThreshold: float = 0.03  # ... while the capture-point error points towards it beyond this [m]
    lateralCaptureStep: bool = False
    lateralCaptureSteps: int = 2  # for this many steps after the push
    lateralZmpIn: float = 0.02  # the stance sole holds the ZMP up to this far inside of its ankle [m]
    lateralZmpOut: float = 0.03  # ... and this far outside (NAO sole ~9 cm wide) [m]
    lateralMaxSeparation: float = 0.16  # widest capture step (feet apart sideways) [m]
    # heading hold (naokit.walk.heading_hold): a straight request walked on the odometry's heading;
    # off by default (the straight-walk evaluation measures the legs' calibration by the deviation)
    headingHold: bool = False
    headingHoldGain: float = 1.5  # [1/s] heading error -> turn rate (the Fastest Walk's own loop: 1.5)
    headingHoldMaxRate: float = 0.3  # [rad/s]


@dataclass
class WalkParams:
    report: ReportParams = field(default_factory=ReportParams)
    gait: GaitParams = field(default_factory=GaitParams)
    limits: LimitParams = field(default_factory=LimitParams)
    balance: BalanceParams = field(default_factory=BalanceParams)

    def copy(self) -> WalkParams:
        return dataclasses.replace(
            self, report=dataclasses.replace(self.report), gait=dataclasses.replace(self.gait),
            limits=dataclasses.replace(self.limits), balance=dataclasses.replace(self.balance))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


_GROUPS = {"report": ReportParams, "gait": GaitParams, "limits": LimitParams, "balance": BalanceParams}
_LENGTHS = {"legJointHardness": 6, "heightPolygon": 5, "polygonLeft": 4}


def validate_params(p: WalkParams, where: str = "walk parameters") -> WalkParams:
    """Check ranges; raise `InputError` naming the field."""

    def bad(name: str, what: str) -> InputError:
        return InputError(f"{where}: {name} {what}")

    r = p.report
    for name, n in _LENGTHS.items():
        v = getattr(r, name)
        if len(v) != n or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in v):
            raise bad(f"report.{name}", f"must be a list of {n} finite numbers")
    if not all(0.0 <= x <= 1.0 for x in r.legJointHardness):
        raise bad("report.legJointHardness", "values must be in [0, 1]")
    if not all(0.0 < x < 1.0 for x in r.heightPolygon):
        raise bad("report.heightPolygon", "values must be in the open interval (0, 1)")
    if not all(abs(x) <= 0.03 for x in r.polygonLeft):
        raise bad("report.polygonLeft", "shifts must be within +-0.03 m")
    checks = [
        ("report.footYDistance", r.footYDistance, 0.07, 0.16),
        ("report.doubleSupportRatio", r.doubleSupportRatio, 0.05, 0.8),
        ("report.xOffset", r.xOffset, -0.04, 0.06),
        ("report.stepDuration", r.stepDuration, 0.15, 1.2),
        ("gait.comHeight", p.gait.comHeight, 0.15, 0.32),
        ("gait.stepHeight", p.gait.stepHeight, 0.0, 0.06),
        ("gait.torsoPitch", p.gait.torsoPitch, -0.3, 0.5),
        ("gait.strideFeedbackSteps", p.gait.strideFeedbackSteps, 2, 40),
        ("gait.strideFeedbackGain", p.gait.strideFeedbackGain, 0.0, 1.0),
        ("gait.swingSpeedLimit", p.gait.swingSpeedLimit, 0.0, 2.0),
        ("gait.strideScaleYInward", p.gait.strideScaleYInward, 0.5, 1.5),
        ("gait.previewHorizon", p.gait.previewHorizon, 0.3, 3.0),
        ("gait.startRampTime", p.gait.startRampTime, 0.05, 3.0),
        ("gait.queuedStrideGainX", p.gait.queuedStrideGainX, 0.5, 1.5),
        ("gait.queuedStrideOffsetX", p.gait.queuedStrideOffsetX, 0.0, 0.02),
    ]
    sv, ss = p.gait.strideScaleSpeeds, p.gait.strideScaleValues
    for name, v in (("gait.strideScaleSpeeds", sv), ("gait.strideScaleValues", ss)):
        if not (isinstance(v, list) and all(isinstance(x, (int, float)) and math.isfinite(x) for x in v)):
            raise bad(name, "must be a list of finite numbers")
    if len(sv) != len(ss):
        raise bad("gait.strideScaleValues", f"needs one value per speed in gait.strideScaleSpeeds ({len(sv)})")
    if any(b <= a for a, b in zip(sv, sv[1:], strict=False)) or any(x < 0 for x in sv):
        raise bad("gait.strideScaleSpeeds", "must be >= 0 and increasing")
    if not all(0.5 <= x <= 1.5 for x in ss):
        raise bad("gait.strideScaleValues", "values must be in [0.5, 1.5]")
    for name, v, lo, hi in checks:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            raise bad(name, f"= {v!r} must be in [{lo}, {hi}]")
    for grp in ("limits", "balance"):
        for f in dataclasses.fields(getattr(p, grp)):
            v = getattr(getattr(p, grp), f.name)
            if isinstance(v, bool):
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise bad(f"{grp}.{f.name}", f"= {v!r} must be a finite number >= 0")
    if p.limits.minFootSeparation >= p.limits.maxFootSeparation:
        raise bad("limits.minFootSeparation", "must be below limits.maxFootSeparation")
    return p


def params_from_dict(data: dict, where: str = "walk parameters") -> WalkParams:
    """Build parameters from nested tables; missing keys keep their defaults."""
    p = WalkParams()
    for gname, table in data.items():
        if gname not in _GROUPS:
            raise InputError(f"{where}: unknown table [{gname}] (expected one of {', '.join(_GROUPS)})")
        if not isinstance(table, dict):
            raise InputError(f"{where}: [{gname}] must be a table")
        grp = getattr(p, gname)
        checked = table_values(grp, table, name=lambda k, g=gname: f"{where}: {g}.{k}",
                               unknown=lambda k, g=gname: f"{where}: unknown field {g}.{k}", finite=False)
        for key, value in checked.items():  # ranges: validate_params
            setattr(grp, key, value)
    return validate_params(p, where)


def load_params(path: str | Path | None) -> WalkParams:
    """Read a parameter TOML file (None = defaults)."""
    if path is None:
        return WalkParams()
    return params_from_dict(read_toml(path), where=str(path))


_DOCS = {
    "report": "Report 4.2 optimisation subset (names as in the report).",
    "legJointHardness": "stiffness [0..1] of HipYawPitch, HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll",
    "heightPolygon": "swing height multipliers in (0,1) at 1/6..5/6 of single support",
    "polygonLeft": "lateral ZMP shifts [m] (+left) at 0, 1/3, 2/3, 1 of left single support; right = mirrored",
    "footYDistance": "lateral distance between the foot centres [m]",
    "doubleSupportRatio": "fraction of a step spent in double support",
    "xOffset": "ZMP reference ahead of the ankle [m]",
    "stepDuration": "duration of one step (single + double support) [s]",
    "gait": "Body height, swing height and preview control.",
    "limits": "Speed/acceleration limits of requests and step feasibility (m, rad, s).",
    "balance": "Sensor feedback and push recovery.",
}


def params_toml(p: WalkParams) -> str:
    """The parameters as a commented TOML document."""
    lines = ["# naokit walking-engine parameters (SI units: m, rad, s)", ""]
    for gname in _GROUPS:
        lines.append(f"# {_DOCS[gname]}")
        lines.append(f"[{gname}]")
        for f in dataclasses.fields(getattr(p, gname)):
            v = getattr(getattr(p, gname), f.name)
            if isinstance(v, bool):
                s = "true" if v else "false"
            elif isinstance(v, list):
                s = "[" + ", ".join(repr(float(x)) for x in v) + "]"
            else:
                s = repr(v)
            doc = _DOCS.get(f.name)
            lines.append(f"{f.name} = {s}" + (f"  # {doc}" if doc else ""))
        lines.append("")
    return "\n".join(lines)


def write_params(path: str | Path, p: WalkParams) -> Path:
    return atomic_write_text(path, params_toml(p))
