"""The instability stop on the MuJoCo NAO under `--realism realistic` (gyro noise, bias and
drift, quantisation, backlash, turf): the default thresholds must not fire on an undisturbed
walk and must fire after a real 20 N lateral push. Truth is the scenario itself (no push / a
push injected into the physics), not the detector's own model.

Robot seeds 303 (the push) and 305 (the undisturbed walk) are guard tuning seeds (301-312,
docs/behavior.md): the benchmark's held-out seeds (1000+) are not used here. The thresholds tuned
on ideal walks (0.04 m forward, 0.02 s rate filter) fire on the undisturbed walk: the walk's own
pitch rocking under realism - the regression this test pins. (It was seed 303 for both until the
stride scales were re-fitted; 303's walk no longer rocks enough for the old thresholds, 305's
does: a scan of 301-312.)
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from naokit.behavior.config import GuardConfig
from naokit.behavior.guard_bench import _walk_once
from naokit.sim.realism import parse, use

pytestmark = pytest.mark.slow

SEED = 303  # the pushed walk
QUIET_SEED = 305  # the undisturbed walk


def _walk(cfg: GuardConfig, push: bool):
    with use(parse("realistic")):
        return _walk_once(20.0 if push else 0.0, -math.pi / 2, 3.2 if push else math.inf, True,
                          SEED if push else QUIET_SEED, 5.0, 0.3, cfg, record=True)


def test_default_guard_quiet_on_an_undisturbed_realistic_walk_where_the_ideal_tuning_fired():
    fell, _, stops, _ = _walk(GuardConfig(), push=False)
    assert not fell and stops == 0
    old = dataclasses.replace(GuardConfig(), capture_threshold_fwd=0.04, capture_threshold_back=0.04,  # both pitch ways
                              capture_threshold_lat=0.03, rate_filter_time=0.02, back_above_speed=0.0)  # at any speed
    _, _, old_stops, _ = _walk(old, push=False)
    assert old_stops >= 1


def test_default_guard_stops_within_a_quarter_second_of_a_lateral_push():
    _, _, stops, log = _walk(GuardConfig(), push=True)
    assert stops >= 1
    first = next(t for t, *_rest, stopped in log if stopped)
    assert 3.2 < first < 3.2 + 0.25
