"""Gait generator: footstep sequence with phases, ZMP reference, swing trajectories, CoM.

(Over 500 lines on purpose: the step list, push recovery's changes to it and the ZMP reference
over it are one state, `Gait`; splitting it would expose that state to other modules.)

Pure planning, no robot: every control cycle `Gait.tick()` advances the time by `dt` and
returns a `GaitFrame` (phase, CoM [m], torso yaw, both foot poses in the plan frame). The
robot side (IK, feedback, sensors) is `naokit.walk.engine`.

Phases (report 6.2):
- `unlimitedDoubleSupport` - standing, no step planned;
- `doubleSupportLeft` / `doubleSupportRight` - both feet on the floor while the ZMP moves
  *onto* the named foot (also the start-up ramp before the first step);
- `singleSupportLeft` / `singleSupportRight` - standing on the named foot, the other swings.
A step is [single support on the stance foot, then double support onto the swing foot].

ZMP reference: starts at the measured CoM and ramps (`gait.startRampTime`) onto the first
stance foot (a jump kicked the robot over in the feasibility probe); in single support it
follows `polygonLeft`/`polygonRight` (lateral shifts) at `xOffset` ahead of the ankle; in
double support it moves linearly from one foot to the next; when stopping it ends between
the feet. The CoM follows from the ZMP preview controller (`naokit.walk.lipm`).

Swing foot: horizontal motion with a quintic smoothstep (no velocity or acceleration at
lift-off and touch-down), height `stepHeight * PCHIP(heightPolygon)` over single support.

Footsteps come from the speed request (`set_speed`, acceleration-limited, see
`naokit.walk.footsteps`) or from the queue of externally planned footsteps (`enqueue`,
each checked against the foot it is planned from; infeasible ones raise
`InfeasibleFootstep` with the reason). Future steps are re-planned at every step start, so
a new request takes effect from the next step on.

Stride compensation: the simulated NAO walks longer steps than its legs are told to (the
position servos lag in the swing and overshoot at touch-down: +10-15 % on queued 3-6 cm
steps), so a forward step is planned `gait.strideScaleX` times as long as wanted - for speed
requests; queued footsteps also take off the constant part of the overshoot per step
(`gait.queuedStrideOffsetX`, `queuedStrideGainX`, see `to_plan`). Two frames: the *plan frame* (`feet`, what
the legs are told) and the *command frame* (`command_feet`, `body_pose()`: where the feet are
meant to land; the frame of `enqueue`). A step's forward distance from its stance foot is
`strideScaleX` x `stride_gain` times as long in the plan frame (the stride gain is the
engine's stride feedback, 1 without it; it applies to queued footsteps as to speed steps, and
each planned step keeps the gain it was planned with, so the command frame stays where the
feet are meant to land when the gain changes); sideways and turning parts and backward steps
are the same in both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from naokit.walk.footsteps import (
    LEFT,
    RIGHT,
    Footstep,
    InfeasibleFootstep,
    Pose2D,
    SpeedRequest,
    SpeedState,
    check_footstep,
    clip_request,
    closing_step,
    midpose,
    next_step_from_speed,
    other,
    wrap,
)
from naokit.walk.lipm import PreviewController, preview_gains
from naokit.walk.params import WalkParams

UNLIMITED_DOUBLE_SUPPORT = "unlimitedDoubleSupport"
PHASES = (UNLIMITED_DOUBLE_SUPPORT, "singleSupportLeft", "singleSupportRight",
          "doubleSupportLeft", "doubleSupportRight")


def single_support(side: str) -> str:
    return "singleSupportLeft" if side == LEFT else "singleSupportRight"


def double_support(side: str) -> str:
    return "doubleSupportLeft" if side == LEFT else "doubleSupportRight"


@dataclass
class PlannedStep:
    """One step: single support on `support` while `swing` moves `start`->`target`, then
    double support onto the swing foot. Times [s] on the gait clock."""

    swing: str
    start: Pose2D  # swing foot before the step
    target: Pose2D  # swing foot after the step
    support: Pose2D  # stance foot
    t_lift: float  # single support starts
    t_touch: float  # single support ends, double support starts
    t_end: float  # double support ends (next step's lift-off)
    shift: tuple[float, float] = (0.0, 0.0)  # push-recovery change of the target [m], included in `target`
    shift_from: float = 0.0  # single-support fraction at which the change was made
    abort: tuple | None = None  # early touch-down: (time, swing foot (x, y, z, yaw) then)
    redirect: tuple | None = None  # capture step: (single-support fraction, swing foot (x, y) then)
    gain: float = 1.0  # the stride gain it was planned with (command frame <-> plan frame)


@dataclass
class GaitFrame:
    """What the gait wants at one control cycle (plan frame, SI)."""

    t: float
    phase: str
    support: str | None  # stance foot in single support, else None
    com: np.ndarray  # (2,) [m]
    com_vel: np.ndarray  # (2,) [m/s]
    zmp_ref: np.ndarray  # (2,) [m]
    torso_yaw: float  # [rad]
    feet: dict[str, np.ndarray]  # side -> (x, y, z, yaw) of the sole [m, rad]
    swing_fraction: float  # 0..1 in single support, else 0


_ZMP_KNOTS = (0.0, 1 / 3, 2 / 3, 1.0)  # single-support fractions of the ZMP polygon


def smoothstep5(f: np.ndarray | float):
    f = np.clip(f, 0.0, 1.0)
    return f * f * f * (10.0 + f * (-15.0 + 6.0 * f))


@dataclass
class _Start:
    t0: float
    t1: float
    p0: np.ndarray
    p1: np.ndarray


class Gait:
    """Footstep sequence + ZMP preview control for one walk, starting from standing feet."""

    def __init__(self, params: WalkParams, dt: float, feet: dict[str, Pose2D], com_xy: np.ndarray):
        self.params = params
        self.dt = float(dt)
        g = params.gait
        self.gains = preview_gains(dt, g.comHeight, g.previewHorizon, g.previewQe, g.previewR)
        self.controller = PreviewController(self.gains, com_xy)
        self.t = 0.0
        self.feet: dict[str, Pose2D] = dict(feet)  # feet on the floor (the swing foot's start), plan frame
        self.command_feet: dict[str, Pose2D] = dict(feet)  # the same feet in the command frame
        self.request = SpeedRequest(0.0, 0.0, 0.0)
        self.speed = SpeedState()  # committed filtered speed (of the current step)
        self.queue: list[Footstep] = []
        self.steps: list[PlannedStep] = []  # current step first, then the preview
        self._start: _Start | None = None
        self._stand_zmp = np.asarray(com_xy, dtype=float).copy()
        self._buffer = np.empty((0, 2))
        self._buffer_t0 = 0.0
        self._dirty = True
        self._open_ended = False
        self._pending_shift = np.zeros(2)
        self._next_override: Pose2D | None = None  # capture step for the next step (push recovery)
        self._no_accel_step = -1  # steps_taken during which a recovery holds the walked speed
        self._spare = max(1, int(round(params.report.stepDuration / dt)))  # samples beyond the horizon
        hp = params.report.heightPolygon
        self._height = PchipInterpolator([0.0, 1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6, 1.0], [0.0, *hp, 0.0])
        self.steps_taken = 0
        self.stride_gain = 1.0  # forward steps x this (the engine's stride feedback)
        self._queue_gain = 1.0  # the stride gain of the queued footsteps (see `enqueue`)
        self._hold = 0  # steps still to be closing steps (after an early touch-down)
        self._back_speed = 0.0  # ... or backward steps at this speed [m/s]

    # ---- requests -------------------------------------------------------------------------
    def set_speed(self, vx: float, vy: float, vtheta: float) -> SpeedRequest:
        """Request a body speed [m/s, m/s, rad/s]; returns it clipped (see `.clipped`)."""
        self.request = clip_request(vx, vy, vtheta, self.params)
        self._dirty = True
        return self.request

    def halt(self) -> None:
        """Emergency stop (instability stop): the request and the walked speed become zero at
        once (no deceleration ramp) and queued footsteps are dropped; the step in progress is
        finished, then the feet are brought together (`gait.stopSteps`)."""
        self.request = SpeedRequest(0.0, 0.0, 0.0)
        self.speed = SpeedState()
        self.queue.clear()
        self._dirty = True

    def enqueue(self, steps: list[Footstep]) -> None:
        """Append externally planned footsteps (command frame, see the module docstring); each
        must be feasible from the foot before it.

        Raises `InfeasibleFootstep` naming the step and the reason; nothing is queued then.
        """
        feet, cmd, nxt = self._feet_after_committed(command=True)
        if not self.queue:  # queued steps keep the stride gain of the time they were queued
            self._queue_gain = self.stride_gain
        for s in self.queue:
            cmd[s.side] = self.to_command(s.pose, feet[other(s.side)], cmd[other(s.side)], self._queue_gain)
            feet[s.side] = s.pose
            nxt = other(s.side)
        new = []
        for i, s in enumerate(steps):
            if nxt is not None and s.side != nxt:
                raise InfeasibleFootstep(f"footstep {i}: must move the {nxt} foot (feet alternate)")
            stance = other(s.side)
            why = check_footstep(s, cmd[stance], self.params)
            if why:
                raise InfeasibleFootstep(f"footstep {i} ({s.side} to x={s.pose.x:.3f} y={s.pose.y:.3f} m): {why}")
            planned = Footstep(s.side, self.to_plan(s.pose, cmd[stance], feet[stance], self._queue_gain))
            feet[s.side], cmd[s.side] = planned.pose, s.pose
            nxt = other(s.side)
            new.append(planned)
        self.queue.extend(new)
        self._dirty = True

    def to_plan(self, pose: Pose2D, stance_cmd: Pose2D, stance_plan: Pose2D, gain: float | None = None) -> Pose2D:
        """A swing-foot pose, command frame -> plan frame, given its stance foot in both;
        `gain`: the stride gain (default the current `stride_gain`)."""
        rel = pose.relative_to(stance_cmd)
        if rel.x > 0:
            g = self.params.gait  # affine: the overshoot has a constant part per step
            o, k, x0 = g.queuedStrideOffsetX, g.queuedStrideGainX, 2.0 * g.queuedStrideOffsetX
            x = (rel.x - o) / k if rel.x >= x0 else rel.x * (x0 - o) / (k * x0)
            rel = Pose2D(x * g.strideScaleX * (self.stride_gain if gain is None else gain), rel.y, rel.theta)
        return stance_plan.compose(rel)

    def to_command(self, pose: Pose2D, stance_plan: Pose2D, stance_cmd: Pose2D, gain: float | None = None) -> Pose2D:
        """The inverse of `to_plan`."""
        rel = pose.relative_to(stance_plan)
        if rel.x > 0:
            g = self.params.gait
            o, k, x0 = g.queuedStrideOffsetX, g.queuedStrideGainX, 2.0 * g.queuedStrideOffsetX
            x, p0 = rel.x / (g.strideScaleX * (self.stride_gain if gain is None else gain)), (x0 - o) / k
            rel = Pose2D(x * k + o if x >= p0 else x * k * x0 / (x0 - o), rel.y, rel.theta)
        return stance_cmd.compose(rel)

    def _feet_after_committed(self, command: bool = False):
        """Feet (plan frame) once the current step is done and the foot to move next; with
        `command`: (plan feet, command-frame feet, next foot)."""
        feet, cmd = dict(self.feet), dict(self.command_feet)
        nxt = None
        if self.steps:
            cur = self.steps[0]
            cmd[cur.swing] = self.to_command(cur.target, cur.support, cmd[other(cur.swing)], cur.gain)
            feet[cur.swing] = cur.target
            nxt = other(cur.swing)
        return (feet, cmd, nxt) if command else (feet, nxt)

    # ---- state ----------------------------------------------------------------------------
    @property
    def standing(self) -> bool:
        return not self.steps and self._start is None

    def wants_to_walk(self) -> bool:
        return bool(self.queue) or not self.request.is_zero() or not self.speed.is_zero()

    def pose_after_step_preview(self) -> Pose2D:
        """Body pose (command frame) once the current step and the next planned one are done."""
        feet = dict(self.command_feet)
        for s in self.steps[:2]:
            feet[s.swing] = self.to_command(s.target, s.support, feet[other(s.swing)], s.gain)
        return midpose(feet[LEFT], feet[RIGHT])

    def body_pose(self) -> Pose2D:
        """The body (mid-feet) pose in the command frame (the frame of queued footsteps)."""
        return midpose(self.command_feet[LEFT], self.command_feet[RIGHT])

    # ---- planning -------------------------------------------------------------------------
    def _feet_together(self, feet: dict[str, Pose2D]) -> bool:
        rel = feet[LEFT].relative_to(feet[RIGHT])
        return (abs(rel.x) < 0.005 and abs(rel.theta) < 0.02
                and abs(rel.y - self.params.report.footYDistance) < 0.005)

    def _plan(self, feet: dict[str, Pose2D], swing: str, speed: SpeedState, t: float,
              horizon_end: float, queue: list[Footstep]) -> list[PlannedStep]:
        """Steps from time `t` with foot `swing` next, until the preview horizon is covered."""
        p = self.params
        tstep = p.report.stepDuration
        tss = tstep * (1.0 - p.report.doubleSupportRatio)
        feet = dict(feet)
        out: list[PlannedStep] = []
        queue = list(queue)
        self._open_ended = True
        stop_budget = max(1, p.gait.stopSteps)
        hold = self._hold
        while t < horizon_end and len(out) < 64:
            gain = self.stride_gain
            if hold > 0 and not queue and (not self.request.is_zero() or not speed.is_zero()):
                hold -= 1  # after an early touch-down: step back (or close the feet) before walking on
                back = SpeedState(vx=-self._back_speed)
                fs = next_step_from_speed(swing, feet, back, p) if back.vx < 0 else closing_step(swing, feet, p)
                speed = SpeedState()  # then re-accelerate from standing
            elif queue:  # alternation was checked by `enqueue`
                fs = queue.pop(0)
                gain = self._queue_gain
            elif not self.request.is_zero() or not speed.is_zero():
                if out or self._no_accel_step < self.steps_taken:  # a recovery holds the next step's speed
                    speed = speed.toward(self.request, tstep, p)
                fs = next_step_from_speed(swing, feet, speed, p, self.stride_gain)
            elif not self._feet_together(feet) and stop_budget > 0:
                fs = closing_step(swing, feet, p)
                stop_budget -= 1
            else:
                self._open_ended = False
                break
            if not out and self._next_override is not None and fs.side == swing:
                fs = Footstep(fs.side, self._next_override)
            elif not out and np.any(self._pending_shift):
                shifted = Footstep(fs.side, Pose2D(fs.pose.x + self._pending_shift[0],
                                                   fs.pose.y + self._pending_shift[1], fs.pose.theta))
                if check_footstep(shifted, feet[other(swing)], p) is None:
                    fs = shifted
            out.append(PlannedStep(swing, feet[swing], fs.pose, feet[other(swing)], t, t + tss, t + tstep,
                                   gain=gain))
            feet[swing] = fs.pose
            swing = other(swing)
            t += tstep
        return out

    def _first_swing(self) -> str:
        r = self.request
        if self.queue:
            return self.queue[0].side
        if r.vy < 0 or (r.vy == 0 and r.vtheta < 0):
            return RIGHT
        return LEFT

    def _zmp_point(self, foot: Pose2D, side: str, frac: np.ndarray) -> np.ndarray:
        """ZMP reference (n, 2) on foot `side` at single-support fractions `frac`."""
        rep = self.params.report
        poly = rep.polygonLeft if side == LEFT else rep.polygonRight
        shift = np.interp(frac, _ZMP_KNOTS, poly)
        c, s = math.cos(foot.theta), math.sin(foot.theta)
        x0 = rep.xOffset
        out = np.empty((len(shift), 2))
        out[:, 0] = foot.x + c * x0 - s * shift
        out[:, 1] = foot.y + s * x0 + c * shift
        return out

    def _zmp_end(self, foot: Pose2D, side: str, end: int) -> np.ndarray:
        """`_zmp_point(foot, side, [0.0 or 1.0])[0]` (end 0 / -1) in scalars: np.interp gives
        the end values of the polygon exactly there."""
        rep = self.params.report
        shift = (rep.polygonLeft if side == LEFT else rep.polygonRight)[end]
        c, s = math.cos(foot.theta), math.sin(foot.theta)
        x0 = rep.xOffset
        return np.array([foot.x + c * x0 - s * shift, foot.y + s * x0 + c * shift])

    def _rest_zmp(self, feet: dict[str, Pose2D]) -> np.ndarray:
        b = midpose(feet[LEFT], feet[RIGHT])
        return b.point(self.params.report.xOffset, 0.0)

    def zmp_reference(self, times: np.ndarray) -> np.ndarray:
        """ZMP reference (n, 2) [m] at gait times `times` for the current plan."""
        times = np.asarray(times, dtype=float)
        n = len(times)
        if np.isnan(times).any():  # NaN is before no phase end, as +inf
            times = np.where(np.isnan(times), np.inf, times)
        if n > 1 and not (times[1:] >= times[:-1]).all():  # unsorted (or NaN): sort, then put back
            order = np.argsort(times, kind="stable")
            out = np.empty((n, 2))
            out[order] = self.zmp_reference(times[order])
            return out
        # times ascending: each phase below covers the times before its end that no earlier
        # phase covered, i.e. the next index range [k, e) (the same values as masking per phase)
        out = np.empty((n, 2))
        out[:] = self._stand_zmp
        k = 0
        st = self._start
        if st is not None:
            e = max(k, int(np.searchsorted(times, st.t1, "left")))
            if e > k:
                f = np.clip((times[k:e] - st.t0) / (st.t1 - st.t0), 0.0, 1.0)
                f = smoothstep5(f)
                out[k:e] = st.p0 + f[:, None] * (st.p1 - st.p0)
                k = e
        for i, s in enumerate(self.steps):
            sup = other(s.swing)
            e = max(k, int(np.searchsorted(times, s.t_touch, "left")))
            if e > k:
                frac = np.minimum(np.maximum((times[k:e] - s.t_lift) / (s.t_touch - s.t_lift), 0.0), 1.0)
                out[k:e] = self._zmp_point(s.support, sup, frac)
                k = e
            e = max(k, int(np.searchsorted(times, s.t_end, "left")))
            if e > k:
                p0 = self._zmp_end(s.support, sup, -1)
                if i + 1 < len(self.steps) or self._open_ended:
                    p1 = self._zmp_end(s.target, s.swing, 0)
                else:
                    feet = {s.swing: s.target, sup: s.support}
                    p1 = self._rest_zmp(feet)
                f = (times[k:e] - s.t_touch) / (s.t_end - s.t_touch)
                out[k:e] = p0 + f[:, None] * (p1 - p0)
                k = e
            if k >= n:
                break
        if self.steps and k < n:
            last = self.steps[-1]
            feet = {last.swing: last.target, other(last.swing): last.support}
            if self._open_ended:  # preview ran out of steps: hold on the last foot
                out[k:] = self._zmp_end(last.target, last.swing, 0)
            else:
                out[k:] = self._rest_zmp(feet)
        return out

    def _replan(self) -> None:
        """Re-plan the steps after the current one and refill the preview buffer."""
        n = self.gains.horizon + self._spare
        horizon_end = self.t + (n + 2) * self.dt
        if self.steps:
            cur = self.steps[0]
            feet, nxt = self._feet_after_committed()
            future = self._plan(feet, nxt, self.speed, cur.t_end, horizon_end, self.queue)
            self.steps = [cur] + future
        elif self._start is not None:
            self.steps = self._plan(self.feet, self._first_swing(), self.speed, self._start.t1,
                                    horizon_end, self.queue)
        times = self.t + self.dt * np.arange(1, n + 2)
        self._buffer = self.zmp_reference(times)
        self._buffer_t0 = self.t + self.dt
        self._dirty = False

    def _begin_step(self) -> None:
        """The current step's single support starts: commit it (speed, queue)."""
        cur = self.steps[0]
        self._pending_shift = np.zeros(2)
        self._next_override = None
        p = self.params
        if self._hold > 0 and not self.queue:
            self._hold -= 1
            self.speed = SpeedState()
        elif self.queue and self.queue[0].side == cur.swing and self.queue[0].pose == cur.target:
            self.queue.pop(0)
        elif (not self.request.is_zero() or not self.speed.is_zero()) and self._no_accel_step < self.steps_taken - 1:
            self.speed = self.speed.toward(self.request, p.report.stepDuration, p)
        self._dirty = True

    def touch_down_now(self, duration: float, back_speed: float | None = None) -> bool:
        """Push recovery by step timing: the swing foot goes straight down where it is now and
        lands `duration` [s] later; the walked speed drops to zero (it re-accelerates to the
        request) and the following steps are re-planned from the new feet. False if no swing."""
        if not self.steps or self._start is not None:
            return False
        cur = self.steps[0]
        if cur.abort is not None or not (cur.t_lift <= self.t < cur.t_touch - duration):
            return False
        foot = self._frame(np.zeros(2)).feet[cur.swing]
        cur.abort = (self.t, foot.copy())
        cur.target, cur.shift = Pose2D(float(foot[0]), float(foot[1]), float(foot[3])), (0.0, 0.0)
        ds = cur.t_end - cur.t_touch
        cur.t_touch = self.t + duration
        cur.t_end = cur.t_touch + ds
        self.speed = SpeedState()
        self._hold = self.params.balance.earlyTouchdownHoldSteps
        self._back_speed = self.params.balance.earlyTouchdownBackSpeed if back_speed is None else back_speed
        self._pending_shift = np.zeros(2)
        self._dirty = True
        return True

    def redirect_swing(self, target: Pose2D, min_remaining: float) -> bool:
        """Push recovery (capture step): the swing foot goes from where it is now to `target`
        (plan frame) over the rest of its swing; later calls in the same swing move only the
        target (call it every cycle with small changes). False (nothing changed) in double support or with less than `min_remaining` [s]
        of swing left."""
        if not self.steps or self._start is not None:
            return False
        cur = self.steps[0]
        if cur.abort is not None or not (cur.t_lift <= self.t < cur.t_touch - min_remaining):
            return False
        if cur.redirect is None:  # later calls in the same swing only move the target (small changes)
            now = self._frame(np.zeros(2))
            foot = now.feet[cur.swing]
            cur.redirect = (now.swing_fraction, (float(foot[0]), float(foot[1])))
        cur.target, cur.shift = Pose2D(float(target.x), float(target.y), cur.target.theta), (0.0, 0.0)
        self._dirty = True
        return True

    def override_next_step(self, target: Pose2D) -> bool:
        """Push recovery (capture step) in double support: the next step (the one after the
        current) goes to `target` (plan frame) instead of its planned place; following steps are
        planned from there. False if there is no next step."""
        if len(self.steps) < 2 or self._start is not None:
            return False
        self._next_override = Pose2D(float(target.x), float(target.y), self.steps[1].target.theta)
        self._dirty = True
        return True

    def add_com_velocity(self, dv: np.ndarray) -> None:
        """Push recovery: a measured velocity change of the body (plan frame) [m/s] enters the
        planned CoM state, so the plan continues from the pushed body."""
        self.controller.state[1] += np.asarray(dv, dtype=float)[:2]
        self._dirty = True

    def reduce_speed(self, dvx: float) -> None:
        """Push recovery: the walked forward speed drops by |dvx| (not below zero); it ramps
        back up to the request at `limits.maxAccX`."""
        if self.speed.vx > 0:
            self.speed = SpeedState(max(0.0, self.speed.vx - abs(dvx)), self.speed.vy, self.speed.vtheta)
            self._dirty = True

    def delay_lift_off(self, delay: float) -> bool:
        """Push recovery (step timing): in double support, the next lift-off (and every later
        step) comes `delay` [s] later; the ZMP reference moves onto the new stance foot that much
        more slowly. False outside double support."""
        if not self.steps or self._start is not None or self.t < self.steps[0].t_touch:
            return False
        cur = self.steps[0]
        cur.t_end += delay
        for s in self.steps[1:]:
            s.t_lift += delay
            s.t_touch += delay
            s.t_end += delay
        self._dirty = True
        return True

    def hold_speed(self) -> None:
        """Push recovery: the next step does not accelerate towards the request (called every
        cycle of a recovery)."""
        self._no_accel_step = self.steps_taken

    def adjust_steps(self, delta: np.ndarray) -> np.ndarray:
        """Push recovery: move footsteps by `delta` (2,) [m] (plan frame), clipped to
        `balance.maxStepAdjustment` and to feasibility. The current swing foot takes the
        whole shift if it is on the side of the lateral shift (else only the forward part),
        the rest moves the next step. Returns the total shift (current + next step)."""
        if not self.steps:
            return np.zeros(2)
        cur = self.steps[0]
        if cur.abort is not None:
            return np.zeros(2)
        lim = self.params.balance.maxStepAdjustment
        d = np.clip(np.asarray(delta, dtype=float), -lim, lim)
        c, s = math.cos(cur.support.theta), math.sin(cur.support.theta)
        lateral = -s * d[0] + c * d[1]  # in the stance foot's frame
        side_ok = (lateral > 0) == (cur.swing == LEFT)
        now = d if side_ok else np.array([c, s]) * (c * d[0] + s * d[1])
        applied = np.zeros(2)
        for scale in (1.0, 0.75, 0.5, 0.25):
            pose = Pose2D(cur.target.x + now[0] * scale, cur.target.y + now[1] * scale, cur.target.theta)
            if check_footstep(Footstep(cur.swing, pose), cur.support, self.params) is None:
                frac = float(np.clip((self.t - cur.t_lift) / (cur.t_touch - cur.t_lift), 0.0, 1.0))
                old = np.asarray(cur.shift)  # the engine changes a step at most once
                cur.target = pose
                cur.shift = (float(old[0] + now[0] * scale), float(old[1] + now[1] * scale))
                cur.shift_from = frac
                applied = now * scale
                break
        self._pending_shift = d - applied if not side_ok else np.zeros(2)
        self._dirty = True
        return applied + self._pending_shift

    # ---- the cycle ------------------------------------------------------------------------
    def tick(self) -> GaitFrame:
        """Advance one control cycle and return the targets for the new time."""
        p = self.params
        if self.standing and self.wants_to_walk():
            com = self.controller.com
            first = self._first_swing()
            t1 = self.t + p.gait.startRampTime
            p1 = self._zmp_point(self.feet[other(first)], other(first), np.array([0.0]))[0]
            self._start = _Start(self.t, t1, com, p1)
            self._dirty = True
        if self._start is not None and self.t >= self._start.t1 - 1e-9:
            self._start = None
            if self.steps:
                self._begin_step()
        if self.steps and self.t >= self.steps[0].t_end - 1e-9:
            done = self.steps.pop(0)
            self.command_feet[done.swing] = self.to_command(done.target, done.support,
                                                            self.command_feet[other(done.swing)], done.gain)
            self.feet[done.swing] = done.target
            self.steps_taken += 1
            if self.steps:
                self._begin_step()
            else:
                self._stand_zmp = self._rest_zmp(self.feet)
                self.speed = SpeedState()
            self._dirty = True
        if self._dirty or self._buffer_t0 > self.t + self.dt + 1e-9 or len(self._buffer) == 0:
            self._replan()
        # shift the buffer to the next sample
        k = int(round((self.t + self.dt - self._buffer_t0) / self.dt))
        if k > 0:
            self._buffer = self._buffer[k:]
            self._buffer_t0 += k * self.dt
            if len(self._buffer) < self.gains.horizon:
                self._replan()
        zmp_now = self._buffer[0].copy()
        self.controller.step(self._buffer)
        self.t += self.dt
        return self._frame(zmp_now)

    def swing_pose(self, s: PlannedStep, frac: float) -> np.ndarray:
        """The swing foot (x, y, z, yaw) of step `s` on its planned path at single-support
        fraction `frac` (0..1); the path of a step without early touch-down or capture-step
        redirect (`naokit.walk.swing_timing` moves along it at its own pace)."""
        p = self.params
        frac = min(1.0, max(0.0, float(frac)))
        h = float(smoothstep5((frac - p.gait.swingStart) / max(1e-6, p.gait.swingEnd - p.gait.swingStart)))
        dth = wrap(s.target.theta - s.start.theta)
        # a target changed mid-swing blends in smoothly from where the foot was
        g2 = float(smoothstep5((frac - s.shift_from) / max(1e-6, 1.0 - s.shift_from)))
        tx, ty = s.target.x - s.shift[0], s.target.y - s.shift[1]
        return np.array([s.start.x + h * (tx - s.start.x) + g2 * s.shift[0],
                         s.start.y + h * (ty - s.start.y) + g2 * s.shift[1],
                         p.gait.stepHeight * float(self._height(frac)),
                         wrap(s.start.theta + h * dth)])

    def _frame(self, zmp_now: np.ndarray) -> GaitFrame:
        p = self.params
        feet3 = {s: np.array([f.x, f.y, 0.0, f.theta]) for s, f in self.feet.items()}
        phase, support, frac = UNLIMITED_DOUBLE_SUPPORT, None, 0.0
        if self._start is not None:
            phase = double_support(other(self.steps[0].swing) if self.steps else LEFT)
        elif self.steps:
            s = self.steps[0]
            if self.t < s.t_touch:
                frac = float(np.clip((self.t - s.t_lift) / (s.t_touch - s.t_lift), 0.0, 1.0))
                support = other(s.swing)
                phase = single_support(support)
                if s.abort is not None:  # early touch-down: straight down from where the foot was
                    t_a, f_a = s.abort
                    down = float(smoothstep5((self.t - t_a) / max(1e-6, s.t_touch - t_a)))
                    feet3[s.swing] = np.array([f_a[0], f_a[1], f_a[2] * (1.0 - down), f_a[3]])
                    yl, yr = feet3[LEFT][3], feet3[RIGHT][3]
                    return GaitFrame(self.t, phase, support, self.controller.com, self.controller.com_vel,
                                     zmp_now, wrap(yr + wrap(yl - yr) / 2.0), feet3, frac)
                h = float(smoothstep5((frac - p.gait.swingStart) / max(1e-6, p.gait.swingEnd - p.gait.swingStart)))
                dth = wrap(s.target.theta - s.start.theta)
                if s.redirect is not None:  # capture step: from where the foot was to the new target
                    f0, (rx, ry) = s.redirect
                    g3 = float(smoothstep5((frac - f0) / max(1e-6, 1.0 - f0)))
                    feet3[s.swing] = np.array([rx + g3 * (s.target.x - rx), ry + g3 * (s.target.y - ry),
                                               p.gait.stepHeight * float(self._height(frac)),
                                               wrap(s.start.theta + h * dth)])
                    yl, yr = feet3[LEFT][3], feet3[RIGHT][3]
                    return GaitFrame(self.t, phase, support, self.controller.com, self.controller.com_vel,
                                     zmp_now, wrap(yr + wrap(yl - yr) / 2.0), feet3, frac)
                feet3[s.swing] = self.swing_pose(s, frac)
            else:
                phase = double_support(s.swing)
                feet3[s.swing] = np.array([s.target.x, s.target.y, 0.0, s.target.theta])
        yl, yr = feet3[LEFT][3], feet3[RIGHT][3]
        yaw = wrap(yr + wrap(yl - yr) / 2.0)
        return GaitFrame(self.t, phase, support, self.controller.com, self.controller.com_vel,
                         zmp_now, yaw, feet3, frac)


@dataclass
class GaitLog:
    """Arrays recorded by `run_gait` (for tests and plots)."""

    t: list[float] = field(default_factory=list)
    com: list[np.ndarray] = field(default_factory=list)
    zmp: list[np.ndarray] = field(default_factory=list)
    zmp_ref: list[np.ndarray] = field(default_factory=list)
    phase: list[str] = field(default_factory=list)
    support: list[str | None] = field(default_factory=list)
    feet: list[dict[str, np.ndarray]] = field(default_factory=list)


def run_gait(gait: Gait, cycles: int) -> GaitLog:
    """Tick a gait `cycles` times (no robot) and record what it planned."""
    log = GaitLog()
    for _ in range(cycles):
        fr = gait.tick()
        log.t.append(fr.t)
        log.com.append(fr.com)
        log.zmp.append(gait.controller.zmp)
        log.zmp_ref.append(fr.zmp_ref)
        log.phase.append(fr.phase)
        log.support.append(fr.support)
        log.feet.append({k: v.copy() for k, v in fr.feet.items()})
    return log
