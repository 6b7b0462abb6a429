"""Sensor models of the simulated NAO, each with configurable noise (`SensorParams`).

Joint encoders (magnetic rotary encoders on the joint output, 12 bit)
    reading = quantise(play(q_true) + offset + N(0, encoder_noise)), quantum
    `encoder_quantum` = 2 pi / 4096. `play(.)` is the mechanical play / gear backlash of
    width `backlash` as the classic backlash operator (the reading follows the true angle
    only after the play has been taken up, so it depends on the direction of approach).
    `offset` is the injected factory calibration error (`naokit.sim.faults`). The servo's
    position loop uses this reading (sampled once per control cycle), see `naokit.sim.robot`.
Motor currents
    I = |tau| / (gear * k_t) + i_friction * tanh(|omega_motor| / omega_0) + N(0, current_noise),
    clipped at 0, where tau is the actuator torque [N m] the servo applies to the joint,
    gear the joint's transmission ratio and k_t the motor torque constant [N m/A]
    (`k_t_leg` for legs, `k_t_arm` for arms/head; nominal values, the URDF gives no motor
    data). i_friction is the no-load / friction current while the motor turns.
Temperatures (first-order thermal model per motor)
    C dT/dt = R I^2 - (T - T_ambient) / R_th with winding resistance R [Ohm], thermal
    resistance R_th [K/W] and capacity C [J/K]; time constant R_th C. With the defaults a
    motor at a constant 1.2 A settles near 100 degC with a 300 s time constant, so a stalled
    leg heats past 80 degC within minutes (as on the real NAO).
IMU
    gyro [rad/s] and accelerometer [m/s^2] (specific force) in the torso frame with white
    noise and a constant gyro bias; angleX / angleY from a complementary filter (gyro
    integration corrected towards the accelerometer's tilt with time constant
    `angle_filter_tau`), read minus the injected body roll/tilt offsets (IMU mounting error).
FSR
    four force sensors per foot (front-left, front-right, rear-left, rear-right, NAO order);
    every contact force on a sole is split bilinearly over the four sensor positions (so the
    centre of pressure is preserved inside the sensor rectangle), plus noise, clipped at 0.

Figures (`SensorParams()` = today's model, kept bit for bit as the `ideal` profile;
`SensorParams.realistic()` = the `realistic` profile; `scaled(k)` multiplies every noise):

| sensor | ideal (today) | realistic | source / assumption |
| --- | --- | --- | --- |
| joint encoder | 12 bit, sigma 0.02 deg, play 0.1 deg | 12 bit (0.088 deg), sigma 0.044 deg (half a code), play 0.1 deg | the NAO measures joint angles with magnetic rotary encoders on the joint (Gouaillier et al., "Mechatronic design of NAO humanoid", ICRA 2009; B-Human wiki "Joint Analysis": the position sensors see most of the gear play), 12 bit = 4096 codes per turn as this module always modelled (the stored copies of the papers did not show the bit count: ASSUMED from the NAO documentation). ASSUMPTION: the reading toggles between neighbouring codes, sigma = 0.5 LSB |
| motor current | sigma 5 mA, not quantised | sigma 10 mA, quantised to 10 mA | LoLA reports `Current` per joint as float amperes (nao_lola_sensor_msgs JointCurrents, "Electrical current, reported from the current sensors in each motor joint", A). ASSUMPTION: no team publishes the ADC step; 10 mA step and one-step noise |
| gyroscope | sigma 0.005 rad/s, bias 0 | sigma 4.9e-4 rad/s (4 mdps/sqrt(Hz) over 50 Hz), quantised to 17.5 mdps, per-run bias sigma 1 deg/s per axis, bias drift within a run (random walk 0.01 dps/sqrt(s)) | NAO V6 inertial unit: 3-axis gyro ~500 deg/s (doc.aldebaran.com/2-8/family/nao_technical/inertial_naov6.html); part not named, figures of an ST LSM6DSL-class MEMS IMU at +-500 dps (data sheet: 4 mdps/sqrt(Hz), 17.50 mdps/LSB, zero-rate level +-3 dps typ.; bias sigma = typ./3; drift: zero-rate change +-0.05 dps/degC typ. over an ASSUMED 5 K warm-up of the torso board in 10 min) |
| accelerometer | sigma 0.05 m/s^2 | sigma 0.0055 m/s^2 (80 ug/sqrt(Hz) over 50 Hz), quantised to 0.061 mg, per-run bias sigma 13 mg | NAO V6: 3-axis accelerometer ~2 g (same page); LSM6DSL-class at +-2 g (80 ug/sqrt(Hz), 0.061 mg/LSB, zero-g level +-40 mg typ.; bias sigma = typ./3) |
| FSR | sigma 0.05 N | sigma 0.05 N + 2 % of the reading, per-sensor gain error sigma 6 %, quantised to 25 N / 4096 | Interlink FSR 400-series integration guide: part-to-part force repeatability +-6 %, single-part +-2 %. ASSUMPTION: 12-bit conversion over 0-25 N |

The IMU and FSR white noise apply per 10 ms reading (the board averages its samples over a
cycle, bandwidth ~50 Hz). Biases and gain errors are drawn once per robot (seed), from their
own stream, so the white-noise streams of today's model are untouched (`SensorExtras`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

ENCODER_QUANTUM = 2.0 * math.pi / 4096.0
STANDARD_G = 9.80665
# IMU: ranges of the NAO V6 inertial unit (+-500 deg/s, +-2 g, Aldebaran/SoftBank "NAO V6 -
# Inertial unit", doc.aldebaran.com/2-8/family/nao_technical/inertial_naov6.html); the part is
# not named there, so the noise, resolution and offsets are those of a 6-axis consumer MEMS IMU
# with these ranges (ST LSM6DSL data sheet, DocID028475: gyro 4 mdps/sqrt(Hz), 17.5 mdps/LSB at
# +-500 dps, zero-rate level +-3 dps typ.; accelerometer 80 ug/sqrt(Hz), 0.061 mg/LSB at +-2 g,
# zero-g level +-40 mg typ.)
GYRO_NOISE_DENSITY_DPS = 0.004  # [deg/s/sqrt(Hz)]
GYRO_LSB_DPS = 0.0175
GYRO_ZERO_RATE_DPS = 3.0
ACCEL_NOISE_DENSITY_G = 80e-6  # [g/sqrt(Hz)]
ACCEL_LSB_G = 0.061e-3
ACCEL_ZERO_G = 0.040
IMU_BANDWIDTH_HZ = 50.0  # one 10 ms cycle averaged (Nyquist of 100 Hz)
IMU_CYCLE_S = 0.01  # one reading per control cycle
# gyro bias drift within a run: the zero-rate level moves +-0.05 dps/degC (typ., zero-rate level
# change vs. temperature of LSM6DSL-class IMUs) while the torso board warms; ASSUMPTION: 5 K in
# the first 10 min of play, modelled as a random walk of that size (0.05 * 5 / sqrt(600) dps/sqrt(s))
GYRO_TEMP_COEFF_DPS_PER_K = 0.05
GYRO_DRIFT_DPS_PER_SQRT_S = GYRO_TEMP_COEFF_DPS_PER_K * 5.0 / math.sqrt(600.0)
FSR_RANGE_N = 25.0  # ASSUMPTION: 12-bit conversion over 0..25 N


@dataclass(frozen=True)
class SensorParams:
    encoder_quantum: float = ENCODER_QUANTUM  # [rad]
    encoder_noise: float = math.radians(0.02)  # sigma [rad]
    backlash: float = math.radians(0.1)  # play width [rad]
    k_t_leg: float = 0.0097  # motor torque constant [N m/A]
    k_t_arm: float = 0.0068
    i_friction: float = 0.04  # no-load current while turning [A]
    omega_0: float = 5.0  # [rad/s] at the motor
    current_noise: float = 0.005  # sigma [A]
    resistance: float = 4.0  # winding [Ohm]
    thermal_resistance: float = 13.0  # [K/W]
    thermal_time_constant: float = 300.0  # [s]
    ambient_c: float = 25.0  # [degC]
    initial_c: float = 30.0  # [degC]
    gyro_noise: float = 0.005  # sigma [rad/s]
    gyro_bias: float = 0.0  # [rad/s], all axes
    accel_noise: float = 0.05  # sigma [m/s^2]
    angle_filter_tau: float = 0.5  # [s]
    fsr_noise: float = 0.05  # sigma [N]
    # quantisation, per-run biases and gain errors (0 = off: today's model, see `realistic`)
    current_quantum: float = 0.0  # [A]
    gyro_quantum: float = 0.0  # [rad/s]
    gyro_bias_sigma: float = 0.0  # per run and axis [rad/s], added to `gyro_bias`
    gyro_drift: float = 0.0  # random walk of the gyro bias within a run [rad/s/sqrt(s)]
    accel_quantum: float = 0.0  # [m/s^2]
    accel_bias_sigma: float = 0.0  # per run and axis [m/s^2]
    fsr_quantum: float = 0.0  # [N]
    fsr_gain_sigma: float = 0.0  # per sensor and run, relative
    fsr_noise_rel: float = 0.0  # sigma relative to the reading

    @classmethod
    def realistic(cls) -> SensorParams:
        """The figures of the `realistic` profile (sources in the module docstring)."""
        return cls(
            encoder_quantum=ENCODER_QUANTUM, encoder_noise=0.5 * ENCODER_QUANTUM,
            current_noise=0.010, current_quantum=0.010,
            gyro_noise=math.radians(GYRO_NOISE_DENSITY_DPS * math.sqrt(IMU_BANDWIDTH_HZ)),
            gyro_quantum=math.radians(GYRO_LSB_DPS), gyro_bias_sigma=math.radians(GYRO_ZERO_RATE_DPS / 3.0),
            gyro_drift=math.radians(GYRO_DRIFT_DPS_PER_SQRT_S),
            accel_noise=ACCEL_NOISE_DENSITY_G * math.sqrt(IMU_BANDWIDTH_HZ) * STANDARD_G,
            accel_quantum=ACCEL_LSB_G * STANDARD_G, accel_bias_sigma=ACCEL_ZERO_G / 3.0 * STANDARD_G,
            fsr_noise=0.05, fsr_noise_rel=0.02, fsr_gain_sigma=0.06, fsr_quantum=FSR_RANGE_N / 4096.0)

    def scaled(self, k: float) -> SensorParams:
        """Every noise figure (white noise, biases, gain errors) times `k`; quantisation kept."""
        return replace(self, encoder_noise=self.encoder_noise * k, current_noise=self.current_noise * k,
                       gyro_noise=self.gyro_noise * k, gyro_bias=self.gyro_bias * k,
                       gyro_bias_sigma=self.gyro_bias_sigma * k, gyro_drift=self.gyro_drift * k, accel_noise=self.accel_noise * k,
                       accel_bias_sigma=self.accel_bias_sigma * k, fsr_noise=self.fsr_noise * k,
                       fsr_noise_rel=self.fsr_noise_rel * k, fsr_gain_sigma=self.fsr_gain_sigma * k)

    @classmethod
    def ideal(cls) -> SensorParams:
        """No noise, no quantisation, no play (for tests and ground-truth comparisons)."""
        return cls(encoder_quantum=0.0, encoder_noise=0.0, backlash=0.0, current_noise=0.0,
                   gyro_noise=0.0, accel_noise=0.0, fsr_noise=0.0)


class EncoderModel:
    """Play + offset + noise + quantisation of the joint angle sensors."""

    def __init__(self, params: SensorParams, offsets: np.ndarray, q0: np.ndarray) -> None:
        self.p = params
        self.offsets = np.asarray(offsets, dtype=float).copy()
        self.gear_side = np.asarray(q0, dtype=float).copy()

    def reset(self, q: np.ndarray) -> None:
        self.gear_side = np.asarray(q, dtype=float).copy()

    def update(self, q_true: np.ndarray) -> None:
        """Backlash operator (call every control cycle)."""
        h = self.p.backlash / 2.0
        self.gear_side = np.clip(self.gear_side, q_true - h, q_true + h)

    def read(self, rng: np.random.Generator) -> np.ndarray:
        r = self.gear_side + self.offsets
        if self.p.encoder_noise > 0:
            r = r + rng.normal(0.0, self.p.encoder_noise, r.shape)
        if self.p.encoder_quantum > 0:
            r = np.round(r / self.p.encoder_quantum) * self.p.encoder_quantum
        return r


def motor_currents(params: SensorParams, torque: np.ndarray, joint_velocity: np.ndarray,
                   gears: np.ndarray, k_t: np.ndarray) -> np.ndarray:
    """Noise-free motor currents [A] from joint torques [N m] and velocities [rad/s]."""
    omega_motor = np.abs(joint_velocity) * gears
    return np.abs(torque) / (gears * k_t) + params.i_friction * np.tanh(omega_motor / params.omega_0)


class ThermalModel:
    """First-order motor temperature driven by current."""

    def __init__(self, params: SensorParams, n: int) -> None:
        self.p = params
        self.temperature = np.full(n, params.initial_c, dtype=float)

    def update(self, current: np.ndarray, dt: float) -> None:
        p = self.p
        t_inf = p.ambient_c + p.resistance * current**2 * p.thermal_resistance
        a = 1.0 - math.exp(-dt / p.thermal_time_constant)
        self.temperature += (t_inf - self.temperature) * a


class ImuFilter:
    """Complementary filter for angleX (roll) / angleY (pitch) [rad]."""

    def __init__(self, params: SensorParams) -> None:
        self.p = params
        self.angle_x = 0.0
        self.angle_y = 0.0

    @staticmethod
    def tilt_from_accel(accel: np.ndarray) -> tuple[float, float]:
        ax, ay, az = accel
        return math.atan2(ay, az), math.atan2(-ax, math.hypot(ay, az))

    def reset(self, roll: float, pitch: float) -> None:
        self.angle_x, self.angle_y = roll, pitch

    def update(self, gyro: np.ndarray, accel: np.ndarray, dt: float) -> None:
        roll_acc, pitch_acc = self.tilt_from_accel(accel)
        k = dt / (self.p.angle_filter_tau + dt)
        # Euler-angle rates from body rates (roll-pitch kinematics)
        cr, sr = math.cos(self.angle_x), math.sin(self.angle_x)
        tp = math.tan(self.angle_y)
        roll_rate = gyro[0] + (gyro[1] * sr + gyro[2] * cr) * tp
        pitch_rate = gyro[1] * cr - gyro[2] * sr
        self.angle_x = (1 - k) * (self.angle_x + roll_rate * dt) + k * roll_acc
        self.angle_y = (1 - k) * (self.angle_y + pitch_rate * dt) + k * pitch_acc


def split_force_bilinear(point_xy: np.ndarray, force: float, fsr_xy: np.ndarray) -> np.ndarray:
    """Split a normal force [N] at `point_xy` (sole frame) over 4 FSRs at `fsr_xy` (4, 2)
    (order FL, FR, RL, RR) bilinearly, clamping the point into the sensor rectangle."""
    x_front = 0.5 * (fsr_xy[0, 0] + fsr_xy[1, 0])
    x_rear = 0.5 * (fsr_xy[2, 0] + fsr_xy[3, 0])
    y_left = 0.5 * (fsr_xy[0, 1] + fsr_xy[2, 1])
    y_right = 0.5 * (fsr_xy[1, 1] + fsr_xy[3, 1])
    u = float(np.clip((point_xy[0] - x_rear) / (x_front - x_rear), 0.0, 1.0))  # 1 = front
    v = float(np.clip((point_xy[1] - y_right) / (y_left - y_right), 0.0, 1.0))  # 1 = left
    return force * np.array([u * v, u * (1 - v), (1 - u) * v, (1 - u) * (1 - v)])


def _quantise(x: np.ndarray, q: float) -> np.ndarray:
    return np.round(x / q) * q if q > 0 else x


class SensorExtras:
    """Quantisation, per-run biases and gain errors of the IMU, current and FSR readings.

    Drawn once per robot from its own stream (`[seed, 5]`), so the white-noise streams of
    today's model are untouched. `active(params)` is False for today's model (all zero)."""

    def __init__(self, params: SensorParams, seed: int) -> None:
        self.p = params
        rng = np.random.default_rng([int(seed), 5])
        self.rng = np.random.default_rng([int(seed), 6])
        self.gyro_bias = rng.normal(0.0, params.gyro_bias_sigma, 3) if params.gyro_bias_sigma > 0 else np.zeros(3)
        self.accel_bias = rng.normal(0.0, params.accel_bias_sigma, 3) if params.accel_bias_sigma > 0 else np.zeros(3)
        g = params.fsr_gain_sigma
        self.fsr_gain = {s: (1.0 + rng.normal(0.0, g, 4)) if g > 0 else np.ones(4) for s in ("L", "R")}
        self.rng_drift = np.random.default_rng([int(seed), 8])

    @staticmethod
    def active(p: SensorParams) -> bool:
        return any(v > 0 for v in (p.current_quantum, p.gyro_quantum, p.gyro_bias_sigma, p.gyro_drift, p.accel_quantum,
                                   p.accel_bias_sigma, p.fsr_quantum, p.fsr_gain_sigma, p.fsr_noise_rel))

    def imu(self, gyro: np.ndarray, accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One cycle's IMU reading (the gyro bias takes one step of its drift per call)."""
        if self.p.gyro_drift > 0:
            self.gyro_bias = self.gyro_bias + self.rng_drift.normal(0.0, self.p.gyro_drift * math.sqrt(IMU_CYCLE_S), 3)
        return (_quantise(gyro + self.gyro_bias, self.p.gyro_quantum),
                _quantise(accel + self.accel_bias, self.p.accel_quantum))

    def current(self, current: np.ndarray) -> np.ndarray:
        return _quantise(current, self.p.current_quantum)

    def fsr(self, side: str, force: np.ndarray) -> np.ndarray:
        f = force * self.fsr_gain[side]
        if self.p.fsr_noise_rel > 0:
            f = f * (1.0 + self.rng.normal(0.0, self.p.fsr_noise_rel, f.shape))
        return _quantise(f, self.p.fsr_quantum)


class StaticReadings:
    """What the sensors of a robot standing still report, for simulations that place the robot
    analytically instead of stepping MuJoCo (e.g. the camera-calibration shot renderer): head
    encoder readings (noise + 12-bit quantisation; the encoder is on the joint, so the play
    does not enter the reading) and the IMU's filtered torso angles (the complementary filter
    of `ImuFilter` run for `cycles` control cycles on a still torso, with the sensor's white
    noise, per-run biases and quantisation). Seeded: `[seed, 7]` and `SensorExtras(seed)`."""

    def __init__(self, params: SensorParams, seed: int, dt: float = 0.01, cycles: int = 100) -> None:
        self.p = params
        self.extras = SensorExtras(params, seed)
        self.rng = np.random.default_rng([int(seed), 7])
        self.dt, self.cycles = dt, int(cycles)

    def joint(self, angle: float) -> float:
        r = angle + (self.rng.normal(0.0, self.p.encoder_noise) if self.p.encoder_noise > 0 else 0.0)
        return float(_quantise(np.array(r), self.p.encoder_quantum))

    def torso(self, roll: float, pitch: float) -> tuple[float, float]:
        cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
        g = STANDARD_G * np.array([-sp, cp * sr, cp * cr])  # specific force in the torso frame
        f = ImuFilter(self.p)
        f.reset(roll, pitch)
        for _ in range(self.cycles):
            gyro = self.rng.normal(0.0, self.p.gyro_noise, 3) if self.p.gyro_noise > 0 else np.zeros(3)
            acc = g + (self.rng.normal(0.0, self.p.accel_noise, 3) if self.p.accel_noise > 0 else 0.0)
            gyro = gyro + self.p.gyro_bias
            gyro, acc = self.extras.imu(gyro, acc)
            f.update(gyro, acc, self.dt)
        return float(f.angle_x), float(f.angle_y)
