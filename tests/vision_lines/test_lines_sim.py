"""End to end on honest shots: MuJoCo renders the field lines from the simulated robot with hidden faults
drawn like real robots; the calibration sees only the shot set (images, measured joints, IMU). Judged on
the injected truth (ground_truth.json). Slow: renders 20 images and fits twice."""

import json
import math
import shutil

import numpy as np
import pytest
import yaml

from naokit.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def line_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("lines") / "robot"
    assert main(["camera", "shoot", "--sim", "--seed", "7", "--kind", "lines", "--out", str(out)]) == 0
    return out


def test_field_lines_recover_the_injected_offsets(line_set, capsys):
    capsys.readouterr()
    assert main(["camera", "calibrate", str(line_set), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["method"] == "lines" and d["robot_seconds"] <= 90
    err = np.array([d["offsets_deg"][n] - d["true_offsets_deg"][n] for n in d["params"]])
    # the targets: <= 0.1 deg RMS, <= 0.25 deg worst per offset
    assert math.sqrt(np.mean(err**2)) <= 0.1 and np.max(np.abs(err)) <= 0.25, err
    assert d["near_px_after"] < d["near_px_before"] and d["far_px_after"] < d["far_px_before"]
    assert set(d["observability"]) >= set(d["params"]) | {"PoseYaw", "PoseZ", "PoseYawRate"}
    assert (line_set / "camera_calibration.toml").exists()


def test_robot_not_at_the_stated_pose_is_refused(line_set, tmp_path, capsys):
    d = tmp_path / "moved"
    shutil.copytree(line_set, d)
    (d / "camera_calibration.toml").write_text("# good\n")
    desc = yaml.safe_load((d / "shots.yaml").read_text())
    desc["robot_pose"]["x_m"] -= 1.2
    desc["robot_pose"]["yaw_deg"] += 20.0
    (d / "shots.yaml").write_text(yaml.safe_dump(desc))
    assert main(["camera", "calibrate", str(d)]) == 2
    assert "not at the stated pose" in capsys.readouterr().err
    assert (d / "camera_calibration.toml").read_text() == "# good\n"


def test_degenerate_parameter_set_is_refused(line_set, capsys):
    assert main(["camera", "calibrate", str(line_set), "--params", "all", "--calibration",
                 str(line_set / "other.toml")]) == 2
    assert "degenerate parameter set" in capsys.readouterr().err
    assert not (line_set / "other.toml").exists()


def test_fitted_per_pose_readings_follow_the_true_reading_errors(line_set):
    """The readings model's per-pose HeadYaw / HeadPitch errors against the simulator's truth
    (true joint angle - recorded reading, per pose; the constant part is the encoder offset, which
    the robot yaw and the camera tilts carry, so both are compared without their means)."""
    from naokit.vision.matrix.lines import calibrate_lines
    from naokit.vision.matrix.shots import load_shot_set

    ss = load_shot_set(line_set)
    truth = {s["image"]: s["head_true_rad"] for s in json.loads((line_set / "ground_truth.json").read_text())["shots"]}
    recorded = {s.image: (s.head_yaw, s.head_pitch) for s in ss.shots}
    res = calibrate_lines(ss, "hulks9")
    assert res.readings == "modelled" and len(res.pose_readings) >= 10
    fitted = np.array([r[:2] for _, r in res.pose_readings])
    true = np.array([[math.degrees(truth[imgs[0]][i] - recorded[imgs[0]][i]) for i in range(2)]
                     for imgs, _ in res.pose_readings])
    true -= true.mean(axis=0)
    assert np.corrcoef(fitted[:, 0], true[:, 0])[0, 1] > 0.6  # HeadYaw: the pans' nuisance
    assert np.corrcoef(fitted[:, 1], true[:, 1])[0, 1] > 0.3


def test_a_fit_leaves_the_callers_observations_as_recorded(line_set):
    """The fit replaces each observation's shot by its fitted readings while it runs; a caller that
    fits the same observations twice (the line bench: several parameter sets and reading models)
    must get the recorded readings back, and the same answer."""
    from naokit.vision.matrix.lines import (
        MAX_FIT_POINTS_PER_SHOT,
        build_line_observations,
        calibrate_lines,
    )
    from naokit.vision.matrix.shots import load_shot_set

    ss = load_shot_set(line_set)
    obs, _ = build_line_observations(ss)
    obs = [o.thinned(MAX_FIT_POINTS_PER_SHOT) for o in obs]  # already thin: the fit uses these objects
    recorded = [o.shot for o in obs]
    first = calibrate_lines(ss, "hulks9", observations=obs)
    assert [o.shot for o in obs] == recorded
    second = calibrate_lines(ss, "hulks9", observations=obs)
    assert second.offsets == pytest.approx(first.offsets, abs=1e-9)
