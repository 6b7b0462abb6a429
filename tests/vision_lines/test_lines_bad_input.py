"""Bad input of the field-line calibration: a clear message naming the cause, nothing written over a
good calibration file."""

import cv2
import numpy as np
import pytest
import yaml

from naokit.cli import main
from naokit.errors import InputError
from naokit.vision.matrix.shots import load_shot_set


def _set(tmp_path, images, pose=True):
    d = tmp_path / "set"
    d.mkdir()
    shots = []
    for k, img in enumerate(images):
        name = f"s{k}.png"
        cv2.imwrite(str(d / name), img[..., ::-1])
        shots.append({"image": name, "camera": "top" if k % 2 == 0 else "bottom", "head_yaw_deg": 10.0 * k,
                      "head_pitch_deg": 20.0, "torso": {"roll_deg": 0.0, "pitch_deg": 0.0, "height_m": 0.31}})
    desc = {"format": "naokit-camera-shots/1", "kind": "lines", "field": "hsl2026-small",
            "cameras": {"top": {"width": 160, "height": 120, "hfov_deg": 60.9, "vfov_deg": 47.6},
                        "bottom": {"width": 160, "height": 120, "hfov_deg": 60.9, "vfov_deg": 47.6}},
            "shots": shots}
    if pose:
        desc["robot_pose"] = {"x_m": 2.7, "y_m": 2.7, "yaw_deg": -57.0}
    (d / "shots.yaml").write_text(yaml.safe_dump(desc))
    return d


def _green(n=6):
    img = np.zeros((120, 160, 3), np.uint8)
    img[:] = (40, 150, 50)
    return [img.copy() for _ in range(n)]


def test_no_lines_visible_refused_and_good_file_kept(tmp_path, capsys):
    d = _set(tmp_path, _green())
    good = d / "camera_calibration.toml"
    good.write_text("# a good calibration\n")
    assert main(["camera", "calibrate", str(d), "--no-overlays"]) == 2
    err = capsys.readouterr().err
    assert "no line points" in err or "no field lines" in err
    assert good.read_text() == "# a good calibration\n"
    assert not (d / "calibration" / "report.json").exists()


def test_missing_pose_and_wrong_method(tmp_path, capsys):
    d = _set(tmp_path, _green(2), pose=False)
    with pytest.raises(InputError, match="robot_pose"):
        load_shot_set(d)
    assert main(["camera", "calibrate", str(d)]) == 2
    assert "robot_pose" in capsys.readouterr().err


def test_lines_set_with_chessboard_method(tmp_path, capsys):
    d = _set(tmp_path, _green(2))
    assert main(["camera", "calibrate", str(d), "--method", "chessboard"]) == 2
    assert "no chessboards" in capsys.readouterr().err


def test_too_few_samples(tmp_path, capsys):
    imgs = _green(2)
    for img in imgs:
        img[60:63, 10:150] = 255  # a line in only two images
    d = _set(tmp_path, imgs)
    assert main(["camera", "calibrate", str(d)]) == 2
    assert "too few samples" in capsys.readouterr().err


def test_unknown_parameter_set(tmp_path, capsys):
    d = _set(tmp_path, _green(2))
    assert main(["camera", "calibrate", str(d), "--params", "bhuman7"]) == 2
    assert "unknown" in capsys.readouterr().err


def test_unknown_readings_model_and_api_refusal(tmp_path, capsys):
    d = _set(tmp_path, _green(2))
    assert main(["camera", "calibrate", str(d), "--readings", "guessed"]) == 2
    err = capsys.readouterr().err
    assert "--readings" in err and "Traceback" not in err
    from naokit.vision.matrix.lines import calibrate_lines

    with pytest.raises(InputError, match="--readings"):
        calibrate_lines(load_shot_set(d), "hulks9", readings="guessed")
