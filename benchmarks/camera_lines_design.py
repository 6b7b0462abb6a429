"""Pan vs robot yaw as a function of the head sweep's pitch range: the field-line fit's predicted
observability per sweep, before any robot moves (`naokit.vision.matrix.sweep_design.predict`).

    naokit bench camera_lines_design

Per sweep (hsl2026-small, the standard calibration pose; head poses from
`naokit.vision.matrix.sweep.plan_sweep` with the pitch rows named, or the fixed B-Human / NaoTH
sweeps): the images that show lines, the spread of each camera's view tilt over them, the
correlation of each camera pan with the robot's yaw (the estimator's own definition, from J'J) and
the predicted standard deviation of the worse pan under the per-pose reading noise
(`PoseNoise`: 0.04 deg per head joint and IMU pitch, 0.5 px per point), once with the recorded
readings taken as exact (`readings=fixed`, the previous model) and once with the per-pose readings
fitted with their prior (`modelled`, the default). A plan computed from the field model through
the nominal chain - the estimator's own model, so these are predictions, never evidence: the
sweeps and models are judged on MuJoCo-rendered images (`camera_lines_day`, `camera_lines_bench`).
No robot seeds: the prediction is deterministic.
"""

from __future__ import annotations

import math

from naokit.benchmark import run_script, tables_text

VARIANTS = (
    ("bhuman5", "B-Human: 5 pans at one pitch per camera (bottom -0.25, top 0.38 rad)", None),
    ("rows 2", "planned, 2 pitch rows -0.15 / 0.15 rad", ((-0.15, ("top", "bottom")), (0.15, ("top", "bottom")))),
    ("rows 4 narrow", "planned, 4 rows -0.30 .. 0.30 rad",
     ((-0.30, ("bottom",)), (-0.10, ("top", "bottom")), (0.10, ("top", "bottom")), (0.30, ("top",)))),
    ("planned", "planned (default), 4 rows -0.45 .. 0.45 rad", "default"),
    ("rows 5 wide", "planned, 5 rows -0.65 .. 0.50 rad (HeadPitch's range at HeadYaw 0)",
     ((-0.65, ("bottom",)), (-0.40, ("bottom",)), (-0.15, ("top", "bottom")), (0.15, ("top", "bottom")),
      (0.50, ("top",)))),
    ("serpentine", "NaoTH-style serpentine: 9 pans x 4 pitches -0.30 .. 0.45 rad", None),
)
SECONDS_PER_POSE = 3.3  # the planned sweep's robot time per head pose (66 s / 20 poses, day robot 1)


def run(args, progress) -> dict:
    from naokit.field import DEFAULT_FIELD, load_field
    from naokit.vision.adapters.sim_shots import intrinsics_of_render, standard_pose, sweep_poses
    from naokit.vision.matrix.sweep import PLAN_ROWS, plan_sweep
    from naokit.vision.matrix.sweep_design import PoseNoise, predict

    fld = load_field(DEFAULT_FIELD)
    pose = standard_pose(DEFAULT_FIELD)
    K = intrinsics_of_render(640, 480)
    rows, raw = [], []
    for key, label, plan in VARIANTS:
        progress(f"sweep {key} ...")
        if plan is None:
            poses = sweep_poses(key, DEFAULT_FIELD, pose, K)
        else:
            poses = plan_sweep(fld, pose, K, rows=PLAN_ROWS if plan == "default" else plan)
        pr = predict(fld, pose, poses, K, noise=PoseNoise(), seconds_per_pose=SECONDS_PER_POSE)
        pitches = [p for _, p in poses]
        worst_fixed = pr.worst_pan_std_deg()
        worst_mod = max(v for n, v in pr.std_modelled_deg.items() if n.startswith("CameraPan"))
        rows.append([label, len(poses), round(math.degrees(max(pitches) - min(pitches)), 1),
                     round(pr.theta_span_deg.get("top", 0.0), 1), round(pr.theta_span_deg.get("bottom", 0.0), 1),
                     round(abs(pr.pan_yaw_correlation.get("top", float("nan"))), 3),
                     round(abs(pr.pan_yaw_correlation.get("bottom", float("nan"))), 3),
                     round(worst_fixed, 3), round(worst_mod, 3)])
        raw.append({"sweep": key, "poses": [[round(y, 4), round(p, 4)] for y, p in poses],
                    "images_with_lines": pr.images_with_lines, "std_fixed_deg": pr.std_deg,
                    "std_modelled_deg": pr.std_modelled_deg, "pan_yaw_correlation": pr.pan_yaw_correlation})
    table = {"name": "pitch_span", "title": "Predicted pan / robot-yaw separation per head sweep (hsl2026-small, "
             "standard pose; per-pose noise 0.04 deg per head joint and IMU pitch, 0.5 px per point) - a plan "
             "from the field model, not a measurement",
             "columns": ["sweep", "head poses", "head pitch span [deg]", "top view-tilt span [deg]",
                         "bottom view-tilt span [deg]", "|corr(pan_top, robot yaw)|", "|corr(pan_bottom, robot yaw)|",
                         "predicted worst pan std, readings fixed [deg]", "predicted worst pan std, readings modelled [deg]"],
             "rows": rows}
    return {"command": "naokit bench camera_lines_design", "seeds": [], "scene_set": f"{DEFAULT_FIELD}, standard pose "
            "(1.5 m out from the goal-area corner), nominal chain (prediction)", "sweeps": raw, "tables": [table]}


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, None, run, tables_text, seed_default=None))
