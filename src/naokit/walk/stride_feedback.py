"""Stride feedback: the forward step length corrected by the robot's own measured progress.

Why: the legs walk longer steps than they are told (the position servos overshoot at
touch-down), by an amount that differs from robot to robot. `gait.strideScaleX` (0.91) is one
fixed correction; with it, realistic robots at 350 mm/s walked +7 to +19 % too fast (ground
truth, tuning seeds 3000-3003), and the engine's leg odometry saw the same overshoot within a
few per cent (+3 to +15 %): the steps are really longer, not mis-measured.

The law (integral control of the stride, in log space so it is symmetric):
every `window` steps of steady forward walking, the measured forward progress M (the engine's
odometry: the torso's displacement expressed in its pose at the start of the window) is
compared with the commanded progress C (the walked speed of each step x the step duration);
the stride gain k (planned forward step = k x `strideScaleX` x request) becomes

    k <- clip(k x (C / M) ** gain, k_min, k_max).

With gain 1 one window removes a constant overshoot exactly; `gain` < 1 averages the
step-to-step noise of the odometry. `k_max` = 1: the feedback only shortens steps (allowed up
to 1.15 it lengthened them at 400 mm/s, where the odometry under-reads more than the legs
overshoot, and the held-out 400 mm/s falls went from 6 to 12 of 20). A window counts only when the walked speed was constant
and forward (>= `min_speed`) in all its steps and no push recovery acted (the engine tells:
`disturbed()`); otherwise it is dropped and a new one starts. Sideways and turning steps are
not touched; queued footsteps are planned with the gain k the feedback left (the gait's
`to_plan`), which does not change while footsteps are queued.

What it cannot fix: slip of the stance foot (the leg odometry does not see it) and the
odometry's own scale error (it under-read the true progress by ~3 % on the tuning seeds),
which therefore stays in the walked speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from naokit.walk.footsteps import Pose2D


@dataclass
class StrideFeedback:
    window: int = 6  # steps per measurement (even: left and right steps alike)
    gain: float = 0.5  # fraction (in log space) of the measured ratio applied per window
    k_min: float = 0.7
    k_max: float = 1.0  # never longer steps than the fixed scale: at 400 mm/s that doubled the falls
    min_speed: float = 0.1  # [m/s] only while walking forward at least this fast
    k: float = 1.0  # the stride gain
    updates: int = 0
    _start: Pose2D | None = None
    _speed: float = 0.0
    _commanded: float = 0.0
    _steps: int = 0
    history: list[float] = field(default_factory=list)  # measured / commanded per counted window
    _seen: tuple[int, int] = (-1, 0)  # (steps_taken, recovery events) at the last engine update

    @classmethod
    def from_params(cls, params) -> StrideFeedback:
        g = params.gait
        return cls(window=int(g.strideFeedbackSteps), gain=float(g.strideFeedbackGain))

    def cycle(self, engine) -> None:
        """The engine's hook, every cycle: at each new step the odometry pose and the walked
        speed go into `on_step`; a step with a push recovery (step adjustment, early
        touch-down, impulse or lateral recovery) or queued footsteps is `disturbed`. The
        gait walks the resulting stride gain."""
        g = engine.gait
        if g.steps_taken == self._seen[0]:
            return
        events = engine.adjustments + engine.touchdowns + engine.impulse.pushes + engine.lateral.pushes
        disturbed = (events != self._seen[1] or engine.lateral.active(g.steps_taken) or bool(g.queue)
                     or g.steps_taken <= engine._impulse_step + engine.params.balance.captureSteps + 1)
        self._seen = (g.steps_taken, events)
        g.stride_gain = self.on_step(engine.odometry.torso, g.speed.vx, engine.params.report.stepDuration, disturbed)

    def reset_window(self) -> None:
        self._start, self._steps, self._commanded = None, 0, 0.0

    def on_step(self, odometry_pose: Pose2D, walked_vx: float, step_duration: float, disturbed: bool) -> float:
        """Call at the start of every step (single support begins) with the odometry pose, the
        walked forward speed of the new step [m/s] and whether a recovery acted; returns k."""
        if disturbed or walked_vx < self.min_speed or (self._start is not None and walked_vx != self._speed):
            self.reset_window()
            if disturbed or walked_vx < self.min_speed:
                return self.k
        if self._start is None:
            self._start, self._speed, self._steps, self._commanded = odometry_pose, walked_vx, 0, 0.0
            self._commanded = walked_vx * step_duration
            return self.k
        if self._steps + 1 >= self.window:
            measured = odometry_pose.relative_to(self._start).x
            if measured > 0.0 and self._commanded > 0.0:
                ratio = measured / self._commanded
                self.history.append(ratio)
                self.k = min(self.k_max, max(self.k_min, self.k * math.exp(-self.gain * math.log(ratio))))
                self.updates += 1
            self._start, self._steps, self._commanded = odometry_pose, 0, walked_vx * step_duration
            return self.k
        self._steps += 1
        self._commanded += walked_vx * step_duration
        return self.k
