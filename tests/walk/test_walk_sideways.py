"""Sideways walking on the MuJoCo NAO (slow): the trailing step's inward scale
(`gait.strideScaleYInward`) against the simulator's ground truth."""

import math

import pytest


def _narrow_separation(params, seed: int) -> tuple[float, float]:
    """Walk 133 mm/s to the left for 12 s (realistic robot): (mean true sole separation after the
    trailing steps [m], achieved sideways speed of the soles' midpoint [m/s]), from 4 s on."""
    import numpy as np

    from naokit.sim.realism import Realism, use
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.run import CLEAR_LANE_START

    with use(Realism.realistic()):
        robot = simio.make_robot(simio.faults_for("zero", seed), CLEAR_LANE_START, seed=seed)
        eng = WalkingEngine(robot, params)
        eng.start()
        eng.set_speed(0.0, 0.133, 0.0)
        seen, seps, mids = -1, [], []
        for k in range(int(12.0 / eng.dt)):
            assert not eng.cycle().fallen
            robot.step()
            if eng.gait.steps_taken != seen:  # a new step begins: both feet are on the floor
                seen = eng.gait.steps_taken
                yaw = simio.true_torso_pose(robot)[2]
                left = robot.true_pose_sole_to_world("left")[:2, 3]
                right = robot.true_pose_sole_to_world("right")[:2, 3]
                d = left - right
                if k * eng.dt > 4.0:
                    seps.append(-math.sin(yaw) * d[0] + math.cos(yaw) * d[1])
                    mids.append((k * eng.dt, 0.5 * (left + right), yaw))
    seps = np.array(seps)
    narrow = seps[seps < params.report.footYDistance + 0.03]  # the feet after a trailing step
    (t0, m0, y0), (t1, m1, _) = mids[0], mids[-1]
    lateral = -math.sin(y0) * (m1 - m0)[0] + math.cos(y0) * (m1 - m0)[1]
    return float(narrow.mean()), float(lateral / (t1 - t0))


@pytest.mark.slow
def test_the_inward_scale_puts_the_trailing_foot_where_it_belongs_and_walks_the_request():
    """Tuning seed 3001 (realistic): planned to its full travel (1.0) the trailing foot lands
    ~6 mm too close to the leading one (the swing leg overshoots inward) and the walk is > 8 %
    too fast; with the default scale it lands within 3 mm of footYDistance and the walk is
    within 5 % of the request (true soles)."""
    from naokit.walk.params import WalkParams

    full = WalkParams()
    full.gait.strideScaleYInward = 1.0
    fy = full.report.footYDistance
    sep_full, v_full = _narrow_separation(full, 3001)
    sep_def, v_def = _narrow_separation(WalkParams(), 3001)
    assert sep_full < fy - 0.004 and v_full > 1.08 * 0.133
    assert abs(sep_def - fy) < 0.003
    assert abs(v_def / 0.133 - 1.0) < 0.05
