"""False-detection trials of the fall guard in MuJoCo: the robot walks (`naokit.walk.engine`),
optionally gets a push it may survive, and the pure detector `FallGuard.check` watches the IMU
every cycle - with the gyro look-ahead (`naokit.motion.fall.PREDICT_S`) and without it (the
previous guard, ``predict_s=0``). It only watches (the walk goes on), so both variants see the
same run. The robot has no encoder offsets (as in the walk benchmarks). Whether the robot fell is MuJoCo's truth (`SimRobot.fallen`: torso low or tilted);
a detection in a run that did not fall is a false detection.

`walk_watch_job(speed, seconds, seed, profile, push_n, push_at_s, push_dir)` -> dict (an
executor job, `naokit.executor`).
"""

from __future__ import annotations

import math

from naokit.motion.fall import PREDICT_S, FallGuard
from naokit.sim.faults import Faults
from naokit.sim.realism import Realism
from naokit.sim.robot import SimRobot

START = (-3.0, 3.0, 0.0)  # clear of the goals and the ball
TAIL_S = 1.5  # [s] watched after `seconds` too, so a detection just before a fall is not counted as false


def walk_watch_job(speed: float, seconds: float, seed: int, profile: str, push_n: float = 0.0,
                   push_at_s: float = 0.0, push_dir: float = 0.0, push_s: float = 0.1) -> dict:
    """Walk at `speed` [m/s] for `seconds` (+ `TAIL_S`); `push_n` [N] for `push_s` at `push_at_s` in direction
    `push_dir` [rad] relative to the heading. Returns fell / fell_at_s and, per guard variant, the
    time [s] of the first detection (None: never fired)."""
    from naokit.walk.engine import WalkingEngine

    robot = SimRobot(faults=Faults.none(), seed=seed, realism=Realism(profile), pose=START)
    engine = WalkingEngine(robot)
    engine.start()
    engine.set_speed(speed, 0.0, 0.0)
    t0 = robot.time()
    first = {"guard": None, "previous": None}
    fell_at = None
    for k in range(int(round((seconds + TAIL_S) / robot.dt))):
        if push_n > 0 and k == int(round(push_at_s / robot.dt)):
            yaw = robot.robot_pose_2d()[2] + push_dir
            robot.push((push_n * math.cos(yaw), push_n * math.sin(yaw), 0.0), push_s)
        engine.cycle()
        imu = robot.imu()
        t = robot.time() - t0
        for name, ps in (("guard", PREDICT_S), ("previous", 0.0)):
            if first[name] is None and FallGuard.check(imu, ps):
                first[name] = round(t, 3)
        robot.step()
        if robot.fallen():
            fell_at = round(robot.time() - t0, 3)
            break
    return {"speed": speed, "seed": seed, "push_n": push_n, "fell": fell_at is not None, "fell_at_s": fell_at,
            "detected_at_s": first["guard"], "previous_detected_at_s": first["previous"]}
