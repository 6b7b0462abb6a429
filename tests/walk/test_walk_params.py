"""Walk parameter files: defaults, round trip, clear errors."""

import pytest

from naokit.errors import InputError
from naokit.walk.params import WalkParams, load_params, params_toml, write_params


def test_defaults_are_the_documented_values_and_right_polygon_is_mirrored():
    p = WalkParams()
    assert p.report.stepDuration == 0.22
    assert p.report.doubleSupportRatio == 0.30
    assert p.report.footYDistance == 0.100
    assert p.gait.stepHeight == 0.020
    assert p.report.polygonRight == [-v for v in p.report.polygonLeft]
    assert len(p.report.heightPolygon) == 5 and len(p.report.legJointHardness) == 6


def test_round_trip_through_toml(tmp_path):
    p = WalkParams()
    p.report.stepDuration = 0.4
    p.report.polygonLeft = [0.001, 0.002, 0.003, 0.004]
    p.balance.gyroFeedback = False
    f = write_params(tmp_path / "walk.toml", p)
    q = load_params(f)
    assert q.to_dict() == p.to_dict()
    assert "heightPolygon" in params_toml(p)


@pytest.mark.parametrize("text,match", [
    ("[report]\nstepDuration = 5.0\n", "report.stepDuration"),
    ("[report]\nheightPolygon = [0.5, 0.5]\n", "heightPolygon"),
    ("[report]\nheightPolygon = [0.5, 1.0, 0.5, 0.5, 0.5]\n", "open interval"),
    ("[gait]\nbogus = 1\n", "unknown field gait.bogus"),
    ("[walk]\nx = 1\n", "unknown table"),
    ("[balance]\ngyroFeedback = 1\n", "true or false"),
    ("[report\n", "not valid TOML"),
])
def test_bad_files_name_the_field(tmp_path, text, match):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError, match=match) as exc:
        load_params(f)
    assert "bad.toml" in str(exc.value)


@pytest.mark.parametrize("text,match", [
    ("[gait]\nstrideScaleSpeeds = [0.2, 0.4]\nstrideScaleValues = [0.9]\n", "one value per speed"),
    ("[gait]\nstrideScaleSpeeds = [0.4, 0.2]\nstrideScaleValues = [0.9, 0.9]\n", "increasing"),
    ("[gait]\nstrideScaleValues = [0.9, 3.0]\n", r"\[0.5, 1.5\]"),
    ("[gait]\nstrideScaleYInward = 0.1\n", "gait.strideScaleYInward"),
])
def test_bad_stride_scale_tables_name_the_field(tmp_path, text, match):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError, match=match):
        load_params(f)


def test_stride_scale_is_the_table_interpolated_and_constant_beyond():
    """stride_scale_x against hand-computed values; empty tables fall back to strideScaleX."""
    from naokit.walk.footsteps import stride_scale_x

    p = WalkParams()
    p.gait.strideScaleSpeeds, p.gait.strideScaleValues = [0.2, 0.3, 0.4], [0.8, 0.9, 1.1]
    assert stride_scale_x(p, 0.0) == pytest.approx(0.8)
    assert stride_scale_x(p, 0.25) == pytest.approx(0.85)
    assert stride_scale_x(p, 0.35) == pytest.approx(1.0)
    assert stride_scale_x(p, 0.5) == pytest.approx(1.1)
    p.gait.strideScaleSpeeds, p.gait.strideScaleValues = [], []
    assert stride_scale_x(p, 0.35) == pytest.approx(p.gait.strideScaleX)
