"""Stop on walking instability (report 7.1), acting within about 0.1 s of a push.

Two detectors (`GuardConfig.mode`):

- ``capture`` (default): the capture-point error of the body estimated from the IMU alone,
  per axis e = h (d + r / omega), omega = sqrt(g / h), h = `com_height`, d = the tilt
  (angleY pitch, angleX roll) minus its slow running mean (`tilt_mean_time`: the walk's own
  lean and the IMU's bias drop out), r = the tilt rate (the gyro when the caller has it, else
  the filtered difference of the angles). A push shows in the rate long before it shows in the
  angle: the stop comes 0.05-0.1 s after a 20 N push instead of when the robot already leans
  far. The walk stops when |e| exceeds `capture_threshold_lat` (roll), `capture_threshold_fwd`
  (pitch, falling forwards) or `capture_threshold_back` (falling backwards; by default never: a
  frontal push is the walking engine's impulse recovery's) and resumes when all are below
  `release_factor` x their threshold for `hold_s`. This is the LIPM capture point
  xi = x + v / omega of a body rotating about its ankle (x = h tilt, v = h rate): it stops a
  robot whose body moves out fast while it still leans little, and not one that leans far
  while coming to rest over its feet (tests/behavior/test_instability_lipm.py).
- ``angle`` (the report's): ring buffers of the last `buffer_length` angleX and angleY
  values; a buffer mean above its threshold stops the walk until both means are below
  `release_factor x threshold` again. By default the mean is taken over |angle| (the report:
  "the magnitude should stay small"; regular sway averages out in a signed mean);
  `use_abs = false` uses |signed mean|.

What "stop" means is `stop_mode`: ``halt`` (default; the walking engine drops its speed to zero
at once, `WalkingEngine.halt()`: the step in progress is finished and the feet are brought
together; a decelerating stop keeps stepping forward into the push), with the engine's impulse
push recovery paused until the walk resumes (`halt_pauses_impulse`, default on: the halt's own
deceleration looks like a frontal push to it, and its backward capture steps tipped the stopping
robot over backwards), and the engine's IMU step adjustment paused as well (`pause_step_adjustment`,
default on: it kept moving the closing steps, so the halted robot stepped on the spot for seconds,
rocking in pitch, instead of standing), ``stand`` (a zero walk request, decelerating at the engine's
`limits.maxAccX`), ``step_in_place`` or ``slow`` (the walked speed drops at once to
`slow_speed`, the walk goes on). `filter` turns the behaviour's walk request into the stop request while the
guard is active; it never changes the behaviour's state, and the behaviour resumes afterwards.
Thresholds come from `GuardConfig` (behaviour config file), per robot model or simulator.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from naokit.behavior.config import STOP_MODES, GuardConfig
from naokit.behavior.world import MotionRequest
from naokit.errors import InputError

GRAVITY = 9.81


@dataclass
class GuardSample:
    time: float
    angle_x: float
    angle_y: float
    mean_x: float  # angle mode: buffer means; capture mode: |capture error| sideways [m]
    mean_y: float  # angle mode: buffer means; capture mode: |capture error| forward [m]
    stopped: bool


class InstabilityGuard:
    def __init__(self, cfg: GuardConfig | None = None):
        self.cfg = cfg or GuardConfig()
        if self.cfg.buffer_length < 1:
            raise InputError("guard.buffer_length must be at least 1")
        if self.cfg.mode not in ("capture", "angle"):
            raise InputError(f"guard.mode must be 'capture' or 'angle', got {self.cfg.mode!r}")
        c = self.cfg
        if c.stop_mode not in STOP_MODES:
            raise InputError(f"guard.stop_mode must be one of {', '.join(STOP_MODES)}, got {c.stop_mode!r}")
        if c.mode == "capture" and not all(
                math.isfinite(v) and v > 0 for v in (c.com_height, c.capture_threshold_lat, c.capture_threshold_fwd,
                                                     c.capture_threshold_back)):
            raise InputError("guard: com_height and the capture thresholds must be positive")
        if not all(math.isfinite(v) for v in (c.back_above_speed, c.pause_max_speed)):
            raise InputError("guard: back_above_speed and pause_max_speed must be finite speeds [m/s]")
        if c.stop_mode == "slow" and not (math.isfinite(c.slow_speed) and c.slow_speed >= 0):
            raise InputError("guard.slow_speed must be a non-negative speed [m/s]")
        self.buf_x: deque[float] = deque(maxlen=self.cfg.buffer_length)
        self.buf_y: deque[float] = deque(maxlen=self.cfg.buffer_length)
        self.stopped = False
        self.stops = 0  # number of stop events
        self.new_stop = False  # the last update started a stop
        self._mean: tuple[float, float] | None = None  # running mean tilt (x, y)
        self._prev: tuple[float, float, float] | None = None  # (time, x, y)
        self._rate = [0.0, 0.0]
        self._calm_since: float | None = None
        self.capture_error = (0.0, 0.0)  # (forward, sideways) [m]
        self._walk_speed: float | None = None

    def _buffer_mean(self, buf: deque[float]) -> float:
        if not buf:
            return 0.0
        if self.cfg.use_abs:
            return sum(abs(v) for v in buf) / len(buf)
        return abs(sum(buf) / len(buf))

    def update(self, angle_x: float, angle_y: float, time: float = 0.0,
               gyro_x: float | None = None, gyro_y: float | None = None,
               walk_speed: float | None = None) -> GuardSample:
        """Feed one IMU sample (angles [rad], time [s], optionally the gyro's roll/pitch rates
        [rad/s] and the walked forward speed [m/s], for `back_above_speed`); returns the sample and
        the decision. A non-finite reading counts as unstable (safe stop)."""
        self._walk_speed = walk_speed
        self.new_stop = False
        if not (math.isfinite(angle_x) and math.isfinite(angle_y)):
            if not self.stopped:
                self.stops += 1
                self.new_stop = True
            self.stopped = True
            self._calm_since = None
            return GuardSample(time, angle_x, angle_y, math.inf, math.inf, True)
        if self.cfg.mode == "angle":
            return self._update_angle(angle_x, angle_y, time)
        return self._update_capture(angle_x, angle_y, time, gyro_x, gyro_y)

    def _update_angle(self, angle_x: float, angle_y: float, time: float) -> GuardSample:
        self.buf_x.append(angle_x)
        self.buf_y.append(angle_y)
        mx, my = self._buffer_mean(self.buf_x), self._buffer_mean(self.buf_y)
        if not self.stopped and (mx > self.cfg.threshold_x or my > self.cfg.threshold_y):
            self.stopped = True
            self.stops += 1
            self.new_stop = True
        elif self.stopped and mx < self.cfg.threshold_x * self.cfg.release_factor and my < self.cfg.threshold_y * self.cfg.release_factor:
            self.stopped = False
        return GuardSample(time, angle_x, angle_y, mx, my, self.stopped)

    def _update_capture(self, angle_x: float, angle_y: float, time: float,
                        gyro_x: float | None, gyro_y: float | None) -> GuardSample:
        c = self.cfg
        dt = 0.0
        if self._prev is not None:
            dt = max(0.0, time - self._prev[0])
        if self._mean is None:
            self._mean = (angle_x, angle_y)
        elif dt > 0:
            a = min(1.0, dt / max(c.tilt_mean_time, 1e-6))
            self._mean = (self._mean[0] + a * (angle_x - self._mean[0]), self._mean[1] + a * (angle_y - self._mean[1]))
        if gyro_x is not None and gyro_y is not None and math.isfinite(gyro_x) and math.isfinite(gyro_y):
            raw = (gyro_x, gyro_y)
        elif self._prev is not None and dt > 0:
            raw = ((angle_x - self._prev[1]) / dt, (angle_y - self._prev[2]) / dt)
        else:
            raw = (0.0, 0.0)
        if dt > 0:
            a = min(1.0, dt / max(c.rate_filter_time, 1e-6))
            self._rate = [self._rate[i] + a * (raw[i] - self._rate[i]) for i in range(2)]
        self._prev = (time, angle_x, angle_y)
        h = c.com_height
        omega = math.sqrt(GRAVITY / h)
        e_lat = h * ((angle_x - self._mean[0]) + self._rate[0] / omega)
        e_fwd = h * ((angle_y - self._mean[1]) + self._rate[1] / omega)
        self.capture_error = (e_fwd, e_lat)
        back = c.capture_threshold_back
        if self._walk_speed is not None and not self._walk_speed > c.back_above_speed:
            back = math.inf  # the walking engine's impulse recovery takes frontal pushes at this speed
        thr_pitch = c.capture_threshold_fwd if e_fwd >= 0 else back
        over = abs(e_lat) > c.capture_threshold_lat or abs(e_fwd) > thr_pitch
        calm = (abs(e_lat) < c.release_factor * c.capture_threshold_lat
                and abs(e_fwd) < c.release_factor * thr_pitch)
        if over:
            if not self.stopped:
                self.stops += 1
                self.new_stop = True
            self.stopped = True
            self._calm_since = None
        elif self.stopped:
            if not calm:
                self._calm_since = None
            elif self._calm_since is None:
                self._calm_since = time
            elif time - self._calm_since >= c.hold_s:
                self.stopped = False
                self._calm_since = None
        return GuardSample(time, angle_x, angle_y, abs(e_lat), abs(e_fwd), self.stopped)

    def filter(self, request: MotionRequest) -> MotionRequest:
        """The motion request to execute: the behaviour's, unless the guard stops walking
        ("halt" and "stand" both become a stand request here; the motion layer that owns a
        walking engine calls `WalkingEngine.halt()` on `new_stop` for the immediate stop)."""
        if self.stopped and request.kind in ("walk", "walk_to"):
            if self.cfg.stop_mode == "slow" and request.kind == "walk":
                vx, vy, vt = request.speed
                k = min(1.0, self.cfg.slow_speed / max(math.hypot(vx, vy), 1e-9))
                return MotionRequest("walk", speed=(vx * k, vy * k, vt * k))
            if self.cfg.stop_mode in ("slow", "step_in_place"):
                return MotionRequest("step_in_place")
            return MotionRequest("stand")
        return request


STEP_IN_PLACE_SPEED = 1e-6  # [m/s] a non-zero request keeps the engine stepping on the spot


class EngineStop:
    """The motion layer's side of the stop, every control cycle: the robot's IMU (angles and
    gyro) and the engine's walked speed into the guard, and the guard's decision onto a walking
    engine (`naokit.walk.engine.WalkingEngine`, used through its methods only). The benchmark
    (`naokit.behavior.guard_bench`) and the Player's motion layer (`Player.motion_cycle`) both
    act through this class, so the benchmarked stop is the one a Player gets.

    On a new stop: ``halt`` -> `engine.halt()`, the impulse push recovery paused until the walk
    resumes (`halt_pauses_impulse`, when the walked speed at the stop is at most
    `pause_max_speed`), the step adjustment paused (`pause_step_adjustment`, at the same speeds), the engine then
    standing or stepping on the spot (`halt_steps_in_place`); both recoveries are back on when the
    walk resumes;
    ``slow`` -> the walked speed drops at once to `slow_speed`; ``stand`` / ``step_in_place``
    change the walk request only. While stopped the request is the stop's; on resume the caller's
    request again. `active = False` feeds the guard but never acts (the benchmark's walk without
    the stop)."""

    def __init__(self, engine, guard: InstabilityGuard, active: bool = True):
        self.engine, self.guard, self.active = engine, guard, active
        self.walking = True
        self._last: tuple[float, float, float] | None = None  # the request last given to the engine
        self._impulse_on = bool(engine.params.balance.impulseRecovery)
        self._adjust_on = bool(engine.params.balance.stepAdjustment)

    def cycle(self, imu, time: float, request: tuple[float, float, float]) -> GuardSample:
        """Feed one IMU reading (`angle_x`, `angle_y`, `gyro`) at `time` [s] with the caller's walk
        request (vx, vy, vtheta) and act on the engine; call before `engine.cycle()`."""
        eng, cfg = self.engine, self.guard.cfg
        gyro = getattr(imu, "gyro", None)
        gx, gy = (float(gyro[0]), float(gyro[1])) if gyro is not None else (None, None)
        walked = float(eng.gait.speed.vx) if eng.gait is not None else None
        s = self.guard.update(imu.angle_x, imu.angle_y, time, gx, gy, walk_speed=walked)
        request = tuple(float(v) for v in request)
        if not self.active:
            if request != self._last:
                eng.set_speed(*request)
                self._last = request
            return s
        if self.guard.new_stop:
            if cfg.stop_mode == "halt":
                eng.halt()
                slow = walked is not None and walked <= cfg.pause_max_speed
                if cfg.halt_pauses_impulse and slow:
                    eng.params.balance.impulseRecovery = False  # the halt's deceleration is no frontal push
                if cfg.pause_step_adjustment and slow:
                    eng.params.balance.stepAdjustment = False  # it kept moving the closing steps
                if cfg.halt_steps_in_place:
                    eng.set_speed(STEP_IN_PLACE_SPEED, 0.0, 0.0)
            elif cfg.stop_mode == "slow":  # the walked speed drops at once (Gait.reduce_speed)
                eng.gait.reduce_speed(max(0.0, eng.gait.speed.vx - min(request[0], cfg.slow_speed)))
        want = not s.stopped
        if want and (not self.walking or request != self._last):
            eng.set_speed(*request)
            self._last = request
        if want != self.walking:
            if want:
                eng.params.balance.impulseRecovery = self._impulse_on
                eng.params.balance.stepAdjustment = self._adjust_on
            elif cfg.stop_mode == "slow":
                k = min(1.0, cfg.slow_speed / max(math.hypot(request[0], request[1]), 1e-9))
                eng.set_speed(request[0] * k, request[1] * k, request[2] * k)
            elif cfg.stop_mode in ("stand", "step_in_place"):
                eng.set_speed(STEP_IN_PLACE_SPEED if cfg.stop_mode == "step_in_place" else 0.0, 0.0, 0.0)
            if not want:
                self._last = None
            self.walking = want
        return s
