"""The instability stop's trigger law against the analytic linear inverted pendulum (LIPM).

Truth: a LIPM with CoM height h, omega = sqrt(g / h), started at offset x0 with velocity v0,
has x(t) = x0 cosh(omega t) + v0 / omega sinh(omega t) and its capture point
xi(t) = x + v / omega = (x0 + v0 / omega) e^(omega t) in closed form. The guard is fed the tilt
x / h and the tilt rate v / h (what the IMU of a body rotating about its ankle reads); the test
checks its stop decision against the closed-form xi, not against the guard's own formula.
"""

from __future__ import annotations

import math

import pytest

from naokit.behavior.config import GuardConfig
from naokit.behavior.instability import GRAVITY, InstabilityGuard
from naokit.behavior.world import MotionRequest
from naokit.errors import InputError

H = 0.26
W = math.sqrt(GRAVITY / H)
DT = 0.01
# no rate filter, a running mean that does not move: the guard's estimate is the bare LIPM law
BARE = GuardConfig(com_height=H, rate_filter_time=1e-9, tilt_mean_time=1e9, capture_threshold_lat=0.035,
                   capture_threshold_fwd=0.05, capture_threshold_back=0.07)


def _lipm(x0: float, v0: float, t: float) -> tuple[float, float]:
    c, s = math.cosh(W * t), math.sinh(W * t)
    return x0 * c + v0 / W * s, x0 * W * s + v0 * c


def _run(cfg: GuardConfig, x0: float, v0: float, axis: str, seconds: float = 1.0, walk_speed: float | None = None):
    """Feed the pendulum (after 0.5 s standing still at zero tilt); returns (first stop time
    after the start of the motion or None, the per-sample analytic capture points)."""
    g = InstabilityGuard(cfg)
    for k in range(50):
        g.update(0.0, 0.0, k * DT, 0.0, 0.0)
    t0 = 50 * DT
    xis = []
    for k in range(int(seconds / DT) + 1):
        t = k * DT
        x, v = _lipm(x0, v0, t)
        xis.append((t, x + v / W))
        # pitch forward (+angleY) moves the CoM forward; roll positive (+angleX) leans to the robot's right
        if axis == "pitch":
            s = g.update(0.0, x / H, t0 + t, 0.0, v / H, walk_speed=walk_speed)
        else:
            s = g.update(x / H, 0.0, t0 + t, v / H, 0.0)
        if s.stopped:
            return t, xis
    return None, xis


def _first_over(xis, thr: float):
    return next((t for t, xi in xis if abs(xi) > thr), None)


@pytest.mark.parametrize(("axis", "sign", "thr"), [("pitch", 1.0, BARE.capture_threshold_fwd),
                                                    ("pitch", -1.0, BARE.capture_threshold_back),
                                                    ("roll", 1.0, BARE.capture_threshold_lat),
                                                    ("roll", -1.0, BARE.capture_threshold_lat)])
def test_stop_at_the_sample_where_the_analytic_capture_point_crosses_its_threshold(axis, sign, thr):
    x0, v0 = sign * 0.002, sign * 0.02  # diverging: xi0 = 5.3 mm, crosses the threshold after 0.1-0.4 s
    t_stop, xis = _run(BARE, x0, v0, axis)
    t_true = _first_over(xis, thr)
    assert t_true is not None and 0.1 < t_true < 0.5
    assert t_stop == pytest.approx(t_true, abs=1e-9)


def test_a_pendulum_coming_to_rest_over_the_foot_never_stops_though_it_leans_far():
    # xi0 = 0 (the orbital energy is zero): the CoM converges to the pivot from a 4 cm offset,
    # a lean of 8.8 deg - far beyond the report's angle thresholds - yet the robot is not falling
    x0 = 0.04
    t_stop, xis = _run(BARE, x0, -W * x0, "pitch")
    assert t_stop is None and max(abs(xi) for _, xi in xis) < 1e-9
    angle = GuardConfig(mode="angle", threshold_y=0.07, buffer_length=10)
    t_angle, _ = _run(angle, x0, -W * x0, "pitch")
    assert t_angle is not None and t_angle < 0.1  # the angle-only law stops this walk


def test_a_fast_small_lean_stops_long_before_the_angle_law():
    # a push: at 1 mm offset but 0.15 m/s the capture point is already 2.5 cm out
    x0, v0 = 0.001, 0.15
    t_cap, xis = _run(BARE, x0, v0, "roll")
    assert t_cap == pytest.approx(_first_over(xis, BARE.capture_threshold_lat), abs=1e-9)
    t_ang, _ = _run(GuardConfig(mode="angle", threshold_x=0.06, buffer_length=10), x0, v0, "roll")
    assert t_ang is not None and t_ang - t_cap >= 0.05  # 0.06 s vs 0.14 s: 8 cycles earlier


def test_the_rate_filter_delays_the_stop_by_at_most_its_exponential_lag():
    # a first-order low-pass on a rate growing as e^(omega t) settles to rate / (1 + omega tau):
    # the stop comes at most ln(1 + omega tau) / omega later (plus a cycle), never earlier
    tau = 0.05
    cfg = GuardConfig(com_height=H, rate_filter_time=tau, tilt_mean_time=1e9, capture_threshold_fwd=0.05)
    t_stop, xis = _run(cfg, 0.002, 0.02, "pitch")
    t_true = _first_over(xis, cfg.capture_threshold_fwd)
    assert t_stop is not None and t_true <= t_stop <= t_true + math.log(1 + W * tau) / W + 2 * DT


def test_release_after_hold_and_slow_mode_request():
    cfg = GuardConfig(com_height=H, rate_filter_time=1e-9, stop_mode="slow", slow_speed=0.1, hold_s=0.3)
    g = InstabilityGuard(cfg)
    g.update(0.0, 0.0, 0.0, 0.0, 0.0)
    s = g.update(0.0, 0.0, DT, 0.0, 2.0 * cfg.capture_threshold_fwd * W / H)
    assert s.stopped and g.new_stop
    slow = g.filter(MotionRequest("walk", speed=(0.3, 0.0, 0.2)))
    assert slow.kind == "walk" and slow.speed == pytest.approx((0.1, 0.0, 0.2 / 3))
    assert g.filter(MotionRequest("walk_to", target=(1.0, 0.0, 0.0))).kind == "step_in_place"
    t = DT
    for _ in range(int(cfg.hold_s / DT) - 2):
        t += DT
        assert g.update(0.0, 0.0, t, 0.0, 0.0).stopped
    for _ in range(4):
        t += DT
        s = g.update(0.0, 0.0, t, 0.0, 0.0)
    assert not s.stopped and g.stops == 1


def test_nan_imu_stops_safely_and_a_nan_gyro_falls_back_to_the_angles():
    g = InstabilityGuard(BARE)
    g.update(0.0, 0.0, 0.0, 0.0, 0.0)
    s = g.update(math.nan, 0.0, DT, 0.0, 0.0)
    assert s.stopped and g.stops == 1
    g = InstabilityGuard(BARE)
    g.update(0.0, 0.0, 0.0)
    rate = 2.0 * BARE.capture_threshold_back * W / H  # pitching backwards, seen only in the angles
    s = g.update(0.0, -rate * DT, DT, math.nan, math.nan)
    assert s.stopped and g.capture_error[0] < -BARE.capture_threshold_back


@pytest.mark.parametrize("bad", [dict(mode="psychic"), dict(stop_mode="teleport"), dict(capture_threshold_back=0.0),
                                 dict(com_height=math.nan), dict(stop_mode="slow", slow_speed=-0.1),
                                 dict(back_above_speed=math.nan), dict(pause_max_speed=math.inf)])
def test_bad_guard_config_is_one_input_error(bad):
    with pytest.raises(InputError):
        InstabilityGuard(GuardConfig(**bad))


def test_guard_bench_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    from naokit.cli import main

    cfg = tmp_path / "b.toml"
    cfg.write_text('[guard]\nstop_mode = "teleport"\n')
    for argv in (["--levels", "20@300,fast"], ["--levels", "20@300", "--headline", "30@300"],
                 ["--levels", "20@300,20@300"], ["--config", str(cfg)], ["--free-speeds", "300,nan"],
                 ["--also-seed", "1"], ["--seed", "8", "--also-seed", "1", "--also-seed", "1"],
                 ["--seed", "8", "--also-seed", "1", "--also-trials", "0"], ["--also-free-trials", "-1"]):
        assert main(["behavior", "guard-bench", "--trials", "1", "--free-trials", "0", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "Traceback" not in err, err


def test_falling_backwards_stops_only_above_back_above_speed():
    # the same backward-diverging pendulum (xi crosses -0.07 m after 0.1-0.5 s): at a walked speed
    # at or below `back_above_speed` the frontal push is the engine's impulse recovery's, no stop
    cfg = GuardConfig(com_height=H, rate_filter_time=1e-9, tilt_mean_time=1e9, capture_threshold_back=0.07,
                      back_above_speed=0.31)
    for speed, stops in ((0.35, True), (0.31, False), (0.0, False), (None, True)):
        t_stop, xis = _run(cfg, -0.002, -0.02, "pitch", walk_speed=speed)
        if stops:
            assert t_stop == pytest.approx(_first_over(xis, 0.07), abs=1e-9), speed
        else:
            assert t_stop is None and _first_over(xis, 0.07) is not None, speed
