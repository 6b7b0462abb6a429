"""Controllers that walk an engine along a path (report 6.2 and the approach it replaced).

`PatternFollower` feeds an engine's footstep queue (`WalkingEngine.enqueue`): at the start
N+1 steps (N = the steps that cover the engine's ZMP preview horizon, the report's
`theControllerParams.N + 1`), then, every control cycle, it tops the queue up to N+1 as
steps are taken. With the whole preview horizon filled the engine's ZMP preview sees the
real future steps instead of a planned stop. (Measured on a 1.5 m walk: a queue of only 2
or 4 steps also arrived within 3 cm without falling, because this engine re-plans its
preview at every step; so a short queue is not what made the report's robot sway - their
interface to the engine was never connected properly, as the report says.)

`WaypointController` is the reference the report replaced (Fig. 6.7): turn towards the next
waypoint (the path's corner points), walk with speed requests, turn on the spot at the goal.

Both drive a `naokit.walk.engine.WalkingEngine` through its public interface (`enqueue`,
`set_speed`, `stop`, `gait`); neither knows what the engine's robot port is connected to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from naokit.walk.footsteps import Pose2D, wrap
from naokit.walk.pattern_generator import PatternError, PatternGenerator, PatternParams, PlanePath


class PatternFollower:
    """Feeds an engine's footstep queue from a `PatternGenerator` (N+1 steps ahead)."""

    def __init__(self, engine, path: PlanePath, goal_heading: float | None = None,
                 pp: PatternParams | None = None):
        self.engine = engine
        gait = engine.gait
        if gait is None or not gait.standing:
            raise PatternError("the engine must be started and standing before a path is followed")
        self.gen = PatternGenerator(path, engine.params, dict(gait.command_feet), goal_heading, pp)
        self.target = self.gen.preview_steps + 1
        self.enqueued = 0
        self._fill()

    def _fill(self) -> None:
        need = self.target - len(self.engine.gait.queue)
        if need > 0 and not self.gen.done:
            steps = self.gen.next_steps(need)
            if steps:
                self.engine.enqueue([s.footstep() for s in steps])
                self.enqueued += len(steps)

    def update(self) -> None:
        """Call once per control cycle (before `engine.cycle()`)."""
        self._fill()

    def set_path(self, path: PlanePath, goal_heading: float | None = None) -> None:
        """New path (plan frame), e.g. the field path re-expressed after self-localisation;
        steps already queued are kept, the following ones converge to the new path."""
        if not self.gen.done:
            self.gen.set_path(path, goal_heading)

    @property
    def finished(self) -> bool:
        return self.gen.done and not self.engine.gait.queue and self.engine.standing


# ---- reference: turn to the next waypoint, walk with speed requests --------------------------
@dataclass
class WaypointParams:
    speed: float = 0.20  # forward request [m/s] (= PatternParams' 5 cm per 0.25 s step)
    turn_rate: float = 0.8  # max turn request [rad/s]
    turn_gain: float = 2.0  # [1/s] heading error -> turn rate
    turn_first: float = math.radians(20.0)  # turn on the spot when the heading error exceeds this
    reach: float = 0.10  # a waypoint counts as reached within this [m] (the last: `goal_reach`)
    goal_reach: float = 0.03
    heading_tol: float = math.radians(3.0)


class WaypointController:
    """The approach the report replaced: waypoints one by one, speed requests (Fig. 6.7)."""

    def __init__(self, engine, waypoints: np.ndarray, goal_heading: float, wp: WaypointParams | None = None):
        self.engine = engine
        self.wp = wp or WaypointParams()
        self.points = np.asarray(waypoints, dtype=float)[1:, :2]  # skip the start
        self.i = 0
        self.goal_heading = goal_heading
        self.state = "walk"
        self.anchor = Pose2D()  # plan frame -> waypoint frame

    def set_anchor(self, anchor: Pose2D) -> None:
        """Pose of the plan frame in the waypoints' frame (self-localisation)."""
        self.anchor = anchor

    def update(self) -> None:
        g = self.engine.gait
        if self.state == "done":
            return
        b = self.anchor.compose(g.body_pose())
        w = self.wp
        if self.state == "walk":
            tgt = self.points[self.i]
            d = math.hypot(tgt[0] - b.x, tgt[1] - b.y)
            last = self.i == len(self.points) - 1
            if d < (w.goal_reach if last else w.reach):
                if last:
                    self.state = "turn"
                else:
                    self.i += 1
                return self.update()
            err = wrap(math.atan2(tgt[1] - b.y, tgt[0] - b.x) - b.theta)
            vt = max(-w.turn_rate, min(w.turn_rate, w.turn_gain * err))
            vx = 0.0 if abs(err) > w.turn_first else w.speed * min(1.0, d / 0.2 if last else 1.0)
            self.engine.set_speed(vx, 0.0, vt)
        elif self.state == "turn":
            err = wrap(self.goal_heading - b.theta)
            if abs(err) < w.heading_tol:
                self.engine.stop()
                self.state = "done"
                return
            self.engine.set_speed(0.0, 0.0, max(-w.turn_rate, min(w.turn_rate, w.turn_gain * err)))

    @property
    def finished(self) -> bool:
        return self.state == "done" and self.engine.standing
