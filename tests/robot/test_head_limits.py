"""The head's anti-collision range (Aldebaran's table) and every head-pose planner kept inside it."""

import math

import numpy as np
import pytest

from naokit.robot.head_limits import clamp_head_pitch, head_pitch_range, within_head_limits
from naokit.vision.adapters.board_render import standard_placements
from naokit.vision.adapters.sim_board_shots import placements
from naokit.vision.adapters.sim_shots import SWEEPS, standard_pose, sweep_poses

D = math.radians


def test_range_at_the_published_points_and_between():
    # Aldebaran, "Head joints - Anti collision limitation" (degrees)
    for yaw, lo, hi in ((0.0, -38.50, 29.51), (27.85, -38.50, 24.18), (-62.45, -24.64, 17.19),
                        (87.49, -18.91, 11.46), (-119.52, -25.73, 18.91)):
        assert head_pitch_range(D(yaw)) == pytest.approx((D(lo), D(hi)), abs=1e-6)
    # linear in between: halfway from 62.45 to 87.49 deg
    lo, hi = head_pitch_range(D((62.45 + 87.49) / 2))
    assert math.degrees(hi) == pytest.approx((17.19 + 11.46) / 2, abs=1e-6)
    assert math.degrees(lo) == pytest.approx((-24.64 - 18.91) / 2, abs=1e-6)
    # the shoulder notch: 0.45 rad down is fine straight ahead, not at 80 deg yaw
    assert within_head_limits(0.0, 0.45) and not within_head_limits(D(80), 0.45)
    assert clamp_head_pitch(D(87.49), 0.45) == pytest.approx(D(11.46))
    with pytest.raises(ValueError, match="outside"):
        head_pitch_range(2.2)
    assert not within_head_limits(float("nan"), 0.0)


@pytest.mark.parametrize("field", ["spl2025", "hsl2026-small"])
def test_every_sweep_stays_inside_the_head_range(field):
    pose = standard_pose(field)
    for name in SWEEPS:
        poses = sweep_poses(name, field, pose)
        assert poses and all(within_head_limits(y, p) for y, p in poses), name
    # the planned sweep still spans a wide pitch range (what separates pans from the robot yaw)
    pitches = [p for _, p in sweep_poses("planned", field, pose)]
    assert max(pitches) - min(pitches) > 0.8


def test_planned_rows_keep_their_pitch_and_narrow_in_yaw():
    from naokit.field import load_field
    from naokit.vision.adapters.sim_shots import intrinsics_of_render
    from naokit.vision.matrix.sweep import MAX_PITCH_SHIFT, PLAN_ROWS, plan_sweep

    fld, pose, K = load_field("hsl2026-small"), standard_pose("hsl2026-small"), intrinsics_of_render(640, 480)
    top_row = ((0.45, ("top",)),)
    poses = plan_sweep(fld, pose, K, rows=top_row)
    # Aldebaran's table: 0.45 - 0.10 rad (20.1 deg) down is allowed up to ~43 deg of yaw (between
    # 43.32 deg / 21.20 and 51.74 / 18.91 deg, less the 0.02 rad margin)
    assert poses and all(abs(p - 0.45) <= MAX_PITCH_SHIFT + 1e-9 for _, p in poses)
    assert max(abs(y) for y, _ in poses) < D(44) and max(abs(y) for y, _ in poses) > D(30)
    flat = plan_sweep(fld, pose, K, rows=top_row, max_shift=math.inf)  # the flattened row: every yaw
    assert max(abs(y) for y, _ in flat) > D(80) and min(p for _, p in flat) < D(13)
    for y, p in plan_sweep(fld, pose, K, rows=PLAN_ROWS):
        assert within_head_limits(y, p) and min(abs(p - r) for r, _ in PLAN_ROWS) <= MAX_PITCH_SHIFT + 1e-9


def test_chessboard_placements_are_reachable_and_floor_boards_follow_the_view():
    for seed in range(5):
        for ps in (placements(np.random.default_rng([seed, 41])), standard_placements(np.random.default_rng(seed))):
            assert all(within_head_limits(p.head_yaw, p.head_pitch) for p in ps)
            for p in ps:
                if p.camera == "top" and p.placement == "floor":
                    # planned: 0.65-0.9 m at 24-29 deg; where the shell stops the head (about
                    # 21 deg at 45 deg yaw) the board lies farther out, at the same place in view
                    view = p.distance * math.tan(p.head_pitch + D(1.2))
                    assert 0.65 * math.tan(D(25.2)) - 1e-9 <= view <= 0.9 * math.tan(D(30.2)) + 1e-9
                    if abs(p.head_yaw) > D(35):
                        assert p.head_pitch < D(22) and p.distance > 0.75
