"""The day's camera-matrix stage: field-line calibration (report 3.2 without a chessboard).

The robot stands at the calibration pose (`naokit.vision.adapters.sim_shots.standard_pose`),
sweeps its head (the `planned` sweep: 4 head-pitch rows x 5 yaws where the field model shows
lines, `naokit.vision.matrix.sweep`) and takes both cameras' images with the camera
settings the camera-settings stage tuned; `naokit.vision.matrix.lines.calibrate_lines` fits the
`hulks9` offsets (body roll/tilt, roll/tilt/pan of each camera, plus the robot's yaw, and every
head pose's reading errors - `readings=modelled`: where the head rests in the gears' play moves all
points of a pose together and, unmodelled, reached the pans through their near-degeneracy with
the robot's yaw) so that the detected line points fall on the field model's lines - what `naokit
camera calibrate --method lines` runs. On the simulator the images are MuJoCo renders of the robot as it stands
(honest shots: the estimator's chain model never draws them) and the errors are judged against
the hidden truth in the fitted parameterisation (`equivalent_line_truth`: the mounting faults,
plus what BodyRoll/BodyTilt must also carry from one stance - the accelerometer bias's tilt of the
IMU reading and a HeadYaw encoder offset's roll/pitch on the leaning torso; both are in
`camera-matrix/shots/ground_truth.json` and reported as `imu_tilt_error_deg` and
`mounting_deg`).

Overlays (`camera-matrix/overlay_*.jpg`): the detected line points (green), the field lines
projected with no correction at the stated pose (red) and with the fitted offsets and pose
(blue).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

OVERLAY_SHOTS = 4  # per camera (the report shows a few)
_SH = 4  # fractional bits of the sub-pixel drawing


def _p(q) -> tuple[int, int]:
    return (int(round(q[0] * (1 << _SH))), int(round(q[1] * (1 << _SH))))


def _overlays(ss, res, ctx) -> list[str]:
    import cv2

    from naokit.field import load_field
    from naokit.fileio import atomic_write_bytes
    from naokit.vision.matrix.camera_matrix import check_offsets
    from naokit.vision.matrix.lines import LineProblem, build_line_observations

    obs, _ = build_line_observations(ss)
    fld = load_field(ss.field_name)
    x, y, yaw = ss.robot_pose
    dx, dy, dyaw = res.pose_correction
    before = LineProblem(obs, fld, (x, y, yaw), res.names)
    after = LineProblem(obs, fld, (x + dx, y + dy, yaw + dyaw), res.names)
    zero, final = check_offsets({}), dict(res.offsets)
    names: list[str] = []
    for cam in ("top", "bottom"):
        ks = [k for k, o in enumerate(before.observations) if o.shot.camera == cam]
        for k in ks[:: max(1, len(ks) // OVERLAY_SHOTS)][:OVERLAY_SHOTS]:
            o = before.observations[k]
            img = cv2.imread(str(ss.image_path(o.shot)), cv2.IMREAD_COLOR)
            for prob, off, colour in ((before, zero, (0, 0, 255)), (after, final, (255, 80, 0))):
                pa, pb = prob.projected_segments(k, off)
                for a, b in zip(pa, pb, strict=True):
                    if np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and max(np.abs(a).max(), np.abs(b).max()) < 1e5:
                        cv2.line(img, _p(a), _p(b), colour, 1, cv2.LINE_AA, _SH)
            for q in o.pixels:
                cv2.circle(img, _p(q), 2 << _SH, (0, 200, 0), 1, cv2.LINE_AA, _SH)
            d_b = before.distances(k, zero, o.pixels)
            d_a = after.distances(k, final, o.pixels)
            text = f"{o.shot.image}: median {np.median(d_b):.1f} px before, {np.median(d_a):.2f} px after"
            cv2.putText(img, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
            cv2.putText(img, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
            name = f"camera-matrix/overlay_{Path(o.shot.image).stem}.jpg"
            ok, jpg = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 85])
            atomic_write_bytes(ctx.root / name, jpg.tobytes())
            names.append(name)
    return names


def camera_matrix(ctx, inputs):
    from naokit.day.artefacts import CameraCalibration, CameraSettings
    from naokit.day.pipeline import StageOutput
    from naokit.vision.matrix.lines import (
        DEFAULT_PARAM_SET,
        calibrate_lines,
        equivalent_line_truth,
        line_truth,
    )

    settings = inputs[CameraSettings].settings
    d = ctx.folder("camera-matrix")
    ctx.say("   head sweep at the calibration pose, field-line images with the tuned camera settings ...")
    ss = ctx.robot.shoot_lines(d / "shots", settings)
    ctx.say(f"   field-line calibration ({DEFAULT_PARAM_SET}) from {len(ss.shots)} images ...")
    res = calibrate_lines(ss, DEFAULT_PARAM_SET)
    overlays = _overlays(ss, res, ctx)
    names = list(res.names)
    numbers: dict[str, Any] = {
        "method": "lines", "params": DEFAULT_PARAM_SET, "fitted": names, "shots": len(ss.shots),
        "shots_used": res.shots_used, "shots_without_lines": res.shots_without_lines,
        "points_used": res.points_used, "robot_seconds": ss.robot_seconds,
        "rms_px_before": res.rms_px_before, "rms_px_after": res.rms_px_after,
        "near_px_before": res.near_px_before, "near_px_after": res.near_px_after,
        "far_px_before": res.far_px_before, "far_px_after": res.far_px_after,
        "robot_yaw_correction_deg": math.degrees(res.pose_correction[2]),
        "readings": res.readings, "reading_rms_deg": res.reading_rms_deg,
        "pan_yaw_correlation": dict(res.pan_yaw_correlation),
        "std_deg": {n: res.observability.std_deg[n] for n in names},
        "observability": res.observability.to_dict(), "condition": res.observability.condition,
        "estimated_deg": {n: math.degrees(res.offsets[n]) for n in names}, "overlays": overlays}
    truth = ctx.robot.camera_truth() if ctx.sim else None
    if truth is not None:  # simulator: errors against the hidden truth, in the fitted parameterisation
        gt = ss.read_ground_truth() or {}
        lt = line_truth(gt) if "offsets_deg" in gt else {"torso_attitude": None, "imu_tilt_error": None}
        eq = equivalent_line_truth(truth, names, lt["torso_attitude"], lt["imu_tilt_error"])
        numbers["mounting_deg"] = {n: math.degrees(v) for n, v in equivalent_line_truth(truth, names).items()}
        if lt["imu_tilt_error"] is not None:
            numbers["imu_tilt_error_deg"] = {"roll": math.degrees(lt["imu_tilt_error"][0]),
                                             "pitch": math.degrees(lt["imu_tilt_error"][1])}
        err = {n: math.degrees(res.offsets[n] - eq[n]) for n in names}
        numbers["true_deg"] = {n: math.degrees(eq[n]) for n in names}
        numbers["offset_error_deg"] = err
        numbers["max_offset_error_deg"] = max(abs(v) for v in err.values())
        numbers["rms_offset_error_deg"] = math.sqrt(sum(v * v for v in err.values()) / len(err))
        numbers["max_true_offset_deg"] = max(abs(v) for v in numbers["true_deg"].values())
    summary = (f"field lines ({DEFAULT_PARAM_SET}) on {res.shots_used} images, {res.points_used} points: "
               f"{res.rms_px_before:.1f} -> {res.rms_px_after:.2f} px RMS"
               + (f", worst offset error {numbers['max_offset_error_deg']:.3f} deg" if truth is not None else ""))
    cal = CameraCalibration(dict(res.offsets), names,
                            {"solver": "lines-lsq", "params": DEFAULT_PARAM_SET, "robot": ss.robot,
                             "rms_px_before": res.rms_px_before, "rms_px_after": res.rms_px_after})
    return StageOutput([cal], summary, numbers)
