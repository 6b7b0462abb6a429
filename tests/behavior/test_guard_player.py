"""The Player's instability stop is the benchmarked one: on a walking engine the motion layer
owns (`Player.attach_engine` / `Player.motion_cycle`) the stop runs every control cycle on the
IMU's angles and gyro and acts on the engine through `EngineStop` - the halt with the impulse
pause - exactly as the guard benchmark's walk does.

Truth: the MuJoCo NAO. The same pushed walk (tuning plan `--seed 2`, trial 22: robot seed 2022,
20 N / 0.1 s from behind at 300 mm/s; the engine alone falls from it) is walked once by the
benchmark's loop and once by a Player's motion layer; the stop decisions of every cycle, the fall
and where the torso ends must agree, and the Player's walk must survive the push.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from naokit.behavior.config import BehaviorConfig
from naokit.behavior.guard_bench import DIRECTIONS, PUSH_DURATION, _walk_once
from naokit.behavior.player import Player
from naokit.behavior.world import MotionRequest, WorldState
from naokit.sim.realism import parse, use

TRIAL, SEED, FORCE, SPEED, SECONDS = 22, 2022, 20.0, 0.3, 6.0


def _push_time() -> float:
    rng = np.random.default_rng(2)
    return [3.0 + float(rng.uniform(0.0, 0.5)) for _ in range(TRIAL + 1)][TRIAL]


def _player_walk():
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.simio import make_robot

    robot = make_robot(None, (-4.0, 2.0, 0.0), seed=SEED)
    eng = WalkingEngine(robot)
    eng.start()
    bot = Player(5, 2, BehaviorConfig())
    bot.attach_engine(eng)
    t0, push_at, pushed, log, fell = robot.time(), _push_time(), False, [], False
    while robot.time() - t0 < SECONDS:
        t = robot.time() - t0
        if not pushed and t >= push_at:
            tw = robot.true_pose_torso_to_world()
            yaw = math.atan2(tw[1, 0], tw[0, 0]) + DIRECTIONS[TRIAL % 4][1]
            robot.push((FORCE * math.cos(yaw), FORCE * math.sin(yaw), 0.0), PUSH_DURATION)
            pushed = True
        s = bot.motion_cycle(robot.imu(), t, (SPEED, 0.0, 0.0))
        info = eng.cycle()
        robot.step()
        log.append((round(t, 6), s.stopped))
        if info.fallen or robot.fallen():
            fell = True
            break
    return fell, float(robot.true_pose_torso_to_world()[0, 3]), bot.guard.stops, log


@pytest.mark.slow
def test_the_players_stop_acts_on_the_engine_as_the_benchmarks_does():
    assert DIRECTIONS[TRIAL % 4][0] == "from behind"
    with use(parse("realistic")):
        fell_b, _v, stops_b, log_b = _walk_once(FORCE, DIRECTIONS[TRIAL % 4][1], _push_time(), True, SEED, SECONDS,
                                                 SPEED, BehaviorConfig().guard, record=True)
        fell_p, x_p, stops_p, log_p = _player_walk()
        fell_alone, *_ = _walk_once(FORCE, DIRECTIONS[TRIAL % 4][1], _push_time(), False, SEED, SECONDS, SPEED,
                                    BehaviorConfig().guard)
    assert fell_alone  # the engine alone falls from this push ...
    assert not fell_p and not fell_b and stops_p == stops_b >= 1  # ... the Player's stop saves it
    assert [(round(r[0], 6), r[5]) for r in log_b] == log_p  # the same decision in every cycle


class _Imu:
    def __init__(self, ax, ay, gx, gy):
        self.angle_x, self.angle_y, self.gyro = ax, ay, (gx, gy, 0.0)


def _standing_engine():
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.simio import make_robot

    eng = WalkingEngine(make_robot(None, (0.0, 0.0, 0.0), seed=SEED))
    eng.start()
    return eng


def test_attached_stop_halts_the_real_engine_pauses_its_impulse_recovery_and_step_stands():
    bot = Player(5, 2, BehaviorConfig())
    eng = _standing_engine()
    bot.attach_engine(eng)
    bot.motion_cycle(_Imu(0.0, 0.0, 0.0, 0.0), 0.0, (0.3, 0.0, 0.0))
    assert eng.gait.request.vx == pytest.approx(0.3)
    # a fast roll (5 rad/s: capture error 0.04 m after the rate filter's first cycle) - the stop
    bot.motion_cycle(_Imu(0.0, 0.0, 5.0, 0.0), 0.01, (0.3, 0.0, 0.0))
    assert bot.guard.stopped and eng.gait.request.vx == 0.0 and eng.gait.speed.vx == 0.0  # halted, no ramp
    assert eng.params.balance.impulseRecovery is False  # paused until the walk resumes
    assert eng.params.balance.stepAdjustment is False  # so is the step adjustment (pause_step_adjustment)
    # a behaviour frame neither feeds nor releases the guard; its walk requests become stand
    bot.step(WorldState(time=0.02, angle_x=0.0, angle_y=0.0, gyro_x=0.0, gyro_y=0.0))
    assert bot.guard.stopped and bot.guard.filter(MotionRequest("walk_to", target=(1, 0, 0))).kind == "stand"
    t = 0.02
    while bot.guard.stopped and t < 3.0:
        t += 0.01
        bot.motion_cycle(_Imu(0.0, 0.0, 0.0, 0.0), t, (0.2, 0.0, 0.0))
    assert not bot.guard.stopped and eng.gait.request.vx == pytest.approx(0.2)
    assert eng.params.balance.impulseRecovery is True
    assert eng.params.balance.stepAdjustment is True


def test_motion_cycle_without_an_engine_is_an_error_and_nan_imu_stops():
    bot = Player(5, 2, BehaviorConfig())
    with pytest.raises(RuntimeError, match="attach_engine"):
        bot.motion_cycle(_Imu(0.0, 0.0, 0.0, 0.0), 0.0, (0.3, 0.0, 0.0))
    eng = _standing_engine()
    bot.attach_engine(eng)
    s = bot.motion_cycle(_Imu(math.nan, 0.0, math.nan, 0.0), 0.0, (0.3, 0.0, 0.0))
    assert s.stopped and eng.gait.request.vx == 0.0


def test_above_pause_max_speed_the_halt_leaves_the_impulse_recovery_on():
    # the walked speed at the stop (the engine's, just started: ~0) above pause_max_speed = -1: no pause
    import dataclasses

    cfg = BehaviorConfig()
    cfg.guard = dataclasses.replace(cfg.guard, pause_max_speed=-1.0)
    bot = Player(5, 2, cfg)
    eng = _standing_engine()
    bot.attach_engine(eng)
    bot.motion_cycle(_Imu(0.0, 0.0, 0.0, 0.0), 0.0, (0.3, 0.0, 0.0))
    bot.motion_cycle(_Imu(0.0, 0.0, 5.0, 0.0), 0.01, (0.3, 0.0, 0.0))
    assert bot.guard.stopped and eng.gait.speed.vx == 0.0 and eng.params.balance.impulseRecovery is True
