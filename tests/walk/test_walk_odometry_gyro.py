"""The odometry's rotation from the gyro (`naokit.walk.odometry_gyro`): the bias estimate at
standstill and the heading integration against analytic rotations (body rates from SciPy's
rotations, an independent construction), the drift of a bias not removed, bad input, and on
the simulated NAO the gyro heading against MuJoCo's true heading."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from naokit.walk.odometry import Odometry
from naokit.walk.odometry_gyro import GyroYaw, expected_heading_sigma

DT = 0.01
SIGMA = math.radians(0.028)  # the realistic profile's gyro white noise per reading (4 mdps/sqrt(Hz), 50 Hz)


def _body_rates(roll: float, pitch: float, yaw_rate: float, t: float, h: float = 1e-4) -> np.ndarray:
    """Body-frame angular rate of R(t) = Rz(yaw_rate t) Ry(pitch) Rx(roll), from SciPy's rotations
    by a central difference (not from the formula under test)."""
    def r(tt):
        return Rotation.from_euler("ZYX", [yaw_rate * tt, pitch, roll])

    return (r(t - h).inv() * r(t + h)).as_rotvec() / (2 * h)


def _walk(g: GyroYaw, roll, pitch, yaw_rate, seconds, bias, rng) -> float:
    heading = 0.0
    for k in range(int(round(seconds / DT))):
        w = _body_rates(roll, pitch, yaw_rate, (k + 0.5) * DT) + bias + rng.normal(0.0, SIGMA, 3)
        heading += g.heading_change(w, roll, pitch)
    return heading


@pytest.mark.parametrize("roll,pitch", [(0.0, 0.0), (0.06, -0.1), (-0.2, 0.3)])
def test_bias_estimated_at_standstill_and_a_constant_turn_recovered(roll, pitch):
    rng = np.random.default_rng(3)
    bias = np.radians([0.8, -1.1, 1.3])  # a per-run zero-rate bias of the NAO's gyro (sigma 1 deg/s)
    g = GyroYaw(DT)
    n = 50
    for _ in range(n):
        g.standstill(bias + rng.normal(0.0, SIGMA, 3))
    assert g.calibrate() and g.fallback is None
    # the bias estimate within 4 sigma of its standard error
    assert np.all(np.abs(g.bias - bias) < 4 * SIGMA / math.sqrt(n))
    yaw_rate, seconds = math.radians(6.0), 5.0  # a 30 deg turn, tilted torso
    heading = _walk(g, roll, pitch, yaw_rate, seconds, bias, rng)
    bound = 4 * expected_heading_sigma(SIGMA, n, seconds, DT) / min(1.0, math.cos(pitch)) + 1e-6
    assert heading == pytest.approx(yaw_rate * seconds, abs=bound)
    assert bound < math.radians(0.1)  # the bound is tight: 30 deg within a tenth of a degree


def test_a_bias_not_removed_drifts_by_bias_times_time():
    rng = np.random.default_rng(5)
    g = GyroYaw(DT)
    for _ in range(50):  # the standstill readings were taken without the bias ...
        g.standstill(rng.normal(0.0, SIGMA, 3))
    assert g.calibrate()
    bias = np.radians([0.0, 0.0, 1.0])  # ... the walk has 1 deg/s
    seconds = 8.0
    heading = _walk(g, 0.0, 0.0, 0.0, seconds, bias, rng)
    assert math.degrees(heading) == pytest.approx(1.0 * seconds, abs=math.degrees(4 * expected_heading_sigma(SIGMA, 50, seconds, DT)))


def test_no_standstill_or_moving_or_nan_readings_fall_back_with_a_reason():
    g = GyroYaw(DT)
    assert not g.calibrate() and "standstill" in g.fallback
    assert g.heading_change([0.0, 0.0, 0.1], 0.0, 0.0) is None
    g = GyroYaw(DT)
    for _ in range(100):
        g.standstill([math.nan, 0.0, 0.0])  # non-finite readings are skipped
    assert not g.calibrate() and "0 finite" in g.fallback
    g = GyroYaw(DT)
    rng = np.random.default_rng(1)
    for k in range(100):  # swaying at 10 deg/s: not standing
        g.standstill([0.0, math.radians(10.0) * math.sin(k * 0.3), 0.0] + rng.normal(0, SIGMA, 3))
    assert not g.calibrate() and "not standing still" in g.fallback
    g = GyroYaw(DT)
    for _ in range(50):
        g.standstill(np.zeros(3))
    assert g.calibrate()
    assert g.heading_change([0.0, math.nan, 0.0], 0.0, 0.0) is None and g.rejected == 1


def _straight_joints():
    """Joint angles of the engine's IK for a torso 0.3 m over planted feet (kinematically: no turn)."""
    from naokit.walk.engine import WalkingEngine, _pose_matrix
    from naokit.walk.footsteps import LEFT, RIGHT
    from naokit.walk.params import WalkParams

    class _NoRobot:  # only the control cycle is needed to build joint angles with the engine's IK
        dt = DT

    eng = WalkingEngine(_NoRobot(), WalkParams())
    feet = {LEFT: np.array([0.1, 0.05, 0.0, 0.0]), RIGHT: np.array([0.1, -0.05, 0.0, 0.0])}
    return [eng._solve(_pose_matrix(0.002 * k, 0.0, eng.torso_height(), 0.0), feet) for k in range(61)], LEFT


def test_odometry_lays_the_leg_translation_along_the_gyro_heading():
    qs, support = _straight_joints()
    w = 0.5  # [rad/s]: the gyro says the body turned while the legs say it walked straight
    odo = Odometry(dt=DT)
    for _ in range(30):
        odo.standstill(type("Imu", (), {"gyro": np.zeros(3)})())
    legs = []
    for q in qs:
        odo.update(q, 0.0, 0.0, support, np.array([0.0, 0.0, w]))
        legs.append(odo.legs)
    n = len(qs) - 1  # the first cycle only sets the start
    assert abs(odo.legs.theta) < 1e-6 and odo.legs.x == pytest.approx(0.002 * n, abs=3e-3)
    th = w * DT * len(qs)  # every cycle's reading turns the heading, the first one's too
    assert odo.torso is odo.gyro_pose and odo.torso.theta == pytest.approx(th, abs=1e-9)
    # each cycle's leg displacement laid out along the heading before that cycle's turn
    x = y = 0.0
    for k in range(n):
        d = legs[k + 1].relative_to(legs[k])
        c, s = math.cos(w * DT * (k + 1)), math.sin(w * DT * (k + 1))
        x, y = x + c * d.x - s * d.y, y + s * d.x + c * d.y
    assert odo.torso.x == pytest.approx(x, abs=1e-9) and odo.torso.y == pytest.approx(y, abs=1e-9)
    assert y > 0.01  # the arc is clearly not the straight line


def test_odometry_without_standstill_or_with_nan_gyro_keeps_the_leg_rotation():
    qs, support = _straight_joints()
    odo = Odometry(dt=DT)  # no standstill readings: fallback
    for q in qs:
        odo.update(q, 0.0, 0.0, support, np.array([math.nan, math.nan, math.nan]))
    assert odo.gyro.fallback and all(math.isfinite(v) for v in (odo.torso.x, odo.torso.y, odo.torso.theta))
    assert odo.torso.theta == pytest.approx(odo.legs.theta) and odo.torso.x == pytest.approx(odo.legs.x)
    legs = Odometry(dt=DT, rotation="legs")
    assert legs.torso is legs.legs
    with pytest.raises(ValueError, match="rotation"):
        Odometry(rotation="compass")


@pytest.mark.slow
def test_gyro_heading_tracks_the_true_heading_better_than_the_legs_in_mujoco():
    """Tuning robot 1 (factory offsets, realistic sensors: per-run gyro bias ~1 deg/s, noise,
    quantisation, drift), 1 m walks at 200 mm/s: MuJoCo's true torso heading against both
    odometries of the same walks; the bias estimate against the simulator's true bias."""
    from naokit.sim import realism
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.odometry_experiment import walks
    from naokit.walk.params import WalkParams

    with realism.use(realism.parse("realistic")):
        rs = walks(200.0, 4, 1000.0, "factory", 1)
        robot = simio.make_robot(simio.faults_for("factory", 1), (-3.2, 0.0, 0.0), seed=11)
        eng = WalkingEngine(robot, WalkParams())
        eng.start()
        true_bias, _ = robot.true_imu_bias()
    assert not any(r["fell"] or r["gyro_fallback"] for r in rs)
    legs = np.mean([abs(r["heading_error_deg"]) for r in rs])
    gyro = np.mean([abs(r["gyro_heading_error_deg"]) for r in rs])
    assert gyro < 0.5 * legs and gyro < 2.0, (gyro, legs)
    g = eng.odometry.gyro
    g.calibrate()
    assert np.linalg.norm(true_bias) > math.radians(0.3)  # a bias worth removing
    assert abs(g.bias[2] - true_bias[2]) < math.radians(0.3)  # yaw axis: the settling sway is left


def test_standstill_limit_is_strict_on_the_yaw_axis_only():
    """A sway on the pitch axis barely moves the heading's bias (the heading rate sees w_y only
    through sin(roll)); the same spread on the yaw axis is a turning robot."""
    rng = np.random.default_rng(7)
    sway = math.radians(3.0) * np.sqrt(2) * np.sin(np.arange(150) * 0.5)  # ~3 deg/s std
    bias = np.radians([0.4, -0.7, 0.9])
    g = GyroYaw(DT)
    for k in range(150):
        g.standstill(bias + np.array([0.0, sway[k], 0.0]) + rng.normal(0, SIGMA, 3))
    assert g.calibrate(), g.fallback
    assert np.degrees(g.bias[2]) == pytest.approx(0.9, abs=0.01)  # the yaw axis' bias is unaffected
    g = GyroYaw(DT)
    for k in range(150):
        g.standstill(bias + np.array([0.0, 0.0, sway[k]]) + rng.normal(0, SIGMA, 3))
    assert not g.calibrate() and "z axis" in g.fallback
