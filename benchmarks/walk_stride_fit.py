"""Walking-engine benchmark 'stride_fit': the measurements the speed requests' stride scales are
fitted to (docs/walk.md, "Stride scales").

- forward: the ideal-profile robot (no robot variation) walks straight requests at 100-400 mm/s
  with the planned step = the request (`strideScaleX` 1, no table, no stride feedback); the
  walked/planned ratio r (ground truth, steady state) and 1 / r, and the least-squares line
  through 1 / r over 200-400 mm/s at 0.2 and 0.4 m/s (what `gait.strideScaleSpeeds` /
  `gait.strideScaleValues` hold, rounded);
- sideways: realistic robots walk 133 mm/s to the left with the trailing (inward) step planned to
  its full travel (`strideScaleYInward` 1) and with the default; the true sole separation after the
  trailing steps against `footYDistance`, the inward overshoot as a fraction of the planned travel,
  and the speed error (ground truth).

Robot seeds are tuning seeds (3000.. : the fit's own), not benchmark seeds.

Run: nice .venv/bin/python benchmarks/walk_stride_fit.py [--json] [--seeds 10] [--workers N]
"""

from __future__ import annotations

import math

import numpy as np

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import Job, add_executor_options, run_jobs
from naokit.walk.bench import run_on_executor

SPEEDS = (0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40)
FIT_FROM = 0.20  # [m/s] the line is fitted to the speeds from here on
VY = 0.133


def _forward_job(vx: float, seed: int, seconds: float) -> float:
    from naokit.sim.realism import Realism, use
    from naokit.walk.params import WalkParams
    from naokit.walk.run import walk_with_request

    p = WalkParams()
    p.gait.strideScaleX, p.gait.strideScaleSpeeds, p.gait.strideScaleValues = 1.0, [], []
    p.gait.strideFeedback = False
    with use(Realism.ideal()):
        r = walk_with_request(vx, 0.0, 0.0, seconds, seed=seed, params=p)
    if r.fell:
        return float("nan")
    return float(r.achieved[0] / vx)


def _sideways_job(inward: float | None, seed: int, seconds: float) -> tuple[float, float]:
    """(mean true sole separation after the trailing steps [m], speed error [%])."""
    from naokit.sim.realism import Realism, use
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.params import WalkParams
    from naokit.walk.run import CLEAR_LANE_START

    p = WalkParams()
    if inward is not None:
        p.gait.strideScaleYInward = inward
    with use(Realism.realistic()):
        robot = simio.make_robot(simio.faults_for("zero", seed), CLEAR_LANE_START, seed=seed)
        eng = WalkingEngine(robot, p)
        eng.start()
        eng.set_speed(0.0, VY, 0.0)
        seen, seps, mids = -1, [], []
        for k in range(int(seconds / eng.dt)):
            if eng.cycle().fallen or robot.fallen():
                return float("nan"), float("nan")
            robot.step()
            if eng.gait.steps_taken != seen:  # a step begins: both feet on the floor
                seen = eng.gait.steps_taken
                if k * eng.dt < 4.0:
                    continue
                yaw = simio.true_torso_pose(robot)[2]
                left = robot.true_pose_sole_to_world("left")[:2, 3]
                right = robot.true_pose_sole_to_world("right")[:2, 3]
                d = left - right
                seps.append(-math.sin(yaw) * d[0] + math.cos(yaw) * d[1])
                mids.append((k * eng.dt, 0.5 * (left + right), yaw))
    seps = np.array(seps)
    narrow = seps[seps < p.report.footYDistance + 0.03]
    (t0, m0, y0), (t1, m1, _) = mids[0], mids[-1]
    lateral = -math.sin(y0) * (m1 - m0)[0] + math.cos(y0) * (m1 - m0)[1]
    return float(narrow.mean()), float(100.0 * (lateral / (t1 - t0) / VY - 1.0))


def run(a, progress) -> dict:
    from naokit.walk.params import WalkParams

    p = WalkParams()
    seeds = [3000 + i for i in range(a.seeds)]

    def call(ex):
        jobs = [Job(f"forward/{v}", _forward_job, (v, 3000, a.seconds), seed=3000) for v in SPEEDS]
        jobs += [Job(f"sideways/{w}/{s}", _sideways_job, (w, s, a.seconds), seed=s) for w in (1.0, None) for s in seeds]
        sweep = run_jobs(jobs, ex, close=False)
        if sweep.failures:
            f = sweep.failures[0]
            raise RuntimeError(f"stride_fit job {f['key']} failed: {f['error']}")
        return {"results": sweep.results}

    res = run_on_executor(a, len(SPEEDS) + 2 * len(seeds), call)
    out = res.pop("results")
    ratios, side = out[:len(SPEEDS)], out[len(SPEEDS):]
    v = np.array(SPEEDS)
    inv = 1.0 / np.array(ratios)
    m = v >= FIT_FROM - 1e-9
    slope, icpt = np.polyfit(v[m], inv[m], 1)
    fit = {"at_0.2": round(float(icpt + slope * 0.2), 3), "at_0.4": round(float(icpt + slope * 0.4), 3)}
    fy = p.report.footYDistance
    travel = 2 * VY * p.report.stepDuration
    full, dflt = side[:len(seeds)], side[len(seeds):]
    over = [(fy - s) / travel for s, _ in full]
    rows_s = [[s, round(f[0] * 1000, 1), round(100 * o, 1), round(f[1], 1), round(d[0] * 1000, 1), round(d[1], 1)]
              for s, f, o, d in zip(seeds, full, over, dflt, strict=True)]
    rows_s.append(["mean", round(float(np.mean([f[0] for f in full])) * 1000, 1), round(100 * float(np.mean(over)), 1),
                   round(float(np.mean([f[1] for f in full])), 1), round(float(np.mean([d[0] for d in dflt])) * 1000, 1),
                   round(float(np.mean([d[1] for d in dflt])), 1)])
    return res | {
        "benchmark": "walk_stride_fit", "seeds": {"forward (ideal robot)": "3000", "sideways (realistic)": f"{seeds[0]}..{seeds[-1]}",
                                                  "note": "tuning seeds: the fit's own"},
        "scene_set": "straight request walks from (-5, 3) on the simulator field",
        "forward": [{"speed_m_s": s, "walked_over_planned": r} for s, r in zip(SPEEDS, ratios, strict=True)],
        "fit": fit, "inward_overshoot_mean": float(np.mean(over)),
        "defaults": {"strideScaleSpeeds": p.gait.strideScaleSpeeds, "strideScaleValues": p.gait.strideScaleValues,
                     "strideScaleYInward": p.gait.strideScaleYInward},
        "tables": [
            {"name": "forward", "title": "Forward: walked / planned step, ideal robot (seed 3000), planned step = request, no feedback",
             "columns": ["request [mm/s]", "walked / planned", "scale that walks the request (1 / ratio)", "fitted line"],
             "rows": [[round(s * 1000), round(r, 3), round(1 / r, 3), round(float(icpt + slope * s), 3) if s >= FIT_FROM - 1e-9 else None]
                      for s, r in zip(SPEEDS, ratios, strict=True)]},
            {"name": "sideways", "title": f"Sideways 133 mm/s, realistic robots: trailing foot planned to its full travel vs the default "
                                          f"strideScaleYInward {p.gait.strideScaleYInward} (footYDistance {fy * 1000:.0f} mm, true soles)",
             "columns": ["seed", "separation after trailing step, full travel [mm]", "inward overshoot [% of travel]",
                         "speed error, full travel [%]", "separation, default [mm]", "speed error, default [%]"],
             "rows": rows_s},
        ],
    }


def options(ap) -> None:
    ap.add_argument("--seeds", type=cc.positive_int(100), default=10, help="sideways robot seeds (3000..)")
    ap.add_argument("--seconds", type=cc.positive_float("s", 600), default=20.0, help="seconds per walk")
    add_executor_options(ap)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run))
