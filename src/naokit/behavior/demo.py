"""`naokit game --sim`: a small simulated game scene with real network traffic on loopback.

- A GameController stand-in sends real RoboCupGameControlData packets (version 18 by default)
  every 0.5 s of simulated time by UDP to every robot (robot N binds 127.0.0.(10+N):3838 -
  loopback has no broadcast, so the stand-in fans out) and receives their return data
  (version 4) on 127.0.0.1:3939. Schedule: initial 2 s, ready 8 s, set 2 s, playing, and at
  `penalty_at` player 2 is penalized for 10 s (request for pickup); finished at the end.
- The robots run `naokit.behavior.player.Player` (agent "Soccer", started by a simulated chest
  press), exchange team messages by UDP on 127.0.0.(10+N):(10000 + team), and are moved by
  the walk-time model (`naokit.plan.walkmodel`, the walking engine's limits) - full
  physics for three robots would be far slower than the scene needs.
- The ball rolls with constant deceleration after a kick (1.8 m/s, 0.5 m/s^2); a goal puts it
  back on the centre mark. Two opponent robots stand as obstacles.
- Perception: own pose and ball with small Gaussian noise (sigma 3 cm), seeded.

Simulated time runs as fast as the computer allows (no sleeping). Output: `game.gif` (the
scene every 0.5 s), `game.png` (trajectories and chaser timeline), `game.json` (summary).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from naokit.behavior.config import BehaviorConfig
from naokit.behavior.player import Player
from naokit.behavior.world import WorldState, no_buttons
from naokit.errors import InputError
from naokit.fileio import atomic_write_bytes, atomic_write_json, save_figure_png
from naokit.net import gamecontrol as gc
from naokit.net.gc_versions import version_for_league
from naokit.net.teammsg import team_port
from naokit.net.udp import GameControllerReceiver, TeamChannel, UdpEndpoint
from naokit.plan.walkmodel import ControllerParams, WalkLimits, WalkState, step_towards, waypoints
from naokit.units import wrap_angle

DT = 0.1
OPPONENTS = [(1.5, 0.8), (2.8, -0.6)]


@dataclass
class GameDemoResult:
    players: int
    seconds: float
    gc_version: int
    gc_packets_sent: int
    gc_packets_received: list[int]
    return_packets_received: int
    team_messages_sent: list[int]
    team_messages_received: list[int]
    kicks: int
    goals: int
    double_chase_seconds: float
    longest_double_chase: float
    chaser_changes: int
    states_seen: list[str]
    files: dict[str, str] = field(default_factory=dict)
    summary: str = ""


def _schedule(t: float, seconds: float) -> int:
    if t < 2.0:
        return 0
    if t < 10.0:
        return 1
    if t < 12.0:
        return 2
    if t < seconds - 2.0:
        return 3
    return 4


def close_all(*endpoints) -> None:
    """Close a game's sockets: the GameController endpoint, the players' receivers and team
    channels (each closed even when an earlier one fails to; the first error is raised after)."""
    first = None
    for e in endpoints:
        try:
            e.close()
        except OSError as exc:
            first = first or exc
    if first is not None:
        raise first


def gc_packet(gc_version: int, team: int, opponent_team: int, t: float, seconds: float, packet_no: int,
              players: int, score: int = 0, penalties: dict | None = None):
    """The GameController stand-in's packet at game time `t` (schedule: `_schedule`)."""
    pkt = gc.make_packet(gc_version, (team, opponent_team), state=_schedule(t, seconds),
                         packet_number=packet_no, players_per_team=players,
                         secs_remaining=int(max(seconds - t, 0)), penalties=penalties or {})
    pkt.teams[0].score = score
    return pkt


def run_game(players: int = 3, seconds: float = 60.0, seed: int = 1, out_dir: str | Path = "out/game",
             gc_version: int | None = None, team: int = 5, opponent_team: int = 6, gc_port: int = gc.GAMECONTROLLER_DATA_PORT,
             return_port: int = gc.GAMECONTROLLER_RETURN_PORT, team_port_override: int | None = None,
             penalty_at: float = 25.0, render: bool = True, cfg: BehaviorConfig | None = None) -> GameDemoResult:
    if not 1 <= players <= 5:
        raise InputError(f"--players must be 1..5 on the walk-time model (1..7 with --opponents), got {players}")
    cfg = cfg or BehaviorConfig()
    gc_version = version_for_league(cfg.team.message_rules) if gc_version is None else gc_version
    if gc_version not in gc.LAYOUTS:
        raise InputError(f"--gc-version must be one of {list(gc.SUPPORTED_VERSIONS)}")
    if seconds < 15:
        raise InputError("--seconds must be at least 15 (initial, ready and set take 12 s)")
    rng = np.random.default_rng(seed)
    out = Path(out_dir)
    lim, ctl = WalkLimits.from_walking_engine(), ControllerParams(dt=DT)
    addrs = [f"127.0.0.{10 + p}" for p in range(1, players + 1)]
    tport = team_port_override or team_port(team)
    gc_ep = UdpEndpoint("127.0.0.1", return_port)
    rx = [GameControllerReceiver(team, host=a, port=gc_port) for a in addrs]
    chans = [TeamChannel(team, host=a, dests=addrs, port=tport, payload_limit=cfg.team.payload_limit) for a in addrs]
    bots = [Player(team, p, cfg, agent="Soccer", players_on_team=players) for p in range(1, players + 1)]
    starts = [(-3.5 + 0.6 * p, (-1) ** p * 2.8, math.pi / 2 * -((-1) ** p)) for p in range(1, players + 1)]
    walkers = [WalkState(*s) for s in starts]
    paths: list[list[tuple[float, float]]] = [[] for _ in bots]
    path_goal: list[tuple[float, float, float] | None] = [None for _ in bots]
    ball = np.array([0.0, 0.0])
    ball_v = np.array([0.0, 0.0])
    score = 0
    kicks = 0
    packet_no = 0
    gc_sent = 0
    returns = 0
    states_seen: list[str] = []
    chaser_log: list[tuple[float, list[int]]] = []
    frames = []
    traj = [[] for _ in bots]
    double = longest = run = 0.0
    prev_chasers: tuple[int, ...] = ()
    changes = 0
    obstacles_c = [(x, y, 0.3) for x, y in OPPONENTS]
    try:
        t = 0.0
        next_gc = 0.0
        while t <= seconds + 1e-9:
            # GameController stand-in
            if t >= next_gc:
                pen = {}
                if penalty_at <= t < penalty_at + 10.0 and players >= 2:
                    pen[(team, 2)] = (7 if gc_version <= 18 else 5, int(penalty_at + 10.0 - t))
                data = gc.encode(gc_packet(gc_version, team, opponent_team, t, seconds, packet_no, players,
                                           score=score, penalties=pen))
                for a in addrs:
                    gc_ep.send(data, (a, gc_port))
                packet_no, gc_sent, next_gc = packet_no + 1, gc_sent + 1, next_gc + 0.5
            chasers = []
            for i, bot in enumerate(bots):
                w = walkers[i]
                pose_est = (w.x + rng.normal(0, 0.03), w.y + rng.normal(0, 0.03), w.th)
                ball_est = (float(ball[0] + rng.normal(0, 0.03)), float(ball[1] + rng.normal(0, 0.03)))
                mates = [(walkers[j].x, walkers[j].y) for j in range(len(bots)) if j != i]
                buttons = no_buttons()
                buttons.chest = 0.2 <= t < 0.4  # the referee/team member starts the robots
                world = WorldState(time=t, pose=pose_est, ball=ball_est, ball_age=0.0,
                                   obstacles=list(OPPONENTS) + mates, buttons=buttons)
                pkts = rx[i].poll()
                msgs = chans[i].poll(own_player=bot.player)
                req, msg, ret = bot.step(world, pkts, msgs)
                if msg is not None:
                    chans[i].send(msg)
                if t % 1.0 < DT / 2:
                    rx[i].send_return(ret, port=return_port)
                if bot.decision.chasing:
                    chasers.append(bot.player)
                # execute the motion request with the walk-time model
                m = req.motion
                if m.kind == "walk_to" and m.target is not None:
                    if path_goal[i] is None or math.hypot(m.target[0] - path_goal[i][0], m.target[1] - path_goal[i][1]) > 0.1 or not paths[i]:
                        circles = obstacles_c + [(ball[0], ball[1], 0.12)] + [(x, y, 0.25) for x, y in mates]
                        paths[i], path_goal[i] = waypoints((w.x, w.y), m.target[:2], circles), m.target
                    step_towards(w, paths[i], m.target[2], lim, ctl)
                elif m.kind == "kick":
                    k = m.kick or "left_foot"
                    heading = w.th + (math.pi / 2 if k == "side_to_left" else -math.pi / 2 if k == "side_to_right" else 0.0)
                    if math.hypot(ball[0] - w.x, ball[1] - w.y) < 0.3:
                        ball_v = 1.8 * np.array([math.cos(heading), math.sin(heading)])
                        kicks += 1
                elif m.kind == "back_off":
                    step_towards(w, [(w.x - 0.3 * math.cos(w.th), w.y - 0.3 * math.sin(w.th))], w.th, lim, ctl)
                elif m.kind == "walk":
                    w.th = wrap_angle(w.th + m.speed[2] * DT)
                else:
                    w.vx = w.vy = w.vth = 0.0
                traj[i].append((t, w.x, w.y))
            # roll the ball
            sp = float(np.hypot(*ball_v))
            if sp > 0:
                ns = max(0.0, sp - 0.5 * DT)
                ball = ball + ball_v * DT
                ball_v = ball_v * (ns / sp)
            if ball[0] > 4.5 and abs(ball[1]) < 0.8:
                score += 1
                ball, ball_v = np.array([0.0, 0.0]), np.array([0.0, 0.0])
            ball = np.clip(ball, [-4.5, -3.0], [4.6, 3.0])
            returns += len(gc_ep.recv_all())
            state = bots[0].game.state
            if not states_seen or states_seen[-1] != state:
                states_seen.append(state)
            chaser_log.append((t, list(chasers)))
            if tuple(chasers) != prev_chasers:
                changes += 1
                prev_chasers = tuple(chasers)
            if len(chasers) > 1:
                double += DT
                run += DT
                longest = max(longest, run)
            else:
                run = 0.0
            if render and abs((t / 0.5) - round(t / 0.5)) < 1e-6:
                frames.append((t, state, [(w.x, w.y, w.th) for w in walkers], tuple(ball), list(chasers), score,
                               [b.game.state == "penalized" for b in bots]))
            t = round(t + DT, 10)
    finally:
        close_all(gc_ep, *rx, *chans)
    res = GameDemoResult(players, seconds, gc_version, gc_sent, [r.stats.accepted for r in rx], returns,
                         [c.sent for c in chans], [c.stats.accepted for c in chans], kicks, score,
                         round(double, 2), round(longest, 2), changes, states_seen)
    if render:
        out.mkdir(parents=True, exist_ok=True)
        res.files["gif"] = str(_render_gif(frames, out / "game.gif", players))
        res.files["png"] = str(_render_png(traj, chaser_log, out / "game.png", players))
    res.summary = (f"{players} players, {seconds:.0f} s: {gc_sent} GC packets (v{gc_version}), "
                   f"{sum(res.team_messages_sent)} team messages, {kicks} kicks, {score} goals, "
                   f"double chase {res.double_chase_seconds:.1f} s (longest {res.longest_double_chase:.1f} s)")
    if render:
        res.files["json"] = str(atomic_write_json(out / "game.json", _jsonable(res)))
    return res


def _jsonable(res: GameDemoResult) -> dict:
    import dataclasses

    return dataclasses.asdict(res)


COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def _field(ax) -> None:
    from matplotlib.patches import Circle as PCircle
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((-4.5, -3.0), 9.0, 6.0, fc="#3a7d3a", ec="white", lw=2))
    ax.plot([0, 0], [-3, 3], "w-", lw=1.5)
    ax.add_patch(PCircle((0, 0), 0.75, fc="none", ec="white", lw=1.5))
    for sx in (-1, 1):
        ax.add_patch(Rectangle((sx * 4.5 - (0.6 if sx > 0 else 0), -1.1), 0.6, 2.2, fc="none", ec="white", lw=1.2))
        ax.plot([sx * 4.5, sx * 4.5], [-0.8, 0.8], color="yellow", lw=4)
    for x, y in OPPONENTS:
        ax.add_patch(PCircle((x, y), 0.15, fc="red", ec="k"))
    ax.set_xlim(-5, 5)
    ax.set_ylim(-3.5, 3.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _render_gif(frames, path: Path, players: int) -> Path:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle as PCircle
    from PIL import Image

    images = []
    for t, state, poses, ball, chasers, score, penalized in frames:
        fig, ax = plt.subplots(figsize=(6, 4.4), dpi=70)
        _field(ax)
        for i, (x, y, th) in enumerate(poses):
            ax.add_patch(PCircle((x, y), 0.15, fc=COLOURS[i], ec="yellow" if (i + 1) in chasers else "k", lw=3 if (i + 1) in chasers else 1))
            ax.plot([x, x + 0.3 * math.cos(th)], [y, y + 0.3 * math.sin(th)], "k-", lw=1.5)
            ax.text(x, y, str(i + 1), ha="center", va="center", fontsize=7, color="white")
            if penalized[i]:
                ax.text(x + 0.2, y + 0.2, "penalized", fontsize=7, color="red", weight="bold")
        ax.add_patch(PCircle(ball, 0.07, fc="white", ec="k"))
        ax.set_title(f"t={t:5.1f} s  state={state}  chasing={chasers}  goals={score}", fontsize=9)
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        plt.close(fig)
        buf.seek(0)
        images.append(Image.open(buf).convert("P", palette=Image.ADAPTIVE))
    bio = io.BytesIO()
    images[0].save(bio, format="GIF", save_all=True, append_images=images[1:], duration=150, loop=0)
    return atomic_write_bytes(path, bio.getvalue())


def _render_png(traj, chaser_log, path: Path, players: int) -> Path:

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 8), gridspec_kw={"height_ratios": [3, 1]})
    _field(ax)
    for i, tr in enumerate(traj):
        a = np.array(tr)
        ax.plot(a[:, 1], a[:, 2], color=COLOURS[i], lw=1.5, label=f"player {i + 1}")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("robot paths (walk-time model)")
    for p in range(1, players + 1):
        ts = [t for t, c in chaser_log if p in c]
        ax2.plot(ts, [p] * len(ts), "|", color=COLOURS[p - 1], ms=8)
    ax2.set_yticks(range(1, players + 1))
    ax2.set_ylabel("chasing player")
    ax2.set_xlabel("time [s]")
    return save_figure_png(fig, path, dpi=90, tight_layout=True)
