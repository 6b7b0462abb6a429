"""Footsteps: 2-D poses, feasibility, and the footstep planner for omnidirectional speed requests.

A foot pose is the ground projection of the ankle (x, y [m], yaw [rad]) in the engine's
*plan frame* (fixed to the floor where the walk started). The *body pose* is the midpoint of
the two feet with their mean yaw; a foot is placed at `body ⊕ (0, ±footYDistance/2, 0)`.

Speed requests (vx, vy, vtheta) are clipped to the limits (the clipping is reported in
`SpeedRequest.clipped`) and approached with the acceleration limits, one step at a time.
Sideways and turning motion use the *lead-foot rule*: a step with the foot on the side of the
motion takes the whole displacement of two steps, the other foot only closes up, so the feet
never cross or collide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from naokit.errors import InputError
from naokit.units import wrap_angle
from naokit.walk.params import WalkParams

LEFT, RIGHT = "left", "right"


def other(side: str) -> str:
    return RIGHT if side == LEFT else LEFT


wrap = wrap_angle  # [rad] -> [-pi, pi)


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position [m] and yaw [rad]."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0

    def compose(self, d: Pose2D) -> Pose2D:
        """self ⊕ d: `d` given in this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(self.x + c * d.x - s * d.y, self.y + s * d.x + c * d.y, wrap(self.theta + d.theta))

    def inverse(self) -> Pose2D:
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, wrap(-self.theta))

    def relative_to(self, ref: Pose2D) -> Pose2D:
        """This pose expressed in the frame of `ref` (ref^-1 ⊕ self)."""
        return ref.inverse().compose(self)

    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def point(self, dx: float, dy: float) -> np.ndarray:
        """A point given in this pose's frame, in the parent frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return np.array([self.x + c * dx - s * dy, self.y + s * dx + c * dy])


def midpose(a: Pose2D, b: Pose2D) -> Pose2D:
    """The body pose between two feet."""
    return Pose2D((a.x + b.x) / 2.0, (a.y + b.y) / 2.0, wrap(b.theta + wrap(a.theta - b.theta) / 2.0))


@dataclass(frozen=True)
class Footstep:
    """Place foot `side` at `pose` (plan frame)."""

    side: str
    pose: Pose2D


class InfeasibleFootstep(InputError):
    """A footstep the robot cannot make; the message says why."""


def check_footstep(step: Footstep, stance: Pose2D, params: WalkParams) -> str | None:
    """None if `step` (swing foot target) is reachable from the stance foot `stance`, else the reason."""
    if step.side not in (LEFT, RIGHT):
        return f"side must be 'left' or 'right', not {step.side!r}"
    if not all(math.isfinite(v) for v in (step.pose.x, step.pose.y, step.pose.theta)):
        return "pose is not finite"
    lim = params.limits
    rel = step.pose.relative_to(stance)
    sign = 1.0 if step.side == LEFT else -1.0
    lateral = sign * rel.y
    if rel.x > lim.maxStepX + 1e-9:
        return f"{rel.x * 1000:.0f} mm forward of the stance foot (max {lim.maxStepX * 1000:.0f} mm)"
    if rel.x < -lim.maxStepXBack - 1e-9:
        return f"{-rel.x * 1000:.0f} mm behind the stance foot (max {lim.maxStepXBack * 1000:.0f} mm)"
    if lateral < lim.minFootSeparation - 1e-9:
        return (f"feet only {lateral * 1000:.0f} mm apart sideways (min {lim.minFootSeparation * 1000:.0f} mm;"
                " the feet would collide or cross)")
    if lateral > lim.maxFootSeparation + 1e-9:
        return f"feet {lateral * 1000:.0f} mm apart sideways (max {lim.maxFootSeparation * 1000:.0f} mm)"
    if abs(rel.theta) > lim.maxStepTheta + 1e-9:
        return f"turns {math.degrees(abs(rel.theta)):.0f} deg against the stance foot (max {math.degrees(lim.maxStepTheta):.0f} deg)"
    return None


@dataclass
class SpeedRequest:
    """A request (vx, vy, vtheta) [m/s, m/s, rad/s] after clipping to the limits."""

    vx: float
    vy: float
    vtheta: float
    clipped: bool = False
    requested: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def is_zero(self) -> bool:
        return self.vx == 0.0 and self.vy == 0.0 and self.vtheta == 0.0


def clip_request(vx: float, vy: float, vtheta: float, params: WalkParams) -> SpeedRequest:
    """Clip a request to the speed limits; the translation keeps its direction (elliptic limit)."""
    for name, v in (("vx", vx), ("vy", vy), ("vtheta", vtheta)):
        if not math.isfinite(v):
            raise InputError(f"speed request {name} = {v!r} is not finite")
    lim = params.limits
    ax = lim.maxSpeedX if vx >= 0 else lim.maxSpeedXBack
    ay = lim.maxSpeedY
    norm = math.hypot(vx / ax, vy / ay) if ax > 0 and ay > 0 else 0.0
    cvx, cvy = (vx / norm, vy / norm) if norm > 1.0 else (vx, vy)
    cvt = max(-lim.maxSpeedTheta, min(lim.maxSpeedTheta, vtheta))
    clipped = norm > 1.0 + 1e-12 or cvt != vtheta
    return SpeedRequest(cvx, cvy, cvt, clipped, (vx, vy, vtheta))


def _approach(v: float, target: float, dv: float) -> float:
    return target if abs(target - v) <= dv else v + math.copysign(dv, target - v)


@dataclass
class SpeedState:
    """The filtered (acceleration-limited) body speed the planner is walking at."""

    vx: float = 0.0
    vy: float = 0.0
    vtheta: float = 0.0

    def toward(self, req: SpeedRequest, dt: float, params: WalkParams) -> SpeedState:
        lim = params.limits
        return SpeedState(_approach(self.vx, req.vx, lim.maxAccX * dt),
                          _approach(self.vy, req.vy, lim.maxAccY * dt),
                          _approach(self.vtheta, req.vtheta, lim.maxAccTheta * dt))

    def is_zero(self) -> bool:
        return abs(self.vx) < 1e-9 and abs(self.vy) < 1e-9 and abs(self.vtheta) < 1e-9


def stride_scale_x(params: WalkParams, vx: float) -> float:
    """The planned/requested forward step ratio of a speed request walked at `vx` [m/s]:
    `gait.strideScaleValues` at `gait.strideScaleSpeeds`, linear in between, constant beyond
    (`gait.strideScaleX` when the table is empty)."""
    g = params.gait
    if not g.strideScaleSpeeds:
        return float(g.strideScaleX)
    return float(np.interp(vx, g.strideScaleSpeeds, g.strideScaleValues))


def next_step_from_speed(swing: str, feet: dict[str, Pose2D], speed: SpeedState,
                         params: WalkParams, stride: float = 1.0) -> Footstep:
    """The footstep for `swing` that moves the body at `speed` for one step.

    The body pose of the step is the midpoint of the current feet advanced by one step of
    motion (lead-foot rule for vy and vtheta); the result is scaled back until feasible.
    A forward step is `stride` x `stride_scale_x` as long as the speed asks for
    (`stride`: the engine's stride feedback, `naokit.walk.stride_feedback`).
    """
    t = params.report.stepDuration
    half = params.report.footYDistance / 2.0
    sign = 1.0 if swing == LEFT else -1.0
    stance = feet[other(swing)]
    # the body frame is the stance foot moved half the foot distance inwards
    body = stance.compose(Pose2D(0.0, sign * half, 0.0))
    sx = stride_scale_x(params, speed.vx) * stride
    inward = 0.0  # the trailing step of a sideways walk: planned `strideScaleYInward` of its travel
    if speed.vy * sign < 0:
        sep = sign * feet[swing].relative_to(stance).y  # how far apart the feet are now (plan)
        inward = sign * (1.0 - params.gait.strideScaleYInward) * max(0.0, sep - 2.0 * half)
    for scale in (1.0, 0.8, 0.6, 0.4, 0.2, 0.0):
        dx = speed.vx * t * scale * (sx if speed.vx > 0 else 1.0)
        dy = 2.0 * speed.vy * t * scale if speed.vy * sign > 0 else inward
        dth = 2.0 * speed.vtheta * t * scale if speed.vtheta * sign > 0 else 0.0
        # half of the motion happened during the previous step, half during this one
        target_body = body.compose(Pose2D(dx, dy, dth))
        pose = target_body.compose(Pose2D(0.0, sign * half, 0.0))
        step = Footstep(swing, pose)
        if check_footstep(step, stance, params) is None:
            return step
    return Footstep(swing, body.compose(Pose2D(0.0, sign * half, 0.0)))


def closing_step(swing: str, feet: dict[str, Pose2D], params: WalkParams) -> Footstep:
    """The step that puts `swing` beside the stance foot (standing position)."""
    sign = 1.0 if swing == LEFT else -1.0
    stance = feet[other(swing)]
    return Footstep(swing, stance.compose(Pose2D(0.0, sign * params.report.footYDistance, 0.0)))


def step_speed(step: Footstep, feet: dict[str, Pose2D], params: WalkParams) -> SpeedState:
    """The body speed a footstep corresponds to (for reporting)."""
    before = midpose(feet[LEFT], feet[RIGHT])
    after_feet = dict(feet)
    after_feet[step.side] = step.pose
    after = midpose(after_feet[LEFT], after_feet[RIGHT])
    rel = after.relative_to(before)
    t = params.report.stepDuration
    return SpeedState(rel.x / t, rel.y / t, rel.theta / t)


def replace_pose(step: Footstep, pose: Pose2D) -> Footstep:
    return replace(step, pose=pose)
