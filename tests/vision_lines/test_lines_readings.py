"""The per-pose readings model of the field-line fit and the sweep-design prediction, against
independent truth: a dense finite-difference Jacobian, and the geometry of pan vs robot yaw (one
view tilt per camera leaves them degenerate - four observables, five unknowns)."""

import math

import numpy as np
import pytest

from naokit.field import load_field
from naokit.vision.adapters.sim_shots import intrinsics_of_render, standard_pose
from naokit.vision.matrix.lines import LineProblem
from naokit.vision.matrix.sweep import PLAN_ROWS, plan_sweep
from naokit.vision.matrix.sweep_design import _design_shots, predict

FIELD = load_field("hsl2026-small")
POSE = standard_pose("hsl2026-small")
K = intrinsics_of_render(640, 480)


def test_grouped_reading_jacobian_equals_the_dense_one():
    poses = [(-0.6, 0.15), (0.0, 0.15), (0.6, -0.15), (0.3, 0.45)]
    obs = [o.thinned(40) for o in _design_shots(FIELD, POSE, poses, K, 3.3, 0.0)]
    prob = LineProblem(obs, FIELD, POSE, ("CameraPan_top", "CameraRoll_bottom", "BodyTilt"))
    prob.enable_readings(prior_px=0.5)
    assert prob.n_groups == len(poses) and prob.n_params == 3 + prob.n_pose + 4 * len(poses)
    x = np.random.default_rng(3).normal(0.0, math.radians(0.3), prob.n_params)
    x[3:3 + prob.n_pose] = 0.0
    grouped = prob.jacobian(x, step=1e-6, central=True)
    dense = np.zeros_like(grouped)
    for i in range(len(x)):  # one column at a time: no grouping at all
        d = np.zeros_like(x)
        d[i] = 1e-6 * max(1.0, abs(x[i])) if i < prob.n_global else 1e-6
        dense[:, i] = (prob.residuals(x + d) - prob.residuals(x - d)) / (2 * d[i])
    assert np.abs(grouped - dense).max() <= 1e-3 * np.abs(dense).max()
    # a pose's readings move only its own images and its own prior
    assert np.count_nonzero(grouped[:, prob.n_global:]) < 0.5 * grouped[:, prob.n_global:].size


def test_one_view_tilt_per_camera_leaves_pan_and_yaw_degenerate():
    one_row = plan_sweep(FIELD, POSE, K, rows=((-0.15, ("top", "bottom")),))  # both cameras see lines
    planned = plan_sweep(FIELD, POSE, K, rows=PLAN_ROWS)
    flat, wide = predict(FIELD, POSE, one_row, K), predict(FIELD, POSE, planned, K)
    assert flat.images_with_lines["top"] >= 3 and flat.images_with_lines["bottom"] >= 3
    assert flat.theta_span_deg["top"] == pytest.approx(0.0, abs=1e-9)
    # only the cameras' parallax about the neck breaks the degeneracy of a single view tilt
    assert min(abs(c) for c in flat.pan_yaw_correlation.values()) > 0.99
    assert max(abs(c) for c in wide.pan_yaw_correlation.values()) < min(abs(c) for c in flat.pan_yaw_correlation.values())
    assert wide.worst_pan_std_deg() < 0.5 * flat.worst_pan_std_deg()
    # modelling the per-pose readings can only help the estimate (the noise model is the truth here)
    for pr in (flat, wide):
        for n in pr.names:
            if n.startswith("Camera"):
                assert pr.std_modelled_deg[n] <= pr.std_deg[n] * 1.001, n
