"""`naokit game --sim --players N --opponents M`: a game with every robot in one MuJoCo world
(`naokit.sim.world`), each walking on its own real walking engine (`naokit.walk.engine`).

Own team: `naokit.behavior.player.Player` (agent "Soccer", started by a simulated chest
press), with the GameController stand-in of `naokit.behavior.demo` sending real
RoboCupGameControlData packets by UDP on loopback and team messages between the players
(`naokit.net`), as in the walk-time-model game. Opponents: a simple behaviour - the opponent
nearest to the ball walks to it (from behind, towards the own team's goal) and dribbles it
with its feet; the others hold their positions. Motion requests become walking-engine speed
requests through the path controller of `naokit.plan.walkmodel` (`step_towards`, waypoints
around the other robots) from each robot's true pose plus perception noise (sigma 3 cm), shaped
by the speed control (`SPEED_CONTROLS`, `naokit.plan.walkmodel.SpeedShaping`).
A "kick" request of a player standing at the ball gives the ball 1.8 m/s along its heading
(the engine has no kick motion); otherwise the ball moves only by physical contact.

Falls: each robot has a `naokit.motion.fall.FallGuard` (safe fall), then the get-up of
`naokit.motion.getup` and a fresh start of its walking engine; `falls` and `getups` count
them per robot, `fall_records` says what each robot was asked to do in the second before. The
own players' instability stop: by default the Player's guard reads the behaviour frame's IMU
angles and turns a stop into a stand request (the engine's ramp);
`engine_stop=True` (`--engine-stop`) runs each own engine under its Player's stop instead
(`Player.attach_engine` / `motion_cycle`: the IMU every control cycle, a halt with the impulse
recovery's pause - the stop `naokit behavior guard-bench` measures on pushed straight walks). In
these games (turning, accelerating, bumping robots) the halt made the own players fall more
(docs/behavior.md), so it is not the default. The opponents have no stop. Goals are counted
when the ball crosses a goal line between the posts; then (and when the ball leaves the field)
it is put back on the centre mark / the nearest touch line.

Timing: the engines run at `control_dt` (20 ms, `naokit.sim.world`), the behaviour every
100 ms. `realtime_factor` = simulated seconds / wall-clock seconds, `cpu_realtime_factor` =
simulated seconds / CPU seconds of this process (on one core); both exclude building the
world and the robots' start (reported as `setup_s`).
"""

from __future__ import annotations

import collections
import copy
import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from naokit.behavior.config import BehaviorConfig
from naokit.behavior.demo import close_all, gc_packet
from naokit.behavior.player import Player
from naokit.behavior.world import WorldState, no_buttons
from naokit.errors import InputError
from naokit.field import load_field
from naokit.motion.fall import FallGuard
from naokit.motion.getup import GetUp
from naokit.motion.keyframes import KeyFrame, KeyframePlayer
from naokit.net import gamecontrol as gc
from naokit.net.gc_versions import version_for_league
from naokit.net.teammsg import team_port
from naokit.net.udp import GameControllerReceiver, TeamChannel, UdpEndpoint
from naokit.plan.walkmodel import (
    ControllerParams,
    SpeedShaping,
    WalkLimits,
    WalkState,
    step_towards,
    waypoints,
)
from naokit.sim.world import World, WorldRobot
from naokit.walk.engine import WalkingEngine
from naokit.walk.params import WalkParams

MAX_PLAYERS = 7
BEHAVIOUR_DT = 0.1
NOISE = 0.03  # perception noise [m]
KICK_SPEED = 1.8  # [m/s]
# how the path controller's speeds become engine requests (`--speed-control`): "smooth" (default)
# asks for at most 0.35 m/s forward (walk_falls' proven speed; the engine's limit is 0.40), slower
# in tight turns, with a low-passed turn request (chosen on game seeds 21-24, docs/getup-world.md);
# "full": the controller's request up to the engine's limits (the previous game)
SPEED_CONTROLS = {
    "smooth": SpeedShaping(forward=0.35, turn_coupling=True, turn_filter=0.3),
    "full": SpeedShaping(),
}
DEFAULT_SPEED_CONTROL = "smooth"


@dataclass
class RobotStats:
    team: str  # "own" | "opponent"
    player: int
    distance_m: float = 0.0  # walked (true torso path, sampled every 100 ms)
    falls: int = 0
    getups: int = 0
    final_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)


HISTORY_S = 1.0  # what a fall record looks back on [s]
FAST = 0.35  # [m/s] a request at least this fast counts as "fast" (the engine's proven straight speed)
TURNING = 0.3  # [rad/s] a turn request above this counts as turning


@dataclass
class FallRecord:
    """One fall and what the robot was asked to do in the `HISTORY_S` before it: the engine's
    (clipped) walk request at the fall and its extremes, robot-robot contact; `cause` is the first
    of: "contact" (touched another robot), "stopping" (the request fell from >= 0.2 m/s to a stand),
    "turning at speed" (>= 0.2 m/s with |turn| > `TURNING`), "fast" (>= `FAST`), "other"."""
    t: float
    team: str
    player: int
    request: tuple[float, float, float]  # at the fall [m/s, m/s, rad/s]
    max_forward: float  # largest forward request in the last HISTORY_S [m/s]
    max_turn: float  # largest |turn| request [rad/s]
    stopping: bool
    contact: bool
    cause: str


def fall_cause(max_forward: float, max_turn: float, stopping: bool, contact: bool) -> str:
    if contact:
        return "contact"
    if stopping:
        return "stopping"
    if max_forward >= 0.2 and max_turn > TURNING:
        return "turning at speed"
    return "fast" if max_forward >= FAST else "other"


@dataclass
class WorldGameResult:
    players: int
    opponents: int
    robots: int
    seconds: float
    field: str
    control_dt: float
    realtime_factor: float
    cpu_realtime_factor: float
    setup_s: float
    goals_own: int
    goals_opponent: int
    kicks: int
    falls: int
    getups: int
    engine_cpu_share: float  # the walking engines' share of this process's CPU time during the game
    robot_contact_s: float  # simulated time with at least two robots in physical contact
    colliding_pairs: int  # distinct pairs of robots that touched
    gc_packets_sent: int
    gc_packets_received: list[int]
    return_packets_received: int  # the players' return data received by the GameController stand-in
    team_messages_sent: list[int]
    states_seen: list[str]
    per_robot: list[RobotStats] = field(default_factory=list)
    summary: str = ""
    engine_stop: bool = False  # the own engines ran under the Players' stop (`--engine-stop`)
    gc_version: int = 19  # the RoboCupGameControlData version the stand-in sent
    fall_records: list[FallRecord] = field(default_factory=list)

    def to_json(self) -> dict:
        return asdict(self)


class _Body:
    """What one robot is doing: walking (engine), protecting a fall, getting up, restarting."""

    def __init__(self, robot: WorldRobot, stats: RobotStats, params: WalkParams | None = None) -> None:
        self.robot = robot
        self.stats = stats
        self.params = params  # walking-engine parameters (None: the defaults); every restart uses them too
        self.engine = WalkingEngine(robot, copy.deepcopy(params))
        self.guard = FallGuard(robot)
        self.mode = "walk"
        self.getup: GetUp | None = None
        self.restart: KeyframePlayer | None = None
        self.state = WalkState(*robot.robot_pose_2d())
        self.path: list[tuple[float, float]] = []
        self.goal: tuple[float, float, float] | None = None
        self.last_xy = robot.robot_pose_2d()[:2]
        self.engine_cpu = 0.0  # compute time of replaced engines [s]
        self.player: Player | None = None  # own team: the Player whose instability stop drives the engine
        self.request: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the walk request of the last behaviour frame
        self.history: collections.deque = collections.deque(maxlen=max(1, int(round(HISTORY_S / robot.dt))))
        self.in_contact = False  # touching another robot in the current state (set by the game loop)
        self.records: list[FallRecord] = []

    def attach(self, player: Player) -> None:
        """The Player's motion layer owns this body's engine: its instability stop (the benchmarked
        `EngineStop`) sees every control cycle and passes the walk request on."""
        self.player = player
        player.attach_engine(self.engine)

    @property
    def walking(self) -> bool:
        return self.mode == "walk"

    def _fall_record(self) -> FallRecord:
        reqs = [v for v, _c in self.history]
        max_fwd = max(v[0] for v in reqs)
        max_turn = max(abs(v[2]) for v in reqs)
        now = reqs[-1]
        stopping = max_fwd >= 0.2 and abs(now[0]) < 0.05 and abs(now[2]) < TURNING
        contact = any(c for _v, c in self.history)
        return FallRecord(round(self.robot.time(), 2), self.stats.team, self.stats.player,
                          tuple(round(float(x), 3) for x in now), round(max_fwd, 3), round(max_turn, 3),
                          stopping, contact, fall_cause(max_fwd, max_turn, stopping, contact))

    def cycle(self) -> None:
        r = self.robot
        if self.mode == "walk":
            if self.player is not None:
                self.player.motion_cycle(r.imu(), r.time(), self.request)
            self.engine.cycle()
            q = self.engine.request
            self.history.append(((q.vx, q.vy, q.vtheta) if q is not None else (0.0, 0.0, 0.0), self.in_contact))
            if self.guard.cycle():
                self.mode = "fall"
                self.stats.falls += 1
                self.records.append(self._fall_record())
            return
        if self.mode == "fall":
            self.guard.cycle()
            if self.guard.state == "lying":
                self.getup = GetUp(r)
                self.mode = "getup"
            return
        if self.mode == "getup":
            if not self.getup.cycle():
                if r.torso_tilt() < math.radians(25.0) and r.torso_position()[2] > 0.27:
                    self.stats.getups += 1
                    self.engine_cpu += float(sum(self.engine.compute_times))
                    self.engine = WalkingEngine(r, copy.deepcopy(self.params))
                    if self.player is not None:
                        self.attach(self.player)
                    self.request = (0.0, 0.0, 0.0)
                    self.restart = KeyframePlayer(r, [KeyFrame(0.4, self.engine.nominal, self.engine._stiffness, "stance")])
                    self.mode = "restart"
                else:  # did not come up (or lies on a side): protect and try again
                    self.guard.reset()
                    self.guard.state = "falling"
                    self.guard.direction = "front"
                    self.mode = "fall"
            return
        if self.mode == "restart" and not self.restart.cycle():
            self.engine.start(transition_s=r.dt, settle_s=0.0)  # the world loop owns stepping
            self.guard.reset()
            self.history.clear()  # a fall record looks back on this walk only
            self.mode = "walk"


def _start_poses(n_own: int, n_opp: int, fld) -> list[tuple[float, float, float]]:
    """Own team on the own half (x < 0) facing +x, opponents mirrored; spread over the width."""
    out = []
    for k, (n, sign) in enumerate(((n_own, -1.0), (n_opp, 1.0))):
        for i in range(n):
            col = i % 3
            row = i // 3
            x = sign * (0.8 + 0.9 * col) * fld.half_length / 4.5
            y = (-1.0 + 2.0 * (row + 0.5) / max(1, math.ceil(n / 3))) * fld.half_width * 0.8
            y += 0.35 * (col - 1) * (1 if k == 0 else -1)
            out.append((x, y, 0.0 if sign < 0 else math.pi))
    return out


def _speed_towards(body: _Body, pose, target, obstacles, lim: WalkLimits, ctl: ControllerParams,
                   shaping: SpeedShaping):
    st = body.state
    st.x, st.y, st.th = pose
    if body.goal is None or math.hypot(target[0] - body.goal[0], target[1] - body.goal[1]) > 0.1 or not body.path:
        body.path, body.goal = waypoints((pose[0], pose[1]), target[:2], obstacles), target
    prev_vth = st.vth
    step_towards(st, body.path, target[2], lim, ctl)
    st.vx, st.vy, st.vth = shaping.shape(st.vx, st.vy, st.vth, prev_vth, lim)
    return st.vx, st.vy, st.vth


def run_world_game(players: int = 4, opponents: int = 4, seconds: float = 30.0, field_name: str | None = None,
                   seed: int = 1, control_dt: float = 0.02, gc_version: int | None = None, team: int = 5,
                   opponent_team: int = 6, gc_port: int = gc.GAMECONTROLLER_DATA_PORT,
                   return_port: int = gc.GAMECONTROLLER_RETURN_PORT, cfg: BehaviorConfig | None = None,
                   progress=None, engine_stop: bool = False, walk_params: WalkParams | None = None,
                   speed_control: str | SpeedShaping = DEFAULT_SPEED_CONTROL, team_port_override: int | None = None) -> WorldGameResult:
    if not 1 <= players <= MAX_PLAYERS:
        raise InputError(f"--players must be 1..{MAX_PLAYERS} with --opponents, got {players}")
    if not 0 <= opponents <= MAX_PLAYERS:
        raise InputError(f"--opponents must be 0..{MAX_PLAYERS}, got {opponents}")
    if not (math.isfinite(seconds) and 0 < seconds <= 3600):
        raise InputError(f"--seconds must be in (0, 3600], got {seconds}")
    fld = load_field(field_name) if field_name else load_field("hsl2026-small")
    gc_version = version_for_league(fld.name) if gc_version is None else gc_version  # the field's league
    if gc_version not in gc.LAYOUTS:
        raise InputError(f"--gc-version must be one of {list(gc.SUPPORTED_VERSIONS)}")
    cfg = cfg or BehaviorConfig()
    rng = np.random.default_rng([seed, 31])
    t_setup = time.perf_counter()
    poses = _start_poses(players, opponents, fld)
    world = World(poses, field=fld.name if field_name else None, seed=seed, control_dt=control_dt)
    world.loop_owned = True
    stats = [RobotStats("own", i + 1) for i in range(players)] + [RobotStats("opponent", i + 1) for i in range(opponents)]
    bodies = [_Body(r, s, walk_params) for r, s in zip(world.robots, stats, strict=True)]
    for b in bodies:  # into the walking stance together, then start every gait
        b.robot.command(b.engine.nominal, b.engine._stiffness)
    world.step(int(round(0.6 / world.dt)))
    for b in bodies:
        b.engine.start(transition_s=world.dt, settle_s=0.0)
        b.engine.compute_times.clear()
    homes = list(poses)
    if isinstance(speed_control, SpeedShaping):
        shaping = speed_control
    elif speed_control in SPEED_CONTROLS:
        shaping = SPEED_CONTROLS[speed_control]
    else:
        raise InputError(f"--speed-control must be one of {', '.join(SPEED_CONTROLS)}, got {speed_control!r}")
    lim = shaping.limits(WalkLimits.from_walking_engine(None if walk_params is None else walk_params.limits))
    ctl = ControllerParams(dt=BEHAVIOUR_DT)
    addrs = [f"127.0.0.{10 + p}" for p in range(1, players + 1)]
    gc_ep = UdpEndpoint("127.0.0.1", return_port)
    rx = [GameControllerReceiver(team, host=a, port=gc_port) for a in addrs]
    tport = team_port_override or team_port(team)  # games running side by side need their own team port
    chans = [TeamChannel(team, host=a, dests=addrs, port=tport, payload_limit=cfg.team.payload_limit)
             for a in addrs]
    bots = [Player(team, p, cfg, agent="Soccer", players_on_team=players) for p in range(1, players + 1)]
    for b, bot in zip(bodies, bots, strict=False) if engine_stop else ():  # engines under the Players' stop
        b.attach(bot)
    setup_s = time.perf_counter() - t_setup
    hx, hy, goal_half = fld.half_length, fld.half_width, fld.goal_inner_width / 2
    per_b = max(1, int(round(BEHAVIOUR_DT / world.dt)))
    n = int(round(seconds / world.dt))
    goals = [0, 0]
    kicks = gc_sent = packet_no = returns = 0
    states_seen: list[str] = []
    contact_cycles = 0
    pairs_seen: set[tuple[int, int]] = set()
    next_gc = 0.0
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        for k in range(n):
            t = k * world.dt
            if k % per_b == 0:
                if t >= next_gc - 1e-9:
                    data = gc.encode(gc_packet(gc_version, team, opponent_team, t, seconds, packet_no, players,
                                               score=goals[0]))
                    for a in addrs:
                        gc_ep.send(data, (a, gc_port))
                    packet_no, gc_sent, next_gc = packet_no + 1, gc_sent + 1, next_gc + 0.5
                ball = world.ball_position()[:2]
                playing = not bots or bots[0].game.state == "playing"
                truth = [b.robot.robot_pose_2d() for b in bodies]
                for i, b in enumerate(bodies):
                    x0, y0 = b.last_xy
                    b.stats.distance_m += math.hypot(truth[i][0] - x0, truth[i][1] - y0)
                    b.last_xy = truth[i][:2]
                for i, b in enumerate(bodies):
                    pose = (truth[i][0] + rng.normal(0, NOISE), truth[i][1] + rng.normal(0, NOISE), truth[i][2])
                    others = [(truth[j][0], truth[j][1]) for j in range(len(bodies)) if j != i]
                    circles = [(x, y, 0.3) for x, y in others]
                    if i < players:
                        target = _own_step(bots[i], rx[i], chans[i], t, pose, ball, rng, others, b, return_port)
                        kind = target[0]
                        if kind == "kick" and math.hypot(ball[0] - pose[0], ball[1] - pose[1]) < 0.3 and b.walking:
                            world.kick_ball(KICK_SPEED * math.cos(pose[2]), KICK_SPEED * math.sin(pose[2]))
                            kicks += 1
                    elif playing:
                        target = _opponent_target(i - players, pose, ball, truth[players:], homes[i], hx)
                    else:  # the opponents wait for the kick-off at their positions
                        target = ("walk_to", homes[i])
                    if b.walking and b.engine.gait is not None:
                        kind, goal_pose = target
                        if kind in ("walk_to", "chase") and goal_pose is not None:
                            obst = circles + ([] if kind == "chase" else [(ball[0], ball[1], 0.12)])
                            v = _speed_towards(b, pose, goal_pose, obst, lim, ctl, shaping)
                        else:
                            v = (0.0, 0.0, 0.0)
                        if b.player is not None:
                            b.request = v  # the Player's motion layer passes it on (or holds it while stopped)
                        else:
                            b.engine.set_speed(*v)
                returns += len(gc_ep.recv_all())
                state = bots[0].game.state if bots else "playing"
                if not states_seen or states_seen[-1] != state:
                    states_seen.append(state)
            for b in bodies:
                b.cycle()
            world.step()
            pairs = world.robot_pairs_in_contact()
            touching = {i for pair in pairs for i in pair}
            for i, b in enumerate(bodies):
                b.in_contact = i in touching
            if pairs:
                contact_cycles += 1
                pairs_seen |= pairs
            bx, by = world.ball_position()[:2]
            if abs(bx) > hx + 0.05:
                if abs(by) < goal_half:
                    goals[0 if bx > 0 else 1] += 1
                    world.set_ball(0.0, 0.0)
                else:
                    world.set_ball(math.copysign(hx - 1.0, bx), math.copysign(min(abs(by), hy), by))
            elif abs(by) > hy + 0.05:
                world.set_ball(bx, math.copysign(hy, by))
            if progress is not None and k % int(round(5.0 / world.dt)) == 0 and k:
                progress(f"t = {t:.0f} s simulated, {time.perf_counter() - wall0:.0f} s wall")
    finally:
        close_all(gc_ep, *rx, *chans)
    wall = max(time.perf_counter() - wall0, 1e-9)
    cpu = max(time.process_time() - cpu0, 1e-9)
    sim = n * world.dt
    for b in bodies:
        b.stats.final_pose = tuple(round(v, 3) for v in b.robot.robot_pose_2d())
        b.stats.distance_m = round(b.stats.distance_m, 3)
    res = WorldGameResult(
        players, opponents, len(bodies), round(sim, 3), fld.name, world.dt, round(sim / wall, 3), round(sim / cpu, 3),
        round(setup_s, 3), goals[0], goals[1], kicks,
        sum(s.falls for s in stats), sum(s.getups for s in stats),
        round(sum(b.engine_cpu + float(sum(b.engine.compute_times)) for b in bodies) / cpu, 3),
        round(contact_cycles * world.dt, 2), len(pairs_seen),
        gc_sent, [r.stats.accepted for r in rx], returns, [c.sent for c in chans], states_seen, stats)
    res.engine_stop, res.gc_version = engine_stop, gc_version
    res.fall_records = sorted((rec for b in bodies for rec in b.records), key=lambda rec: rec.t)
    res.summary = (f"{players} v {opponents} in one MuJoCo world ({fld.name}), {sim:.0f} s simulated: "
                   f"real-time factor {res.realtime_factor:.2f}x wall, {res.cpu_realtime_factor:.2f}x per CPU second; "
                   f"goals {goals[0]}:{goals[1]}, kicks {kicks}, falls {res.falls}, get-ups {res.getups}, "
                   f"robots in contact {res.robot_contact_s:.1f} s ({res.colliding_pairs} pairs)")
    return res


def _own_step(bot: Player, rx, chan, t, pose, ball, rng, others, body: _Body, return_port: int):
    ball_est = (float(ball[0] + rng.normal(0, NOISE)), float(ball[1] + rng.normal(0, NOISE)))
    buttons = no_buttons()
    buttons.chest = 0.2 <= t < 0.4  # the referee/team member starts the robots
    imu = body.robot.imu()
    w = WorldState(time=t, pose=pose, ball=ball_est, ball_age=0.0, obstacles=others, buttons=buttons,
                   angle_x=imu.angle_x, angle_y=imu.angle_y, fallen=not body.walking)
    req, msg, ret = bot.step(w, rx.poll(), chan.poll(own_player=bot.player))
    if msg is not None:
        chan.send(msg)
    if t % 1.0 < BEHAVIOUR_DT / 2:
        rx.send_return(ret, port=return_port)
    m = req.motion
    if m.kind == "walk_to" and m.target is not None:
        return "walk_to", m.target
    if m.kind == "kick":
        return "kick", None
    return m.kind, None


def _opponent_target(j: int, pose, ball, opp_truth, home, hx: float):
    """Nearest opponent chases the ball towards -x (the own team's goal); the others hold home."""
    d = [math.hypot(ball[0] - p[0], ball[1] - p[1]) for p in opp_truth]
    if int(np.argmin(d)) == j:
        gx = -hx
        ang = math.atan2(0.0 - ball[1], gx - ball[0])
        if math.hypot(ball[0] - pose[0], ball[1] - pose[1]) < 0.35:  # at the ball: walk through it
            return "chase", (ball[0] + 0.3 * math.cos(ang), ball[1] + 0.3 * math.sin(ang), ang)
        return "walk_to", (ball[0] - 0.2 * math.cos(ang), ball[1] - 0.2 * math.sin(ang), ang)
    return "walk_to", home
