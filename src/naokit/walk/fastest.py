"""The Fastest Walk test of the 2026 Humanoid Soccer League, in the simulator (an experiment
runner: it drives the MuJoCo NAO through `naokit.walk.simio`).

The robot stands behind one touchline, facing the field, and walks straight across it to
the other touchline. Distance: the field's width between the outer edges of the two
touchlines (`Field.width + Field.line_width`: 6.0 m on `hsl2026-small`), measured with the
torso, which starts on the outer edge of the near line and has finished when its ground
projection crosses the outer edge of the far line. The clock starts when the walk request is
made (the robot is already in its walking stance) and stops at the finish; the walk is
compared with the ideal time at `IDEAL_SPEED` (350 mm/s, the issue's target). The robot
walks at `speed` (default `FASTEST_SPEED`, 350 mm/s, see below) and holds its heading with its own
odometry: the engine's heading hold (`balance.headingHold`, `naokit.walk.heading_hold`: turn rate =
-`headingHoldGain` x odometry heading error, within +-`headingHoldMaxRate`) is switched on for the
run; the robot never sees the simulator's ground truth. A fall ends the run (`fell: true`, no time); a run that does not
finish within `timeout_s` is counted as not finished.

The walk crosses at x = `CROSS_X` (between the centre circle and the penalty area), so it
passes neither the ball on the centre mark nor a goal.

Default request `FASTEST_SPEED` = 350 mm/s, not the engine's `maxSpeedX` (400 mm/s): the test
scores a fall as a failure, and at 400 mm/s the realistic robots trip (the swing foot's toe
catches the floor while the swing leg lags its plan at the joints' velocity limits; the robot
pitches forward over it within ~0.7 s). On the tuning seeds 6000-6009 4 of 10 crossings fell at
400 mm/s before the stride feedback and 3 of the first 7 with it; at 350 mm/s 1 of 10 before
it (the stride feedback now walks a 350 mm/s request at ~360 mm/s instead of ~380). The
engine's `maxSpeedX` stays 400 mm/s; `--speed 400` is the faster, riskier variant. The two
crossings that still fell at 350 mm/s (seed 7005, tuning seed 6001) were the same trip; the
engine's swing timing (`naokit.walk.swing_timing`: the swing leg never commanded beyond its
joints' velocity limits) removed it on the tuning seeds (docs/walk.md).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from naokit.errors import InputError
from naokit.walk.params import WalkParams

IDEAL_SPEED = 0.35  # [m/s] the target speed; the ideal time is distance / this
FASTEST_SPEED = 0.35  # [m/s] the default request (see the module docstring)
CROSS_X = -2.0  # [m] field x of the walk (clear of the ball on the centre mark)


@dataclass
class FastestResult:
    field: str
    distance_m: float
    time_s: float | None  # None when it fell or did not finish
    fell: bool
    finished: bool
    mean_speed_mm_s: float | None
    ideal_time_s: float
    requested_mm_s: float
    clipped: bool
    seed: int
    lateral_drift_m: float  # true sideways offset at the end (or the fall)

    def to_json(self) -> dict:
        return asdict(self)

    def text(self) -> str:
        head = f"Fastest Walk on {self.field}: {self.distance_m:.2f} m touchline to touchline, request {self.requested_mm_s:.0f} mm/s" + (
            " (clipped to the limit)" if self.clipped else "")
        if self.fell:
            res = "FELL - run ended, no time"
        elif not self.finished:
            res = "did not finish in time"
        else:
            res = (f"{self.time_s:.2f} s ({self.mean_speed_mm_s:.0f} mm/s); ideal at {IDEAL_SPEED * 1000:.0f} mm/s: "
                   f"{self.ideal_time_s:.2f} s ({self.time_s - self.ideal_time_s:+.2f} s)")
        return f"{head}\n{res}; sideways drift {self.lateral_drift_m * 1000:.0f} mm (seed {self.seed})"


def field_crossing(field_name: str) -> tuple[float, float]:
    """(width between the touchlines' outer edges [m], y of the far line's outer edge) of a
    field model (`naokit.field`; an unknown name is its `InputError`)."""
    from naokit.field import load_field

    f = load_field(field_name)
    w = float(f.width + f.line_width)
    return w, w / 2


def fastest_walk(field_name: str = "hsl2026-small", speed: float | None = None, seed: int = 1,
                 params: WalkParams | None = None, timeout_s: float = 60.0, noise: bool = True) -> FastestResult:
    """One Fastest Walk run (see the module docstring); `speed` [m/s]."""
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine

    if not (math.isfinite(timeout_s) and timeout_s > 0):
        raise InputError(f"timeout must be positive, got {timeout_s}")
    width, half = field_crossing(field_name)
    params = (params or WalkParams()).copy()
    params.balance.headingHold = True  # one law for holding a straight line (naokit.walk.heading_hold)
    v = min(FASTEST_SPEED, params.limits.maxSpeedX) if speed is None else float(speed)
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"--speed must be a positive number, got {v}")
    robot = simio.make_robot(simio.faults_for("zero", seed), (CROSS_X, -half, math.pi / 2), seed=seed, noise=noise)
    engine = WalkingEngine(robot, params)
    engine.start()
    req = engine.set_speed(v, 0.0, 0.0)
    n = int(round(timeout_s / engine.dt))
    fell, finished, t_fin = False, False, None
    for k in range(n):
        info = engine.cycle()
        if info.fallen or robot.fallen():
            fell = True
            break
        robot.step()
        y = float(simio.true_torso_pose(robot)[1])
        if y >= half:
            finished, t_fin = True, (k + 1) * engine.dt
            break
    pose = simio.true_torso_pose(robot)
    drift = float(pose[0] - CROSS_X)
    mean = (width / t_fin * 1000.0) if finished else None
    return FastestResult(field_name, width, t_fin, fell, finished, mean, width / IDEAL_SPEED, req.vx * 1000.0,
                         bool(req.clipped), seed, drift)
