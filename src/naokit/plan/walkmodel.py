"""naokit's one walking-time model: how long a NAO needs to walk a path (planning and behaviour).

One set of figures, `WalkLimits`: top speeds forward / backward / sideways / turning and the
acceleration limits. `WalkLimits.from_walking_engine()` takes them from the walking engine's
request limits (`naokit.walk.params.LimitParams`: 0.32 / 0.15 / 0.15 m/s, 1.2 rad/s, 0.6 m/s^2,
3.0 rad/s^2); `WalkLimits.from_plan_config(cfg)` from the planner file's [walk_model] section
(the figures the rotation penalties were derived from). Two ways to use them:

- `walk_time(poses, limits)` - the analytic time of an (n, 3) pose path walked
  omnidirectionally (no accelerations): an omnidirectional walk moves forward, sideways and
  turns at the same time, each at its own top speed, so one segment from pose i to pose i+1
  (displacement in the robot frame at pose i, heading change the shorter way round) takes

      t = max(forward or backward distance / its speed, |sideways| / sideways_speed, |dtheta| / turn_speed).

  A 2-D path is walked the classic way (`turn_walk_turn`): turn on the spot towards the next
  corner, walk straight, turn to the goal heading at the end. This is how the planner
  benchmark judges the rotation-aware RRT.
- `simulate_walk(start, target, obstacles, limits, ctl)` - the same limits with accelerations
  and a path-following controller, integrated with a fixed step (what the ball-approach
  decision's model truth and the `naokit game` demo use):
  far from the target (> `omni_radius`) turn towards the next waypoint (on the spot while the
  heading error exceeds `turn_in_place`), walk forward with proportional heading correction,
  slow down near the final target; near the target approach omnidirectionally while turning to
  the final heading; done within `pos_tolerance` and `angle_tolerance`. Its waypoints come from
  the exact visibility-graph planner (`naokit.plan.visgraph`) around the obstacle discs
  (`waypoints`); an obstacle that contains the start or the goal is ignored.

Both are models: the walk measured on the simulator is the truth they are judged against
(`naokit.behavior.walkfit`, `naokit behavior decide-bench --truth sim`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from naokit.errors import InputError
from naokit.units import wrap_angle

# obstacle-free box for the follower's path search: the walker is not confined to the field
_FAR = (-1e3, 1e3, -1e3, 1e3)


@dataclass
class WalkLimits:
    """Speed [m/s, rad/s] and acceleration [m/s^2, rad/s^2] limits of the walk."""

    v_forward: float = 0.32
    v_backward: float = 0.15
    v_side: float = 0.15
    v_turn: float = 1.2
    a_xy: float = 0.6
    a_turn: float = 3.0

    @classmethod
    def from_walking_engine(cls, limits=None) -> WalkLimits:
        """The walking engine's request limits (`naokit.walk.params.LimitParams`; default: the
        engine's defaults)."""
        from naokit.walk.params import LimitParams

        lp = LimitParams() if limits is None else limits
        return cls(lp.maxSpeedX, lp.maxSpeedXBack, lp.maxSpeedY, lp.maxSpeedTheta,
                   min(lp.maxAccX, lp.maxAccY), lp.maxAccTheta)

    @classmethod
    def from_plan_config(cls, cfg) -> WalkLimits:
        """The [walk_model] speeds of a `PlanConfig` (accelerations: the defaults)."""
        return cls(cfg.forward_speed, cfg.backward_speed, cfg.sideways_speed, cfg.turn_speed)


# ------------------------------------------------------------------ analytic (pose paths)


def walk_time(path: np.ndarray, limits: WalkLimits) -> float:
    """Walking time [s] along an (n, 3) pose path, walked omnidirectionally (see module doc)."""
    p = np.asarray(path, dtype=float)
    if len(p) < 2:
        return 0.0
    lim = limits
    d = np.diff(p[:, :2], axis=0)
    c, s = np.cos(p[:-1, 2]), np.sin(p[:-1, 2])
    fx = c * d[:, 0] + s * d[:, 1]
    fy = -s * d[:, 0] + c * d[:, 1]
    dth = np.abs(wrap_angle(np.diff(p[:, 2])))
    tx = np.where(fx >= 0, fx / lim.v_forward, -fx / lim.v_backward)
    t = np.maximum(np.maximum(tx, np.abs(fy) / lim.v_side), dth / lim.v_turn)
    return float(t.sum())


def turn_walk_turn(path_xy: np.ndarray, start_theta: float, goal_theta: float) -> np.ndarray:
    """Poses for walking a 2-D path facing each segment (turns on the spot at the corners)."""
    p = np.asarray(path_xy, dtype=float)[:, :2]
    poses = [(p[0, 0], p[0, 1], start_theta)]
    for a, b in zip(p[:-1], p[1:], strict=True):
        if np.hypot(*(b - a)) < 1e-9:
            continue
        h = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
        poses.append((a[0], a[1], h))
        poses.append((b[0], b[1], h))
    poses.append((p[-1, 0], p[-1, 1], goal_theta))
    return np.array(poses)


# ------------------------------------------------------------------ simulated follower


@dataclass
class ControllerParams:
    dt: float = 0.1  # integration step [s]
    turn_in_place: float = 0.5  # heading error above which the robot turns on the spot [rad]
    omni_radius: float = 0.35  # final approach radius (omnidirectional) [m]
    waypoint_radius: float = 0.15  # switch to the next waypoint within this distance [m]
    pos_tolerance: float = 0.04  # [m]
    angle_tolerance: float = 0.12  # [rad]
    k_turn: float = 2.5  # heading P gain [1/s]
    k_pos: float = 1.5  # position P gain of the final approach [1/s]
    max_time: float = 90.0  # give up after this [s]


@dataclass
class WalkState:
    x: float
    y: float
    th: float
    vx: float = 0.0  # robot frame [m/s]
    vy: float = 0.0
    vth: float = 0.0


def waypoints(start, goal, obstacles) -> list[tuple[float, float]]:
    """Shortest waypoint list (goal included, start not) around `obstacles` ((x, y, r) discs the
    walker's centre must not enter, already inflated by the robot's radius). Obstacles that
    contain the start or the goal are ignored; without a path the goal alone is returned."""
    from naokit.plan.collision import DiscWorld
    from naokit.plan.visgraph import shortest_path

    s = np.asarray(start, dtype=float)[:2]
    g = np.asarray(goal, dtype=float)[:2]
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    keep = (np.hypot(*(obs[:, :2] - s).T) > obs[:, 2]) & (np.hypot(*(obs[:, :2] - g).T) > obs[:, 2])
    out = shortest_path(DiscWorld(obs[keep], _FAR, 1e-6), s, g)  # 1 um: tangent points outside
    if out is None:
        return [(float(g[0]), float(g[1]))]
    return [(float(x), float(y)) for x, y in out[1][1:]]


def _approach(cur: float, target: float, max_step: float) -> float:
    return cur + max(-max_step, min(max_step, target - cur))


def step_towards(state: WalkState, wps: list[tuple[float, float]], final_heading: float,
                 lim: WalkLimits, ctl: ControllerParams) -> bool:
    """Advance `state` by one step of `ctl.dt` along `wps` (consumed in place). Returns True
    when the final pose is reached."""
    while len(wps) > 1 and math.hypot(wps[0][0] - state.x, wps[0][1] - state.y) < ctl.waypoint_radius:
        wps.pop(0)
    tx, ty = wps[0]
    final = len(wps) == 1
    dx, dy = tx - state.x, ty - state.y
    dist = math.hypot(dx, dy)
    if final and dist < ctl.pos_tolerance and abs(wrap_angle(final_heading - state.th)) < ctl.angle_tolerance:
        state.vx = state.vy = state.vth = 0.0
        return True
    c, s = math.cos(state.th), math.sin(state.th)
    if final and dist < ctl.omni_radius:
        # omnidirectional final approach
        ex, ey = c * dx + s * dy, -s * dx + c * dy  # target in the robot frame
        cx, cy = ctl.k_pos * ex, ctl.k_pos * ey
        cth = ctl.k_turn * wrap_angle(final_heading - state.th)
    else:
        bearing = wrap_angle(math.atan2(dy, dx) - state.th)
        cth = ctl.k_turn * bearing
        if abs(bearing) > ctl.turn_in_place:
            cx = 0.0
        else:
            # slow down for the final target so the approach does not overshoot
            v_stop = math.sqrt(2 * lim.a_xy * max(dist - ctl.omni_radius * 0.5, 0.0)) if final else lim.v_forward
            cx = min(lim.v_forward, v_stop + 0.05) * math.cos(bearing)
        cy = 0.0
    # speed limits: elliptic in (x, y), separate forward/backward
    vxl = lim.v_forward if cx >= 0 else lim.v_backward
    scale = math.hypot(cx / vxl, cy / lim.v_side)
    if scale > 1.0:
        cx, cy = cx / scale, cy / scale
    cth = max(-lim.v_turn, min(lim.v_turn, cth))
    state.vx = _approach(state.vx, cx, lim.a_xy * ctl.dt)
    state.vy = _approach(state.vy, cy, lim.a_xy * ctl.dt)
    state.vth = _approach(state.vth, cth, lim.a_turn * ctl.dt)
    state.x += (c * state.vx - s * state.vy) * ctl.dt
    state.y += (s * state.vx + c * state.vy) * ctl.dt
    state.th = wrap_angle(state.th + state.vth * ctl.dt)
    return False


def simulate_walk(start: tuple[float, float, float], target: tuple[float, float, float], obstacles,
                  lim: WalkLimits | None = None, ctl: ControllerParams | None = None) -> float:
    """Simulated time [s] to walk from pose `start` to pose `target` around `obstacles` ((x, y, r),
    inflated); `ctl.max_time` if not reached."""
    lim = lim or WalkLimits()
    ctl = ctl or ControllerParams()
    wps = waypoints(start, target, obstacles)
    st = WalkState(*start)
    t = 0.0
    while t < ctl.max_time:
        if step_towards(st, wps, target[2], lim, ctl):
            return t
        t += ctl.dt
    return ctl.max_time


# ------------------------------------------------------------------ speed requests for a walking engine


@dataclass
class SpeedShaping:
    """How a path controller's speed becomes a walking-engine request, each behaviour frame.

    `forward`: the forward speed the controller may ask for [m/s] (None: the engine's limit).
    `turn_coupling`: while turning, the forward speed is kept inside the ellipse
    (vx / forward)^2 + (vtheta / v_turn)^2 <= 1 - a tight turn is walked slowly.
    `turn_filter`: each frame the turn request moves this fraction of the way to the controller's
    (1 = unfiltered; smaller values smooth a turn request that swings from frame to frame)."""

    forward: float | None = None
    turn_coupling: bool = False
    turn_filter: float = 1.0

    def __post_init__(self) -> None:
        if self.forward is not None and not (math.isfinite(self.forward) and self.forward > 0):
            raise InputError(f"speed shaping: forward must be a positive speed, got {self.forward}")
        if not (math.isfinite(self.turn_filter) and 0 < self.turn_filter <= 1):
            raise InputError(f"speed shaping: turn_filter must be in (0, 1], got {self.turn_filter}")

    def limits(self, lim: WalkLimits) -> WalkLimits:
        """The controller's limits: `lim` with the forward speed capped at `forward`."""
        if self.forward is None:
            return lim
        return WalkLimits(min(lim.v_forward, self.forward), lim.v_backward, lim.v_side, lim.v_turn, lim.a_xy,
                          lim.a_turn)

    def shape(self, vx: float, vy: float, vth: float, prev_vth: float,
              lim: WalkLimits) -> tuple[float, float, float]:
        """The request for the controller's (vx, vy, vth), given the previous frame's turn request."""
        vth = prev_vth + self.turn_filter * (vth - prev_vth)
        if self.turn_coupling and vx > 0:
            vx = min(vx, lim.v_forward * math.sqrt(max(0.0, 1.0 - (vth / lim.v_turn) ** 2)))
        return vx, vy, vth
