"""Lateral push recovery: the sideways counterpart of `naokit.walk.push_recovery`.

Why (20 N / 0.1 s sideways pushes at 300 mm/s on the realistic MuJoCo NAO, tuning robot seeds
2000-2019, 3000-3019, 4000-4019 with push times from rng(2), rng(3), rng(4); 13 of 60 fell):
the IMU capture-point step adjustment of the engine already catches the sideways motion itself
(the swing foot or the next step goes up to 6 cm wider and the body's capture point is back
between the feet within two steps), but the walk goes on at the full forward speed while the
body rolls 10-15 deg and yaws +-15-20 deg over its feet; the forward steps then land on a
tipped body, the torso pitches a few degrees per step and the robot falls 1.2-2.4 s after the
push (all 13; traced cycle by cycle on 4016, pushed towards the stance side, and 2001, towards
the swing side: both fell forwards). Slowing the walk to 0.1 m/s 0.1 s after the push (a
by-hand experiment) kept the pitch within 5-9 deg in 9 of those 13.

What it does (`balance.lateralRecovery`, default on):

1. Detection: the lateral capture-point error of the body from the IMU,
   e = -h (roll deviation + roll rate / omega) (`tilt_capture_error`; the roll against its
   2 s running mean), beyond `lateralPushThreshold` (0.03 m; undisturbed walking at 300-350
   mm/s stays within 0.02 m on tuning seeds 2100-2101) marks a sideways push (about 0.1 s
   after it starts).
2. Speed: the walked forward speed drops at once to `lateralPushSpeed` (0.15 m/s) and is held
   there for `lateralHoldSteps` (4) steps, then ramps back to the request at `limits.maxAccX`.
3. Step timing (`lateralMaxDelay`, 0.3 s; 0 = off): in a double support of the recovery, while
   the error still points towards the old stance foot by more than `lateralDelayThreshold`
   (0.03 m), that foot carries the body: its lift-off waits (`Gait.delay_lift_off`, up to
   `lateralMaxDelay` per step) instead of lifting the loaded foot. Why (traced on tuning seeds
   4000-4079, 12000-12079, docs/walk.md): after a push towards the stance side the swing foot
   lands, but the body is still over the old stance foot (rolled 7-12 deg onto it, capture point
   within 1-3 cm of its ankle); the plan lifts that foot anyway, the body drops onto the
   unready side and rocks over both feet (roll +-10-18 deg) until it falls 1-2 s later.
4. Optional (`lateralCaptureStep`, off by default): the LIPM capture step
   (`lateral_capture_step`: the capture point predicted for the touch-down with the stance
   sole holding the ZMP as near to it as it can, plus the periodic gait's inward offset
   w / (1 + e^(omega T))) for the swing foot when the push goes towards its side; when it goes
   towards the stance side the swing foot cannot cross over it: it lands at its planned place
   and the next step (the other foot, now the outer one) takes the capture step. On the 60
   tuning pushes it survived fewer (36/60 from the measured CoM, 40/60 from the plan's capture
   point plus the IMU error; 53/60 with the step adjustment's clipped steps instead), so the
   step adjustment places the sideways steps by default.

The step laws are pure functions (no robot, no simulator); `LateralRecovery.cycle` is called by
the engine every cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from naokit.walk.footsteps import LEFT, Pose2D, SpeedState


def lateral_offset(width: float, step_time: float, w: float) -> float:
    """Periodic LIPM walking with the feet `width` [m] apart sideways, step time T, ZMP at the
    stance foot: at each touch-down the capture point lies w / (1 + e^(omega T)) inside (towards
    the other foot) of the new foot. (From xi_end - p = (xi_start - p) e^(omega T) with the
    offset alternating sides.)"""
    return width / (1.0 + math.exp(w * step_time))


def lateral_capture_step(xi: float, stance_y: float, side: float, remaining: float, w: float, width: float,
                         step_time: float, zmp_in: float, zmp_out: float, min_sep: float,
                         max_sep: float) -> tuple[float, float]:
    """Lateral place (1-D, the heading frame's y) for the swing foot: `side` +1 if it is the
    left foot (it steps towards +y of the stance foot at `stance_y`), -1 for the right. Until its
    touch-down in `remaining` [s] the stance sole holds the ZMP as close to the capture point
    `xi` as it can (`zmp_in` towards the swing side, `zmp_out` away from it). The target is the
    predicted capture point plus the periodic offset `lateral_offset` outwards; returns
    (target clipped to the separations [min_sep, max_sep] from the stance foot, unclipped)."""
    xi_td = predict_lateral(xi, stance_y, side, remaining, w, zmp_in, zmp_out)
    want = xi_td + side * lateral_offset(width, step_time, w)
    sep = min(max_sep, max(min_sep, side * (want - stance_y)))
    return stance_y + side * sep, want


def predict_lateral(xi: float, stance_y: float, side: float, t: float, w: float, zmp_in: float,
                    zmp_out: float) -> float:
    """LIPM: the lateral capture point after `t` [s] on the stance foot at `stance_y` whose sole
    holds the ZMP within `zmp_in` towards `side` and `zmp_out` away from it, as close to the
    capture point as it can (the ankle strategy): xi(t) = zmp + (xi - zmp) e^(omega t)."""
    lo, hi = sorted((stance_y - side * zmp_out, stance_y + side * zmp_in))
    zmp = min(hi, max(lo, xi))
    return zmp + (xi - zmp) * math.exp(w * max(0.0, t))


def tilt_capture_error(roll_dev: float, roll_rate: float, h: float, w: float) -> float:
    """Lateral capture-point error [m] (+ = towards the robot's left) of a body rotating about
    its stance ankle at height h: roll positive (left side up) moves it to the right."""
    return -h * (roll_dev + roll_rate / w)


@dataclass
class LateralRecovery:
    """Sideways push recovery state for one walk (see the module docstring)."""

    pushes: int = 0
    _until_step: int = -1  # recovering while gait.steps_taken <= this
    _dir: float = 0.0  # +1: the push moves the body towards +y (its left)
    _placed_step: int = -1
    delays: int = 0  # cycles of lift-off delay (step timing)
    _delay_step: int = -1
    _delayed: float = 0.0

    def active(self, steps_taken: int) -> bool:
        return self.pushes > 0 and steps_taken <= self._until_step

    def cycle(self, engine, frame, imu) -> None:
        g, p = engine.gait, engine.params
        b = p.balance
        if engine._tilt_mean is None:
            return
        h = p.gait.comHeight
        w = math.sqrt(9.81 / h)
        e = tilt_capture_error(imu.angle_x - float(engine._tilt_mean[1]), float(engine._gyro[0]), h, w)
        if not self.active(g.steps_taken) and abs(e) > b.lateralPushThreshold:
            self.pushes += 1
            self._dir = math.copysign(1.0, e)
            self._until_step = g.steps_taken + b.lateralHoldSteps
            if g.speed.vx > b.lateralPushSpeed:
                g.speed = SpeedState(b.lateralPushSpeed, g.speed.vy, g.speed.vtheta)
                g._dirty = True
        if not self.active(g.steps_taken):
            return
        g.hold_speed()
        if b.lateralMaxDelay > 0:
            self.delay(g, b, e, engine.dt)
        if b.lateralCaptureStep and g.steps_taken <= self._until_step - b.lateralHoldSteps + b.lateralCaptureSteps:
            self._place(engine, g, p, w, frame)

    def delay(self, g, b, e: float, dt: float) -> None:
        """Step timing: in double support, while the capture-point error `e` still points towards
        the old stance foot (beyond `lateralDelayThreshold`), that foot keeps the body: its lift-off
        waits (up to `lateralMaxDelay` per step) instead of lifting the foot that carries it."""
        if not g.steps or g._start is not None:
            return
        cur = g.steps[0]
        if g.t < cur.t_touch:
            return
        if self._delay_step != g.steps_taken:
            self._delay_step, self._delayed = g.steps_taken, 0.0
        old_side = -self.side_sign(cur.swing)  # the old stance foot lies towards -side of the new one
        if old_side * e > b.lateralDelayThreshold and self._delayed < b.lateralMaxDelay:
            g.delay_lift_off(dt)
            self._delayed += dt
            self.delays += 1

    def _place(self, engine, g, p, w: float, frame) -> None:
        """The LIPM capture step (see the module docstring) for the swing foot if the push goes
        towards its side, else for the next step (the other foot)."""
        b, rep, lim = p.balance, p.report, p.limits
        if not g.steps or g._start is not None:
            return
        yaw = frame.torso_yaw
        n = (-math.sin(yaw), math.cos(yaw))  # the heading frame's y axis in the plan frame

        def lat(x: float, y: float) -> float:
            return n[0] * x + n[1] * y

        # the measured capture point (CoM from the joint encoders and the IMU, its velocity over the
        # stance foot): the plan's own capture point already follows the ZMP of the steps placed here
        com, vel = engine._com_meas, engine._vel_meas
        xi = lat(com[0], com[1]) + lat(vel[0], vel[1]) / w
        cur = g.steps[0]
        tstep = rep.stepDuration
        args = (w, rep.footYDistance, tstep, b.lateralZmpIn, b.lateralZmpOut, lim.minFootSeparation,
                b.lateralMaxSeparation)
        side = self.side_sign(cur.swing)
        if cur.t_lift <= g.t < cur.t_touch - b.captureMinRemaining and cur.abort is None:
            st_y = lat(cur.support.x, cur.support.y)
            if side * self._dir > 0:  # towards the swing side: this foot steps out
                y, _ = lateral_capture_step(xi, st_y, side, cur.t_touch - g.t, *args)
                dy = y - lat(cur.target.x, cur.target.y)
                if abs(dy) > 1e-3:
                    g.redirect_swing(Pose2D(cur.target.x + n[0] * dy, cur.target.y + n[1] * dy, cur.target.theta),
                                     b.captureMinRemaining)
                return
            # towards the stance side: no crossing; the next step (the stance foot) steps out
            xi = predict_lateral(xi, st_y, side, cur.t_touch - g.t, w, b.lateralZmpIn, b.lateralZmpOut)
            t_from = cur.t_touch
        elif g.t >= cur.t_touch and -side * self._dir > 0:  # double support, the next swing foot is outside
            t_from = g.t
        else:
            return
        if len(g.steps) < 2:
            return
        nxt = g.steps[1]
        y, _ = lateral_capture_step(xi, lat(cur.target.x, cur.target.y), -side, nxt.t_touch - t_from, *args)
        dy = y - lat(nxt.target.x, nxt.target.y)
        if abs(dy) > 1e-3:
            g.override_next_step(Pose2D(nxt.target.x + n[0] * dy, nxt.target.y + n[1] * dy, nxt.target.theta))

    @staticmethod
    def side_sign(side: str) -> float:
        return 1.0 if side == LEFT else -1.0


__all__ = ["LateralRecovery", "lateral_capture_step", "lateral_offset", "predict_lateral", "tilt_capture_error"]
