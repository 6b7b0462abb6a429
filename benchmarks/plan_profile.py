"""Where the RRT's time goes on blocked scenes: CPU time per part of one plan, beside the same
plan through the generic numpy loop and OMPL's RRTConnect, in the same run.

Scenes: the cluttered set (`naokit plan bench --set cluttered`), spl2025 field, scene seed
`--scene-seed`; only blocked scenes (straight start-goal line not free); first plans (fresh
planner, no cache) and one replan with the goal moved 3 cm (waypoint cache on). Every plan is
repeated `--repeat` times (the same planner seed each time, so the same tree), the per-scene
median is taken, then the median over scenes. Parts of the compiled path (`naokit.plan.rrt_disc`)
are timed by wrapping its calls with `time.thread_time`:

  checker   scene -> DiscWorld validity checker (Replanner)
  search    tree root + cache replay + batch loop (compiled kernels, the random draws)
  select    candidate choice: shortcut and tightening of the finalists (compiled)
  finish    poses, cubic spline, its collision check, lengths (compiled) and the PlanResult
  glue      the rest of `Replanner.plan` (obstacle memory, start/goal check, cache update, Python)

`generic` = the same RRT through its numpy loop (a validity checker that is not a DiscWorld,
`rrt_disc` not used): what the Python glue cost before the compiled path. The machine is shared:
CPU time of this thread; compare rows of the same run.

    .venv/bin/python benchmarks/plan_profile.py [--n 60] [--scene-seed 1] [--repeat 5] [--json]
"""

from __future__ import annotations

import os
import time

import numpy as np

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.plan import ompl_adapter, rrt_disc
from naokit.plan.bench import is_blocked
from naokit.plan.collision import DiscWorld
from naokit.plan.config import PlanConfig
from naokit.plan.generate import field_from_model, generate
from naokit.plan.replan import Replanner
from naokit.plan.rrt import RRTPlanner

PARTS = ("checker", "search", "select", "finish")


class _Generic:
    """A DiscWorld seen only through the ValidityChecker protocol (the generic numpy path)."""

    def __init__(self, w: DiscWorld):
        self.w, self.bounds, self.centers = w, w.bounds, w.centers

    def points_free(self, p):
        return self.w.points_free(p)

    def segments_free(self, a, b):
        return self.w.segments_free(a, b)


def _timed(acc: dict, key: str, fn):
    def wrapper(*a, **k):
        c0 = time.thread_time()
        try:
            return fn(*a, **k)
        finally:
            acc[key] += time.thread_time() - c0
    return wrapper


def options(ap) -> None:
    ap.add_argument("--n", type=cc.positive_int(100000), default=60, help="cluttered scenes (default 60)")
    ap.add_argument("--scene-seed", type=cc.seed, default=1, help="scene generator seed (default 1)")
    ap.add_argument("--repeat", type=cc.positive_int(1000), default=5, help="repetitions per plan (default 5)")


def run(a, progress) -> dict:
    cfg = PlanConfig()
    scenes = [s for s in generate(a.n, a.scene_seed, "cluttered", field_from_model("spl2025")) if is_blocked(s, cfg)]
    acc = dict.fromkeys(PARTS, 0.0)
    orig = {"search": rrt_disc.search, "finish": rrt_disc.finish, "select": rrt_disc.select_candidates_kernel}
    orig_world, orig_cm = DiscWorld.from_scene, DiscWorld.__dict__["from_scene"]
    rows: dict[str, list[float]] = {k: [] for k in ("total", *PARTS, "glue", "replan", "generic", "ompl")}
    with_ompl = ompl_adapter.available()
    try:
        rrt_disc.search = _timed(acc, "search", orig["search"])
        rrt_disc.finish = _timed(acc, "finish", orig["finish"])
        rrt_disc.select_candidates_kernel = _timed(acc, "select", orig["select"])
        DiscWorld.from_scene = _timed(acc, "checker", orig_world)
        for k, sc in enumerate(scenes):
            per: dict[str, list[float]] = {key: [] for key in rows}
            for r in range(a.repeat + 1):  # r = 0: warm-up, not recorded
                for key in acc:
                    acc[key] = 0.0
                rp = Replanner(cfg, np.random.default_rng([1, k]))
                c0 = time.thread_time()
                rp.plan(sc)
                total = time.thread_time() - c0
                parts = dict(acc)
                moved = sc.with_goal((sc.goal[0] + 0.03, sc.goal[1], sc.goal[2]))
                c0 = time.thread_time()
                rp.plan(moved)
                replan = time.thread_time() - c0
                w = _Generic(orig_world(sc, cfg.clearance))
                c0 = time.thread_time()
                RRTPlanner(cfg).solve(w, sc.start, sc.goal, np.random.default_rng([1, k]))
                generic = time.thread_time() - c0
                c0 = time.thread_time()
                if with_ompl:
                    ompl_adapter.plan_ompl(sc, "RRTConnect", cfg.clearance, cfg.max_extension, cfg.goal_probability,
                                           1000 + k)
                ompl = time.thread_time() - c0
                if r == 0:
                    continue
                # the select kernel runs inside search: count it once, in select
                parts["search"] -= parts["select"]
                for key in PARTS:
                    per[key].append(parts[key])
                per["total"].append(total)
                per["glue"].append(total - sum(parts[key] for key in PARTS))
                per["replan"].append(replan)
                per["generic"].append(generic)
                per["ompl"].append(ompl if with_ompl else float("nan"))
            for key in rows:
                rows[key].append(float(np.median(per[key])) * 1e6)
            if k % 10 == 9:
                progress(f"{k + 1}/{len(scenes)} blocked scenes")
    finally:
        rrt_disc.search, rrt_disc.finish = orig["search"], orig["finish"]
        rrt_disc.select_candidates_kernel = orig["select"]
        DiscWorld.from_scene = orig_cm
    med = {key: float(np.median(v)) for key, v in rows.items()}
    names = {"total": "rrt first plan (Replanner.plan, all parts)", "checker": "  scene -> DiscWorld",
             "search": "  search (root, replay, batch loop)", "select": "  select (shortcut, tighten)",
             "finish": "  finish (poses, spline, check, result)", "glue": "  glue (memory, checks, cache, Python)",
             "replan": "rrt replan, goal moved 3 cm (cache on)", "generic": "rrt first plan, generic numpy loop",
             "ompl": "OMPL RRTConnect (+ naokit smoothing)"}
    table = [[names[key], round(med[key], 1), round(med[key] / med["total"], 3)] for key in names]
    load = round(os.getloadavg()[0], 1)
    return {"scenes": len(scenes), "scene_seed": a.scene_seed, "repeat": a.repeat, "median_us": med,
            "scene_set": f"cluttered, {a.n} scenes (the {len(scenes)} blocked), scene seed {a.scene_seed}, field spl2025",
            "seeds": {"scenes": a.scene_seed, "planner": 1}, "load_average": load,
            "note": f"CPU time of this thread; load average {load} on {os.cpu_count()} cores (shared machine)",
            "tables": [{"name": "profile", "title": f"Where one RRT plan's CPU time goes (blocked scenes of the "
                        f"cluttered set, scene seed {a.scene_seed}; median over scenes of the median of {a.repeat} "
                        "repetitions) [us]; ratio to the first plan's total",
                        "columns": ["part", "median us", "of total"], "rows": table}]}


def text(res: dict) -> str:
    t = res["tables"][0]
    lines = [t["title"]] + [f"{r[0]:<44}{r[1]:>9.1f}{r[2]:>8.3f}" for r in t["rows"]] + [res["note"]]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, text, seed_default=None))
