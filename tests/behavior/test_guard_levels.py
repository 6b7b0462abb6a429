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
