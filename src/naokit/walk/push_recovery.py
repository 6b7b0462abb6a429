"""Impulse push recovery: an accelerometer estimate of a push's velocity change, fed into the
gait's CoM state, and capture-point step placement (LIPM).

Why (measured on frontal 20 N / 0.1 s pushes at 300 mm/s, `naokit walk bench push`): the push
takes ~0.36 m/s of forward speed off the body within the 0.1 s (2 N s on ~5.3 kg) while the
torso hardly tilts yet (the IMU tilt estimate moved < 2 cm of capture point in that time), but
the position-controlled legs keep driving the torso forward over the stance foot at the planned
0.3 m/s. Accelerating the stopped body back onto the plan needs the ZMP behind the heel: the
stance foot rolls onto its heel, the torso pitches back, and the next (planned, forward) step
lands 10 cm ahead of a CoM that is no longer coming - every frontal push fell.

What it does instead (`balance.impulseRecovery`, default on):

1. `ImpulseDetector`: the torso's horizontal acceleration against its running mean (the
   engine's `_acc_dev`, gravity-aligned, heading frame) beyond `impulseAccel` (2.5 m/s^2;
   normal walking at 300-350 mm/s stays within about +-1.4 m/s^2) starts a push; the samples
   since it left +-`impulseAccelEnd` are included, and the push ends when it is back within that
   band. Its integral is the push's velocity change dv (the accelerometer sees the external force
   F/m directly, long before the body tilts). A forward push's rebound (the body caught by the
   next step) is no frontal push: no backward window starts within `refractory` (0.4 s) of a
   forward acceleration beyond the start threshold or of a forward window whose integral reaches
   `forward_dv` (`impulseForwardDv`, 0.15 m/s: a push from behind that the legs partly resist
   stays below 2.5 m/s^2 - traced on tuning seed 4050, its catch then read as a frontal push,
   stopped the walk dead and the robot fell). In the engine no window starts either while the
   lateral recovery slows the walk (`impulseLateralGate`): its own slow-down decelerates the
   body by 2.5-3 m/s^2 (traced on tuning seeds 4000, 4008, 4025, 4068: the early touch-down
   that followed threw away the sideways step and all four fell).
2. Every cycle of the push, the gait's planned CoM velocity gets the same change (the plan
   follows the real body instead of dragging it back onto the old trajectory), and the walked
   speed drops by dv (never below zero, never raised), so the next steps are shorter and the
   speed ramps back up to the request at `limits.maxAccX`.
3. Capture-point step placement: the swing foot (or the next step, in double support) is put
   where the LIPM capture point of the corrected CoM state will be at its touch-down,
   `capture_step`, minus the offset the reduced speed's steady walk needs there, clipped to
   `captureStepMaxX` forward and `captureStepMaxBack` behind the stance foot (the latter beyond
   `limits.maxStepXBack`: a frontal push can put the step behind the stance foot).

All functions here are pure (no robot, no simulator); the engine calls them every cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = 9.81


def omega(com_height: float) -> float:
    """LIPM natural frequency sqrt(g / h) [1/s]."""
    return math.sqrt(GRAVITY / com_height)


def capture_point(com: float, com_vel: float, w: float) -> float:
    """Instantaneous capture point (divergent component of motion) xi = c + c' / omega."""
    return com + com_vel / w


def predict_capture_point(xi: float, zmp: float, w: float, t: float) -> float:
    """LIPM with the ZMP held at `zmp`: xi(t) = zmp + (xi(0) - zmp) e^(omega t)."""
    return zmp + (xi - zmp) * math.exp(w * t)


def steady_offset(step_length: float, step_time: float, w: float) -> float:
    """Capture point ahead of the newly placed foot at touch-down in periodic LIPM walking with
    step length L and step time T (ZMP at the stance foot): d = L / (e^(omega T) - 1). Placing
    the foot at (capture point - d) keeps walking at L per step; d = 0 stops in one step."""
    if step_length == 0.0:
        return 0.0
    return step_length / (math.exp(w * step_time) - 1.0)


def capture_step(xi: float, stance_zmp: float, remaining: float, w: float, next_step_length: float,
                 step_time: float, lo: float, hi: float, zmp_back: float = 0.0, zmp_front: float = 0.0) -> float:
    """Where to put the swing foot's ZMP point (1-D, along the walking direction): at the capture
    point predicted for its touch-down in `remaining` [s], less the steady offset for
    `next_step_length`, clipped to the stance-relative range [stance_zmp + lo, stance_zmp + hi].
    Until then the stance foot holds the ZMP as close to the capture point as its sole allows
    (`zmp_back` behind / `zmp_front` ahead of `stance_zmp`: the ankle strategy), so a capture
    point over the sole does not diverge."""
    zmp = min(stance_zmp + zmp_front, max(stance_zmp - zmp_back, xi))
    xi_td = predict_capture_point(xi, zmp, w, max(0.0, remaining))
    target = xi_td - steady_offset(next_step_length, step_time, w)
    return min(stance_zmp + hi, max(stance_zmp + lo, target))


@dataclass
class ImpulseDetector:
    """A push from the torso acceleration (1-D, the walking direction): `update(acc, dt)`
    returns the velocity change to apply this cycle (0 outside a push). `dv` is the total of
    the push in progress (or of the last one), `active` whether one is in progress."""

    start: float = 2.5  # |acceleration| that starts a push [m/s^2]
    end: float = 1.0  # |acceleration| below which it has ended [m/s^2]
    max_time: float = 0.3  # longest push window [s]
    backward_only: bool = True  # only pushes against the walking direction (see the module docstring)
    refractory: float = 0.4  # [s] no backward push within this time after a forward one (its rebound)
    min_dv: float = 0.08  # [m/s] a window counts as a push (and is acted on) once its integral exceeds this
    forward_dv: float = 0.0  # [m/s] a forward window integrating to this also starts the refractory time (0: off)
    active: bool = False
    dv: float = 0.0
    pushes: int = 0
    _pre: float = 0.0  # integral since |acc| left the band (before the start threshold)
    _elapsed: float = 0.0
    _sign: float = 0.0
    _confirmed: bool = False
    _since_forward: float = math.inf  # time since the last forward acceleration beyond `start` (or forward window)
    _fwd: float = 0.0  # integral of the forward window in progress (acceleration beyond `end`) [m/s]

    def update(self, acc: float, dt: float) -> float:
        if not math.isfinite(acc):
            return 0.0
        self._fwd = self._fwd + acc * dt if acc > self.end else 0.0
        forward = acc > self.start or (self.forward_dv > 0 and self._fwd > self.forward_dv)
        self._since_forward = 0.0 if forward else self._since_forward + dt
        if self.active:
            self._elapsed += dt
            if abs(acc) < self.end or acc * self._sign < 0 or self._elapsed > self.max_time:
                self.active = False
                self._pre = 0.0
                return 0.0
            self._pre += acc * dt
            if not self._confirmed:
                return self.update_confirm()
            out, self._pre = self._pre, 0.0
            self.dv += out
            return out
        if abs(acc) < self.end or (self.backward_only and (acc > 0 or self._since_forward < self.refractory)):
            self._pre = 0.0
            return 0.0
        if self._pre * acc < 0:  # the sign changed without going through the band
            self._pre = 0.0
        self._pre += acc * dt
        if abs(acc) > self.start:
            self.active, self._elapsed, self._sign = True, 0.0, math.copysign(1.0, acc)
            self._confirmed, self.dv = False, 0.0
            return self.update_confirm()
        return 0.0

    def update_confirm(self) -> float:
        """Until a window is confirmed: act once its integral exceeds `min_dv` (at once at its start,
        or later in it)."""
        if abs(self._pre) < self.min_dv:
            return 0.0
        self._confirmed = True
        self.pushes += 1
        out, self._pre = self._pre, 0.0
        self.dv += out
        return out
