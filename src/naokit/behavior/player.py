"""One robot's standard game behaviour (report 7.3): the agent selection at start-up, then the
game-state handling and the parallel parts - role decision, head control, body control,
display control - as options of the state-machine engine, plus the instability guard on the
motion request (on a walking engine the motion layer owns: `attach_engine` / `motion_cycle`, the
benchmarked stop, naokit.behavior.instability.EngineStop). Reads a `WorldState`, the decoded GameController packets and team messages;
returns `Requests`, an optional outgoing team message and the GameController return data.

Parallel parts of the "playing" state (executed in this order every frame; a later part may
override the motion request of an earlier one):
- role: ball-approach weight -> team decision -> chase (walk to the kick pose, kick there)
  or support (walk to a support position behind the ball, spread by player number);
- head: look at the ball when it was seen within 2 s, else scan;
- body: stand up when fallen; back off after `bumper_backoff_hits` bumper hits within
  `bumper_backoff_window` (0.5 m straight back, walk request);
- display: eyes blue when chasing, green otherwise (ball seen: bright, else dim); chest LED
  per game state (SPL rule).

Every state a GameController 12-19 can send is an option state: initial, setup (v17) and standby
(v18) stand and wait, ready walks to the kick-off position, set and finished stand, playing
runs the parallel parts, penalized stands. While an HSL 19 GameController says `stopped`, the
motion request is "freeze" whatever the state (no stand-up, no guard action).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from naokit.behavior.agents import AgentSelector
from naokit.behavior.approach import ApproachWeight, approach_weight
from naokit.behavior.config import BehaviorConfig
from naokit.behavior.engine import Engine, Option, State
from naokit.behavior.gamestate import CHEST_LED, GAME_STATES, GameInfo, GameStateMachine
from naokit.behavior.instability import EngineStop, GuardSample, InstabilityGuard
from naokit.behavior.team import SendPolicy, TeamDecision
from naokit.behavior.world import BLUE, GREEN, MotionRequest, Requests, WorldState
from naokit.net.gamecontrol import GameControlData, ReturnData
from naokit.net.teammsg import TeamMessage
from naokit.units import wrap_angle as wrap


@dataclass
class Frame:
    world: WorldState
    info: GameInfo
    req: Requests = field(default_factory=Requests)
    weight: ApproachWeight | None = None
    chasing: bool = False


def ready_position(player: int) -> tuple[float, float, float]:
    """Kick-off formation in the own half (x < 0), facing the opponent goal."""
    slots = [(-4.2, 0.0), (-1.0, 0.0), (-1.8, 1.2), (-1.8, -1.2), (-3.0, 0.6), (-3.0, -0.6)]
    x, y = slots[(player - 1) % len(slots)]
    return (x, y, 0.0)


class Player:
    def __init__(self, team: int, player: int, cfg: BehaviorConfig | None = None, agent: str = "Soccer",
                 players_on_team: int = 5):
        self.team, self.player = team, player
        self.cfg = cfg or BehaviorConfig()
        self.selector = AgentSelector(agent, self.cfg.game)
        self.game = GameStateMachine(team, player, self.cfg.game)
        self.decision = TeamDecision(player, self.cfg.team)
        self.policy = SendPolicy(self.cfg.team, players=players_on_team)
        self.guard = InstabilityGuard(self.cfg.guard)
        self.engine_stop: EngineStop | None = None  # see attach_engine()
        self.seq = 0
        self.bumper_hits: list[float] = []
        self._bumper_prev = False
        self.backoff_until = -math.inf
        self.engine = Engine(self._build())

    # ---- options -------------------------------------------------------------------------
    def _build(self) -> Option:
        def gs(name):
            return lambda f: f.info.state == name

        def to(name):
            return (lambda f, n=name: f.info.state == n), name

        states = list(GAME_STATES)
        role = Option("role_decision", [State("decide", action=self._role)])
        head = Option("head_control", [
            State("scan", action=lambda f: setattr(f.req, "head", "scan"),
                  transitions=[(lambda f: f.world.ball_age < 2.0, "look_at_ball")]),
            State("look_at_ball", action=lambda f: setattr(f.req, "head", "look_at_ball"),
                  transitions=[(lambda f: f.world.ball_age >= 2.0, "scan")]),
        ])
        body = Option("body_control", [State("watch", action=self._body)])
        display = Option("display_control", [State("show", action=self._display)])
        game_states = []
        for s in states:
            trans = [to(o) for o in states if o != s]
            action = {"ready": self._ready, "playing": None}.get(s, self._stand)
            subs = [role, head, body, display] if s == "playing" else [display]
            game_states.append(State(s, action=action, transitions=trans, suboptions=subs))
        _ = gs
        game = Option("game_state", game_states)
        unstiff = Option("unstiff", [State("limp", action=lambda f: setattr(f.req, "motion", MotionRequest("unstiff")))])
        return Option("soccer", [
            State("play", transitions=[(lambda f: f.info.unstiff, "unstiff")], suboptions=[game]),
            State("unstiff", transitions=[(lambda f: not f.info.unstiff, "play")], suboptions=[unstiff]),
        ])

    def _stand(self, f: Frame) -> None:
        f.req.motion = MotionRequest("stand")

    def _ready(self, f: Frame) -> None:
        f.req.motion = MotionRequest("walk_to", target=ready_position(self.player))

    def _role(self, f: Frame) -> None:
        w = f.world
        if f.chasing and f.weight is not None:
            k = f.weight.kick
            d = math.hypot(k.x - w.pose[0], k.y - w.pose[1])
            if d < 0.06 and abs(wrap(k.theta - w.pose[2])) < 0.2:
                f.req.motion = MotionRequest("kick", kick=k.kind)
            else:
                f.req.motion = MotionRequest("walk_to", target=(k.x, k.y, k.theta))
        elif w.ball is not None:
            bx, by = w.ball
            off = ((self.player % 3) - 1) * 1.2
            tx, ty = max(-4.0, bx - 1.3), max(-2.5, min(2.5, by + (off if off else 0.9)))
            f.req.motion = MotionRequest("walk_to", target=(tx, ty, math.atan2(by - ty, bx - tx)))
        else:
            f.req.motion = MotionRequest("walk", speed=(0.0, 0.0, 0.5))  # turn to find the ball

    def _body(self, f: Frame) -> None:
        b = f.world.buttons
        hit = b.left_bumper_left or b.left_bumper_right or b.right_bumper_left or b.right_bumper_right
        now = f.world.time
        if hit and not self._bumper_prev:
            self.bumper_hits.append(now)
        self._bumper_prev = hit
        self.bumper_hits = [t for t in self.bumper_hits if now - t <= self.cfg.game.bumper_backoff_window]
        if len(self.bumper_hits) >= self.cfg.game.bumper_backoff_hits:
            self.backoff_until, self.bumper_hits = now + 0.5 / 0.15, []
        if f.world.fallen:
            f.req.motion = MotionRequest("stand_up")
        elif now < self.backoff_until:
            f.req.motion = MotionRequest("back_off", speed=(-0.15, 0.0, 0.0))

    def _display(self, f: Frame) -> None:
        f.req.leds["chest"] = CHEST_LED[f.info.state]
        if f.info.state == "playing":
            base = BLUE if f.chasing else GREEN
            scale = 1.0 if f.world.ball_age < 2.0 else 0.3
            f.req.leds["eyes"] = tuple(c * scale for c in base)

    # ---- the instability stop on a walking engine ---------------------------------------
    def attach_engine(self, engine) -> EngineStop:
        """The motion layer owns `engine` (a `naokit.walk.engine.WalkingEngine`): from now on the
        instability stop runs every control cycle in `motion_cycle` - the benchmarked stop
        (`EngineStop`: the IMU's angles and gyro, the halt with the impulse pause or the capture
        step) - instead of on the behaviour frame's angles; `step` still turns walk requests into
        stand requests while it is stopped. Call again after replacing the engine."""
        if self.engine_stop is not None:
            self.guard = InstabilityGuard(self.cfg.guard)
        self.engine_stop = EngineStop(engine, self.guard)
        return self.engine_stop

    def motion_cycle(self, imu, time: float, request: tuple[float, float, float]) -> GuardSample:
        """One control cycle of the motion layer, before `engine.cycle()`: the IMU reading
        (`angle_x`, `angle_y`, `gyro`) and the walk request (vx, vy, vtheta) the motion layer
        made of this Player's motion request; the stop acts on the attached engine."""
        if self.engine_stop is None:
            raise RuntimeError("Player.motion_cycle needs attach_engine(engine) first")
        return self.engine_stop.cycle(imu, time, request)

    # ---- one frame -----------------------------------------------------------------------
    def step(self, world: WorldState, packets: list[GameControlData] = (), messages: list[TeamMessage] = ()):
        """One behaviour frame. Returns (requests, team message to send or None, return data)."""
        now = world.time
        behaviour = self.selector.update(now, world.buttons)
        if behaviour is None or self.selector.events[-1].time == now:
            # still selecting (or selected in this very frame): the game states see packets
            # but not the selection's chest presses
            import dataclasses

            self.game.update(now, dataclasses.replace(world.buttons, chest=False), list(packets))
            self.game._chest_prev = world.buttons.chest
            req = Requests(MotionRequest("freeze" if self.game.stopped else "stand"))
            req.leds["left_eye"], req.leds["right_eye"] = self.selector.eyes(now)
            req.leds["chest"] = self.game.chest_led
            return req, None, self._return_data(world)
        info = self.game.update(now, world.buttons, list(packets))
        for m in messages:
            self.decision.receive(m, now)
        weight = approach_weight(world.pose, world.ball, world.obstacles, self.cfg.approach) if world.ball is not None else None
        eligible = info.state == "playing" and not world.fallen and weight is not None
        w = weight.weight if weight is not None else math.inf
        excluded = frozenset()
        if info.gc_alive and self.game.last_packet is not None:
            own = self.game.last_packet.team(self.team)
            excluded = frozenset(i + 1 for i, p in enumerate(own.players) if p.penalty != 0)
        chasing = self.decision.decide(now, w if eligible else math.inf, eligible, excluded)
        f = Frame(world, info, Requests(), weight, chasing)
        self.engine.run(f, now)
        if self.engine_stop is None:  # else the motion layer feeds it every control cycle
            self.guard.update(world.angle_x, world.angle_y, now, world.gyro_x, world.gyro_y)
        f.req.motion = self.guard.filter(f.req.motion)
        if info.stopped:
            f.req.motion = MotionRequest("freeze")  # HSL emergency stop: not even a stand-up
        out = None
        reason = self.policy.should_send(now, info.state, w, self.decision, info.message_budget,
                                         self.policy.seconds_left(info.secs_remaining, info.first_half, info.game_phase_name),
                                         game_phase=info.game_phase_name)
        if reason is not None:
            self.seq += 1
            out = TeamMessage(self.team, self.player, self.seq, w, world.pose,
                              world.ball if world.ball is not None else (0.0, 0.0), world.ball_age,
                              chasing=chasing, fallen=world.fallen, ball_seen=world.ball_age < 2.0,
                              penalized=info.state == "penalized")
            self.policy.mark_sent(now, w, self.decision, reason)
        return f.req, out, self._return_data(world)

    def _return_data(self, world: WorldState) -> ReturnData:
        rel = (0.0, 0.0)
        if world.ball is not None:
            dx, dy = world.ball[0] - world.pose[0], world.ball[1] - world.pose[1]
            c, s = math.cos(world.pose[2]), math.sin(world.pose[2])
            rel = (c * dx + s * dy, -s * dx + c * dy)
        age = world.ball_age if math.isfinite(world.ball_age) else -1.0
        return ReturnData(self.player, self.team, world.fallen, world.pose, age, rel)
