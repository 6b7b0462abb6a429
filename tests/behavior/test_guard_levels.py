"""guard-bench push levels: the FORCE@SPEED list and its refusals."""

import pytest

from naokit.behavior.guard_bench import level_name, parse_levels
from naokit.errors import InputError


def test_levels_parse_force_at_speed_in_order():
    assert parse_levels("20@300, 25@300,20@350") == [(20.0, 0.3), (25.0, 0.3), (20.0, 0.35)]
    assert level_name(20.0, 0.35) == "20 N at 350 mm/s"


@pytest.mark.parametrize("bad", ["", "20", "20@", "@300", "20@300@1", "x@300", "0@300", "20@0", "nan@300",
                                 "20@inf", "500@300", "20@300,20@300"])
def test_bad_levels_are_one_input_error(bad):
    with pytest.raises(InputError):
        parse_levels(bad)


@pytest.mark.parametrize("also_trials, also_free", [(None, None), (3, 1), (0, 2)])
def test_job_count_is_what_the_bench_runs(monkeypatch, also_trials, also_free):
    """The CLI sizes its worker pool with `job_count`; it must count the walks `run_guard_bench`
    really submits, with the further seed sets' defaults. Bookkeeping only: the simulated walk is
    replaced by an instant undisturbed result (the walks themselves are tested elsewhere)."""
    from naokit.behavior import guard_bench as gb
    from naokit.executor import SerialExecutor

    class Counting(SerialExecutor):
        jobs = 0

        def run(self, jobs, done):
            Counting.jobs += len(jobs)
            super().run(jobs, done)

    monkeypatch.setattr(gb, "_walk_once", lambda *a, **k: (False, 0.3, 0, []))
    levels, speeds = [(20.0, 0.3), (25.0, 0.3)], [0.3, 0.35]
    gb.run_guard_bench(trials=4, seed=7, free_trials=2, executor=Counting(), levels=levels, free_speeds=speeds,
                       also_seeds=[8, 9], also_trials=also_trials, also_free_trials=also_free)
    assert Counting.jobs == gb.job_count(4, 2, len(levels), len(speeds), 2, also_trials, also_free)
    at, af = (4 if also_trials is None else also_trials), (2 if also_free is None else also_free)
    assert Counting.jobs == 2 * (2 * 4 + 2 * 2) + 2 * 2 * (2 * at + 2 * af)
