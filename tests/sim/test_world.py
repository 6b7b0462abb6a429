"""Several robots in one MuJoCo world (naokit.sim.world): every robot is present with its own
prefixed model, each walks forward on its own walking engine, robots collide physically, and
the vectorised FSR readings equal the single-robot simulator's per-contact computation."""

import math

import mujoco
import numpy as np
import pytest

from naokit.errors import InputError
from naokit.robot.description import load_description
from naokit.sim.sensors import split_force_bilinear
from naokit.sim.world import World, build_world_mjcf
from naokit.walk.engine import WalkingEngine


def _walk(world: World, speeds, seconds: float, on_cycle=None) -> list[WalkingEngine]:
    world.loop_owned = True
    engines = [WalkingEngine(r) for r in world.robots]
    for e in engines:
        e.robot.command(e.nominal, e._stiffness)
    world.step(int(round(0.5 / world.dt)))
    for e, v in zip(engines, speeds, strict=True):
        e.start(transition_s=world.dt, settle_s=0.0)
        e.set_speed(*v)
    for _ in range(int(round(seconds / world.dt))):
        for e in engines:
            e.cycle()
        world.step()
        if on_cycle is not None:
            on_cycle(world)
    return engines


def test_every_robot_is_in_the_model_with_its_own_prefix():
    n = 5
    m = mujoco.MjModel.from_xml_string(build_world_mjcf(n))
    for i in range(n):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"r{i}_torso") >= 0
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"r{i}_gyro") >= 0
    assert m.nu == 25 * n  # 25 motors per NAO
    assert m.neq == n  # one HipYawPitch coupling each
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball") >= 0


def test_each_robot_walks_forward_on_its_own_engine():
    poses = [(-3.0, -2.0, 0.0), (-3.0, 0.0, 0.0), (-3.0, 2.0, math.pi / 2)]
    w = World(poses)
    start = [r.robot_pose_2d() for r in w.robots]
    _walk(w, [(0.25, 0.0, 0.0), (0.15, 0.0, 0.0), (0.25, 0.0, 0.0)], 3.0)
    moved = []
    for r, p0 in zip(w.robots, start, strict=True):
        x, y, _ = r.robot_pose_2d()
        assert not r.fallen()
        moved.append((x - p0[0]) * math.cos(p0[2]) + (y - p0[1]) * math.sin(p0[2]))  # along its heading
    assert moved[0] > 0.4 and moved[2] > 0.4  # about 0.25 m/s x 3 s (minus the acceleration ramp)
    assert 0.2 < moved[1] < moved[0]  # the slower request walks less: each engine drives its own robot


def test_robots_collide_physically():
    # robot 0 walks into robot 1, standing 0.35 m ahead of it; robot 2 walks alone as the control
    w = World([(-2.0, 0.0, 0.0), (-1.65, 0.0, math.pi), (-2.0, 2.0, 0.0)])
    x1 = w.robots[1].torso_position()[0]
    seen, gap = [], []

    def watch(world):
        seen.extend(world.robot_pairs_in_contact())
        gap.append(world.robots[1].torso_position()[0] - world.robots[0].torso_position()[0])

    _walk(w, [(0.25, 0.0, 0.0), (0.0, 0.0, 0.0), (0.25, 0.0, 0.0)], 4.0, on_cycle=watch)
    assert (0, 1) in seen and (0, 2) not in seen and (1, 2) not in seen
    # the torsos (boxes 0.09 m deep) never pass through each other
    assert min(gap) > 0.08
    alone = w.robots[2].torso_position()[0] - (-2.0)
    blocked = w.robots[0].torso_position()[0] - (-2.0)
    assert alone > 0.6 and blocked < alone - 0.2 or w.robots[1].torso_position()[0] > x1 + 0.1


def test_fsr_equals_the_per_contact_reference():
    w = World([(-3.0, 0.0, 0.0), (-1.0, 1.0, 0.5)])
    w.step(20)
    m, d = w.model, w.data
    f6 = np.zeros(6)
    for r in w.robots:
        ref = {"L": np.zeros(4), "R": np.zeros(4)}
        for k in range(d.ncon):
            c = d.contact[k]
            for side, g in (("L", "left_sole"), ("R", "right_sole")):
                gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, r.pre + g)
                if gid in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(m, d, k, f6)
                    rot = d.xmat[r._ankle[side]].reshape(3, 3)
                    fz = abs(float((f6[0] * c.frame[:3]) @ rot[:, 2]))
                    p = rot.T @ (c.pos - d.xpos[r._ankle[side]])
                    ref[side] += split_force_bilinear(p[:2], fz, r._fsr_xy[side])
        got = r.fsr()
        assert np.allclose(got.left, ref["L"], atol=1e-9) and np.allclose(got.right, ref["R"], atol=1e-9)
        total = got.left.sum() + got.right.sum()
        mass = sum(lk.mass for lk in load_description().links.values())
        assert total == pytest.approx(mass * 9.81, rel=0.15)  # standing: the soles carry the robot's weight


def test_bad_robot_counts_are_input_errors():
    with pytest.raises(InputError):
        World([])
    with pytest.raises(InputError):
        World([(0.0, 0.0, 0.0)] * 17)
    with pytest.raises(InputError):
        World([(0.0, float("nan"), 0.0)])
