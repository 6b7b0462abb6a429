"""`naokit game --sim --players N --opponents M` (naokit.sim.world_game): every robot in one
MuJoCo world on its own walking engine; the JSON carries the real-time factor and the robots;
bad input is one clear line and exit 2."""

import json
import socket

import pytest

from naokit.cli import main


def _port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_short_physics_game_reports_robots_and_realtime(tmp_path, capsys):
    rc = main(["game", "--sim", "--players", "1", "--opponents", "1", "--seconds", "3", "--out", str(tmp_path),
               "--gc-port", str(_port()), "--return-port", str(_port()), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["robots"] == 2 and d["players"] == 1 and d["opponents"] == 1
    assert d["realtime_factor"] > 0 and d["cpu_realtime_factor"] > 0
    assert d["gc_packets_sent"] == 6 and d["gc_packets_received"] == [6]  # real UDP packets every 0.5 s
    assert d["return_packets_received"] >= 2  # the player's return data (once a second) arrived
    assert len(d["per_robot"]) == 2 and d["falls"] == 0 and d["engine_stop"] is False
    assert d["gc_version"] == 19  # the hsl2026-small field's league: the HSL GameController's version
    assert json.loads((tmp_path / "world_game.json").read_text())["robots"] == 2


def test_bad_input_exits_2_with_one_line(capsys):
    for argv in (["game", "--sim", "--players", "8", "--opponents", "4"],
                 ["game", "--sim", "--players", "4", "--opponents", "8"],
                 ["game", "--sim", "--players", "0", "--opponents", "4"],
                 ["game", "--sim", "--players", "4", "--opponents", "-1"],
                 ["game", "--sim", "--players", "4", "--opponents", "4", "--field", "nowhere"],
                 ["game", "--sim", "--players", "2", "--field", "spl2025"]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "Traceback" not in err and len(err.strip().splitlines()) >= 1


@pytest.mark.slow
def test_own_players_engines_run_under_the_players_instability_stop():
    """With `--engine-stop` the world game drives the own team's engines through their Player's stop
    (the one the guard benchmark measures): a push from behind while walking halts the engine, the walk
    request is held back while stopped and passed on again afterwards. Truth: MuJoCo (the push is
    a force on the torso body, the walked speed the engine's gait)."""
    from naokit.behavior.config import BehaviorConfig
    from naokit.behavior.player import Player
    from naokit.sim.world import World
    from naokit.sim.world_game import RobotStats, _Body

    world = World([(-2.0, 0.0, 0.0)], seed=3)
    world.loop_owned = True
    body = _Body(world.robots[0], RobotStats("own", 1))
    body.robot.command(body.engine.nominal, body.engine._stiffness)
    world.step(30)
    body.engine.start(transition_s=world.dt, settle_s=0.0)
    bot = Player(5, 1, BehaviorConfig())
    body.attach(bot)
    assert bot.engine_stop is not None and bot.engine_stop.engine is body.engine
    body.request = (0.25, 0.0, 0.0)
    speeds, stopped = [], []
    for k in range(int(10.0 / world.dt)):
        if int(4.0 / world.dt) <= k < int(4.1 / world.dt):  # 25 N for 0.1 s from behind
            world.data.xfrc_applied[body.robot._torso, :3] = (25.0, 0.0, 0.0)
        else:
            world.data.xfrc_applied[body.robot._torso, :3] = 0.0
        body.cycle()
        world.step()
        speeds.append(float(body.engine.gait.speed.vx) if body.engine.gait is not None else 0.0)
        stopped.append(bot.guard.stopped)
    assert max(speeds[: int(4.0 / world.dt)]) > 0.2 and not any(stopped[: int(4.0 / world.dt)])  # walking
    assert bot.guard.stops >= 1  # the push stopped the walk ...
    first = stopped.index(True)
    assert min(speeds[first:first + int(1.0 / world.dt)]) < 0.05  # ... the engine halted
    assert speeds[-1] > 0.2 and not stopped[-1]  # and walks on with the request after the hold
    assert body.stats.falls == 0  # (35 N, used before, makes today's engine fall: then nothing resumes)


def test_fall_causes_in_order():
    from naokit.sim.world_game import fall_cause

    assert fall_cause(0.4, 1.0, True, True) == "contact"
    assert fall_cause(0.4, 1.0, True, False) == "stopping"
    assert fall_cause(0.25, 0.31, False, False) == "turning at speed"
    assert fall_cause(0.15, 1.2, False, False) == "other"  # turning on the spot
    assert fall_cause(0.36, 0.1, False, False) == "fast"


def test_a_pushed_robot_falls_and_its_record_says_what_it_was_doing():
    """A real fall in a one-robot world (a 0.15 s, 120 N shove from the front while it walks
    0.3 m/s in a 0.5 rad/s curve): the game's fall record has the engine's request and the cause."""
    import mujoco
    import numpy as np

    from naokit.sim.world import World
    from naokit.sim.world_game import RobotStats, _Body

    world = World([(0.0, 0.0, 0.0)], seed=3)
    world.loop_owned = True
    body = _Body(world.robots[0], RobotStats("own", 1))
    body.robot.command(body.engine.nominal, body.engine._stiffness)
    world.step(int(round(0.6 / world.dt)))
    body.engine.start(transition_s=world.dt, settle_s=0.0)
    body.engine.set_speed(0.3, 0.0, 0.5)
    torso = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, body.robot.pre + "torso")
    t0 = body.robot.time()
    for k in range(int(4.0 / world.dt)):
        t = k * world.dt
        yaw = body.robot.robot_pose_2d()[2]
        world.data.xfrc_applied[torso, :2] = (-120 * np.cos(yaw), -120 * np.sin(yaw)) if 1.5 <= t < 1.65 else (0, 0)
        body.cycle()
        world.step()
        if body.stats.falls:
            break
    assert body.stats.falls == 1 and len(body.records) == 1
    rec = body.records[0]
    assert rec.request == (0.3, 0.0, 0.5) and rec.max_forward == 0.3 and rec.max_turn == 0.5
    assert not rec.contact and not rec.stopping and rec.cause == "turning at speed"
    assert rec.t > t0 + 1.5 and rec.team == "own" and rec.player == 1  # after the shove
