"""The ball-approach decision judged on walking times MEASURED on the simulator (report 7.2).

`naokit behavior decide-bench --truth sim`. The model benchmark (`naokit.behavior.decide_bench`)
judges the decision on the walk-time model (`naokit.plan.walkmodel.simulate_walk`), the same
kind of model the weights were fitted to - a self-referential truth. Here every candidate robot
really walks: its path to the kick pose is planned by naokit's RRT (`naokit.plan`) and walked by
naokit's walking engine with the pattern follower on the MuJoCo NAO
(`naokit.walk.pattern_experiment.follow_scene`, pose fix once per second, sensor noise on);
the measured time from the start until the robot stands at the kick pose is its true time.

Scene set "near-ball" (the decision only matters where several robots are in reach): the ball
uniform in x [-3, 3], y [-2, 2] m; 2-4 own robots 0.5-3 m from the ball (uniform bearing and
heading); 0-3 opponent robots 0.4-2.5 m from the ball as obstacles; every pair of objects at
least 0.5 m apart. Seeds: the default seed 11 is held out from the weight fitting
(`fit-weights`, seed 5, full-field scenes) and from any tuning.

Per robot the kick pose walked to is the one the model ranks fastest for that robot (one walk
per robot; a sideways kick adds `side_kick_penalty` seconds, as in the weight). Robots are
walked in the model's order; after the first, a walk is stopped `cap_margin` seconds after the
best measured time so far (such a robot cannot be the fastest; its loss is then counted as
at least `cap_margin`, i.e. censored). A robot that falls counts as capped. A decision is
correct when its robot's measured time is within `tie_tolerance` of the smallest (default
0.5 s, about one walking step: shorter differences are within the walk's run-to-run noise).

Decisions compared, from the same noisy perception (equal information: every robot's own pose
estimate, the ball and the obstacles seen from it, mapped through that estimate; the noise
model of `decide_bench._perceive`): the weight (lowest `approach_weight`) and distance-only
(smallest robot-ball distance). Also reported: the model oracle (lowest model time from the
true poses) - how well the model itself predicts the measured winner.

Long run, resumable: with `cache`, every finished scene is written (atomically) to that JSON
file, and a rerun with the same seed skips the scenes already there.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from naokit.behavior.approach import kick_poses
from naokit.behavior.config import ApproachConfig
from naokit.behavior.decide_bench import (
    BALL_CLEARANCE,
    NOISE_LEVELS,
    OBSTACLE_RADIUS,
    ROBOT_RADIUS,
    Scene,
    noisy_picks,
)
from naokit.errors import InputError
from naokit.fileio import atomic_write_json, read_json
from naokit.plan.walkmodel import ControllerParams, WalkLimits, simulate_walk

SCENE_SET = ("near-ball: ball in x [-3, 3], y [-2, 2] m; 2-4 robots 0.5-3 m from the ball; "
             "0-3 opponents 0.4-2.5 m from the ball; objects >= 0.5 m apart")
CENSORED_S = 99.0  # time given to an uncapped walk that fell or never arrived [s]
FIELD_BOUNDS = (-4.5 - 0.7 + ROBOT_RADIUS, 4.5 + 0.7 - ROBOT_RADIUS, -3.0 - 0.7 + ROBOT_RADIUS, 3.0 + 0.7 - ROBOT_RADIUS)


def near_ball_scene(rng: np.random.Generator) -> Scene:
    """One near-ball scene (see module docstring)."""
    ball = (float(rng.uniform(-3.0, 3.0)), float(rng.uniform(-2.0, 2.0)))
    taken = [ball]

    def place(dmin: float, dmax: float) -> tuple[float, float]:
        while True:
            d, a = rng.uniform(dmin, dmax), rng.uniform(-math.pi, math.pi)
            x, y = ball[0] + d * math.cos(a), ball[1] + d * math.sin(a)
            if abs(x) <= 4.5 and abs(y) <= 3.0 and all(math.hypot(x - u, y - v) >= 0.5 for u, v in taken):
                taken.append((x, y))
                return float(x), float(y)

    robots = [(*place(0.5, 3.0), float(rng.uniform(-math.pi, math.pi))) for _ in range(int(rng.integers(2, 5)))]
    obstacles = [place(0.4, 2.5) for _ in range(int(rng.integers(0, 4)))]
    return Scene(ball, robots, obstacles)


def _discs(scene: Scene) -> np.ndarray:
    """The discs the walker's centre must avoid: opponents (inflated by the robot) and the ball."""
    d = [(x, y, OBSTACLE_RADIUS + ROBOT_RADIUS) for x, y in scene.obstacles]
    d.append((scene.ball[0], scene.ball[1], BALL_CLEARANCE))
    return np.array(d, dtype=float).reshape(-1, 3)


def model_times(scene: Scene, cfg: ApproachConfig, lim: WalkLimits, ctl: ControllerParams):
    """Per robot: (best model time incl. side-kick penalty [s], its kick pose)."""
    discs = _discs(scene)
    out = []
    for r in scene.robots:
        best = (math.inf, None)
        for k in kick_poses(scene.ball, cfg):
            t = simulate_walk(r, (k.x, k.y, k.theta), discs, lim, ctl)
            t += cfg.side_kick_penalty if k.kind.startswith("side") else 0.0
            if t < best[0]:
                best = (t, k)
        out.append(best)
    return out


def walk_on_sim(start, kick, scene: Scene, seed: int, timeout_s: float | None):
    """Plan (naokit RRT, same discs as the model; discs containing start or goal dropped) and walk
    to `kick` on the MuJoCo NAO. Returns (measured time [s], fell, timed_out, path length [m])."""
    from naokit.plan import DiscWorld, PlanConfig, RRTPlanner
    from naokit.plan import Scene as PlanScene
    from naokit.walk.pattern_experiment import follow_scene

    discs = _discs(scene)
    s, g = np.asarray(start[:2]), np.array([kick.x, kick.y])
    keep = (np.hypot(*(discs[:, :2] - s).T) > discs[:, 2]) & (np.hypot(*(discs[:, :2] - g).T) > discs[:, 2])
    world = DiscWorld(discs[keep], FIELD_BOUNDS, 0.0)
    goal = (kick.x, kick.y, kick.theta)
    plan = RRTPlanner(PlanConfig()).solve(world, start, goal, np.random.default_rng(seed))
    if not plan.found:
        raise InputError(f"decide-bench --truth sim: no path to the kick pose ({plan.status.value}: {plan.message})")
    r = follow_scene(PlanScene(tuple(start), goal), "pattern", seed=seed, plan=plan, timeout_s=timeout_s)
    return float(r.walk_time_s), bool(r.fell), bool(r.timed_out or r.error), float(plan.length_m)


@dataclass
class SimDecideResult:
    scenes: int
    seed: int
    scene_set: str
    tie_tolerance: float
    cap_margin: float
    walks: int
    falls: int
    capped: int
    by_noise: list[dict] = field(default_factory=list)
    model_oracle_pick_rate: float = 0.0
    model_vs_sim_rank_correlation: float = 0.0
    median_sim_over_model_time: float = 0.0
    cpu_s: float = 0.0
    tables: list[dict] = field(default_factory=list)


def _scene_record(k: int, sc: Scene, seed: int, cfg: ApproachConfig, lim: WalkLimits, ctl: ControllerParams,
                  cap_margin: float) -> dict:
    mt = model_times(sc, cfg, lim, ctl)
    order = np.argsort([t for t, _ in mt])
    sim = [math.nan] * len(sc.robots)
    capped = [False] * len(sc.robots)
    fell = [False] * len(sc.robots)
    best = math.inf
    for j in order:
        j = int(j)
        t_model, kick = mt[j]
        pen = cfg.side_kick_penalty if kick.kind.startswith("side") else 0.0
        cap = None if not math.isfinite(best) else max(1.0, best + cap_margin - pen)
        t, f, to, _ = walk_on_sim(sc.robots[j], kick, sc, seed=int(seed) * 1000 + k * 10 + j, timeout_s=cap)
        fell[j] = f
        if f or to:  # stopped at the cap, fell, or never arrived: censored
            capped[j] = True
            t = cap if cap is not None else CENSORED_S
        sim[j] = t + pen
        if not capped[j]:
            best = min(best, sim[j])
    return {"scene": k, "model": [t for t, _ in mt], "sim": sim, "capped": capped, "fell": fell}


def run_decide_sim(scenes: int = 30, seed: int = 11, cfg: ApproachConfig | None = None,
                   noise_levels=NOISE_LEVELS, tie_tolerance: float = 0.5, cap_margin: float = 5.0,
                   cache: str | Path | None = None, progress=None) -> SimDecideResult:
    """See the module docstring."""
    cfg = cfg or ApproachConfig()
    lim, ctl = WalkLimits.from_walking_engine(), ControllerParams()
    rng = np.random.default_rng(seed)
    scene_list = [near_ball_scene(rng) for _ in range(scenes)]
    done: dict[int, dict] = {}
    if cache is not None and Path(cache).exists():
        old = read_json(cache)
        if isinstance(old, dict) and old.get("seed") == seed and old.get("cap_margin") == cap_margin:
            done = {int(r["scene"]): r for r in old.get("records", []) if int(r["scene"]) < scenes}
    c0 = time.process_time()
    for k, sc in enumerate(scene_list):
        if k in done:
            continue
        done[k] = _scene_record(k, sc, seed, cfg, lim, ctl, cap_margin)
        if cache is not None:
            atomic_write_json(cache, {"seed": seed, "cap_margin": cap_margin, "scene_set": SCENE_SET,
                                      "records": [done[i] for i in sorted(done)]})
        if progress:
            progress(k + 1, scenes)
    recs = [done[k] for k in range(scenes)]
    by_noise = []
    for sxy, sth_deg in noise_levels:
        nrng = np.random.default_rng([seed, int(sxy * 1000), int(sth_deg * 10)])
        acc = {"w": 0, "d": 0, "wm": 0, "dm": 0}
        loss = {"w": 0.0, "d": 0.0}
        for sc, rec in zip(scene_list, recs, strict=True):
            wi, di = noisy_picks(sc, sxy, sth_deg, nrng, cfg)
            sim, mod = rec["sim"], rec["model"]
            bs, bm = min(sim), min(mod)
            acc["w"] += sim[wi] <= bs + tie_tolerance
            acc["d"] += sim[di] <= bs + tie_tolerance
            acc["wm"] += mod[wi] <= bm + 0.1
            acc["dm"] += mod[di] <= bm + 0.1
            loss["w"] += sim[wi] - bs
            loss["d"] += sim[di] - bs
        n = scenes
        by_noise.append({"sigma_xy": sxy, "sigma_theta_deg": sth_deg,
                         "weight_pick_rate_sim": acc["w"] / n, "distance_pick_rate_sim": acc["d"] / n,
                         "weight_mean_loss_sim_s": loss["w"] / n, "distance_mean_loss_sim_s": loss["d"] / n,
                         "weight_pick_rate_model": acc["wm"] / n, "distance_pick_rate_model": acc["dm"] / n})
    oracle = float(np.mean([r["sim"][int(np.argmin(r["model"]))] <= min(r["sim"]) + tie_tolerance for r in recs]))
    from scipy.stats import spearmanr

    ms = [(m, s) for r in recs for m, s, c in zip(r["model"], r["sim"], r["capped"], strict=True) if not c]
    rho = float(spearmanr([a for a, _ in ms], [b for _, b in ms]).statistic) if len(ms) > 2 else math.nan
    ratio = float(np.median([b / a for a, b in ms if a > 0])) if ms else math.nan
    res = SimDecideResult(scenes, seed, SCENE_SET, tie_tolerance, cap_margin,
                          walks=sum(len(r["sim"]) for r in recs), falls=sum(sum(r["fell"]) for r in recs),
                          capped=sum(sum(r["capped"]) for r in recs), by_noise=by_noise,
                          model_oracle_pick_rate=oracle, model_vs_sim_rank_correlation=rho,
                          median_sim_over_model_time=ratio, cpu_s=time.process_time() - c0)
    res.tables = [{
        "name": "sim",
        "title": (f"Ball-approach decision judged on walking times measured on the simulator ({scenes} "
                  f"{SCENE_SET.split(':')[0]} scenes, seed {seed}, held out from the weight fitting; correct = "
                  f"within {tie_tolerance} s of the fastest measured robot); the same decisions judged on the "
                  "walk-time model for comparison"),
        "columns": ["sigma xy [m]", "sigma theta [deg]", "weight (sim)", "distance-only (sim)",
                    "weight loss [s]", "distance loss [s]", "weight (model)", "distance-only (model)"],
        "rows": [[b["sigma_xy"], b["sigma_theta_deg"], round(b["weight_pick_rate_sim"], 3),
                  round(b["distance_pick_rate_sim"], 3), round(b["weight_mean_loss_sim_s"], 2),
                  round(b["distance_mean_loss_sim_s"], 2), round(b["weight_pick_rate_model"], 3),
                  round(b["distance_pick_rate_model"], 3)] for b in by_noise],
    }]
    return res
