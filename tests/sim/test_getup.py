"""Get-up (naokit.motion.getup via naokit.sim.getup): a robot lying on its front in MuJoCo
stands up with the keyframe motion and then stands for 2 s (torso upright, at standing
height); the side is read from the IMU; bad input is one clear line and exit 2."""

import json
import math

import pytest

from naokit.cli import main
from naokit.errors import InputError
from naokit.motion.getup import lying_side
from naokit.sim import Faults, SimRobot
from naokit.sim.getup import HOLD_S, UPRIGHT_HEIGHT, lay_down, run_getup, run_trial
from naokit.sim.realism import Realism


def test_lying_side_from_the_imu_matches_how_the_robot_was_laid_down():
    import numpy as np

    for side in ("front", "back"):
        r = SimRobot(faults=Faults.none(), seed=3, realism=Realism("ideal"))
        lay_down(r, side, np.random.default_rng(3))
        r.step(100)
        assert lying_side(r.imu()) == side
        assert r.torso_tilt() > math.radians(70)  # really lying


def test_gets_up_from_the_front_and_stands():
    t = run_trial("front", 1, Realism("ideal"))
    assert t.detected == "front"
    assert t.success and t.time_s is not None and t.time_s < 8.0
    assert t.final_tilt_deg < 10.0 and t.final_height_m > UPRIGHT_HEIGHT  # still standing after HOLD_S
    assert HOLD_S == 2.0


def test_bad_input_is_one_clear_error(capsys):
    with pytest.raises(InputError):
        run_getup("side", 1)
    with pytest.raises(InputError):
        run_getup("front", 0)
    assert main(["sim", "getup", "--from", "upside-down", "--trials", "1"]) == 2  # left/right are starts now
    assert main(["sim", "getup", "--from", "front", "--trials", "0"]) == 2
    assert main(["sim", "getup", "--from", "sideways", "--trials", "1", "--json"]) == 2
    out = capsys.readouterr()
    assert "Traceback" not in out.err + out.out
    assert json.loads(out.out.strip().splitlines()[-1])["error"]
