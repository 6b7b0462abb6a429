"""The realism sources added for issue 22 (temperature, stance, soles, nap, gyro drift), the
realism of `use()` reaching executor workers, and the statistics of the realism benchmarks -
each against its documented figure or an analytic / reference-library result."""

import math

import mujoco
import numpy as np
import pytest
from scipy.stats import nct
from scipy.stats import t as student_t

from naokit.executor import Job, ProcessExecutor, run_jobs
from naokit.robot.postures import posture as get_posture
from naokit.sim import Faults, SensorParams, SimRobot
from naokit.sim.realism import PHYSICAL, SOURCES, Realism, use
from naokit.sim.realism_bench import (
    bootstrap_std,
    realism_of,
    runs_for_power,
    runs_for_proportions,
    variance_shares,
)
from naokit.sim.realism_physics import NAP_AMPLITUDE, SOLE_FRICTION, temperature_gain
from naokit.sim.sensors import SensorExtras


def only(source: str) -> Realism:
    return Realism.realistic(off=tuple(s for s in SOURCES if s != source))


def test_temperature_gain_is_copper_and_magnet_coefficients():
    # analytic: k_t(T)/R(T) with copper +0.393 %/K, NdFeB -0.12 %/K, 25 K above the reference
    assert temperature_gain(np.array([55.0]), 30.0)[0] == pytest.approx((1 - 0.0012 * 25) / (1 + 0.00393 * 25))
    assert temperature_gain(np.array([30.0]), 30.0)[0] == 1.0


def test_temperature_state_softens_each_servo_by_its_own_temperature():
    r = SimRobot(faults=Faults.none(), seed=3, realism=only("temperature"))
    t = r.thermal.temperature.copy()
    assert t.min() >= 25.0 and t.max() <= 55.0 and t.std() > 3.0  # U(25, 55) per motor
    r.step(1)
    gain = temperature_gain(r.thermal.temperature, r.config.sensors.initial_c)[r._act_joint]
    kp = r.model.actuator_gainprm[:, 0]
    stiff = r._stiffness[r._act_joint]
    mask = stiff > 0
    np.testing.assert_allclose(kp[mask], (r._kp_nominal * gain * stiff)[mask], rtol=1e-12)
    # the same robot without the source keeps the nominal gains
    r0 = SimRobot(faults=Faults.none(), seed=3, realism=only("friction"))
    r0.step(1)
    np.testing.assert_allclose(r0.model.actuator_gainprm[mask, 0], (r0._kp_nominal * stiff)[mask])


def test_stance_sets_the_legs_down_with_the_documented_spread():
    posture = get_posture("walkingStand").angles
    names = [f"{s}{j}" for s in "LR" for j in ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")]
    from naokit.robot.port import JOINT_INDEX

    idx = [JOINT_INDEX[n] for n in names]
    diffs = []
    for seed in range(12):
        r = SimRobot(faults=Faults.none(), seed=seed, realism=only("stance"))
        diffs.append(np.degrees(r.true_joint_angles()[idx] - posture[idx]))
    d = np.concatenate(diffs)
    assert abs(d.mean()) < 0.2
    assert 0.38 < d.std(ddof=1) < 0.62  # documented sigma 0.5 deg (120 draws: +-0.07 at 2 sigma)
    ideal = SimRobot(faults=Faults.none(), seed=0)
    np.testing.assert_allclose(ideal.true_joint_angles()[idx], posture[idx], atol=1e-12)


def test_soles_differ_per_foot_within_the_documented_range():
    ks = []
    for seed in range(10):
        r = SimRobot(faults=Faults.none(), seed=seed, realism=only("soles"))
        v = r.variation
        mu = {s: r.model.geom_friction[g, 0] / v.mu0[s] for s, g in v.sole_geoms.items()}
        assert mu["L"] == pytest.approx(v.sole_k["L"]) and mu["R"] == pytest.approx(v.sole_k["R"])
        ks += [mu["L"], mu["R"]]
        assert mu["L"] != mu["R"]
    assert SOLE_FRICTION[0] <= min(ks) and max(ks) <= SOLE_FRICTION[1]


def test_nap_friction_follows_the_direction_of_an_injected_sliding_velocity():
    r = SimRobot(faults=Faults.none(), seed=4, realism=only("nap"))
    v = r.variation
    gid = v.sole_geoms["L"]
    m, d = r.model, r.data
    assert m.geom_friction[gid, 0] == pytest.approx(v.mu0["L"])  # at rest: no nap effect
    for ang in (0.0, 1.0, 2.5, -2.0):
        d.qvel[:] = 0.0
        d.qvel[0:2] = 0.2 * math.cos(ang), 0.2 * math.sin(ang)  # the whole robot sliding at 0.2 m/s
        mujoco.mj_forward(m, d)
        v._apply_floor(r)
        expect = v.mu0["L"] * (1.0 + NAP_AMPLITUDE * math.cos(ang - v.nap_dir))
        assert m.geom_friction[gid, 0] == pytest.approx(expect, rel=1e-9)


def test_gyro_bias_drifts_as_a_random_walk_of_the_documented_size():
    rw = math.radians(0.0102)
    p = SensorParams(gyro_drift=rw)
    steps = 2000  # 20 s of 10 ms readings
    ends = []
    for seed in range(300):
        x = SensorExtras(p, seed)
        for _ in range(steps):
            g, _ = x.imu(np.zeros(3), np.zeros(3))
        ends.append(g)
    e = np.array(ends).ravel()
    assert np.std(e) == pytest.approx(rw * math.sqrt(steps * 0.01), rel=0.1)
    assert SensorParams.realistic().gyro_drift > 0 and SensorParams().gyro_drift == 0


def _profile_in_worker() -> dict:
    return SimRobot(faults=Faults.none(), seed=1).realism.to_json()


def test_use_reaches_spawned_executor_workers():
    want = Realism.realistic(off=("floor",), noise_scale=2.0)
    with use(want):
        sweep = run_jobs([Job("a", _profile_in_worker), Job("b", _profile_in_worker)], ProcessExecutor(2))
    assert sweep.failures == []
    assert sweep.results == [want.to_json(), want.to_json()]
    assert SimRobot(faults=Faults.none(), seed=1).realism.profile == "ideal"  # restored


def test_bench_cases_and_sources():
    assert set(PHYSICAL) == set(SOURCES) - {"sensors"}
    assert realism_of("off:nap").off == ("nap",)
    with pytest.raises(Exception, match="unknown source 'wind'"):
        realism_of("off:wind")
    with pytest.raises(Exception, match="unknown case 'best'"):
        realism_of("best")


def test_variance_shares_recover_known_components():
    rng = np.random.default_rng(0)
    a, b = rng.normal(0, math.sqrt(3.0), 3000), rng.normal(0, 1.0, 3000)
    sh = variance_shares(a + b, {"a": b, "b": a}, n_boot=500)
    assert sh["a"]["share_pct"] == pytest.approx(75.0, abs=3.0)
    assert sh["b"]["share_pct"] == pytest.approx(25.0, abs=4.0)
    assert sh["a"]["ci_low"] < 75.0 < sh["a"]["ci_high"]
    s, lo, hi = bootstrap_std(rng.normal(0, 2.0, 400), 500)
    assert lo < 2.0 < hi and s == pytest.approx(2.0, rel=0.15)


def test_runs_for_power_against_the_noncentral_t():
    for d in (0.5, 1.0, 2.0):
        n = runs_for_power(d)
        df = 2 * n - 2
        crit = student_t.ppf(0.95, df)
        power = 1.0 - nct.cdf(crit, df, d * math.sqrt(n / 2.0))
        assert power >= 0.79
        n2 = n - 2
        power2 = 1.0 - nct.cdf(student_t.ppf(0.95, 2 * n2 - 2), 2 * n2 - 2, d * math.sqrt(n2 / 2.0))
        assert power2 < 0.8


def test_runs_for_proportions_by_simulation():
    n = runs_for_proportions(0.35, 0.10)
    rng = np.random.default_rng(1)
    x1, x2 = rng.binomial(n, 0.35, 4000), rng.binomial(n, 0.10, 4000)
    p = (x1 + x2) / (2 * n)
    z = (x1 - x2) / n / np.sqrt(2 * p * (1 - p) / n)
    assert 0.75 < np.mean(z > 1.6449) < 0.88
