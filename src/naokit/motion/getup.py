"""Get-up motions from the front (prone) and from the back (supine), as keyframe motions
(`naokit.motion.keyframes`) on the `Robot` port.

The key postures are naokit's own, written for this robot's joint ranges and torques after
the sequence the teams' published get-up motions follow (B-Human/NaoTH: arms take the weight,
legs are pulled under the body, the robot rocks back onto its feet into a deep squat, then
stands up); from the back the robot first sits up on its arms behind it, spreads its legs like
a frog and tips forwards over them onto its front, and the front get-up follows (the teams'
other route from the back, rolling onto the front first; the sit-up is B-Human's: hips bridged
so the arms get under the back, then elbows and hips together).

Closed loop: the key frames after the rock back carry an abort gate (`KeyFrame.abort_tilt`):
when the IMU says the body is falling instead of rising (tilt beyond `ABORT_TILT`, or beyond
`FACE_DOWN_TILT` while rocking back), the motion stops and the fall guard's safe fall
(`naokit.motion.fall.FallGuard`) takes over until the robot lies still. The squat after the rock back waits
for the torso to be up by the accelerometer's gravity direction (`SQUAT_ACCEL_GATE`). While the squat closes and
the robot stands, the hips get sagittal feedback from the IMU pitch (`KeyFrame.balance`,
`BALANCE`): a torso pitching forwards is righted before it tips the robot over. The back motion's
tip onto the front is gated on the IMU pitch (`pitch_above`; `end_below`: a tip that never came
ends the motion), and lying down after it ends the motion when the torso rocks back up
(`stop_below`, `RISING_PITCH`).

Each back attempt tips with the next of `TIPS` (the sitting recovery with the next attempt's). A motion that ends on
the feet is over only after the robot has stood for `STAND_CONFIRM_S`; a robot that falls again meanwhile falls
safely and the get-up goes on (`relapses`).

Every lying state (`GetUp`): after a motion (ended, failed or aborted) the robot settles and the
engine reads the state again - front, back, left or right side (`lying_pose`, IMU), sitting
(upright but the feet unloaded, `on_feet`, FSRs) or on its feet - and plays the motion for it:
front get-up; back motion, then the front get-up; the side roll onto the front (`SIDE_ROLLS`);
from sitting the back motion's tip again (`_sitting`). Front/back attempts and side/sitting
recoveries have bounded budgets; the next front attempt plays the next rock back (`ROCK_BACK`); the front get-up
after a back motion that rolled the robot onto its front plays the first.

`lying_side(imu) -> "front" | "back" | None` (pitch only), `lying_pose(imu) -> front | back | left |
right | None`; `getup_frames(state, variant=0) -> list[KeyFrame]`; `GetUp(robot)` (`cycle()` True
while it runs, `read_state()`, `side`, `first_side`, `history`, `player`, `attempts`, `aborts`,
`rolls`, `side_rolls`, `sit_ups`, `relapses`, `confirm_t`, `done`).
"""

from __future__ import annotations

import math

import numpy as np

from naokit.motion.fall import STILL_RATE, STILL_S, FallGuard
from naokit.motion.keyframes import KeyFrame, KeyframePlayer, imu_tilt, pose, stiffness
from naokit.robot.port import Robot
from naokit.robot.postures import posture

SIDES = ("front", "back")
LYING = ("front", "back", "left", "right")  # every lying state `lying_pose` reads
LYING_TILT = math.radians(50.0)  # pitch beyond this (IMU angleY) = lying on the front/back
SAFE_FALL_MAX_S = 1.5  # [s] at most this long in the safe fall after an aborted motion
SETTLE_MAX_S = 1.0  # [s] at most this long waiting for the body to be still between two motions
# a tip forwards that has not come within its hold (the IMU pitch still below `ROLLED_TILT`) ends the back
# motion: the robot still sits up or has fallen back, and the state read next chooses the motion (the
# sitting recovery tries the tip again) instead of lying down backwards
TIP_GATE_ENDS = True
# the back motion ends with the robot tipped onto its front: chest down at least this far (IMU pitch)
ROLLED_TILT = math.radians(25.0)
# the tip onto the front goes on to the lying down the moment the IMU pitch passes this, while the body is
# still rotating forwards (`KeyFrame.advance_above`), not after the tip frame's full second: held longer, the
# piked posture either rolls the robot on over its head onto its back (torso tilt up to 150 deg) or, once the
# rotation has stopped on hands and feet, the hip extension levers the torso back up to sitting (traced on tuning
# seeds 400-449). On tuning seeds 400-449 and 1-40, 101-129 (back, realistic): 47/50 and 62/69 stood with 45 deg,
# 45/50 and 63/69 with 55 deg, 45/50 and 61/69 with 70 deg, 32/50 and 35/40 (1-40) with no early advance
TIP_ADVANCE = math.radians(45.0)
# lying down after the tip: a torso that rocks back up (IMU pitch below this) ends the back motion - the
# sitting recovery then catches it with the hands behind the hips and tips it again
RISING_PITCH = math.radians(20.0)
# a get-up is over once the robot has stood on its feet (tilt below LYING_TILT) for this long after the motion; a robot
# that falls again meanwhile (a squat or stand that tips over late) falls safely and the get-up goes on from where it
# lies, within the same budgets (0 = over the moment the motion ends on the feet, the previous behaviour)
STAND_CONFIRM_S = 2.0
# the soles carry the body: a standing NAO (5.3 kg) loads its FSRs with about 50 N, sitting on the floor
# with the legs out the feet carry only a part of the legs' weight
FEET_LOADED_N = 25.0


def lying_side(imu) -> str | None:
    """front / back from the IMU pitch alone (None otherwise, also on a side); see `lying_pose`."""
    if imu.angle_y > LYING_TILT:
        return "front"
    if imu.angle_y < -LYING_TILT:
        return "back"
    return None


def gravity_up(imu) -> tuple[float, float, float]:
    """The world's up direction in the torso frame (x forward, y left, z up) from the IMU angles
    (angleX = atan2(a_y, a_z), angleY = atan2(-a_x, hypot(a_y, a_z)) of the accelerometer at rest).
    Near pitch +-90 deg angleX is ill-defined, but its weight cos(angleY) is then about 0."""
    r, p = float(imu.angle_x), float(imu.angle_y)
    return -math.sin(p), math.sin(r) * math.cos(p), math.cos(r) * math.cos(p)


def lying_pose(imu) -> str | None:
    """How the robot lies, from the IMU: "front" (chest down), "back", "left" or "right" (lying on
    that side: roll beyond 90 deg to the left or right), or None when the torso is tilted less than
    `LYING_TILT` (upright: standing, squatting or sitting). The lying direction is the torso axis
    closest to the vertical among forward (x) and left (y)."""
    if imu_tilt(imu) < LYING_TILT:
        return None
    ux, uy, _ = gravity_up(imu)
    if abs(ux) >= abs(uy):
        return "front" if ux < 0 else "back"
    return "right" if uy > 0 else "left"


def on_feet(fsr) -> bool:
    """The soles carry the body (total FSR force above `FEET_LOADED_N`): standing or squatting, not
    sitting on the floor."""
    return float(np.sum(fsr.left) + np.sum(fsr.right)) > FEET_LOADED_N


# sagittal feedback (naokit.motion.keyframes.KeyFrame.balance) while closing the squat and standing up
# (P [rad/rad], D [rad s/rad]; chosen on tuning seeds 1-30: front 29/30, against 28/30 without it - the
# failures had been robots falling forwards out of the squat)
BALANCE = (0.5, 0.05)


def _stand_frames(after_squat: float = 0.8) -> list[KeyFrame]:
    stand = posture("walkingStand")
    return [KeyFrame(after_squat, stand.angles, stiffness(1.0, 0.8), "stand", balance=BALANCE)]


# the rock back from the crouch (hands and feet on the floor) onto the feet, in three variants:
# it is a throw whose outcome depends on the robot's torque (battery, motor temperature, gear
# friction: with those three realism sources off the original (last) variant alone stands up
# far more often), and no one variant suits every robot; attempt k plays ROCK_BACK[k % 3]
# (naokit's own figures: the first two found by random search on tuning seeds 101-114, the order
# chosen on the same seeds - see docs/getup-world.md)
ROCK_BACK = (
    # (hands off: duration, shoulder pitch, HipYawPitch, knee, ankle pitch;
    #  squat: duration, shoulder pitch, hip pitch, ankle pitch) [s, deg]
    (0.32, -10.5, -52.0, 104.0, -39.0, 0.54, 64.5, -73.0, -21.0),
    (0.32, -19.5, -55.5, 101.5, -35.0, 0.56, 60.0, -75.0, -23.5),
    (0.4, 0.0, -55.0, 100.0, -20.0, 0.5, 100.0, -70.0, -15.0),  # the original rock back
)
# after the rock back the torso must be on its way up: a tilt beyond this means the body is
# falling (forwards on the face or backwards), and the motion is aborted for a safe fall
ABORT_TILT = math.radians(60.0)
# while rocking back from the crouch (torso about horizontal, tilt ~90 deg), a tilt beyond this
# means the head is going down: the rock back failed and the robot falls on its face
FACE_DOWN_TILT = math.radians(105.0)


# the squat after the rock back is held until the torso is up (pitch below SQUAT_PITCH, at most SQUAT_HOLD_S
# longer), read from the accelerometer's gravity direction (`KeyFrame.accel_gate`; the filtered IMU angle lags the
# rock back by up to 60 deg and opened the gate with the torso still at 40-50 deg, after which "sit wide" moved the
# centre of mass over the toes); the knees bend to SQUAT_KNEE [deg] (was 100: robots stuck with the torso at ~60 deg,
# hips and ankles at their torque limits, fell back onto their faces). Tuning seeds 500-549, 1-40, 101-129 (front):
# 118/119 stood, 114/119 with the gravity gate alone, 113/119 with neither (docs/getup-world.md)
SQUAT_PITCH = math.radians(35.0)
SQUAT_HOLD_S = 0.8
SQUAT_ACCEL_GATE = True
SQUAT_KNEE = 115.0


def _front(variant: int = 0) -> list[KeyFrame]:
    s = stiffness(1.0, 1.0)
    d_ho, a_ho, hyp_ho, k_ho, ap_ho, d_sq, a_sq, hp_sq, ap_sq = ROCK_BACK[variant % len(ROCK_BACK)]
    return [
        KeyFrame(0.3, pose((0, -30), (90, 75, -90, -5, 0, 0), (0, 0, 0, 0, 0, 0)), s, "free arms"),
        KeyFrame(0.3, pose((0, -30), (70, 70, -120, -5, 0, 0), (0, 0, -20, 50, -30, 0)), s, "arms to the side"),
        KeyFrame(0.3, pose((0, -30), (-15, 70, -120, -10, 0, 0), (-5, 0, -85, 121, -50, 0)), s, "knees in"),
        KeyFrame(0.35, pose((0, -30), (-15, 70, -120, -70, 0, 0), (0, 0, -58, 45, -68, 0)), s, "plank"),
        KeyFrame(0.3, pose((0, -30), (-40, -5, -90, -88, 0, 0), (-30, -18, -88, -5, -10, -20)), s, "push up"),
        KeyFrame(d_ho, pose((0, -30), (a_ho, 0, -120, -2, 0, 0), (hyp_ho, -20, -88, k_ho, ap_ho, 5),
                            right_leg=(hyp_ho, -20, -88, k_ho - 15, ap_ho + 28, 7)), s, "hands off"),
        KeyFrame(d_sq, pose((0, -30), (a_sq, 20, 0, -5, 0, 0), (-50, 0, hp_sq, SQUAT_KNEE, ap_sq, -5)), s, "squat, arms push",
                 pitch_below=SQUAT_PITCH, max_hold=SQUAT_HOLD_S, abort_tilt=FACE_DOWN_TILT, accel_gate=SQUAT_ACCEL_GATE),
        KeyFrame(0.4, pose((0, 0), (90, 30, 0, -2, 0, 0), (-40, 0, -60, 121, -41, 0)), s, "sit wide",
                 abort_tilt=ABORT_TILT),
        KeyFrame(0.5, pose((0, 0), (90, 7, 0, -2, 0, 0), (0, 0, -55, 121, -67, 0)), s, "squat closed",
                 abort_tilt=ABORT_TILT, balance=BALANCE),
    ] + _stand_frames(0.6)


# lying down flat after the tip: (legs back: duration, shoulder pitch, shoulder roll, elbow roll, HipYawPitch,
# hip roll, hip pitch, knee, ankle pitch, leg stiffness, arm stiffness; lie flat: duration, arm stiffness)
LIE = (0.6, 30.0, 20.0, -23.0, -65.0, 45.0, 0.0, 0.0, 0.0, 0.8, 0.3, 0.5, 0.3)


# the tip forwards over the frog legs, per attempt: (duration [s], knee [deg] of the tip posture); attempt k plays
# TIPS[k % 3] (the sitting recovery the next attempt's). With the 1 s tip alone robots stalled in a seated forward
# fold (pelvis on the floor, torso stopped at ~50 deg) and the lying down levered them back up onto their backs; the
# faster throw carries the pelvis over the feet. Tuning seeds 1-40, 101-129, 400-449 (back, realistic): 116/119
# stood, 112/119 with the 1 s tip alone, 109/119 with the knees at 30 deg alone (docs/getup-world.md)
TIPS = ((0.7, 0.0), (1.0, 30.0), (1.0, 0.0))


def _back(variant: int = 0) -> list[KeyFrame]:
    """From the back: sit up on the arms behind the body, then tip forwards over frog-spread
    legs onto the front (the front get-up follows, see `GetUp`). The arms cannot sit the robot
    up alone (shoulder pitch 1.33 N m) and hip flexion alone lifts the lighter legs: the hips
    first bridge so the arms get under the back, then elbows and hips work together."""
    s = stiffness(1.0, 1.0)
    soft_legs = stiffness(0.94, 1.0)  # the hips must not lift the legs while the arms push
    tucked = (119, 8.48, -22.46, -88, 0, 0)
    tip_s, tip_knee = TIPS[variant % len(TIPS)]
    # figures from random searches (see docs/getup-world.md); the motion is sensitive to them
    return [
        KeyFrame(0.4, pose((0, 29), tucked, (0, 0, 27, 90, 0, 0)), s, "bridge"),
        KeyFrame(0.45, pose((0, 29), tucked, (0, 0, -30, 4.03, 0, 0)), s, "arms under"),
        KeyFrame(0.63, pose((0, 29), (115.77, 8, 90, -32.37, 0, 0), (0, 0, -65.34, 0, -60, 0)), soft_legs, "push up"),
        KeyFrame(0.47, pose((0, 29), (119, 8, 90, -2, 0, 0), (0, 0, -85.09, 0, -60, 0)), soft_legs, "sit"),
        KeyFrame(0.35, pose((0, 29), (-51.83, 2.17, 90, -2, 0, 0), (-65, 19.98, -78.68, 80.42, -9.49, 40.66)), s,
                 "frog legs"),
        KeyFrame(tip_s, pose((0, -6.18), (-60, -15, 90, -23.59, 0, 0), (-65, 45, -83.75, tip_knee, -67.85, -2.72)), s,
                 "tip forwards", pitch_above=math.radians(65.0), max_hold=1.0, end_below=ROLLED_TILT if TIP_GATE_ENDS else None,
                 advance_above=TIP_ADVANCE),
        # legs back first, keeping them spread, arms relaxed (pressed overhead they would lever the body back over)
        KeyFrame(LIE[0], pose((0, -20), (LIE[1], LIE[2], 90, LIE[3], 0, 0), (LIE[4], LIE[5], LIE[6], LIE[7], LIE[8], 0)),
                 stiffness(LIE[9], LIE[10]), "legs back", stop_below=RISING_PITCH),
        KeyFrame(LIE[11], pose((0, -20), (90, 40, -90, -30, 0, 0), (0, 0, 0, 0, 0, 0)), stiffness(0.8, LIE[12]), "lie flat",
                 stop_below=RISING_PITCH),
    ]


def _sitting(variant: int = 0) -> list[KeyFrame]:
    """From sitting on the floor (a tip forwards that did not come, a lying down that rocked the robot
    back up): the back motion from its sitting posture on - hands behind the hips, frog legs, the tip."""
    frames = _back(variant)
    return frames[[f.name for f in frames].index("sit"):]


# the roll from a side onto the front (left-side values for lying on the RIGHT side, mirrored for the
# left): (upper arm, upper leg, lower arm, lower leg) [deg]. The upper arm reaches forwards across the
# chest and the upper leg swings forwards (hip flexed and adducted): the centre of mass moves in front of
# the shoulder and hip the body lies on and it rolls chest down. Held until the IMU reads the front (at
# most `SIDE_HOLD_S` longer), then the robot lies prone. Recovery k plays SIDE_ROLLS[k % 2]: the first
# pushes with the lower arm behind the back and the lower hip extended, the second takes the lower arm
# overhead out of the way (on tuning seeds 1-10, both sides, the 15 robots still on their side after
# settling: 12 and 11 chest down; the first leaves 2 on the side, the second 4 on the back).
SIDE_ROLLS = (
    ((0, -18, -90, -30, 0, 0), (0, -21, -90, 0, 0, 0), (119, 40, -90, -10, 0, 0), (0, 0, 20, 0, 0, 0)),
    ((0, -18, -90, -30, 0, 0), (0, -21, -90, 0, 0, 0), (-90, 10, -90, -10, 0, 0), (0, 0, 0, 0, 0, 0)),
)
SIDE_HOLD_S = 1.0


def _side(which: str, variant: int = 0) -> list[KeyFrame]:
    up_arm, up_leg, lo_arm, lo_leg = SIDE_ROLLS[variant % len(SIDE_ROLLS)]
    if which == "right":
        reach = pose((0, 20), up_arm, up_leg, right_arm=lo_arm, right_leg=lo_leg)
    else:
        reach = pose((0, 20), lo_arm, lo_leg, right_arm=up_arm, right_leg=up_leg)
    prone = pose((0, -20), (90, 10, -90, -10, 0, 0), (0, 0, 0, 0, 0, 0))
    return [KeyFrame(0.5, reach, stiffness(1.0, 1.0), "reach over", pitch_above=LYING_TILT, max_hold=SIDE_HOLD_S),
            KeyFrame(0.4, prone, stiffness(0.8, 0.8), "lie prone")]


def getup_frames(side: str, variant: int = 0) -> list[KeyFrame]:
    """The key frames from `side` (front, back, left, right or sitting); `variant` picks the rock
    back (`ROCK_BACK`) of the front and the roll (`SIDE_ROLLS`) from a side."""
    if side == "front":
        return _front(variant)
    if side == "back":
        return _back(variant)
    if side in ("left", "right"):
        return _side(side, variant)
    if side == "sitting":
        return _sitting(variant)
    raise ValueError(f"side: expected front, back, left, right or sitting, got {side!r}")


class GetUp:
    """Stand up from wherever the robot lies (see the module docstring): the state from the IMU and
    the FSRs (`read_state`: front, back, left, right, sitting, or None when on its feet), then the
    motion for it. A front or back get-up spends one of `attempts` attempts (the back motion's roll
    onto the front and the front get-up after it are one attempt); the recoveries from a side (roll onto
    the front) or from sitting (the tip forwards again) spend one of `recoveries`. When a motion has
    ended and the robot is not on its feet, it holds the last posture until the body is still (at most
    `SETTLE_MAX_S`), reads the state again and goes on from there; an aborted motion (a key frame's
    abort gate) first falls safely (`FallGuard`, at most `SAFE_FALL_MAX_S`). With both budgets spent
    the robot stays where it is. `first_side` is the state read at the start, `side` the motion playing
    now, `history` the motions played; counters `attempts`, `aborts`, `rolls` (back motions that
    ended on the front), `side_rolls`, `sit_ups`."""

    def __init__(self, robot: Robot, side: str | None = None, attempts: int = 3, recoveries: int = 3) -> None:
        self.robot = robot
        self.attempts = 0
        self.max_attempts = int(attempts)
        self.recoveries = 0
        self.max_recoveries = int(recoveries)
        self.player = None
        self.side: str | None = None
        self.history: list[str] = []
        self.falling: FallGuard | None = None  # the safe fall after an aborted motion
        self.falling_t = 0.0
        self.settle_t: float | None = None  # waiting for the body to be still between two motions
        self._still = 0.0
        self.aborts = 0
        self.rolls = 0
        self.side_rolls = 0
        self.sit_ups = 0
        self.finished = False  # the last motion has ended (standing, or both budgets spent)
        self.confirm_t: float | None = None  # on its feet after a motion: how long it has stood [s]
        self.relapses = 0  # falls while standing after a motion (before STAND_CONFIRM_S was over)
        self.first_side = side or self.read_state()
        if self.first_side is not None and not self._dispatch(self.first_side):
            self.finished = True

    def read_state(self) -> str | None:
        """front / back / left / right (`lying_pose`), sitting (torso upright, feet not loaded), None
        (on its feet)."""
        state = lying_pose(self.robot.imu())
        if state is None and not on_feet(self.robot.fsr()):
            return "sitting"
        return state

    def _play(self, side: str, variant: int) -> None:
        self.side = side
        self.history.append(side)
        self.player = KeyframePlayer(self.robot, getup_frames(side, variant))
        self.falling = None
        self.settle_t = None

    def _dispatch(self, state: str) -> bool:
        """Start the motion for `state`; False when its budget is spent."""
        if state in SIDES:
            if self.attempts >= self.max_attempts:
                return False
            self.attempts += 1
            self._play(state, self.attempts - 1)
            return True
        if self.recoveries >= self.max_recoveries:
            return False
        self.recoveries += 1
        if state == "sitting":
            self.sit_ups += 1
            self._play(state, self.attempts)
        else:
            self.side_rolls += 1
            self._play(state, self.side_rolls - 1)
        return True

    def _next(self) -> bool:
        """The last motion is over and the body still: go on from the state it is in now."""
        state = self.read_state()
        if state is None:
            self.finished = True
            return False
        if self.side in ("back", "sitting") and state == "front" and self.attempts >= 1:
            # the back get-up goes on from the front (same attempt) with the first rock back: the robot lies
            # prone afresh, and ROCK_BACK's order is for front retries (tuning seeds 1-40, 101-120: back 50/60,
            # against 46/60 with the attempt's variant - second back attempts then stood on 5 of 8 seeds, not 3)
            self.rolls += 1
            self._play("front", 0)
        elif not self._dispatch(state):
            self.finished = True
            return False
        return self.player.cycle()

    def _settled(self) -> bool:
        """Hold the last posture until the gyro is quiet for `STILL_S` (at most `SETTLE_MAX_S`)."""
        self.player.cycle()  # a finished motion holds its last key posture
        rate = float(np.linalg.norm(np.asarray(self.robot.imu().gyro, dtype=float)))
        self._still = self._still + self.robot.dt if rate < STILL_RATE else 0.0
        self.settle_t += self.robot.dt
        return self._still >= STILL_S or self.settle_t >= SETTLE_MAX_S

    def cycle(self) -> bool:
        """One control cycle; False once the last motion has ended (standing or given up)."""
        if self.player is None or self.finished:
            return False
        if self.falling is not None:  # an aborted motion: safe fall, then go on once still
            self.falling.cycle()
            if self.falling.state != "lying" and self.falling_t < SAFE_FALL_MAX_S:
                self.falling_t += self.robot.dt
                return True
            self.falling = None
            return self._next()
        if self.settle_t is not None:
            if not self._settled():
                return True
            self.settle_t = None
            return self._next()
        if self.confirm_t is not None:  # on its feet: hold the stand until it has stood for STAND_CONFIRM_S
            self.player.cycle()
            if imu_tilt(self.robot.imu()) > LYING_TILT:  # fallen again: safe fall, then go on from where it lies
                self.confirm_t = None
                self.relapses += 1
                self.falling, self.falling_t = FallGuard(self.robot), 0.0
                self.falling.cycle()
                return True
            self.confirm_t += self.robot.dt
            if self.confirm_t >= STAND_CONFIRM_S:
                self.finished = True
                return False
            return True
        if self.player.cycle():
            return True
        if self.player.aborted:
            self.aborts += 1
            self.falling, self.falling_t = FallGuard(self.robot), 0.0
            self.falling.cycle()
            return True
        if self.read_state() is None:  # on its feet: the get-up is over once it has stood for STAND_CONFIRM_S
            if STAND_CONFIRM_S <= 0:
                self.finished = True
                return False
            self.confirm_t = 0.0
            return True
        self.settle_t, self._still = 0.0, 0.0  # still down: settle, then go on from where it lies
        return True

    @property
    def done(self) -> bool:
        """True once the get-up has ended (standing, or both budgets spent)."""
        return self.player is None or self.finished
