"""The walking engine against the `Robot` port: gait -> leg IK -> joint commands, every cycle.
(Just over 500 lines: the cycle's steps are one state; each law lives in its own module.)

`WalkingEngine(robot, params)` drives any `naokit.robot.port.Robot` (the MuJoCo simulator
or a real-robot adapter) in its fixed control cycle `robot.dt`:

1. read the measured joint angles and the IMU; a torso tilt beyond `FALL_TILT` ends the
   walk (`fallen`), the legs are made soft and nothing else is commanded;
2. odometry from the measured angles and the support foot, its rotation from the gyro
   (`naokit.walk.odometry`, `naokit.walk.odometry_gyro`);
3. push recovery: (a) `balance.stepAdjustment`: the capture-point error of the body, estimated
   from the IMU (tilt relative to its running mean plus the gyro rate, as a rotation about the
   stance foot), moves the current swing foot's target if it is on the side the body falls to,
   else the next step (clipped to feasibility); (b) `balance.swingTiltCompensation`: the swing
   foot is placed from the *measured* torso (the plan's torso rotated about the stance sole by
   the tilt deviation, clipped to `maxTiltCompensation`), so a tipped robot still puts its foot
   on the floor where the plan wants it (20-25 N pushes); (c) optional
   (`balance.earlyTouchdownAccel`, off): a backward torso acceleration early in a swing puts the
   swing foot down at once; (d) `balance.impulseRecovery` (default on, `naokit.walk.push_recovery`):
   a push against the walking direction (accelerometer, as a velocity change; not while the lateral
   recovery slows the walk, `balance.impulseLateralGate`) enters the planned CoM state and the walked
   speed, the swing foot goes down early, the next steps go to the capture point;
4. stride feedback (`gait.strideFeedback`, default on, `naokit.walk.stride_feedback`): at
   each step the forward stride gain follows the odometry's progress against the commanded one;
5. the gait (`naokit.walk.gait`) gives the CoM, torso yaw and both sole poses in the plan
   frame; the torso is placed so the whole-body CoM (constant offset in the torso frame,
   from the nominal stance) is at the planned CoM at height `gait.comHeight`;
6. analytic leg IK (`naokit.robot.ik.leg_ik`), the right leg with the left leg's HipYawPitch (one
   motor drives both); the swing foot moves along its path no faster than its joints can
   (`gait.swingSpeedLimit`, default on, `naokit.walk.swing_timing`);
7. gyro feedback (`balance.gyroFeedback`, default on): a low-pass-filtered torso rate is
   added to the pitch and roll of the ankles on the floor (damps the pendulum rocking);
8. `robot.command(targets, stiffness)` with `legJointHardness` on the leg joints.

The engine does not step the robot; `run()` does (cycle, then `robot.step()`). Joint calibration
is the robot's business: wrap the robot in `CalibratedRobot`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from naokit.robot.description import load_description
from naokit.robot.ik import leg_ik
from naokit.robot.kinematics import com_in_torso, pose_sole_to_torso, set_leg_angles
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES, Robot
from naokit.robot.postures import posture
from naokit.units import wrap_angle
from naokit.walk.footsteps import LEFT, RIGHT, Footstep, Pose2D, SpeedRequest, stride_scale_x
from naokit.walk.gait import UNLIMITED_DOUBLE_SUPPORT, Gait, GaitFrame
from naokit.walk.heading_hold import HeadingHold
from naokit.walk.lateral_recovery import LateralRecovery
from naokit.walk.odometry import Odometry, _rot_xy
from naokit.walk.params import WalkParams
from naokit.walk.push_recovery import ImpulseDetector, capture_step, omega
from naokit.walk.stride_feedback import StrideFeedback
from naokit.walk.swing_timing import SwingTiming

FALL_TILT = math.radians(50.0)  # torso roll or pitch beyond this = fallen
TILT_MEAN_TIME = 2.0  # [s] running mean of the torso tilt (step adjustment)
SUPPORT_HYSTERESIS = 1.2  # a foot becomes the support foot when it carries 1.2x the other's load
LEG_SUFFIXES = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")


def _pose_matrix(x: float, y: float, z: float, yaw: float, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    t = np.eye(4)
    t[:3, :3] = rz @ _rot_xy(roll, pitch)
    t[:3, 3] = (x, y, z)
    return t


def _inverse(t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


@dataclass
class CycleInfo:
    t: float  # gait time [s]
    phase: str
    support: str | None
    fallen: bool
    compute_s: float  # engine computation this cycle [s]


class WalkingEngine:
    """LIPM/ZMP preview walking for one robot; see the module docstring."""

    def __init__(self, robot: Robot, params: WalkParams | None = None, desc=None):
        self.robot = robot
        self.params = params or WalkParams()
        self.dt = float(robot.dt)
        self.desc = desc or load_description()
        self.base = posture("walkingStand").angles.copy()  # arms and head
        self.fallen, self.gait = False, None  # gait: a Gait once started
        self.odometry = Odometry(desc=self.desc, dt=self.dt)
        self.compute_times: list[float] = []
        self._gyro = np.zeros(3)
        self._com_offset = np.array([0.0, 0.0, -0.05])
        self._last_support = LEFT
        self._q_cmd = self.base.copy()
        self.adjustments, self.capture_error = 0, np.zeros(2)
        self._tilt_mean: np.ndarray | None = None
        self._acc_mean: np.ndarray | None = None
        self._acc_dev = np.zeros(2)
        self.touchdowns = 0  # early touch-downs (step timing, push recovery)
        self._touchdown_step, self._adjusted_step = -10, -1
        b = self.params.balance
        self.impulse = ImpulseDetector(b.impulseAccel, b.impulseAccelEnd, min_dv=b.impulseMinDv,
                                       forward_dv=b.impulseForwardDv)
        self._impulse_step = -10  # steps_taken at the last impulse recovery
        self.lateral = LateralRecovery()  # sideways push recovery (naokit.walk.lateral_recovery)
        self.stride = StrideFeedback.from_params(self.params)  # naokit.walk.stride_feedback
        self.heading, self.request = HeadingHold.from_params(self.params), None  # naokit.walk.heading_hold
        self._lag_mean: float | None = None  # running mean of measured - planned CoM along the heading [m]
        self._com_meas = np.zeros(2)  # CoM from the measured joints and IMU, plan frame [m]
        self._vel_meas = np.zeros(2)  # its velocity over the stance foot (low-passed) [m/s]
        self._rel_prev = None
        self._delayed = 0.0  # lift-off delay in the current double support [s]
        self._delay_step = -1
        self._stiffness, (self._lo, self._hi) = self._stiffness_vector(), self.desc.limits()
        lim = self.params.gait.swingSpeedLimit  # swing timing (naokit.walk.swing_timing), 0 = off
        self.swing = SwingTiming(lim, self.desc.velocities(), self.dt) if lim > 0 else None
        self.nominal = self._nominal_stance()

    # ---- set-up ---------------------------------------------------------------------------
    def _stiffness_vector(self) -> np.ndarray:
        s = np.full(len(JOINT_NAMES), 0.8)
        for side in "LR":
            for suf, h in zip(LEG_SUFFIXES, self.params.report.legJointHardness, strict=True):
                s[JOINT_INDEX[side + suf]] = h
        return s

    def torso_height(self) -> float:
        return self.params.gait.comHeight - self._com_offset[2]

    def _solve(self, torso: np.ndarray, feet: dict[str, np.ndarray],
               torso_for: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Joint targets (26,) for a torso pose (4x4) and sole poses (x, y, z, yaw) in the plan
        frame; `torso_for[side]` overrides the torso pose for one leg (tilt compensation)."""
        inv = _inverse(torso)
        q = self._q_cmd.copy()
        yaw = math.atan2(torso[1, 0], torso[0, 0])
        # feet parallel to the torso: HipYawPitch = 0 is exact (cheaper coupled IK mode)
        straight = all(abs(wrap_angle(feet[s][3] - yaw)) < 1e-9 for s in (LEFT, RIGHT))
        hyp = 0.0 if straight else None
        for side in (LEFT, RIGHT):
            f = feet[side]
            inv_s = _inverse(torso_for[side]) if torso_for and side in torso_for else inv
            sole = inv_s @ _pose_matrix(f[0], f[1], f[2], f[3])
            res = leg_ik(side, sole, hip_yaw_pitch=hyp, desc=self.desc)
            q = set_leg_angles(q, side, res.angles)
            hyp = res.angles[0]
        return q

    def _nominal_stance(self) -> np.ndarray:
        """Walking stance: feet at +-footYDistance/2, CoM over `xOffset`, at `comHeight`."""
        p = self.params
        half = p.report.footYDistance / 2.0
        feet = {LEFT: np.array([0.0, half, 0.0, 0.0]), RIGHT: np.array([0.0, -half, 0.0, 0.0])}
        q = self.base.copy()
        for _ in range(3):  # CoM offset depends on the stance: fixed point
            self._com_offset = com_in_torso(q, self.desc)
            torso = self._torso_matrix(np.array([p.report.xOffset, 0.0]), 0.0)
            self._q_cmd = q
            q = self._solve(torso, feet)
        self._q_cmd = q.copy()
        return q

    def _torso_matrix(self, com_xy: np.ndarray, yaw: float) -> np.ndarray:
        r = _pose_matrix(0.0, 0.0, 0.0, yaw, self.params.gait.torsoPitch)[:3, :3]
        off = r @ self._com_offset
        return _pose_matrix(com_xy[0] - off[0], com_xy[1] - off[1], self.params.gait.comHeight - off[2],
                            yaw, self.params.gait.torsoPitch)

    def start(self, transition_s: float = 1.0, settle_s: float = 0.5) -> None:
        """Move from the current posture to the walking stance, then start the gait standing."""
        q0 = np.asarray(self.robot.joint_angles(), dtype=float).copy()
        n = max(1, int(round(transition_s / self.dt)))
        for k in range(1, n + 1):
            f = k / n
            f = f * f * (3 - 2 * f)
            self.robot.command(q0 + f * (self.nominal - q0), self._stiffness)
            self.robot.step()
        for _ in range(max(0, int(round(settle_s / self.dt)))):
            self.robot.command(self.nominal, self._stiffness)
            self.robot.step()
            self.odometry.standstill(self.robot.imu())  # the gyro's zero-rate bias (odometry rotation)
        self._q_cmd = self.nominal.copy()
        self._init_gait()

    def _init_gait(self) -> None:
        p = self.params
        half = p.report.footYDistance / 2.0
        feet = {LEFT: Pose2D(0.0, half, 0.0), RIGHT: Pose2D(0.0, -half, 0.0)}
        com = self._measured_com_standing()
        self.gait = Gait(p, self.dt, feet, com)
        self.odometry = self.odometry.restarted()  # keeps the standstill gyro readings
        self.lateral = LateralRecovery()
        self.stride = StrideFeedback.from_params(self.params)
        self.heading, self.request = HeadingHold.from_params(self.params), None
        self._gyro[:] = 0.0
        self._tilt_mean = None
        self._acc_mean = None
        self._acc_dev = np.zeros(2)

    def _measured_com_standing(self) -> np.ndarray:
        """CoM (2,) in the plan frame from the measured joints, the feet where the plan put them."""
        q = np.asarray(self.robot.joint_angles(), dtype=float)
        imu = self.robot.imu()
        r = _rot_xy(imu.angle_x, imu.angle_y)
        com = r @ com_in_torso(q, self.desc)
        mid = 0.5 * (r @ pose_sole_to_torso(LEFT, q, self.desc)[:3, 3] + r @ pose_sole_to_torso(RIGHT, q, self.desc)[:3, 3])
        return (com - mid)[:2]

    # ---- requests -------------------------------------------------------------------------
    def set_speed(self, vx: float, vy: float, vtheta: float) -> SpeedRequest:
        """Walk at (vx [m/s], vy [m/s], vtheta [rad/s]); clipped to the limits (see `.clipped`)."""
        self._require_started()
        self.request = self.gait.set_speed(vx, vy, vtheta)  # the user's (the heading hold walks its own turn)
        return self.request

    def enqueue(self, steps: list[Footstep]) -> None:
        """Walk externally planned footsteps (the gait's command frame); infeasible ones raise
        `InfeasibleFootstep`."""
        self._require_started()
        self.gait.enqueue(steps)

    def stop(self) -> None:  # with the deceleration ramp
        self.set_speed(0.0, 0.0, 0.0)

    def halt(self) -> None:
        """Stop at once, without the acceleration ramp of `stop()` (see `Gait.halt`)."""
        self._require_started()
        self.gait.halt()
        self.request = None

    def _require_started(self) -> None:
        if self.gait is None:
            raise RuntimeError("WalkingEngine.start() must be called first")

    @property
    def standing(self) -> bool:
        return self.gait is not None and self.gait.standing

    def pose_after_step_preview(self) -> Pose2D:
        """Where the body will be after the current and the next planned step, in the
        odometry frame (the start pose for a path planner, report 6.1)."""
        self._require_started()
        g = self.gait
        rel = g.pose_after_step_preview().relative_to(g.body_pose())
        return self.odometry.torso.compose(rel)

    # ---- the cycle ------------------------------------------------------------------------
    def cycle(self) -> CycleInfo:
        """Compute and send one cycle of joint commands (does not step the robot)."""
        self._require_started()
        t0 = time.thread_time()
        g = self.gait
        p = self.params
        q_meas = np.asarray(self.robot.joint_angles(), dtype=float)
        imu = self.robot.imu()
        if self.fallen or abs(imu.angle_x) > FALL_TILT or abs(imu.angle_y) > FALL_TILT:
            if not self.fallen:
                self.fallen = True
                # hold where it lies, softly (protects the joints, as a NAO does when falling)
                self.robot.command(np.clip(q_meas, self._lo, self._hi), np.full(len(JOINT_NAMES), 0.1))
            return CycleInfo(g.t, "fallen", None, True, time.thread_time() - t0)
        a = min(1.0, self.dt / max(p.balance.gyroFilterTime, 1e-6))
        self._gyro += a * (np.asarray(imu.gyro, dtype=float) - self._gyro)

        if p.balance.headingHold:  # straight requests on the odometry's heading (naokit.walk.heading_hold)
            self.heading.cycle(self)
        frame = g.tick()
        self._update_acceleration(imu)
        tilt = np.array([imu.angle_y, imu.angle_x])  # (pitch, roll)
        if self._tilt_mean is None:
            self._tilt_mean = tilt.copy()
        self._tilt_mean += (self.dt / TILT_MEAN_TIME) * (tilt - self._tilt_mean)
        support = self._support_for_odometry(frame, self.robot.fsr())
        self.odometry.update(q_meas, imu.angle_x, imu.angle_y, support, imu.gyro)
        if p.balance.impulseRecovery:
            self._impulse_recovery(frame, q_meas, imu)
        if p.balance.stepAdjustment:
            self._step_adjustment(frame, q_meas, imu)
        if p.balance.lateralRecovery:
            self.lateral.cycle(self, frame, imu)
        if p.gait.strideFeedback:
            self.stride.cycle(self)

        torso = self._torso_matrix(frame.com, frame.torso_yaw)
        torso_for = None
        if p.balance.swingTiltCompensation and frame.support is not None and self._tilt_mean is not None:
            torso_for = {("right" if frame.support == LEFT else "left"): self._tilted_torso(torso, frame, imu)}
        solve = self._solve if self.swing is None else lambda *a: self.swing.solve(self, *a)  # swing timing
        q = solve(torso, frame.feet, torso_for)
        if p.balance.gyroFeedback:
            on_floor = [frame.support] if frame.support else [LEFT, RIGHT]
            for side in on_floor:
                pre = "L" if side == LEFT else "R"
                q[JOINT_INDEX[pre + "AnklePitch"]] += p.balance.gyroGainPitch * self._gyro[1]
                q[JOINT_INDEX[pre + "AnkleRoll"]] += p.balance.gyroGainRoll * self._gyro[0]
        q = np.clip(q, self._lo, self._hi)  # feedback may push an ankle past its limit
        self._q_cmd = q
        self.robot.command(q, self._stiffness)
        dt_c = time.thread_time() - t0
        self.compute_times.append(dt_c)
        return CycleInfo(frame.t, frame.phase, frame.support, False, dt_c)

    def _update_acceleration(self, imu) -> None:
        """The horizontal acceleration of the torso against its running mean (gravity-aligned
        frame with the torso's heading; low-passed with `balance.accelFilterTime`): a push shows
        here within a few cycles, long before it tilts the body."""
        a = (_rot_xy(imu.angle_x, imu.angle_y) @ np.asarray(imu.accel, dtype=float))[:2]
        if self._acc_mean is None:
            self._acc_mean = a.copy()
        self._acc_mean += (self.dt / TILT_MEAN_TIME) * (a - self._acc_mean)
        k = min(1.0, self.dt / max(self.params.balance.accelFilterTime, 1e-6))
        self._acc_dev += k * ((a - self._acc_mean) - self._acc_dev)

    def _tilted_torso(self, torso: np.ndarray, frame: GaitFrame, imu) -> np.ndarray:
        """The torso as it really is: the plan's torso rotated about the stance sole by the
        measured tilt deviation (IMU angles minus their running mean). Placing the swing foot
        from this torso puts it on the real floor where the plan wants it, even when the body
        is tipped over its stance foot (after a push)."""
        lim = self.params.balance.maxTiltCompensation
        dev_roll = float(np.clip(imu.angle_x - self._tilt_mean[1], -lim, lim))
        dev_pitch = float(np.clip(imu.angle_y - self._tilt_mean[0], -lim, lim))
        yaw = frame.torso_yaw
        cy, sy = math.cos(yaw), math.sin(yaw)
        rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        r_dev = rz @ _rot_xy(dev_roll, dev_pitch) @ rz.T
        st = frame.feet[frame.support]
        pivot = np.array([st[0], st[1], 0.0])
        out = torso.copy()
        out[:3, :3] = r_dev @ torso[:3, :3]
        out[:3, 3] = pivot + r_dev @ (torso[:3, 3] - pivot)
        return out

    def _support_for_odometry(self, frame: GaitFrame, fsr) -> str:
        """The foot carrying clearly more weight (FSR sums, hysteresis factor 1.2)."""
        fl, fr = float(np.sum(fsr.left)), float(np.sum(fsr.right))
        if fl > SUPPORT_HYSTERESIS * fr:
            self._last_support = LEFT
        elif fr > SUPPORT_HYSTERESIS * fl:
            self._last_support = RIGHT
        return self._last_support

    def _impulse_recovery(self, frame: GaitFrame, q_meas: np.ndarray, imu) -> None:
        """Impulse push recovery (see `naokit.walk.push_recovery`): the push's velocity change
        along the heading enters the planned CoM and the walked speed, the planned CoM moves to
        the measured one (less the walk's usual tracking lag); the swing foot (in double
        support: the next step) goes to the capture point at its touch-down."""
        g = self.gait
        u = np.array([math.cos(frame.torso_yaw), math.sin(frame.torso_yaw)])
        if frame.support is not None:
            side = frame.support
        elif frame.phase.startswith("doubleSupport"):
            side = RIGHT if frame.phase.endswith("Right") else LEFT
        else:
            side = self._last_support
        r = _rot_xy(imu.angle_x, imu.angle_y)
        rel = (r @ (com_in_torso(q_meas, self.desc) - pose_sole_to_torso(side, q_meas, self.desc)[:3, 3]))[:2]
        c, s = math.cos(frame.torso_yaw), math.sin(frame.torso_yaw)
        rel_plan = np.array([c * rel[0] - s * rel[1], s * rel[0] + c * rel[1]])
        self._com_meas = frame.feet[side][:2] + rel_plan
        if self._rel_prev is not None and self._rel_prev[0] == side:  # CoM velocity over the stance foot
            k = min(1.0, self.dt / max(self.params.balance.accelFilterTime, 1e-6))
            self._vel_meas += k * ((rel_plan - self._rel_prev[1]) / self.dt - self._vel_meas)
        self._rel_prev = (side, rel_plan)
        lag = float(u @ (self._com_meas - g.controller.com))
        b = self.params.balance
        acc = float(self._acc_dev[0]) if g.speed.vx <= b.impulseMaxSpeed else 0.0
        if b.impulseLateralGate and self.lateral.active(g.steps_taken) and not self.impulse.active:
            acc = 0.0  # the lateral recovery's own slow-down is not a frontal push
        dv = self.impulse.update(acc, self.dt)
        recovering = self.impulse.pushes > 0 and g.steps_taken <= self._impulse_step + b.captureSteps
        if dv == 0.0 and not recovering:
            if self._lag_mean is None:
                self._lag_mean = lag
            else:
                self._lag_mean += (self.dt / TILT_MEAN_TIME) * (lag - self._lag_mean)
            return
        if dv != 0.0:
            g.add_com_velocity(u * dv)
            if dv < 0:
                g.reduce_speed(dv)
            self._impulse_step = g.steps_taken
            if (b.impulseTouchdown and frame.support is not None and frame.swing_fraction <= b.earlyTouchdownUntil
                    and g.steps_taken > self._touchdown_step + 2 and g.touch_down_now(b.earlyTouchdownTime, 0.0)):
                self.touchdowns += 1  # then closing steps (the capture steps place them)
                self._touchdown_step = g.steps_taken
        elif b.captureFollow:  # after the push, for `captureSteps` steps: the plan's velocity is the measured one
            g.add_com_velocity(u * float(u @ (self._vel_meas - g.controller.com_vel)))
        g.hold_speed()
        if dv != 0.0 or b.captureFollow:  # the plan's CoM is the measured one (less the usual lag)
            g.controller.shift(u * (lag - (self._lag_mean or 0.0)))
        self._place_capture_step(u)

    def _place_capture_step(self, u: np.ndarray) -> None:
        g, p = self.gait, self.params
        b = p.balance
        if not g.steps or g._start is not None:
            return
        w = omega(p.gait.comHeight)
        xi = float(u @ (self._com_meas + (self._vel_meas if b.captureMeasuredVelocity else g.controller.com_vel) / w))
        if self._delay_step != g.steps_taken:
            self._delay_step, self._delayed = g.steps_taken, 0.0
        tstep = p.report.stepDuration
        length = g.speed.vx * tstep * stride_scale_x(p, g.speed.vx)
        cur = g.steps[0]
        if cur.t_lift <= g.t < cur.t_touch - b.captureMinRemaining and cur.abort is None:
            step, stance, redirect = cur, cur.support, True
        elif g.t >= cur.t_touch and len(g.steps) > 1:
            step, stance, redirect = g.steps[1], cur.target, False
            behind = float(u @ np.array([stance.x, stance.y])) + p.report.xOffset - b.captureZmpBack - xi
            if behind > 0 and self._delayed < b.captureMaxDelay:  # the capture point is behind the new
                g.delay_lift_off(self.dt)  # stance sole: stay in double support (the rear foot holds it)
                self._delayed += self.dt
                return
        else:
            return
        stance_zmp = float(u @ np.array([stance.x, stance.y])) + p.report.xOffset
        x = capture_step(xi, stance_zmp, step.t_touch - g.t, w, length, tstep, -b.captureStepMaxBack,
                         b.captureStepMaxX, b.captureZmpBack, b.captureZmpFront) - p.report.xOffset
        along = float(u @ np.array([step.target.x, step.target.y]))
        tgt = Pose2D(step.target.x + u[0] * (x - along), step.target.y + u[1] * (x - along), step.target.theta)
        if redirect:
            g.redirect_swing(tgt, b.captureMinRemaining)
        else:
            g.override_next_step(tgt)

    def _step_adjustment(self, frame: GaitFrame, q_meas: np.ndarray, imu) -> None:
        """Capture-point step adjustment.

        The deviation of the body from the plan is estimated from the IMU only: the torso
        tilt relative to its slow running mean (the walk's own mean lean and the filter's
        bias drop out) and the filtered gyro rate, both as a rotation of the body about the
        stance ankle at `comHeight`. The capture-point error e = h (tilt + rate / omega)
        (omega = sqrt(g / h)) moves the swing foot when it is on the side the body is
        falling to (and forwards/backwards in any case); otherwise it is kept for the next
        step. Small errors (below `captureThreshold`) are normal walking and ignored."""
        p = self.params
        g = self.gait
        h = p.gait.comHeight
        tilt = np.array([imu.angle_y, imu.angle_x])
        omega = math.sqrt(9.81 / h)
        dev = tilt - self._tilt_mean
        rate = np.array([self._gyro[1], self._gyro[0]])
        # pitch forward -> +x, roll positive (left side up) -> falling to the right (-y)
        pos_body = h * np.array([dev[0], -dev[1]])
        vel_body = h * np.array([rate[0], -rate[1]])
        e_body = pos_body + vel_body / omega
        self.capture_error = e_body
        b = p.balance
        if (b.earlyTouchdownAccel > 0 and frame.support is not None and self._acc_dev[0] < -b.earlyTouchdownAccel
                and frame.swing_fraction <= b.earlyTouchdownUntil and g.steps_taken > self._touchdown_step + 2
                and g.touch_down_now(b.earlyTouchdownTime)):
            self.touchdowns += 1  # one per push: not again within the next two steps
            self._touchdown_step = g.steps_taken
            return
        if frame.support is None or frame.swing_fraction > 0.6 or self._adjusted_step == g.steps_taken:
            return
        if g.steps_taken <= self._touchdown_step + 2:  # closing the feet after an early touch-down: the
            return  # tilt's running mean is stale then (the body rocks back forward)
        # normal walking rocks the estimate by ~15 mm forward and ~10 mm sideways: only react
        # to clear disturbances, sideways and forward/backward separately
        lateral = abs(e_body[1]) > p.balance.captureThreshold and not (
            p.balance.lateralRecovery and p.balance.lateralCaptureStep and self.lateral.active(g.steps_taken))
        forward = abs(e_body[0]) > 2.0 * p.balance.captureThreshold
        if not (lateral or forward):
            return
        if g.steps_taken <= self._impulse_step + 2:  # the impulse recovery has placed the steps
            forward = False
            if not lateral:
                return
        mask = np.array([1.0 if forward else 0.0, 1.0 if lateral else 0.0])
        c, s = math.cos(frame.torso_yaw), math.sin(frame.torso_yaw)

        def to_plan(v):
            v = v * mask
            return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])

        applied = g.adjust_steps(p.balance.captureGain * to_plan(e_body))
        self._adjusted_step = g.steps_taken
        if np.any(applied):
            self.adjustments += 1

    def run(self, seconds: float, on_cycle=None) -> int:
        """Cycle and step the robot for `seconds`; stops early when fallen. Returns cycles run."""
        n = int(round(seconds / self.dt))
        for k in range(n):
            info = self.cycle()
            if on_cycle is not None:
                on_cycle(info)
            if info.fallen:
                return k + 1
            self.robot.step()
        return n

    @property
    def phase(self) -> str:
        return UNLIMITED_DOUBLE_SUPPORT if self.gait is None else self.gait._frame(np.zeros(2)).phase
