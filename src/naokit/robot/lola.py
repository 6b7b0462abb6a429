"""`LolaRobot`: the `Robot` port over LoLA (NAO V6), at LoLA's 12 ms cycle.

Transports: the robot's Unix socket (`LolaRobot.unix("/tmp/robocup")`, when naokit runs on the
robot) or TCP through the relay (`LolaRobot.tcp(host, port)`; `naokit.robot.lola_relay`).
URLs (`naokit.robot.connect.open_robot`): `lola:PATH`, `lola+tcp://HOST:PORT`.

Timing and lock-step: a reader thread reads every sensor packet as it arrives (LoLA stops
listening to a client that does not read) and keeps the newest. `step()` answers the newest
packet with the controller's current command - at most one command map per packet - and
waits for the next packet (`dt` = 0.012 s; `time()` counts packets since the connection).
Inside `step(n)` the command the controller gave for those n cycles is sent every cycle.

Safety (the robot comes first):
* A command is never repeated stale: when the controller does not come back to `step()`
  before the next packet arrives (a missed deadline), that packet gets no answer. After more
  than `max_missed` (10) consecutive missed deadlines the reader thread takes over: it moves
  the robot from its measured posture to the safe posture (`safe_posture`: "sit" = crouch,
  for a robot on its feet; "hold" = stay where it is, for a robot held by a template) at
  reduced stiffness, then fades the stiffness to 0, and the controller's next call raises
  `SafetyStop` naming the cause.
* A motor at 80 degC or more (`naokit.robot.safety.TEMPERATURE_LIMIT_C`) stops the same way.
* `close()` (also on Ctrl-C or an error in a `with` block) does the same safe stop when the
  robot was commanded (`armed`): it sits down before the stiffness goes off. A robot that was
  only read (e.g. `naokit robot check`) is left untouched.
* A body id (RobotConfig[0]) that changes mid-run is an error (`DeviceError`); nothing more is
  sent to the unknown robot.
* Protocol errors (wrong packet size, missing keys, NaN, a peer that closes or stops sending
  for `timeout_s`) raise one clear `DeviceError`/`InputError`; commanding stops.

Units at the port: radians, rad/s, m/s^2 (accel = specific force, `accel_to_port`), A (the
current magnitudes), degC, N (FSR: LoLA's kg x 9.81).
"""

from __future__ import annotations

import math
import socket
import threading
import time
import warnings
from collections import deque

import numpy as np

from naokit.errors import DeviceError, InputError, NaokitError, SafetyStop
from naokit.robot import lola_protocol as lp
from naokit.robot.description import load_description
from naokit.robot.port import (
    JOINT_INDEX,
    JOINT_NAMES,
    Buttons,
    FsrReading,
    ImuReading,
    clamp_joint_targets,
)
from naokit.robot.safety import TEMPERATURE_LIMIT_C

GRAVITY = 9.81
N = len(JOINT_NAMES)
MAX_MISSED = 10
SAFE_MOVE_S = 1.5  # move to the safe posture [s]
SAFE_FADE_S = 0.5  # then fade the stiffness to 0 [s]
SAFE_STIFFNESS = 0.6


def sit_posture() -> np.ndarray:
    """The crouch a NAO sits down into before its stiffness goes off (26,) [rad].

    Knees and ankles at their bend limits, the hips at -0.95 rad so that the torso stands
    upright over them (IMU pitch ~0 deg in the simulator; the sum of the hip torques that hold
    it 0.04 N m, against 1.15 N m and a torso leaning 16 deg back at the earlier -0.70 rad).
    Teams' published sit-down postures put the hips at -0.86 to -1.01 rad for the same reason."""
    from naokit.robot.postures import posture

    q = posture("standStraight").angles
    for side in "LR":
        q[JOINT_INDEX[side + "HipYawPitch"]] = 0.0
        q[JOINT_INDEX[side + "HipRoll"]] = 0.0
        q[JOINT_INDEX[side + "HipPitch"]] = -0.95
        q[JOINT_INDEX[side + "KneePitch"]] = 2.11
        q[JOINT_INDEX[side + "AnklePitch"]] = -1.18
        q[JOINT_INDEX[side + "AnkleRoll"]] = 0.0
    q[JOINT_INDEX["HeadPitch"]] = 0.0
    q[JOINT_INDEX["HeadYaw"]] = 0.0
    return q


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = bytearray()
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            if buf:
                raise DeviceError(f"LoLA closed the connection in the middle of a packet ({len(buf)} of {n} bytes)")
            raise ConnectionAbortedError
        buf += chunk
    return bytes(buf)


class LolaRobot:
    """The `Robot` port over a LoLA stream socket (see the module docstring)."""

    dt = lp.CYCLE_S

    def __init__(self, sock: socket.socket, where: str, timeout_s: float = 0.5, max_missed: int = MAX_MISSED,
                 safe_posture: str = "sit", body: str = "v6", log=None):
        if safe_posture not in ("sit", "hold"):
            raise InputError(f"safe_posture: expected sit or hold, got {safe_posture!r}")
        self.where = where
        self.timeout_s = float(timeout_s)
        self.max_missed = int(max_missed)
        self.safe_posture = safe_posture
        self._sock = sock
        self._log = log
        desc = load_description(body)
        self._lo, self._hi = desc.limits()
        self._cond = threading.Condition()
        self._packet: lp.SensorPacket | None = None
        self._seq = 0  # packets received
        self._delivered = 0  # packet the controller sees
        self._answered = 0  # newest packet answered
        self._in_step = False
        self._armed = False
        self._command: np.ndarray | None = None
        self._stiffness: np.ndarray | None = None
        self._led_dirty: dict[str, np.ndarray] = {}
        self._fatal: NaokitError | None = None
        self._safe: dict | None = None  # active safe-stop sequence
        self._stopped: NaokitError | None = None
        self._closing = False
        self.body_id: str | None = None
        self.robot_config: tuple[str, ...] | None = None
        self.missed_total = 0
        self.consecutive_missed = 0
        self.clamp_warnings = 0
        self.arrivals: deque[float] = deque(maxlen=100000)
        self.decode_s: deque[float] = deque(maxlen=100000)  # CPU [s] per packet: socket read + decode
        self.encode_send_s: deque[float] = deque(maxlen=100000)  # CPU [s] per command: encode + send
        self.messages: list[str] = []
        self._reader = threading.Thread(target=self._read_loop, name="lola-reader", daemon=True)
        self._reader.start()
        with self._cond:
            ok = self._cond.wait_for(lambda: self._seq > 0 or self._fatal is not None, timeout=max(2.0, 4 * self.timeout_s))
            if self._fatal is not None:
                self._close_socket()
                raise self._fatal
            if not ok:
                self._close_socket()
                raise DeviceError(f"{where}: connected, but no LoLA sensor packet arrived within "
                                  f"{max(2.0, 4 * self.timeout_s):.1f} s")
            self._delivered = self._seq

    # ------------------------------------------------------------------ construction
    @classmethod
    def unix(cls, path: str, **kw) -> LolaRobot:
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            s.settimeout(2.0)
            s.connect(path)
        except FileNotFoundError:
            s.close()
            raise DeviceError(f"lola:{path}: no such socket (is the lola service / serve-lola running?)") from None
        except ConnectionRefusedError:
            s.close()
            raise DeviceError(f"lola:{path}: connection refused (no server is listening on that socket)") from None
        except OSError as exc:
            s.close()
            raise DeviceError(f"lola:{path}: cannot connect ({exc.strerror or exc})") from None
        return cls(s, f"lola:{path}", **kw)

    @classmethod
    def tcp(cls, host: str, port: int, **kw) -> LolaRobot:
        try:
            s = socket.create_connection((host, port), timeout=3.0)
        except ConnectionRefusedError:
            raise DeviceError(f"lola+tcp://{host}:{port}: connection refused (is the relay / serve-lola running?)") from None
        except OSError as exc:
            raise DeviceError(f"lola+tcp://{host}:{port}: cannot connect ({exc.strerror or exc})") from None
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return cls(s, f"lola+tcp://{host}:{port}", **kw)

    # ------------------------------------------------------------------ reader thread
    def _read_loop(self) -> None:
        sock = self._sock
        sock.settimeout(self.timeout_s if self.timeout_s > 0 else None)
        first = True
        while not self._closing:
            try:
                c0 = time.thread_time()  # CPU time of this thread: socket read + decode
                data = _recv_exact(sock, lp.SENSOR_PACKET_SIZE)
                pkt = lp.decode_sensor(data)
                self.decode_s.append(time.thread_time() - c0)
            except ConnectionAbortedError:
                if first:
                    err = DeviceError(f"{self.where}: the server closed the connection before the first packet "
                                      "(another client is connected? LoLA serves one client at a time)")
                else:
                    err = DeviceError(f"{self.where}: LoLA closed the connection")
                self._set_fatal(err)
                return
            except TimeoutError:
                if self._closing:
                    return
                self._set_fatal(DeviceError(f"{self.where}: LoLA stopped sending (no sensor packet for "
                                            f"{self.timeout_s * 1000:.0f} ms)"))
                return
            except NaokitError as exc:
                self._set_fatal(DeviceError(f"{self.where}: {exc}") if isinstance(exc, InputError) else exc)
                return
            except OSError as exc:
                if not self._closing:
                    self._set_fatal(DeviceError(f"{self.where}: connection failed ({exc.strerror or exc})"))
                return
            first = False
            now = time.monotonic()
            answer = None
            with self._cond:
                if self.body_id is None:
                    self.body_id = pkt.body_id
                    self.robot_config = tuple(pkt.robot_config)
                elif pkt.body_id != self.body_id:
                    self._fatal = DeviceError(f"{self.where}: the body id changed mid-run ({self.body_id} -> "
                                              f"{pkt.body_id}): a different robot; nothing more is sent")
                    self._cond.notify_all()
                    return
                self._packet = pkt
                self._seq += 1
                self.arrivals.append(now)
                if self._armed and self._safe is None and self._stopped is None:
                    behind = self._seq - 1 - self._answered
                    if not self._in_step and behind > 0:
                        self.consecutive_missed = behind
                        if behind > self.max_missed:
                            self._begin_safe_locked(SafetyStop(
                                f"the controller missed its 12 ms deadline for {behind} cycles in a row: "
                                f"stiffness lowered through the {self.safe_posture} posture and stopped"))
                    if (self._armed and float(np.max(pkt.temperature)) >= TEMPERATURE_LIMIT_C
                            and self._safe is None):
                        i = int(np.argmax(pkt.temperature))
                        self._begin_safe_locked(SafetyStop(
                            f"{lp.LOLA_JOINTS[i]} at {pkt.temperature[i]:.1f} degC >= {TEMPERATURE_LIMIT_C:.0f} degC: "
                            f"stiffness lowered through the {self.safe_posture} posture and stopped; let it cool"))
                if self._safe is not None:
                    answer = self._safe_command_locked()
                    self._answered = self._seq
                self._cond.notify_all()
            if answer is not None:
                self._send(answer)

    def _set_fatal(self, err: NaokitError) -> None:
        with self._cond:
            if self._fatal is None:
                self._fatal = err
            if self._safe is not None and self._stopped is None:
                self._stopped = self._safe["reason"]
                self._safe = None
            self._cond.notify_all()

    def _send(self, data: bytes) -> None:
        try:
            self._sock.sendall(data)
        except OSError as exc:
            with self._cond:
                if self._fatal is None and not self._closing:
                    self._fatal = DeviceError(f"{self.where}: cannot send to LoLA ({exc.strerror or exc})")
                self._cond.notify_all()

    # ------------------------------------------------------------------ safe stop
    def _begin_safe_locked(self, reason: NaokitError) -> None:
        p = self._packet
        start = lp.to_port(p.position) if p is not None else (self._command if self._command is not None else np.zeros(N))
        s0 = self._stiffness if self._stiffness is not None else (lp.to_port(p.stiffness) if p is not None else np.zeros(N))
        target = sit_posture() if self.safe_posture == "sit" else start.copy()
        target = np.clip(target, self._lo, self._hi)
        move = int(round(SAFE_MOVE_S / self.dt)) if self.safe_posture == "sit" else 0
        fade = int(round(SAFE_FADE_S / self.dt))
        self._safe = {"reason": reason, "start": start, "target": target, "s0": np.minimum(s0, 1.0),
                      "k": 0, "move": move, "fade": fade}
        self.messages.append(str(reason))
        if self._log:
            self._log(str(reason))

    def _safe_command_locked(self) -> bytes:
        sf = self._safe
        k, move, fade = sf["k"], sf["move"], sf["fade"]
        s_move = np.minimum(sf["s0"], SAFE_STIFFNESS) if self.safe_posture == "sit" else sf["s0"]
        if k < move:
            a = 0.5 - 0.5 * math.cos(math.pi * (k + 1) / move)
            q = sf["start"] + a * (sf["target"] - sf["start"])
            s = s_move
        else:
            j = k - move
            q = sf["target"]
            s = s_move * max(0.0, 1.0 - (j + 1) / fade)
        sf["k"] = k + 1
        if k >= move + fade:
            s = np.zeros(N)
            self._stopped = sf["reason"]
            self._safe = None
        data = lp.encode_command(Position=lp.from_port(q), Stiffness=lp.from_port(s))
        self._cond.notify_all()
        return data

    def safe_stop(self, reason: str = "stopped", timeout_s: float | None = None) -> None:
        """Lower the stiffness through the safe posture now (blocking); no-op if never commanded."""
        with self._cond:
            if not self._armed or self._stopped is not None or self._fatal is not None:
                return
            if self._safe is None:
                self._begin_safe_locked(SafetyStop(reason))
            limit = timeout_s if timeout_s is not None else 3.0 * (SAFE_MOVE_S + SAFE_FADE_S) + 2.0 + self.timeout_s
            self._cond.wait_for(lambda: self._stopped is not None or self._fatal is not None, timeout=limit)

    # ------------------------------------------------------------------ Robot port
    def _check(self) -> None:
        if self._fatal is not None:
            raise self._fatal
        if self._stopped is not None:
            raise self._stopped
        if self._safe is not None:
            self._cond.wait_for(lambda: self._stopped is not None or self._fatal is not None,
                                timeout=3.0 * (SAFE_MOVE_S + SAFE_FADE_S) + 2.0 + self.timeout_s)
            raise self._stopped or self._fatal or SafetyStop("safe stop did not finish")

    def time(self) -> float:
        return self._delivered * self.dt

    @property
    def armed(self) -> bool:
        return self._armed

    @property
    def packets(self) -> int:
        return self._seq

    def command(self, targets: np.ndarray, stiffness: np.ndarray | None = None) -> None:
        clipped, over = clamp_joint_targets(targets, self._lo, self._hi)
        if over:
            self.clamp_warnings += 1
            warnings.warn("joint targets beyond the limits clamped: " + ", ".join(over), RuntimeWarning, stacklevel=2)
        if stiffness is not None:
            s = np.asarray(stiffness, dtype=float)
            if s.shape != (N,) or np.any(~np.isfinite(s)):
                raise InputError(f"stiffness: expected {N} finite values in [0, 1]")
            s = np.clip(s, 0.0, 1.0)
        with self._cond:
            self._check()
            self._command = clipped
            if stiffness is not None:
                self._stiffness = s
            elif self._stiffness is None:
                self._stiffness = lp.to_port(self._packet.stiffness)
            self._armed = True

    def step(self, cycles: int = 1) -> None:
        if cycles < 0:
            raise InputError("step: cycles must be >= 0")
        for _ in range(int(cycles)):
            with self._cond:
                self._check()
                self._check_temperature_locked()
                data = None
                if self._armed and self._command is not None and self._answered < self._seq:
                    t0 = time.thread_time()  # CPU time: encode + send
                    parts = {"Position": lp.from_port(self._command), "Stiffness": lp.from_port(self._stiffness)}
                    parts.update(self._led_dirty)
                    self._led_dirty = {}
                    data = lp.encode_command(**parts)
                    behind = self._seq - 1 - self._answered
                    if self._answered > 0 and behind > 0:
                        self.missed_total += behind
                    self._answered = self._seq
                    self.consecutive_missed = 0
                self._in_step = True
            if data is not None:
                self._send(data)
                self.encode_send_s.append(time.thread_time() - t0)
            with self._cond:
                start = self._seq
                ok = self._cond.wait_for(lambda s=start: self._seq > s or self._fatal is not None
                                         or self._stopped is not None or self._safe is not None,
                                         timeout=max(self.timeout_s, 0.05) + 0.5)
                self._in_step = False
                self._check()
                if not ok:
                    raise DeviceError(f"{self.where}: LoLA stopped sending (no sensor packet for "
                                      f"{self.timeout_s * 1000:.0f} ms)")
                self._delivered = self._seq

    def _check_temperature_locked(self) -> None:
        p = self._packet
        if self._armed and p is not None and float(np.max(p.temperature)) >= TEMPERATURE_LIMIT_C:
            if self._safe is None:
                i = int(np.argmax(p.temperature))
                self._begin_safe_locked(SafetyStop(
                    f"{lp.LOLA_JOINTS[i]} at {p.temperature[i]:.1f} degC >= {TEMPERATURE_LIMIT_C:.0f} degC: "
                    f"stiffness lowered through the {self.safe_posture} posture and stopped; let it cool"))
            self._check()

    def packet(self) -> lp.SensorPacket:
        """The newest sensor packet the controller sees (LoLA order)."""
        return self._packet

    def joint_angles(self) -> np.ndarray:
        return lp.to_port(self._packet.position)

    def stiffness_measured(self) -> np.ndarray:
        return lp.to_port(self._packet.stiffness)

    def currents(self) -> np.ndarray:
        return np.abs(lp.to_port(self._packet.current))

    def temperatures(self) -> np.ndarray:
        return lp.to_port(self._packet.temperature)

    def imu(self) -> ImuReading:
        p = self._packet
        return ImuReading(np.asarray(p.gyroscope, dtype=float).copy(), lp.accel_to_port(p.accelerometer),
                          float(p.angles[0]), float(p.angles[1]))

    def fsr(self) -> FsrReading:
        f = np.asarray(self._packet.fsr, dtype=float) * GRAVITY
        return FsrReading(f[:4].copy(), f[4:].copy())

    def buttons(self) -> Buttons:
        t = np.asarray(self._packet.touch) > 0.5
        return Buttons(chest=bool(t[0]), head_front=bool(t[1]), head_middle=bool(t[2]), head_rear=bool(t[3]),
                       left_bumper_left=bool(t[4]), left_bumper_right=bool(t[5]),
                       right_bumper_left=bool(t[9]), right_bumper_right=bool(t[10]))

    def set_leds(self, name: str, rgb: tuple[float, float, float]) -> None:
        vals = tuple(float(v) for v in rgb)
        if len(vals) != 3 or not all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in vals):
            raise InputError(f"set_leds: rgb must be three values in [0, 1], got {rgb!r}")
        keys = {"eyes": ("LEye", "REye"), "chest": ("Chest",), "left_foot": ("LFoot",), "right_foot": ("RFoot",)}
        if name not in keys:
            raise InputError(f"set_leds: unknown LED group {name!r}; expected one of {', '.join(keys)}")
        with self._cond:
            for k in keys[name]:
                self._led_dirty[k] = lp.eye_array(np.tile(vals, (8, 1)), k) if k.endswith("Eye") else np.array(vals)

    # ------------------------------------------------------------------ closing
    def cycle_stats(self) -> dict:
        """Cycle rate and jitter from the packet arrival times."""
        a = np.asarray(self.arrivals, dtype=float)
        d = np.diff(a) * 1000.0 if len(a) > 1 else np.zeros(0)
        return {"packets": int(self._seq),
                "cycle_ms_median": float(np.median(d)) if d.size else None,
                "cycle_ms_p99": float(np.percentile(d, 99)) if d.size else None,
                "missed_deadlines": int(self.missed_total)}

    def _close_socket(self) -> None:
        self._closing = True
        try:
            self._sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        try:
            self._sock.close()
        except OSError:
            pass

    def close(self, safe: bool = True) -> None:
        """Safe stop (if the robot was commanded and `safe`), then disconnect."""
        if safe:
            try:
                self.safe_stop("closing: the robot sits down before its stiffness goes off")
            except NaokitError:
                pass
        self._close_socket()
        self._reader.join(timeout=1.0)

    def __enter__(self) -> LolaRobot:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(safe=True)
