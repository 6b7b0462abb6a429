"""The few things the walk evaluations need from the simulator, in one place.

Uses only the public API of `naokit.sim` (SimRobot, Faults, SimConfig, SensorParams) and
its sim-only ground truth; robot-side code (the engine) never imports this module.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from naokit.errors import InputError


def faults_for(offsets: str, seed: int):
    """Encoder offsets of the simulated robot: "zero", "factory" (seeded draw) or a file."""
    from naokit.sim import Faults, load_encoder_offsets

    if offsets == "zero":
        return Faults.none()
    if offsets == "factory":
        return Faults.from_seed(seed)
    if not Path(offsets).exists():
        raise InputError(f"--offsets: expected zero, factory or an existing file, got {offsets!r}")
    return Faults(encoder_offsets=load_encoder_offsets(offsets))


def load_calibration_arg(path: str | None):
    if path is None:
        return None
    from naokit.robot.calibration import load_calibration

    return load_calibration(path)


def make_robot(faults, start: tuple[float, float, float], seed: int = 0, noise: bool = True,
               control_dt: float = 0.01):
    """A SimRobot standing (walkingStand) at field pose `start` = (x, y, yaw) [m, rad]."""
    from naokit.sim import SensorParams, SimConfig, SimRobot

    cfg = SimConfig(control_dt=control_dt, sensors=SensorParams() if noise else SensorParams.ideal())
    return SimRobot(config=cfg, faults=faults, seed=seed, pose=start)


def calibrated(robot, calibration):
    """Wrap the robot so naokit's joint calibration is applied (or return it unchanged)."""
    if calibration is None:
        return robot
    from naokit.robot.calibration import CalibratedRobot

    return CalibratedRobot(robot, calibration)


def true_torso_pose(robot) -> np.ndarray:
    """Ground truth (x, y, yaw) of the torso [m, rad] ("ceiling camera")."""
    t = robot.true_pose_torso_to_world()
    return np.array([t[0, 3], t[1, 3], math.atan2(t[1, 0], t[0, 0])])


def push(robot, force_xyz, duration: float) -> None:
    robot.push(np.asarray(force_xyz, dtype=float), duration)


def fallen(robot) -> bool:
    return bool(robot.fallen())


def current_realism():
    """The simulator realism of the running command (`naokit.sim.realism.current()`)."""
    from naokit.sim.realism import current

    return current()


def call_in_realism(realism, fn, *args, **kwargs):
    """`fn(*args, **kwargs)` with `realism` as the default of every simulated robot it builds.
    Executor jobs go through this: a worker process is spawned without the driver's realism
    context, so the job carries it (results then do not depend on the executor)."""
    from naokit.sim.realism import use

    with use(realism):
        return fn(*args, **kwargs)
