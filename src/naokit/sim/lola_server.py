"""The MuJoCo NAO served through the LoLA protocol (`naokit sim serve-lola`).

`LolaSimServer(robot, endpoint, pace=True)` listens on a Unix stream socket (`("unix", path)`)
or TCP (`("tcp", host, port)`) and behaves like the NAO V6's `lola` service
(`naokit.robot.lola_protocol`): one client at a time (a second client is accepted and closed
at once, and the refusal is logged), one 896-byte sensor packet per 12 ms control cycle,
at most one command map applied per packet (lock-step; a client sending several in one cycle
gets the last one applied and a warning counted). Partial command maps are accepted.

Cycle (`serve_cycle`): apply the command received for the previous packet, step the
simulator one 12 ms cycle (`SimRobot` built with `control_dt = 0.012`), send the next packet.
Paced (default): packets leave every 12 ms of wall time; an answer that arrives after the next
packet was sent is applied when it arrives (counted as `late_answers`: naokit never depends on
what LoLA does with late answers). `pace=False` (`--as-fast-as-client`): the next packet
leaves as soon as the client answered the previous one, or after 12 ms of wall time if it does
not answer - never slower than real time; without a client the simulation waits.

Sensor mapping: Position/Temperature/Current from the port (`from_port`), Stiffness = the last
commanded stiffness, Accelerometer = -specific force (LoLA's sign), Gyroscope and Angles from
`imu()`, FSR in kg (N / 9.81, as LoLA reports), Touch from `buttons()`, Battery
[charge, status, current, temperature], Status 0..3 from the motor temperature (0 below
75 degC, 1 from 75, 2 from 80, 3 from 85), RobotConfig a 20-character simulator body id
(`SIMNAOV6` + the seed), version "6.0.0".

Simulator-only ground truth (`truth=("tcp", host, port)`, off by default): a separate TCP port
answering each request line with one JSON line `{"simulator_only": true, "time_s",
"encoder_offsets_rad": {joint: value}, "torso_pose": [x, y, yaw], "fallen"}` - for benchmarks
and `--sim-truth` on `naokit legs calibrate` / `naokit walk straight`; never part of LoLA.
"""

from __future__ import annotations

import json
import math
import os
import select
import socket
import stat
import sys
import threading
import time
import warnings
from dataclasses import dataclass, field

import msgpack
import numpy as np

from naokit import cli_common as cc
from naokit.errors import DeviceError, InputError
from naokit.robot import lola_protocol as lp
from naokit.robot.connect import parse_host_port, query_truth  # noqa: F401 (query_truth: re-exported)
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES

GRAVITY = 9.81
VERSION = "6.0.0"


def parse_endpoint(socket_path: str | None, tcp: str | None) -> tuple:
    """`--socket PATH` / `--tcp HOST:PORT` -> ("unix", path) or ("tcp", host, port)."""
    if (socket_path is None) == (tcp is None):
        raise InputError("give exactly one of --socket PATH or --tcp HOST:PORT")
    if socket_path is not None:
        if not socket_path:
            raise InputError("--socket: empty path")
        return ("unix", socket_path)
    return ("tcp", *parse_host_port(tcp, "--tcp"))


def listen(endpoint: tuple) -> socket.socket:
    """A listening stream socket for ("unix", path) or ("tcp", host, port)."""
    try:
        if endpoint[0] == "unix":
            path = endpoint[1]
            if os.path.lexists(path):
                if not stat.S_ISSOCK(os.lstat(path).st_mode):
                    raise DeviceError(f"{path}: exists and is not a socket; choose another --socket path")
                probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                try:
                    probe.connect(path)
                except (ConnectionRefusedError, FileNotFoundError):
                    os.unlink(path)  # a stale socket file left by a dead server
                else:
                    raise DeviceError(f"{path}: another server is already listening there")
                finally:
                    probe.close()
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.bind(path)
        else:
            s = socket.socket(socket.AF_INET6 if ":" in endpoint[1] else socket.AF_INET, socket.SOCK_STREAM)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind((endpoint[1], endpoint[2]))
        s.listen(4)
        return s
    except OSError as exc:
        raise DeviceError(f"cannot listen on {describe(endpoint)}: {exc.strerror or exc}") from None


def describe(endpoint: tuple) -> str:
    return endpoint[1] if endpoint[0] == "unix" else f"{endpoint[1]}:{endpoint[2]}"


def body_id_for(seed: int, body: str = "v6") -> str:
    """A 20-character simulator body/head id (LoLA ids are 20 characters)."""
    return f"SIMNAO{body.upper()[:2]}{int(seed) % 10**12:012d}"


def temperature_status(temps_c: np.ndarray) -> np.ndarray:
    t = np.asarray(temps_c, dtype=float)
    return np.select([t >= 85.0, t >= 80.0, t >= 75.0], [3, 2, 1], 0).astype(int)


@dataclass
class ServerStats:
    packets: int = 0
    commands: int = 0
    late_answers: int = 0
    extra_commands: int = 0
    refused_clients: int = 0
    clients: int = 0
    bad_commands: int = 0
    overruns: int = 0  # paced cycles whose physics made the packet leave late
    messages: list[str] = field(default_factory=list)
    # the robot at the cycle its last joint's stiffness went to 0 (a safe stop's end):
    # {"cycle", "torso_tilt_rad", "torso_height_m", "joint_angles"}; None while powered
    relaxed: dict | None = None


class LolaSimServer:
    """A simulated NAO speaking LoLA (see the module docstring)."""

    def __init__(self, robot, endpoint: tuple, pace: bool = True, body: str = "v6", seed: int = 0,
                 truth: tuple | None = None, log=None, once: bool = False):
        if abs(robot.dt - lp.CYCLE_S) > 1e-9:
            raise InputError(f"the simulated robot must run at LoLA's {lp.CYCLE_S * 1000:.0f} ms cycle, not {robot.dt * 1000:g} ms")
        self.robot = robot
        self.endpoint = endpoint
        self.pace = pace
        self.once = once
        self.stats = ServerStats()
        self._log = log or (lambda msg: print(f"serve-lola: {msg}", file=sys.stderr, flush=True))
        self._listener = listen(endpoint)
        self._client: socket.socket | None = None
        self._unpacker = msgpack.Unpacker(raw=False)
        self._awaiting = False  # a packet was sent and not answered yet
        self._pending: list[dict] = []
        self._stiffness = np.asarray(getattr(robot, "_stiffness", np.ones(len(JOINT_NAMES))), dtype=float).copy()
        self._targets = np.asarray(robot.joint_angles(), dtype=float).copy()
        self._leds: dict[str, np.ndarray] = {}
        self._sonar = np.array([True, True])
        ident = body_id_for(seed, body)
        self.robot_config = (ident, VERSION, ident[:-1] + "H", VERSION)
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._truth_sock = listen(truth) if truth is not None else None
        self._truth_thread = None
        if self._truth_sock is not None:
            self._truth_thread = threading.Thread(target=self._serve_truth, daemon=True)
            self._truth_thread.start()
        self.served_clients = 0

    # ---------------------------------------------------------------- packets
    def sensor_packet(self) -> lp.SensorPacket:
        r = self.robot
        imu = r.imu()
        fsr = r.fsr()
        b = r.buttons()
        cur = np.asarray(r.currents(), dtype=float)
        temps = np.asarray(r.temperatures(), dtype=float)
        touch = np.zeros(14)
        for i, on in ((0, b.chest), (1, b.head_front), (2, b.head_middle), (3, b.head_rear),
                      (4, b.left_bumper_left), (5, b.left_bumper_right), (9, b.right_bumper_left),
                      (10, b.right_bumper_right)):
            touch[i] = 1.0 if on else 0.0
        leg_current = float(np.sum(lp.from_port(cur)))
        return lp.SensorPacket(
            stiffness=lp.from_port(self._stiffness), position=lp.from_port(r.joint_angles()),
            temperature=lp.from_port(temps), current=lp.from_port(cur),
            battery=np.array([0.98, 0.0, -min(leg_current + 0.9, 10.0), 32.0]),
            accelerometer=lp.accel_from_port(imu.accel), gyroscope=np.asarray(imu.gyro, dtype=float),
            angles=np.array([imu.angle_x, imu.angle_y]), sonar=np.array([5.0, 5.0]),
            fsr=np.concatenate([fsr.left, fsr.right]) / GRAVITY, touch=touch,
            status=lp.from_port(temperature_status(temps)).astype(int), robot_config=self.robot_config)

    def _apply(self, cmd: dict[str, np.ndarray]) -> None:
        if "Position" in cmd:
            self._targets = lp.to_port(cmd["Position"])
        if "Stiffness" in cmd:
            was_powered = bool(np.any(self._stiffness > 0.0))
            self._stiffness = np.clip(lp.to_port(cmd["Stiffness"]), 0.0, 1.0)
            if was_powered and not np.any(self._stiffness > 0.0):
                self._record_relaxed()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # clamped targets: counted by the robot
            self.robot.command(self._targets, self._stiffness)
        for key, group in (("Chest", "chest"), ("LFoot", "left_foot"), ("RFoot", "right_foot")):
            if key in cmd:
                self._leds[key] = cmd[key]
                self.robot.set_leds(group, tuple(float(np.clip(v, 0.0, 1.0)) for v in cmd[key]))
        for key in ("LEye", "REye", "LEar", "REar", "Skull"):
            if key in cmd:
                self._leds[key] = cmd[key]
        if "LEye" in cmd:
            rgb = lp.eye_segments(cmd["LEye"], "LEye").mean(axis=0)
            self.robot.set_leds("eyes", tuple(float(np.clip(v, 0.0, 1.0)) for v in rgb))
        if "Sonar" in cmd:
            self._sonar = cmd["Sonar"]

    @property
    def leds(self) -> dict[str, np.ndarray]:
        return dict(self._leds)

    # ---------------------------------------------------------------- client i/o
    def _drop_client(self, why: str | None = None) -> None:
        if self._client is not None:
            try:
                self._client.close()
            except OSError:
                pass
            self._client = None
            self._awaiting = False
            self._unpacker = msgpack.Unpacker(raw=False)
            if why:
                self._log(why)

    def _drain_client(self, max_reads: int = 8) -> None:
        """Read what the connected client has queued (without waiting): a client that has just
        left may still have its last command and then its end of stream queued, and only the
        read after the command sees that it is gone."""
        for _ in range(max_reads):
            if self._client is None:
                return
            try:
                ready, _, _ = select.select([self._client], [], [], 0.0)
            except (OSError, ValueError):
                return
            if not ready:
                return
            self._read_client()

    def _accept(self) -> None:
        try:
            conn, _ = self._listener.accept()
        except OSError:
            return
        if self._client is not None:
            self._drain_client()  # the previous client may have left a moment ago
        if self._client is not None:
            self.stats.refused_clients += 1
            self._log("refused a second client: LoLA serves one client at a time")
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            conn.close()
            return
        if conn.family in (socket.AF_INET, socket.AF_INET6):
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._client = conn
        self.stats.clients += 1
        self.served_clients += 1
        self._awaiting = False
        self._log("client connected")

    def _read_client(self) -> None:
        try:
            data = self._client.recv(65536)
        except (ConnectionResetError, OSError):
            data = b""
        if not data:
            self._drop_client("client disconnected")
            return
        self._unpacker.feed(data)
        try:
            for obj in self._unpacker:
                try:
                    cmd = lp.decode_command(obj)
                except InputError as exc:
                    self.stats.bad_commands += 1
                    self._log(f"ignored a malformed command: {exc}")
                    continue
                self._pending.append(cmd)
        except (ValueError, msgpack.UnpackException) as exc:
            self.stats.bad_commands += 1
            self._drop_client(f"client sent bytes that are not MessagePack ({type(exc).__name__}); connection closed")

    def _wait(self, until: float, stop_on_answer: bool) -> None:
        """Serve sockets until `until` (monotonic) or, if `stop_on_answer`, the first answer."""
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= until:
                return
            rl = [self._listener] + ([self._client] if self._client is not None else [])
            try:
                ready, _, _ = select.select(rl, [], [], min(until - now, 0.05))
            except (OSError, ValueError):
                return
            if self._client is not None and self._client in ready:  # first: notices a client that left
                n_before = len(self._pending)
                self._read_client()
                if len(self._pending) > n_before:
                    if self._awaiting:
                        self._awaiting = False
                    else:
                        self.stats.late_answers += 1
                    if stop_on_answer:
                        if self._listener in ready:
                            self._accept()
                        return
            if self._listener in ready:  # then a new client (refused while another is connected)
                self._accept()

    def _send_packet(self) -> None:
        if self._client is None:
            return
        data = lp.encode_sensor(self.sensor_packet())
        try:
            self._client.sendall(data)
        except OSError:
            self._drop_client("client disconnected")
            return
        self.stats.packets += 1
        self._awaiting = True

    def _record_relaxed(self) -> None:
        """What the robot looked like when its motors went limp. The ideal simulated robot has
        no gear friction, so with every stiffness at 0 it folds up within ~0.5 s even from a
        balanced crouch (a real NAO's gear trains hold it); a safe stop is judged here, at the
        cycle the stiffness reached 0, not at some later wall-clock moment."""
        r = self.robot
        self.stats.relaxed = {"cycle": int(self.stats.packets), "torso_tilt_rad": float(r.torso_tilt()),
                              "torso_height_m": float(r.data.xpos[r._torso][2]),
                              "joint_angles": np.asarray(r.joint_angles(), dtype=float).copy()}

    def _apply_pending(self) -> None:
        if not self._pending:
            return
        if len(self._pending) > 1:
            self.stats.extra_commands += len(self._pending) - 1
        merged: dict[str, np.ndarray] = {}
        for cmd in self._pending:  # partial maps: later keys win
            merged.update(cmd)
        self._pending.clear()
        self.stats.commands += 1
        self._apply(merged)

    # ---------------------------------------------------------------- loop
    def serve(self, max_cycles: int | None = None) -> ServerStats:
        """Run until `stop()`, Ctrl-C, `max_cycles` simulated cycles, or (with `once`) the end
        of the first client's connection."""
        dt = lp.CYCLE_S
        next_tick = time.monotonic()
        cycles = 0
        try:
            while not self._stop.is_set():
                if self._client is None:
                    if self.once and self.served_clients > 0:
                        break
                    if not self.pace:
                        self._wait(time.monotonic() + 0.05, stop_on_answer=False)
                        next_tick = time.monotonic()
                        continue
                if self.pace:
                    self._wait(next_tick, stop_on_answer=False)
                elif self._awaiting:
                    self._wait(time.monotonic() + dt, stop_on_answer=True)
                with self._lock:
                    self._apply_pending()
                    self.robot.step(1)
                cycles += 1
                self._send_packet()
                if max_cycles is not None and cycles >= max_cycles:
                    break
                next_tick += dt
                if self.pace and time.monotonic() > next_tick + dt:
                    self.stats.overruns += 1
                    next_tick = time.monotonic()
        finally:
            self.close()
        return self.stats

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self._stop.set()
        self._drop_client()
        for s in (self._listener, self._truth_sock):
            if s is not None:
                try:
                    s.close()
                except OSError:
                    pass
        if self.endpoint[0] == "unix":
            try:
                os.unlink(self.endpoint[1])
            except OSError:
                pass

    # ---------------------------------------------------------------- sim-only truth
    def truth(self) -> dict:
        r = self.robot
        with self._lock:
            t = r.true_pose_torso_to_world()
            offs = r.faults.encoder_offsets
            return {"simulator_only": True, "time_s": round(float(r.time()), 6),
                    "encoder_offsets_rad": {n: float(offs[JOINT_INDEX[n]]) for n in JOINT_NAMES},
                    "torso_pose": [float(t[0, 3]), float(t[1, 3]), float(math.atan2(t[1, 0], t[0, 0]))],
                    "fallen": bool(r.fallen())}

    def _serve_truth(self) -> None:
        sock = self._truth_sock
        while not self._stop.is_set():
            try:
                sock.settimeout(0.2)
                conn, _ = sock.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            with conn:
                conn.settimeout(5.0)
                buf = b""
                try:
                    while not self._stop.is_set():
                        chunk = conn.recv(4096)
                        if not chunk:
                            break
                        buf += chunk
                        while b"\n" in buf:
                            _, buf = buf.split(b"\n", 1)
                            conn.sendall((json.dumps(self.truth()) + "\n").encode())
                except OSError:
                    pass


def make_server_robot(inject: str | None, fixture: str, body: str = "v6", sigma_deg: float = 1.0):
    """The SimRobot behind serve-lola: `inject` a seed or offsets file (None = perfect robot),
    `fixture` field | template (feet strapped) | template_torso (torso clamped too); returns
    (robot, seed)."""
    from naokit.sim import Faults, SimConfig, SimRobot, load_encoder_offsets

    aliases = {"feet": "template", "torso": "template_torso"}
    fx = aliases.get(fixture, fixture)
    if fx not in ("field", "template", "template_torso"):
        raise InputError(f"--fixture: expected field, template (feet) or template_torso (torso), got {fixture!r}")
    seed = 0
    if inject is None:
        faults = Faults.none()
    else:
        try:
            seed = int(inject)
        except ValueError:
            if not os.path.exists(inject):
                raise InputError(f"--inject: expected a seed (integer) or an existing offsets file, got {inject!r}") from None
            faults = Faults(encoder_offsets=load_encoder_offsets(inject))
        else:
            if seed < 0:
                raise InputError(f"--inject: a seed must be >= 0, got {seed}")
            faults = Faults.from_seed(seed, sigma_encoder=math.radians(sigma_deg))
    robot = SimRobot(config=SimConfig(control_dt=lp.CYCLE_S), faults=faults, seed=seed, fixture=fx, body=body)
    return robot, seed


def register_cli(sub) -> None:
    """Adds `naokit sim serve-lola` to the `naokit sim` sub-commands."""
    p = sub.add_parser("serve-lola", help="serve the simulated NAO V6 through the LoLA protocol (Unix socket or TCP)")
    p.add_argument("--socket", type=cc.socket_path, default=None, metavar="PATH", help="Unix stream socket to serve (like the robot's /tmp/robocup)")
    p.add_argument("--tcp", type=cc.host_port, default=None, metavar="HOST:PORT", help="serve on TCP instead (what the relay offers)")
    p.add_argument("--inject", default=None, metavar="SEED|FILE",
                   help="encoder offsets of the simulated robot: a SEED (drawn as in legs calibrate --inject, sigma "
                        "--sigma-deg) or an offsets FILE (default: a perfect robot)")
    p.add_argument("--sigma-deg", type=cc.nonneg_float("deg", 45), default=1.0, help="sigma of the seeded offset draw [deg] (default: 1)")
    p.add_argument("--fixture", default="field",
                   help="field (free, walkingStand), template (= feet: soles strapped, torso free) or template_torso "
                        "(= torso: torso clamped too) (default: field)")
    p.add_argument("--body", default="v6", choices=("v5", "v6"), help="NAO body (default: v6, what LoLA serves)")
    p.add_argument("--as-fast-as-client", action="store_true",
                   help="send the next packet as soon as the client answered (tests, benchmarks); default: 12 ms wall-time pacing")
    p.add_argument("--truth", type=cc.host_port, default=None, metavar="HOST:PORT",
                   help="SIMULATOR ONLY: also serve the ground truth (injected offsets, torso pose) as JSON lines on this TCP port")
    p.add_argument("--once", action="store_true", help="exit when the first client disconnects")
    p.add_argument("--seconds", type=cc.positive_float("s", 10**6), default=None, help="stop after this many simulated seconds (default: run until Ctrl-C)")
    from naokit.sim.realism import add_arguments as add_realism_args

    add_realism_args(p)
    p.set_defaults(func=_serve_cli)


def _serve_cli(args) -> int:
    if args.seconds is not None and not (math.isfinite(args.seconds) and args.seconds > 0):
        raise InputError(f"--seconds: expected a positive number, got {args.seconds}")
    if not (math.isfinite(args.sigma_deg) and args.sigma_deg >= 0):
        raise InputError(f"--sigma-deg: expected a number >= 0, got {args.sigma_deg}")
    endpoint = parse_endpoint(args.socket, args.tcp)
    truth = ("tcp", *parse_host_port(args.truth, "--truth")) if args.truth else None
    robot, seed = make_server_robot(args.inject, args.fixture, body=args.body, sigma_deg=args.sigma_deg)
    server = LolaSimServer(robot, endpoint, pace=not args.as_fast_as_client, body=args.body, seed=seed,
                           truth=truth, once=args.once)
    where = describe(endpoint) if endpoint[0] == "unix" else f"{endpoint[1]}:{server._listener.getsockname()[1]}"
    print(f"serve-lola: serving a simulated NAO {args.body.upper()} (body id {server.robot_config[0]}, fixture "
          f"{robot.fixture}) on {where}; {'as fast as the client' if args.as_fast_as_client else '12 ms wall-time cycle'}"
          + (f"; SIMULATOR-ONLY ground truth on {args.truth}" if truth else ""), file=sys.stderr, flush=True)
    max_cycles = None if args.seconds is None else int(round(args.seconds / lp.CYCLE_S))
    try:
        stats = server.serve(max_cycles=max_cycles)
    except KeyboardInterrupt:
        server.close()
        stats = server.stats
    print(f"serve-lola: {stats.packets} packets, {stats.commands} commands, {stats.late_answers} late answers, "
          f"{stats.refused_clients} refused clients, {stats.overruns} overruns", file=sys.stderr)
    return 0
