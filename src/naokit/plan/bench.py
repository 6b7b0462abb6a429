"""Planner benchmark over a scene set (`naokit plan bench`, `benchmarks/plan_bench.py`).

For every scene each planner makes a first plan (fresh planner, seed derived from the run seed
and the scene index); lengths are divided by the visibility graph's exact optimum of the same
scene under the same collision model (ratio >= 1 up to rounding). Then, on the *blocked*
scenes (straight start-goal segment not free), the replanning experiment: `replans` further
plans with the goal jittered by N(0, jitter) per axis (redrawn if not free), each compared with
the previous plan by the homotopy test of `naokit.plan.homotopy`; `jumping_rate` = jumps /
replans. "rrt" keeps one stateful planner per scene (waypoint cache on), "rrt_nocache" is the
same RRT with q = 0 (fresh random numbers, no cache), OMPL planners and the potential field
replan from scratch, the visibility graph is deterministic.

Timing: `*_ms` is wall clock per plan (`time.perf_counter` inside the planner, what a robot
waits), `*_cpu_ms` the planning thread's CPU time of the whole planner call (`time.thread_time`:
for the RRT the scene -> validity checker conversion, obstacle memory and cache included; for
OMPL the space set-up, its Python validity callbacks and the smoothing) - robust against other
processes competing for the cores, so the headline on a shared machine. Not timed: building the
per-scene planner object (`_Planner.reset`) and the benchmark's own checks (spline clearance).
"""

from __future__ import annotations

import math
import os
import platform
import time
from dataclasses import replace

import numpy as np

from naokit.plan import ompl_adapter
from naokit.plan.collision import DiscWorld
from naokit.plan.config import PlanConfig
from naokit.plan.homotopy import same_sides
from naokit.plan.potential import plan_potential
from naokit.plan.replan import Replanner
from naokit.plan.rrt import RRTPlanner
from naokit.plan.scene import Scene
from naokit.plan.visgraph import plan_visgraph
from naokit.plan.walkmodel import WalkLimits, turn_walk_turn, walk_time


def _pct(x, q):
    x = [v for v in x if v == v]
    return float(np.percentile(x, q)) if x else float("nan")


def clean(obj):
    """NaN -> None recursively (JSON has no NaN)."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [clean(v) for v in obj]
    if isinstance(obj, float) and obj != obj:
        return None
    return obj


def is_blocked(scene: Scene, cfg: PlanConfig) -> bool:
    w = DiscWorld.from_scene(scene, cfg.clearance)
    return not w.segment_free(scene.start, scene.goal)


def jitter_goal(scene: Scene, rng: np.random.Generator, sigma: float, cfg: PlanConfig) -> Scene:
    w = DiscWorld.from_scene(scene, cfg.clearance + 0.01)
    for _ in range(100):
        g = np.array(scene.goal[:2]) + rng.normal(0.0, sigma, 2)
        if w.points_free(g)[0]:
            return scene.with_goal((float(g[0]), float(g[1]), scene.goal[2]))
    return scene


_RRTS = ("rrt", "rrt_nocache", "rrt_rot", "rrt_seq", "rrt_flip")


class _Planner:
    """Uniform face for the benchmark: plan(scene) -> (found, ms, length, path, iterations)."""

    def __init__(self, name: str, cfg: PlanConfig, seed: int):
        self.name, self.cfg, self.seed = name, cfg, seed
        self.rrt: Replanner | None = None
        self.calls = 0

    def reset(self, scene_index: int) -> None:
        """A new scene: the RRT variants get a fresh planner (no cache, no obstacle memory) with
        their own seeded generator, built here - before the clock starts, as a robot builds its
        planner once (seeding from a list costs tens of microseconds, more than OMPL's setSeed)."""
        self.rrt = None
        self.scene_index = scene_index
        self.calls = 0
        n = self.name
        if n in _RRTS:
            cfg = self.cfg
            if n == "rrt_nocache":
                cfg = replace(cfg, cache_probability=0.0)
            elif n == "rrt_seq":  # the report's one-target-at-a-time loop
                cfg = replace(cfg, batch_size=1)
            elif n == "rrt_flip":
                cfg = replace(cfg, flip_detours=True)
            self.rrt = Replanner(cfg, np.random.default_rng([self.seed, scene_index]), rotation_aware=(n == "rrt_rot"))

    def plan(self, scene: Scene):
        """(found, wall ms, length, path, iterations); `last_cpu_ms` = this thread's CPU time of
        the planner call alone (what the benchmark's own checks cost is not counted)."""
        c0 = time.thread_time()
        out, r = self._plan(scene)
        self.last_cpu_ms = (time.thread_time() - c0) * 1e3
        # spline judged without the clearance (robot radius only), outside the timed call
        self.last_spline_free = DiscWorld.from_scene(scene).polyline_free(r.spline) if r is not None and r.found else None
        return out

    def _plan(self, scene: Scene):
        """((found, wall ms, length, path, iterations), the PlanResult or None for OMPL)."""
        self.calls += 1
        n = self.name
        if n in _RRTS:
            r = self.rrt.plan(scene)
        elif n == "visgraph":
            r = plan_visgraph(scene, self.cfg)
        elif n == "potential":
            r = plan_potential(scene, self.cfg)
        else:
            r = None
        if r is not None:
            return (r.found, r.ms, r.length_m, r.path, r.iterations), r
        if n.startswith("ompl_"):
            o = ompl_adapter.plan_ompl(scene, n[5:], self.cfg.clearance, self.cfg.max_extension,
                                       self.cfg.goal_probability, self.seed * 100003 + self.scene_index * 101 + self.calls)
            return (o["found"], o["ms"] + o["smooth_ms"], o["length"], o.get("path"), 0), None
        raise ValueError(n)


def default_planners(with_ompl: bool = True) -> list[str]:
    names = ["rrt", "rrt_nocache", "visgraph", "potential"]
    if with_ompl and ompl_adapter.available():
        names += ["ompl_RRT", "ompl_RRTConnect"]
    return names


_WARM: set[str] = set()


def _warm_up(names: list[str], scene: Scene, cfg: PlanConfig, seed: int) -> None:
    """One throwaway plan per planner, once per process, before anything is timed: loads the
    compiled kernels (numba's cache) and OMPL, whose first call can otherwise exceed OMPL's time
    limit. Each worker of a parallel run does it, so serial and parallel runs time the same."""
    for name in names:
        if name not in _WARM:
            pl = _Planner(name, cfg, seed)
            pl.reset(0)
            pl.plan(scene)
            _WARM.add(name)


def bench_scenes(first: int, scenes: list[Scene], names: list[str], cfg: PlanConfig, seed: int, replans: int,
                 jitter: float) -> list[dict]:
    """The benchmark's job: scenes `first`, `first` + 1, ... (their indices seed every planner,
    so a scene's figures do not depend on which job or worker plans it). Per scene: the exact
    optimum, blocked or not, and per planner the first plan and the jittered replans."""
    if scenes:
        _warm_up(names, scenes[0], cfg, seed)
    out = []
    pls = {name: _Planner(name, cfg, seed) for name in names}
    for j, sc in enumerate(scenes):
        i = first + j
        v = plan_visgraph(sc, cfg)
        rec = {"optimal": v.length_m if v.found else float("nan"), "blocked": is_blocked(sc, cfg), "planners": {}}
        # planners interleaved scene by scene, every planner meeting the machine's load of the same
        # moment; their order rotates from scene to scene so that none is always first after the
        # optimum's visibility graph (caches) - the numbers but the times do not depend on it
        for name in names[i % len(names):] + names[:i % len(names)]:
            pl = pls[name]
            pl.reset(i)
            ok, t, L, path, it = pl.plan(sc)
            r = {"ok": bool(ok), "ms": t, "cpu": pl.last_cpu_ms, "length": L, "it": it,
                 "spline_free": pl.last_spline_free, "replans": []}
            rec["planners"][name] = r
            if not rec["blocked"] or replans <= 0:
                continue
            prev = path if ok else None
            jr = np.random.default_rng([seed, i, 7])
            centers = sc.obstacle_array()[:, :2]
            for _ in range(replans):
                sj = jitter_goal(sc, jr, jitter, cfg)
                ok2, t2, _L2, path2, it2 = pl.plan(sj)
                jump = None
                if ok2 and prev is not None:
                    jump = not same_sides(prev, path2, centers)
                r["replans"].append({"ok": bool(ok2), "ms": t2, "cpu": pl.last_cpu_ms, "it": it2, "jump": jump})
                prev = path2 if ok2 else prev
        out.append(rec)
    return out


def run_bench(scenes: list[Scene], cfg: PlanConfig | None = None, seed: int = 1, replans: int = 5,
              jitter: float = 0.03, planners: list[str] | None = None, time_limit_ms: float = 20.0,
              scene_set: str = "", executor=None, scenes_per_job: int = 10, progress=False) -> dict:
    """Run the planner set over `scenes`; returns the JSON-able summary (see module docstring).

    Every figure exists for all scenes and for the blocked ones (`*_blocked`: the straight
    start-goal segment is not free - where planning is hard; the headline). `*_ms_blocked` are
    first plans (fresh planner, no cache: the cold start), `*_ms_replan_blocked` the jittered
    replans; jumping is measured on blocked scenes only (on a free line nothing can jump).

    `executor` (`naokit.executor`; default serial): jobs of `scenes_per_job` scenes run there and
    are merged in scene order - the same numbers as serial except the timings. Timings are
    per planner call on the worker's planning thread (CPU time) with the planners interleaved
    inside each job, so parallel workers do not distort them (wall-clock `ms` figures do see
    the workers competing for cores). The result adds "executor" {kind, workers} and
    "wall_seconds" of the sweep."""
    from naokit.executor import Job, run_jobs

    cfg = cfg or PlanConfig()
    names = planners or default_planners()
    per = max(1, int(scenes_per_job))
    jobs = [Job(f"scenes {a}-{min(a + per, len(scenes)) - 1}", bench_scenes,
                (a, scenes[a:a + per], names, cfg, seed, replans, jitter), seed=seed)
            for a in range(0, len(scenes), per)]
    load0 = _load()
    sweep = run_jobs(jobs, executor, progress=progress)
    if sweep.failures:
        from naokit.errors import NaokitError

        f = sweep.failures[0]
        raise NaokitError(f"planning benchmark: job {f['key']} failed: {f['error']}")
    recs = [r for chunk in sweep.results for r in chunk]
    out = summarise(recs, names, time_limit_ms)
    out.update({
        "scene_set": scene_set,
        "replans_per_blocked_scene": replans,
        "goal_jitter_m": jitter,
        "seed": seed,
        "time_limit_ms": time_limit_ms,
        "ompl": ompl_adapter.ompl_version() if any(n.startswith("ompl_") for n in names) else None,
        "machine": f"{platform.machine()} {platform.processor() or ''} python {platform.python_version()}".strip(),
        "executor": sweep.executor,
        "wall_seconds": round(sweep.wall_seconds, 3),
        "load_average": [load0, _load()],
        "note": (f"load average {load0} at the start, {_load()} at the end on {os.cpu_count()} cores (the machine is "
                 "shared): compare CPU times of planners in the same run, planners interleaved scene by scene"),
    })
    out["tables"] = bench_tables(out)
    return clean(out)


def _load() -> float | None:
    try:
        return round(os.getloadavg()[0], 1)
    except OSError:
        return None


def summarise(recs: list[dict], names: list[str], time_limit_ms: float) -> dict:
    """The per-planner figures over the per-scene records of `bench_scenes` (in scene order)."""
    B = np.array([r["blocked"] for r in recs], dtype=bool)
    nb = int(B.sum())
    n = len(recs)
    rows = []
    for name in names:
        P = [r["planners"][name] for r in recs]
        ms, cpu = [p["ms"] for p in P], [p["cpu"] for p in P]
        oks = [p["ok"] for p in P]
        ratios = [p["length"] / r["optimal"] if p["ok"] and r["optimal"] == r["optimal"] and r["optimal"] > 0
                  else float("nan") for p, r in zip(P, recs, strict=True)]
        within = sum(p["ok"] and p["ms"] <= time_limit_ms for p in P)
        spl_free = [p["spline_free"] for p in P if p["spline_free"] is not None]
        reps = [q for p in P for q in p["replans"]]
        iters_first = [p["it"] for p, r in zip(P, recs, strict=True) if r["blocked"] and p["replans"]]
        iters_replan = [q["it"] for q in reps if q["ok"]]
        rep_ms, rep_cpu = [q["ms"] for q in reps], [q["cpu"] for q in reps]
        nrep = sum(q["jump"] is not None for q in reps)
        jumps = sum(bool(q["jump"]) for q in reps)
        ms_a, cpu_a, rat_a, ok_a = np.array(ms), np.array(cpu), np.array(ratios), np.array(oks, dtype=bool)
        jr_ = (jumps / nrep) if nrep else None
        row = {
            "name": name,
            "success_rate": float(ok_a.mean()) if n else float("nan"),
            "success_within_limit_rate": within / n if n else float("nan"),
            "median_ms": _pct(ms, 50),
            "p95_ms": _pct(ms, 95),
            "max_ms": float(max(ms)) if ms else float("nan"),
            "median_cpu_ms": _pct(cpu, 50),
            "p95_cpu_ms": _pct(cpu, 95),
            "max_cpu_ms": float(max(cpu)) if cpu else float("nan"),
            "median_length_ratio": _pct(rat_a, 50),
            "p95_length_ratio": _pct(rat_a, 95),
            "max_length_ratio": float(np.nanmax(rat_a)) if np.isfinite(rat_a).any() else float("nan"),
            "jumping_rate": jr_,
            "replans_compared": nrep,
            "spline_collision_free_rate": (sum(spl_free) / len(spl_free)) if spl_free else None,
            # blocked scenes (the headline)
            "success_rate_blocked": float(ok_a[B].mean()) if nb else float("nan"),
            "median_ms_blocked": _pct(ms_a[B], 50),
            "p95_ms_blocked": _pct(ms_a[B], 95),
            "median_cpu_ms_blocked": _pct(cpu_a[B], 50),
            "p95_cpu_ms_blocked": _pct(cpu_a[B], 95),
            "median_ms_replan_blocked": _pct(rep_ms, 50),
            "p95_ms_replan_blocked": _pct(rep_ms, 95),
            "median_cpu_ms_replan_blocked": _pct(rep_cpu, 50),
            "p95_cpu_ms_replan_blocked": _pct(rep_cpu, 95),
            "median_length_ratio_blocked": _pct(rat_a[B], 50),
            "p95_length_ratio_blocked": _pct(rat_a[B], 95),
            "jumping_rate_blocked": jr_,
            # free scenes (straight line free: trivial for every planner)
            "median_ms_free": _pct(ms_a[~B], 50),
            "p95_ms_free": _pct(ms_a[~B], 95),
            "p95_length_ratio_free": _pct(rat_a[~B], 95),
        }
        if name.startswith("rrt"):
            row["median_iterations_first_blocked"] = _pct(iters_first, 50)
            row["median_iterations_replan"] = _pct(iters_replan, 50)
            row["mean_iterations_first_blocked"] = float(np.mean(iters_first)) if iters_first else float("nan")
            row["mean_iterations_replan"] = float(np.mean(iters_replan)) if iters_replan else float("nan")
        rows.append(row)
    return {"planners": rows, "scenes": n, "blocked_scenes": nb}


def _r(v, nd):
    return None if v is None or v != v else round(float(v), nd)


def bench_tables(res: dict) -> list[dict]:
    """The `tables` of the benchmark JSON (TEAM convention): blocked scenes first (headline)."""
    where = f"{res.get('scene_set') or 'scene file'}, planner seed {res['seed']}"
    blocked = {
        "name": "blocked",
        "title": (f"Blocked scenes ({res['blocked_scenes']} of {res['scenes']}; {where}): first plans (cold, "
                  f"no cache) and {res['replans_per_blocked_scene']} replans per scene with the goal jittered "
                  f"{res['goal_jitter_m']} m; CPU time of the planning thread [ms]; length / exact optimum"),
        "columns": ["planner", "success", "median ms", "p95 ms", "median cpu ms", "p95 cpu ms",
                    "replan median cpu ms", "median length", "p95 length", "jumping replans"],
        "rows": [[r["name"], _r(r["success_rate_blocked"], 3), _r(r["median_ms_blocked"], 2),
                  _r(r["p95_ms_blocked"], 2), _r(r["median_cpu_ms_blocked"], 2), _r(r["p95_cpu_ms_blocked"], 2),
                  _r(r["median_cpu_ms_replan_blocked"], 2), _r(r["median_length_ratio_blocked"], 3),
                  _r(r["p95_length_ratio_blocked"], 3), _r(r["jumping_rate_blocked"], 4)] for r in res["planners"]],
    }
    free = {
        "name": "free",
        "title": (f"Free scenes ({res['scenes'] - res['blocked_scenes']} of {res['scenes']}; {where}): the "
                  "straight line is free - every planner should be instant and optimal"),
        "columns": ["planner", "median ms", "p95 ms", "p95 length"],
        "rows": [[r["name"], _r(r["median_ms_free"], 3), _r(r["p95_ms_free"], 3), _r(r["p95_length_ratio_free"], 3)]
                 for r in res["planners"]],
    }
    return [blocked, free]


def rotation_study(scenes: list[Scene], cfg: PlanConfig | None = None, seed: int = 1) -> dict:
    """Walking time (naokit.plan.walkmodel) of three ways to get from start pose to goal pose:

    - rrt_rot: the rotation-aware RRT (x, y, theta tree, penalised cost, heading DP),
    - vis_twt: the optimal 2-D path walked turn-walk-turn (what the report's 2-D RRT implied),
    - vis_dp: the optimal 2-D path with the same heading DP as rrt_rot (naokit.plan.headings).
    """
    from naokit.plan.headings import optimise_headings

    cfg = cfg or PlanConfig()
    t_rot, t_twt, t_dp = [], [], []
    lim = WalkLimits.from_plan_config(cfg)
    for i, sc in enumerate(scenes):
        v = plan_visgraph(sc, cfg)
        pl = RRTPlanner(cfg, np.random.default_rng([seed, i, 3]), rotation_aware=True)
        r = pl.solve(DiscWorld.from_scene(sc, cfg.clearance), sc.start, sc.goal)
        if not (v.found and r.found):
            continue
        t_rot.append(walk_time(r.path, lim))
        t_twt.append(walk_time(turn_walk_turn(v.path, sc.start[2], sc.goal[2]), lim))
        t_dp.append(walk_time(optimise_headings(v.path[:, :2], sc.start[2], sc.goal[2], pl._edge_cost,
                                                cfg.rot_penalty), lim))
    a, b, c = np.array(t_rot), np.array(t_twt), np.array(t_dp)
    n = len(a)
    return clean({
        "scenes": n,
        "median_walk_s_rrt_rot": _pct(a, 50),
        "median_walk_s_vis_turn_walk_turn": _pct(b, 50),
        "median_walk_s_vis_heading_dp": _pct(c, 50),
        "rrt_rot_faster_than_turn_walk_turn_rate": float(np.mean(a < b)) if n else float("nan"),
        "rrt_rot_faster_than_vis_heading_dp_rate": float(np.mean(a < c)) if n else float("nan"),
        "median_ratio_rot_over_twt": _pct(a / b, 50) if n else float("nan"),
        "median_ratio_rot_over_vis_dp": _pct(a / c, 50) if n else float("nan"),
    })


def manoeuvre_scenes(n: int, seed: int) -> list[Scene]:
    """Short manoeuvres: goal 0.5-1.5 m away in a random direction *relative to the robot*,
    goal heading = start heading +- 45 deg (e.g. step back or sideways to a ball), 0-3 obstacles."""
    from naokit.plan.generate import OBSTACLE_R
    from naokit.plan.scene import Obstacle

    rng = np.random.default_rng(seed)
    out: list[Scene] = []
    while len(out) < n:
        sx, sy, th = rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi)
        d, phi = rng.uniform(0.5, 1.5), rng.uniform(-math.pi, math.pi)
        gx, gy = sx + d * math.cos(th + phi), sy + d * math.sin(th + phi)
        gth = th + rng.uniform(-math.pi / 4, math.pi / 4)
        obs = [Obstacle(float(rng.uniform(-4, 4)), float(rng.uniform(-2.8, 2.8)), OBSTACLE_R)
               for _ in range(int(rng.integers(0, 4)))]
        sc = Scene((sx, sy, th), (gx, gy, float(gth)), tuple(obs))
        if sc.pose_problem(sc.start, "s", 0.05) is None and sc.pose_problem(sc.goal, "g", 0.05) is None:
            out.append(sc)
    return out
