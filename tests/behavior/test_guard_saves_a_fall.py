"""The instability stop on the MuJoCo NAO: a push the walking engine alone falls from is
survived with the stop (default guard config), on a tuning seed of the guard benchmark.

Truth is the physics: the same robot seed, push (20 N / 0.1 s from behind while walking
300 mm/s, the push time of the benchmark's tuning plan `--seed 2`, trial 22) walked twice,
without and with the stop; a fall is the simulator's torso tilt. Tuning seeds 2000-2039 are
not the benchmark's held-out seeds (1000-1039, 3000-3039). Also pins the interplay with the
engine's impulse push recovery: with the halt alone (the impulse recovery reading the halt's
own deceleration as a frontal push) a tuning walk (trial 1, from the left) falls that the paused
recovery survives - on the engine without the lateral step timing and the impulse gates of
bc1996d (`balance.impulseLateralGate = false`, `impulseForwardDv = 0`, `lateralMaxDelay = 0`);
with them the engine no longer takes that deceleration for a push, and both halts stand.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from naokit.behavior.config import GuardConfig
from naokit.behavior.guard_bench import DIRECTIONS, _walk_once
from naokit.sim.realism import parse, use

pytestmark = pytest.mark.slow



def _push_time(seed: int, k: int) -> float:
    rng = np.random.default_rng(seed)
    return [3.0 + float(rng.uniform(0.0, 0.5)) for _ in range(k + 1)][k]


def _walk(trial: int, use_guard: bool, cfg: GuardConfig, side: str = "from behind", params=None):
    name, direction = DIRECTIONS[trial % 4]
    assert name == side
    with use(parse("realistic")):
        return _walk_once(20.0, direction, _push_time(2, trial), use_guard, 2000 + trial, 6.0, 0.3, cfg, params=params)


def test_a_push_the_engine_alone_falls_from_is_survived_with_the_stop():
    # trial 22: robot seed 2022, pushed from behind; the engine alone falls (trials 2, 18 and, before
    # the engine's stride feedback, 38 were this test's walk: the walking engine's later changes made
    # the engine alone survive them)
    fell_without, *_ = _walk(22, False, GuardConfig())
    fell_with, _, stops, _ = _walk(22, True, GuardConfig())
    assert fell_without
    assert not fell_with and stops >= 1


def test_halt_with_the_impulse_recovery_on_falls_where_the_paused_one_stands():
    # trial 1 (seed 2001, pushed from the left): with the impulse recovery on during the halt it falls,
    # paused it stands (the mechanism, traced on trial 14 with an earlier engine: the recovery reads
    # the halt's own deceleration as a frontal push and adds backward steps under a body that is
    # already stopping) - on the engine without bc1996d's gates, which stop that misreading at the
    # source: with them both halts stand (trials 0-119 at 20 N: no difference any more)
    from naokit.walk.params import WalkParams

    ungated = WalkParams()
    ungated.balance.impulseLateralGate, ungated.balance.impulseForwardDv, ungated.balance.lateralMaxDelay = False, 0.0, 0.0
    both = dataclasses.replace(GuardConfig(), halt_pauses_impulse=False)
    fell_paused, *_ = _walk(1, True, GuardConfig(), "from the left", params=ungated)
    fell_both, *_ = _walk(1, True, both, "from the left", params=ungated)
    assert not fell_paused and fell_both
    fell_paused_today, *_ = _walk(1, True, GuardConfig(), "from the left")
    fell_both_today, *_ = _walk(1, True, both, "from the left")
    assert not fell_paused_today and not fell_both_today
