"""Odometry correction table (report 4.1): building, interpolation, correction, broken tables."""

import json
import math

import numpy as np
import pytest
from scipy import stats

from naokit.cli import main
from naokit.errors import InputError
from naokit.walk.odometry_lut import FORMAT, best_ratio, build_lut, evaluate, expected_abs, load_lut


def _walks(rng, rate_deg_per_m, sigma_deg, n):
    """n walks of about 1 m with a known heading bias per metre plus normal scatter per walk."""
    d = rng.uniform(0.9, 1.1, n)
    return [(float(rate_deg_per_m * di + rng.normal(0.0, sigma_deg)), float(di)) for di in d]


def test_table_recovers_a_known_heading_bias_per_metre_and_leaves_only_the_scatter():
    rng = np.random.default_rng(7)
    truth = {100.0: 6.0, 200.0: 4.0, 300.0: 2.0}  # deg per m, linear in speed: 8 - 0.02 v
    sigma = 0.8
    survey = {v: _walks(rng, r, sigma, 40) for v, r in truth.items()}
    lut = build_lut(survey)  # auto
    assert lut.model in ("linear", "speed")
    for row in lut.rows:
        assert abs(row.heading_error_deg_per_m - truth[row.speed_mm_s]) < 3 * row.se_deg_per_m + 1e-9
        # standard error of a mean of 40 walks, or of a straight line through 3 x 40 walks at 100/200/300
        se = sigma / math.sqrt(40) if lut.model == "speed" else \
            sigma * math.sqrt(1 / 120 + (row.speed_mm_s - 200.0) ** 2 / (80 * 100.0 ** 2))
        assert row.se_deg_per_m == pytest.approx(se, rel=0.25)
    assert lut.rate(150.0)[0] == pytest.approx(5.0, abs=0.3)
    held = {v: _walks(rng, r, sigma, 400) for v, r in truth.items()}
    res = evaluate(lut, held)
    # before: the folded normal of bias + scatter; after: what is left is the scatter, E|N(0, sigma)|
    floor = stats.foldnorm(0.0, scale=sigma).mean()
    assert res["heading_error_after_deg"] == pytest.approx(floor, rel=0.1)
    assert res["scatter_floor_deg"] == pytest.approx(floor, rel=0.1)
    assert res["heading_error_before_deg"] == pytest.approx(4.0, rel=0.05)
    assert res["systematic_before_deg"] == pytest.approx(math.sqrt((36 + 16 + 4) / 3), rel=0.05)
    assert res["systematic_after_deg"] < 3 * res["systematic_after_se_deg"] + 0.05


def test_pure_scatter_cannot_be_halved_and_best_ratio_predicts_it():
    # bias equal to the scatter: even a perfect table leaves E|N(0,s)| / E|N(s,s)| of the error
    for mu in (0.5, 1.0, 3.0):
        assert expected_abs(mu, 1.3) == pytest.approx(stats.foldnorm(mu / 1.3, scale=1.3).mean(), rel=1e-9)
    rng = np.random.default_rng(11)
    survey = {100.0: _walks(rng, 1.0, 1.0, 2000), 200.0: _walks(rng, 1.0, 1.0, 2000)}
    exact = stats.foldnorm(0.0, scale=1.0).mean() / stats.foldnorm(1.0, scale=1.0).mean()
    assert best_ratio(survey) == pytest.approx(exact, rel=0.05)
    assert exact > 0.5
    lut = build_lut(survey)
    held = {v: _walks(rng, 1.0, 1.0, 2000) for v in survey}
    res = evaluate(lut, held)
    assert res["heading_error_after_deg"] / res["heading_error_before_deg"] == pytest.approx(exact, rel=0.08)


def test_auto_pools_the_speeds_when_they_do_not_differ():
    rng = np.random.default_rng(3)
    survey = {v: _walks(rng, -5.0, 3.0, 8) for v in (100.0, 200.0, 300.0)}
    lut = build_lut(survey)
    assert lut.model == "constant"
    assert set(lut.cv_rmse_deg_per_m) == {"speed", "linear", "constant"}
    rates = {r.heading_error_deg_per_m for r in lut.rows}
    assert len(rates) == 1
    with pytest.raises(InputError, match="unknown model"):
        build_lut(survey, model="spline")
    with pytest.raises(InputError, match="linear"):
        build_lut({100.0: [(1.0, 1.0), (2.0, 1.0)]}, model="linear")


def test_table_is_the_mean_error_per_metre_and_corrects_a_walk_with_that_error(tmp_path):
    # survey: at 100 mm/s the odometry over-reports the heading by 2 deg per m, at 300 by -4
    survey = {100.0: [(2.0, 1.0), (2.2, 1.1), (1.8, 0.9)], 300.0: [(-4.0, 1.0), (-3.6, 0.9)]}
    lut = build_lut(survey, robot="r", offsets="factory", model="speed")
    assert [r.speed_mm_s for r in lut.rows] == [100.0, 300.0]
    assert lut.rows[0].heading_error_deg_per_m == pytest.approx(2.0)
    assert lut.rows[1].heading_error_deg_per_m == pytest.approx(-4.0)
    # linear in between, held beyond the ends (and flagged)
    assert lut.rate(200.0) == (pytest.approx(-1.0), False)
    assert lut.rate(50.0) == (pytest.approx(2.0), True)
    assert lut.rate(400.0) == (pytest.approx(-4.0), True)
    # a 1.5 m walk at 100 mm/s with the systematic error + 0.1 deg of scatter: only the scatter is left
    assert lut.corrected_heading_error(3.1, 100.0, 1.5) == pytest.approx(0.1)
    f = lut.save(tmp_path / "lut.json")
    again = load_lut(f)
    assert again.rows == lut.rows and again.offsets == "factory"


@pytest.mark.parametrize("content,match", [
    ("not json", "not a readable JSON"),
    (json.dumps({"format": "other", "version": 1, "rows": []}), "not an odometry table"),
    (json.dumps({"format": FORMAT, "version": 7, "rows": []}), "version"),
    (json.dumps({"format": FORMAT, "version": 1, "rows": []}), "no rows"),
    (json.dumps({"format": FORMAT, "version": 1, "rows": [{"speed_mm_s": 100, "heading_error_deg_per_m": "x"}]}),
     "finite number"),
    (json.dumps({"format": FORMAT, "version": 1, "rows": [{"speed_mm_s": -1, "heading_error_deg_per_m": 1}]}),
     "positive"),
    (json.dumps({"format": FORMAT, "version": 1, "rows": [{"mode": "hop", "speed_mm_s": 1, "heading_error_deg_per_m": 1}]}),
     "unknown mode"),
    (json.dumps({"format": FORMAT, "version": 1, "rows": [{"speed_mm_s": 100, "heading_error_deg_per_m": 1},
                                                          {"speed_mm_s": 100, "heading_error_deg_per_m": 2}]}),
     "twice"),
])
def test_a_broken_table_is_a_clear_error(tmp_path, content, match):
    f = tmp_path / "lut.json"
    f.write_text(content)
    with pytest.raises(InputError, match=match):
        load_lut(f)


def test_cli_broken_table_exits_2_before_walking(tmp_path, capsys):
    f = tmp_path / "lut.json"
    f.write_text("{")
    assert main(["walk", "odometry", "--apply-lut", str(f), "--json"]) == 2
    out = capsys.readouterr()
    assert "lut.json" in json.loads(out.out)["error"] and "Traceback" not in out.err
    assert main(["walk", "odometry", "--apply-lut", str(tmp_path / "missing.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not found" in err[0]
    f.write_text(json.dumps({"format": FORMAT, "version": 1, "rows": [{"speed_mm_s": 100, "heading_error_deg_per_m": None}]}))
    assert main(["walk", "odometry", "--apply-lut", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "finite number" in err[0]


def test_survey_with_every_walk_fallen_builds_nothing():
    with pytest.raises(InputError, match="nothing to build"):
        build_lut({100.0: []})


@pytest.mark.slow
def test_table_from_survey_halves_the_heading_error_on_heldout_walks(tmp_path, capsys):
    f = tmp_path / "lut.json"  # the report's table: for the odometry whose rotation comes from the legs
    assert main(["walk", "odometry", "--speeds", "150", "--runs", "2", "--seed", "3", "--out", str(f), "--rotation", "legs",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rotation"] == "legs"
    assert main(["walk", "odometry", "--speeds", "150", "--runs", "2", "--seed", "3", "--apply-lut", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rotation"] == "legs" and out["heading_error_legs_deg"] == out["heading_error_before_deg"]
    assert out["heading_error_after_deg"] <= 0.5 * out["heading_error_before_deg"]
    # the rotation from the gyro on the same walks sees the turn: below the legs' without any table
    assert out["heading_error_gyro_deg"] < 0.5 * out["heading_error_before_deg"]
    assert main(["walk", "odometry", "--speeds", "150", "--runs", "1", "--apply-lut", str(f), "--rotation", "gyro"]) == 2
    assert "corrects the legs odometry" in capsys.readouterr().err
    # the cause corrected (true offsets as calibration) on the same held-out seeds also beats no correction
    assert out["heading_error_oracle_calibration_deg"] < out["heading_error_before_deg"]
    assert out["scatter_floor_deg"] <= out["heading_error_before_deg"]


def test_judge_and_correlations_on_walk_records():
    """The held-out summary of `naokit walk odometry --apply-lut` on records with a known
    structure: the odometry misses a random part of the true turn (the error is minus the
    unseen turn), so the corrected error correlates fully with the true heading change."""
    from naokit.walk.odometry_experiment import correlations, judge

    rng = np.random.default_rng(5)

    def rec(v, unseen):
        return {"heading_error_deg": 4.0 - unseen, "odometry_distance_m": 1.0, "achieved_speed_mm_s": v * 0.95,
                "duration_s": 1000.0 / v + 4.0, "true_heading_change_deg": -4.0 + unseen,
                "deviation_deg_per_mm": 0.004, "fell": False}

    held = {"plain": {v: [rec(v, u) for u in rng.normal(0, 1.0, 30)] for v in (100.0, 300.0)},
            "oracle": {v: [rec(v, 4.0 + u)  for u in rng.normal(0, 0.5, 10)] for v in (100.0, 300.0)}}
    held["plain"][300.0].append(rec(300.0, 0.0) | {"fell": True, "heading_error_deg": 90.0})
    survey = {v: [rec(v, u) for u in rng.normal(0, 1.0, 30)] for v in (100.0, 300.0)}
    from naokit.walk.odometry_experiment import pairs

    lut = build_lut({v: pairs(rs) for v, rs in survey.items()})
    res = judge(lut, held, survey)
    assert res["falls"] == 1  # counted, and left out of the errors
    assert res["heading_error_before_deg"] == pytest.approx(4.0, abs=0.3)
    assert res["heading_error_after_deg"] == pytest.approx(stats.foldnorm(0.0).mean(), rel=0.25)
    assert res["heading_error_oracle_calibration_deg"] == pytest.approx(stats.foldnorm(0.0, scale=0.5).mean(), rel=0.35)
    assert res["best_ratio_from_survey"] < 0.5
    c = correlations(lut, held["plain"])
    assert c["true_heading_change_deg"] == pytest.approx(-1.0, abs=1e-9)
    assert c["achieved_speed_mm_s"] is None  # no spread within a speed: nothing to correlate
    assert c["walks"] == 60


def _bench_module():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "walk_odometry_lut.py"
    spec = importlib.util.spec_from_file_location("walk_odometry_lut_bench", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_benchmark_report_puts_a_robot_with_bias_below_its_scatter_among_the_hard_cases():
    """The benchmark's tables from walk records with a known structure: robot 11 has a bias of
    4 scatters (a table halves its error), robot 12 a bias of half a scatter (nothing can)."""
    import argparse

    bench = _bench_module()
    rng = np.random.default_rng(9)

    def recs(bias, sigma, n, v):
        return [{"heading_error_deg": float(bias + rng.normal(0, sigma)), "odometry_distance_m": 1.0,
                 "achieved_speed_mm_s": 0.8 * v + float(rng.normal(0, 3)), "duration_s": 1000.0 / v + 4.0,
                 "true_heading_change_deg": 0.0, "deviation_deg_per_mm": 0.003, "fell": False,
                 # the gyro rotation: no bias, a quarter of the legs' scatter
                 "gyro_heading_error_deg": float(rng.normal(0, 0.5)), "gyro_fallback": False} for _ in range(n)]

    a = argparse.Namespace(robots=[11, 12], speeds=[100, 300], runs=40, survey_runs=40, oracle_runs=10, distance=1000.0,
                           tuning_robots=[], legs_method="sensors", legs_runs=0, realism="realistic",
                           realism_off=[], noise_scale=1.0)
    per_robot = []
    for robot, bias in ((11, 8.0), (12, 1.0)):
        survey = {float(v): recs(bias, 2.0, 40, v) for v in a.speeds}
        held = {"plain": {float(v): recs(bias, 2.0, 40, v) for v in a.speeds},
                "oracle": {float(v): recs(0.0, 2.0, 10, v) for v in a.speeds}}
        per_robot.append(bench.robot_result(a, robot, survey, held))
    res = bench._report(a, per_robot)
    json.dumps(res, allow_nan=False)  # strict JSON, as `naokit bench` saves it
    tables = {t["name"]: t for t in res["tables"]}
    cols = tables["heading"]["columns"]
    rows = {r[0]: dict(zip(cols, r, strict=True)) for r in tables["heading"]["rows"]}
    assert rows[11]["case"] == "easy" and rows[12]["case"] == "hard"
    assert rows[11]["with / without"] < 0.5 < rows[12]["with / without"]
    # the best ratio predicted from the survey: folded-normal means, E|N(0,2)| / E|N(1,2)| for robot 12
    assert rows[12]["best ratio (survey)"] == pytest.approx(
        stats.foldnorm(0.0, scale=2.0).mean() / stats.foldnorm(0.5, scale=2.0).mean(), abs=0.08)
    summary = {r[0]: r for r in tables["summary"]["rows"]}
    assert summary["held-out robots, easy (best ratio <= 0.5)"][1] == "11"
    assert summary["held-out robots, hard (best ratio > 0.5)"][1] == "12"
    assert 0.3 < res["survey_heldout_rms_z"] < 2.0  # same distribution: differences are chance
    # the rotation tables: the gyro's error is E|N(0, 0.5)| on both robots, below what the table leaves
    rc = tables["rotation"]["columns"]
    rot = {r[0]: dict(zip(rc, r, strict=True)) for r in tables["rotation"]["rows"]}
    for robot in (11, 12):
        assert rot[robot]["gyro rotation"] == pytest.approx(stats.foldnorm(0.0, scale=0.5).mean(), rel=0.2)
        assert rot[robot]["gyro rotation"] < rot[robot]["+ table"]
        assert rot[robot]["odometry (legs)"] == rows[robot]["without table [deg]"]
        assert rot[robot]["gyro fallbacks"] == 0
    sc = tables["rotation_summary"]["columns"]
    hard = dict(zip(sc, {r[0]: r for r in tables["rotation_summary"]["rows"]}["held-out robots, hard (best ratio > 0.5)"],
                    strict=True))
    assert hard["table halved"] == "0/1" and hard["gyro halved"] == "1/1"


def test_cli_model_without_out_is_a_clear_error(tmp_path, capsys):
    assert main(["walk", "odometry", "--model", "linear", "--apply-lut", str(tmp_path / "t.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--model" in err[0] and "--out" in err[0]
