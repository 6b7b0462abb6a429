"""One walk on the simulator with a speed request (and an optional push), measured with the
simulator's ground truth: did it fall, what speed did it achieve, how much did the engine
compute per cycle. Used by `naokit walk run` and the walk benchmarks.

Achieved speed is measured in steady state, from `settle_s` after the start until the end,
with the ground truth sampled once per gait cycle (two steps): each cycle's torso
displacement is expressed in the robot's frame at the start of that cycle and the sum is
divided by the time, so vx, vy are the forward/sideways speed in the robot's own frame even
when its heading drifts; vtheta is the mean turn rate (drift included).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from naokit.walk import simio
from naokit.walk.engine import WalkingEngine
from naokit.walk.footsteps import wrap
from naokit.walk.params import WalkParams

# Start of the request walks: a lane clear of everything on the simulator field. The goal posts
# stand at x = +-4.5 m, |y| <= 1.0 m (hsl2026-small); a 30 s walk at 400 mm/s covers ~12 m and
# its heading drifts by up to ~0.2 rad (~1 m sideways), so the robot starts behind one goal line
# at y = 3 m (the touchline; MuJoCo's floor plane collides without bound). From (-4, 2) the
# drifting 350 mm/s walk of tuning seed 2004 ran into the far goal post after ~24 s and fell.
CLEAR_LANE_START = (-5.0, 3.0, 0.0)
GOAL_POST_NEAR = 0.5  # [m] a fall with the torso this close to a goal post counts as one at the post


def near_goal_post(x: float, y: float) -> bool:
    """Is the field point (x, y) [m] within `GOAL_POST_NEAR` of one of the simulator's goal posts?"""
    from naokit.sim import field as sf

    r = sf.GOAL_POST_DIAMETER / 2
    return any(math.hypot(x - sx * (sf.FIELD_LENGTH / 2 + r), y - sy * (sf.GOAL_INNER_WIDTH / 2 + r)) < GOAL_POST_NEAR
               for sx in (-1.0, 1.0) for sy in (-1.0, 1.0))


@dataclass
class RequestWalkResult:
    requested: tuple[float, float, float]  # (vx, vy, vtheta) [m/s, m/s, rad/s] after clipping
    clipped: bool
    seconds: float
    fell: bool
    fell_at_s: float | None
    achieved: tuple[float, float, float]  # steady-state (vx, vy, vtheta)
    speed_error_pct: float  # of the dominant component
    compute_median_ms: float
    compute_p95_ms: float
    cycle_ms: float
    push_n: float
    step_adjustments: int
    max_tilt_deg: float  # true torso tilt after the start
    end_xy: tuple[float, float] = (0.0, 0.0)  # true torso position at the end (or the fall) [m]
    at_goal_post: bool = False  # it fell within GOAL_POST_NEAR of a goal post (an obstacle in the lane)

    def to_json(self) -> dict:
        d = asdict(self)
        d["requested_mm_s_deg_s"] = [self.requested[0] * 1000, self.requested[1] * 1000, math.degrees(self.requested[2])]
        d["achieved_mm_s_deg_s"] = [self.achieved[0] * 1000, self.achieved[1] * 1000, math.degrees(self.achieved[2])]
        return d

    def text(self) -> str:
        r, a = self.to_json()["requested_mm_s_deg_s"], self.to_json()["achieved_mm_s_deg_s"]
        return (f"requested vx {r[0]:.0f} mm/s, vy {r[1]:.0f} mm/s, vtheta {r[2]:.1f} deg/s"
                + (" (clipped to the limits)" if self.clipped else "") + "\n"
                f"achieved  vx {a[0]:.0f} mm/s, vy {a[1]:.0f} mm/s, vtheta {a[2]:.1f} deg/s "
                f"(error {self.speed_error_pct:+.1f} %)\n"
                f"fell: {f'yes at {self.fell_at_s:.1f} s' if self.fell else 'no'}; max tilt {self.max_tilt_deg:.1f} deg; "
                f"push {self.push_n:.0f} N, step adjustments {self.step_adjustments}\n"
                f"engine compute per cycle: median {self.compute_median_ms:.3f} ms, p95 {self.compute_p95_ms:.3f} ms "
                f"of {self.cycle_ms:.0f} ms ({100 * self.compute_median_ms / self.cycle_ms:.1f} %)")


def walk_with_request(vx: float, vy: float, vtheta: float, seconds: float, offsets: str = "zero",
                      seed: int = 1, params: WalkParams | None = None, push_n: float = 0.0,
                      push_at_s: float | None = None, push_duration_s: float = 0.1,
                      push_direction: float = math.pi / 2, settle_s: float = 3.0,
                      start: tuple[float, float, float] = CLEAR_LANE_START, noise: bool = True) -> RequestWalkResult:
    """Walk for `seconds` with a request [m/s, m/s, rad/s]; push `push_n` [N] at `push_at_s`
    (default mid-walk) in direction `push_direction` [rad] relative to the robot's heading
    (default: from its right towards its left). The default start `CLEAR_LANE_START` keeps the
    walk clear of the goals and the ball (the floor plane is unbounded)."""
    from naokit.errors import InputError

    if not (math.isfinite(seconds) and seconds > 0):
        raise InputError(f"--seconds must be positive, got {seconds}")
    params = params or WalkParams()
    robot = simio.make_robot(simio.faults_for(offsets, seed), start, seed=seed, noise=noise)
    engine = WalkingEngine(robot, params)
    engine.start()
    req = engine.set_speed(vx, vy, vtheta)
    n = int(round(seconds / engine.dt))
    k_settle = min(n - 1, int(round(settle_s / engine.dt)))
    k_push = int(round((push_at_s if push_at_s is not None else seconds / 2) / engine.dt))
    pose0 = None
    body = np.zeros(2)  # summed body-frame displacement [m]
    turned = 0.0
    every = max(1, int(round(2 * params.report.stepDuration / engine.dt)))
    last = None
    k_last = k_settle
    fell_at = None
    max_tilt = 0.0
    for k in range(n):
        if k == k_settle:
            pose0 = simio.true_torso_pose(robot)
            last = pose0
        elif last is not None and (k - k_settle) % every == 0:
            cur = simio.true_torso_pose(robot)
            d = cur[:2] - last[:2]
            c, s = math.cos(last[2]), math.sin(last[2])
            body += (c * d[0] + s * d[1], -s * d[0] + c * d[1])
            turned += wrap(cur[2] - last[2])
            last = cur
            k_last = k
        if push_n > 0 and k == k_push:
            yaw = simio.true_torso_pose(robot)[2] + push_direction
            simio.push(robot, (push_n * math.cos(yaw), push_n * math.sin(yaw), 0.0), push_duration_s)
        info = engine.cycle()
        if info.fallen or robot.fallen():
            fell_at = k * engine.dt
            break
        robot.step()
        max_tilt = max(max_tilt, robot.torso_tilt())
    if fell_at is None and last is not None and last is not pose0:
        span = (k_last - k_settle) * engine.dt
        ach = (float(body[0] / span), float(body[1] / span), float(turned / span))
    else:
        ach = (0.0, 0.0, 0.0)
    reqv = (req.vx, req.vy, req.vtheta)
    i = int(np.argmax([abs(req.vx) / 0.3, abs(req.vy) / 0.1, abs(req.vtheta) / 1.0]))
    err = 100.0 * (ach[i] - reqv[i]) / reqv[i] if abs(reqv[i]) > 1e-9 else 0.0
    ct = np.asarray(engine.compute_times) * 1000.0
    end = simio.true_torso_pose(robot)
    return RequestWalkResult(reqv, req.clipped, seconds, fell_at is not None, fell_at, ach, float(err),
                             float(np.median(ct)) if len(ct) else 0.0,
                             float(np.percentile(ct, 95)) if len(ct) else 0.0, engine.dt * 1000.0,
                             push_n, engine.adjustments, math.degrees(max_tilt), (float(end[0]), float(end[1])),
                             fell_at is not None and near_goal_post(float(end[0]), float(end[1])))
