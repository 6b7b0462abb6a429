"""Planners against independent truth: analytic shortest paths, dense collision sampling,
homotopy of replans, potential-field local minima, rotation-aware walking."""

import math

import numpy as np
import pytest

from naokit.errors import InputError
from naokit.plan import PlanConfig, plan_path
from naokit.plan.bench import is_blocked, jitter_goal
from naokit.plan.collision import DiscWorld
from naokit.plan.generate import generate, random_scene, wall_scene
from naokit.plan.homotopy import same_sides
from naokit.plan.potential import plan_potential
from naokit.plan.replan import ObstacleMemory, Replanner
from naokit.plan.result import PlanStatus
from naokit.plan.rrt import RRTPlanner
from naokit.plan.scene import Obstacle, Scene
from naokit.plan.visgraph import plan_visgraph
from naokit.plan.walkmodel import WalkLimits, turn_walk_turn, walk_time


def _dense_min_clearance(scene, pts, n=60):
    """Smallest distance of the densely sampled polyline to any obstacle edge minus the robot radius."""
    p = np.asarray(pts)[:, :2]
    t = np.linspace(0, 1, n)[:, None]
    samples = np.concatenate([a + t * (b - a) for a, b in zip(p[:-1], p[1:], strict=True)])
    obs = scene.obstacle_array()
    if len(obs) == 0:
        return math.inf
    d = np.hypot(samples[:, None, 0] - obs[None, :, 0], samples[:, None, 1] - obs[None, :, 1]) - obs[None, :, 2]
    return float(d.min() - scene.robot_radius)


def test_visgraph_single_disc_matches_analytic_length():
    a, R = 2.0, 0.25 + 0.15 + 1e-6  # the visibility graph inflates by a documented extra micrometre
    sc = Scene((-a, 0.0, 0.0), (a, 0.0, 0.0), (Obstacle(0.0, 0.0, 0.25),))
    res = plan_visgraph(sc, PlanConfig(clearance=0.0))
    expected = 2 * math.sqrt(a * a - R * R) + R * (math.pi - 2 * math.acos(R / a))
    assert res.found
    assert res.length_m == pytest.approx(expected, rel=1e-9)
    assert _dense_min_clearance(sc, res.path) >= 0.0  # the drawn polyline stays outside the disc
    assert DiscWorld.from_scene(sc).polyline_free(res.path)  # and passes the strict exact test
    assert res.length_m <= res.raw_length_m <= expected * 1.01


def test_visgraph_free_line_and_unreachable_goal():
    free = plan_visgraph(Scene((-3, 0, 0), (3, 1, 0), (Obstacle(0, 2, 0.25),)))
    assert free.length_m == pytest.approx(math.hypot(6, 1))
    ring = tuple(Obstacle(2 + 0.45 * math.cos(a), 0.45 * math.sin(a), 0.25) for a in np.linspace(0, 2 * math.pi, 12, endpoint=False))
    sc = Scene((-3, 0, 0), (2, 0, 0), ring)
    assert not plan_visgraph(sc).found
    assert plan_visgraph(sc).status is PlanStatus.INFEASIBLE
    res = plan_path(sc, config=PlanConfig(max_iterations=200, max_restarts=1))
    assert not res.found and res.status is PlanStatus.TIMEOUT and "no path" in res.message
    assert res.iterations >= 2 * 200 and res.restarts == 1  # maxIterationCounter hit twice: one restart


def test_rrt_paths_are_free_end_at_goal_and_near_optimal():
    cfg = PlanConfig()
    scenes = [s for s in generate(60, 11) if is_blocked(s, cfg)][:15]
    ratios = []
    for i, sc in enumerate(scenes):
        res = plan_path(sc, config=cfg, rng=np.random.default_rng(i))
        assert res.found
        np.testing.assert_allclose(res.path[0, :2], sc.start[:2])
        np.testing.assert_allclose(res.path[-1, :2], sc.goal[:2])
        assert _dense_min_clearance(sc, res.path) >= cfg.clearance - 1e-9
        assert _dense_min_clearance(sc, res.raw_path) >= cfg.clearance - 1e-9
        seg = np.hypot(*np.diff(res.raw_path[:, :2], axis=0).T)
        assert seg.max() <= cfg.max_extension + 1e-9  # extendTo clips every branch
        opt = plan_visgraph(sc, cfg).length_m
        assert res.length_m >= opt - 1e-6  # nothing beats the exact optimum
        ratios.append(res.length_m / opt)
    assert np.median(ratios) < 1.05


def test_rrt_deterministic_and_nearest_backends_identical():
    sc = next(s for s in generate(40, 2) if is_blocked(s, PlanConfig()))
    paths = [plan_path(sc, config=PlanConfig(nearest=k), rng=np.random.default_rng(9)).path for k in ("linear", "kdtree", "scipy")]
    for p in paths[1:]:
        np.testing.assert_allclose(p, paths[0])


def test_waypoint_cache_prevents_jumps_and_saves_iterations():
    cfg = PlanConfig()
    scenes = [s for s in generate(80, 5) if is_blocked(s, cfg)][:12]
    jumps = {True: 0, False: 0}
    first_it, replan_it = [], []
    for use_cache in (True, False):
        c = cfg if use_cache else cfg.with_(cache_probability=0.0)
        for i, sc in enumerate(scenes):
            pl = Replanner(c, np.random.default_rng([4, i]))
            prev = pl.plan(sc)
            if use_cache:
                first_it.append(prev.iterations)
            jr = np.random.default_rng([4, i, 1])
            for _ in range(3):
                r = pl.plan(jitter_goal(sc, jr, 0.03, cfg))
                jumps[use_cache] += not same_sides(prev.path, r.path, sc.obstacle_array()[:, :2])
                if use_cache:
                    replan_it.append(r.iterations)
                prev = r
    assert jumps[True] <= 1
    assert jumps[True] < jumps[False] or jumps[False] == 0
    assert np.mean(replan_it) < 0.6 * np.mean(first_it)


def test_cache_cleared_when_goal_moves_beyond_tolerance():
    cfg = PlanConfig()
    sc = next(s for s in generate(40, 8) if is_blocked(s, cfg))
    pl = Replanner(cfg, np.random.default_rng(1))
    pl.plan(sc)
    assert pl.cache.waypoints is not None
    near = sc.with_goal((sc.goal[0] + 0.05, sc.goal[1], sc.goal[2]))
    r_near = pl.plan(near)
    assert r_near.iterations < cfg.min_iterations  # replayed cache, accepted early
    far = None
    rng = np.random.default_rng(0)
    while far is None:
        cand = random_scene(rng)
        if np.hypot(cand.goal[0] - sc.goal[0], cand.goal[1] - sc.goal[1]) > 1.0:
            try:
                cand2 = sc.with_goal(cand.goal)
                cand2.check_poses(cfg.clearance)
                if is_blocked(cand2, cfg):
                    far = cand2
            except InputError:
                pass
    r_far = pl.plan(far)
    assert r_far.iterations >= cfg.min_iterations  # fresh search, cache was dropped
    np.testing.assert_allclose(pl.cache.goal[:2], far.goal[:2])


def test_obstacle_memory_keeps_close_unseen_obstacles():
    mem = ObstacleMemory(min_view_distance=0.5)
    o = np.array([[1.0, 0.0, 0.25]])
    assert len(mem.update(o, (-2.0, 0.0))) == 1
    kept = mem.update(np.zeros((0, 3)), (0.4, 0.0))  # edge 0.35 m away: too close to be seen
    assert len(kept) == 1 and kept[0, 0] == 1.0
    dropped = mem.update(np.zeros((0, 3)), (-2.0, 0.0))  # far again, perception is trusted
    assert len(dropped) == 0
    # a planner that lost sight of a close obstacle still plans around it
    pl = Replanner(PlanConfig(), np.random.default_rng(0))
    sc = Scene((0.0, 0.0, 0.0), (3.0, 0.0, 0.0), (Obstacle(0.8, 0.0, 0.25),))
    pl.plan(sc)
    lost = Scene((0.2, 0.0, 0.0), (3.0, 0.0, 0.0), ())
    res = pl.plan(lost)
    assert _dense_min_clearance(sc, res.path) >= 0.0


def test_bad_poses_give_invalid_status_with_clear_messages():
    sc = Scene((0.1, 0.0, 0.0), (3.0, 0.0, 0.0), (Obstacle(0.0, 0.0, 0.25),))
    res = plan_path(sc)
    assert res.status is PlanStatus.INVALID_START and not res.found
    assert "start (0.100, 0.000) is inside obstacle 0" in res.message
    with pytest.raises(InputError, match="start .* inside obstacle"):
        res.raise_for_input()  # what `naokit plan rrt` does with a user's scene
    out = plan_path([], start=(0, 0), goal=(6.0, 0.0))
    assert out.status is PlanStatus.INVALID_GOAL and "goal (6.000, 0.000) is outside the field" in out.message
    for planner in ("visgraph", "potential", "rrt_rot"):
        assert plan_path(sc, config=PlanConfig(planner=planner)).status is PlanStatus.INVALID_START
        goal_in = Scene((-3.0, 0.0, 0.0), (0.05, 0.0, 0.0), sc.obstacles)
        assert plan_path(goal_in, config=PlanConfig(planner=planner)).status is PlanStatus.INVALID_GOAL


class _Corridor:
    """A validity checker that is not a DiscWorld: a 6 m x 2 m box with a wall at x = 0 that
    leaves a gap for y > 0.5 (the planner must only use points_free / segments_free / bounds)."""

    bounds = (-3.0, 3.0, -1.0, 1.0)

    def points_free(self, p):
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        inside = (p[:, 0] >= -3) & (p[:, 0] <= 3) & (p[:, 1] >= -1) & (p[:, 1] <= 1)
        return inside & ~((np.abs(p[:, 0]) < 0.1) & (p[:, 1] < 0.5))

    def segments_free(self, a, b):
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        t = np.linspace(0.0, 1.0, 200)[None, :, None]  # dense sampling: 3 cm on a 6 m segment < 0.2 m wall
        pts = a[:, None, :] + t * (b - a)[:, None, :]
        return self.points_free(pts.reshape(-1, 2)).reshape(len(a), -1).all(axis=1)


def test_rrt_solves_in_any_validity_checker():
    from naokit.plan.validity import ValidityChecker

    chk = _Corridor()
    assert isinstance(chk, ValidityChecker)
    res = RRTPlanner(PlanConfig()).solve(chk, (-2.0, -0.5), (2.0, -0.5), np.random.default_rng(3))
    assert res.status is PlanStatus.FOUND
    assert chk.segments_free(res.path[:-1, :2], res.path[1:, :2]).all()
    assert res.path[:, 1].max() > 0.5  # went through the gap
    assert res.length_m >= 2 * math.hypot(2.0, 1.0) - 1e-6  # the straight route via the gap corner
    bad = RRTPlanner(PlanConfig()).solve(chk, (0.0, 0.0), (2.0, -0.5))
    assert bad.status is PlanStatus.INVALID_START and "not free" in bad.message


def test_plan_path_api_with_obstacle_tuples_and_start_equals_goal():
    res = plan_path([(0.0, 0.0, 0.25)], start=(-3, 0, 0), goal=(3, 0, 0))
    assert res.found and res.length_m > 6.0 and res.spline.shape[1] == 3
    same = plan_path([], start=(1, 1, 0), goal=(1, 1, 0))
    assert same.found and same.length_m == 0.0


def test_potential_field_fails_on_walls_and_succeeds_in_free_space():
    free = plan_potential(Scene((-3, -1, 0), (3, 1, 0)))
    assert free.found and free.length_m == pytest.approx(math.hypot(6, 2), rel=0.01)
    rng = np.random.default_rng(3)
    fails = [not plan_potential(wall_scene(rng)).found for _ in range(10)]
    assert sum(fails) >= 8
    res = plan_potential(wall_scene(np.random.default_rng(4)))
    assert "local minimum" in res.message or "collide" in res.message


def test_rotation_aware_rrt_walks_backwards_for_a_short_step_back():
    cfg = PlanConfig(planner="rrt_rot")
    sc = Scene((0.0, 0.0, 0.0), (-0.8, 0.0, 0.0), (Obstacle(2.0, 2.0, 0.25),))
    res = plan_path(sc, config=cfg, rng=np.random.default_rng(0))
    assert res.found and res.planner == "rrt_rot"
    assert np.max(np.abs(res.path[:, 2])) < 0.5  # keeps facing forward instead of turning around
    vis = plan_visgraph(sc, cfg)
    lim = WalkLimits.from_plan_config(cfg)
    assert walk_time(res.path, lim) < walk_time(turn_walk_turn(vis.path, 0.0, 0.0), lim)


def test_walk_time_model_analytic():
    cfg = WalkLimits.from_plan_config(PlanConfig(forward_speed=0.25, backward_speed=0.1, sideways_speed=0.1, turn_speed=1.0))
    assert walk_time(np.array([[0, 0, 0], [1, 0, 0]]), cfg) == pytest.approx(4.0)
    assert walk_time(np.array([[0, 0, 0], [-1, 0, 0]]), cfg) == pytest.approx(10.0)
    assert walk_time(np.array([[0, 0, math.pi / 2], [0, 1, math.pi / 2]]), cfg) == pytest.approx(4.0)
    assert walk_time(np.array([[0, 0, 0], [0, 0, 2.0]]), cfg) == pytest.approx(2.0)


def test_generators_respect_their_specification():
    rng = np.random.default_rng(1)
    for _ in range(30):
        s = random_scene(rng)
        assert 3 <= len(s.obstacles) <= 10
        assert all(o.r == 0.25 and abs(o.x) <= 4.5 and abs(o.y) <= 3.0 for o in s.obstacles)
        assert math.hypot(s.goal[0] - s.start[0], s.goal[1] - s.start[1]) >= 3.0
        s.check_poses()
        w = wall_scene(rng)
        assert len(w.obstacles) == 4
        assert is_blocked(w, PlanConfig())
        w.check_poses()
    a, b = generate(5, 7), generate(5, 7)
    assert [x.to_dict() for x in a] == [x.to_dict() for x in b]


def test_world_bounds_include_border():
    sc = Scene((-4.9, 0, 0), (4.9, 0, 0))
    w = DiscWorld.from_scene(sc)
    assert w.bounds == pytest.approx((-5.05, 5.05, -3.55, 3.55))
    assert plan_path(sc).found


def test_heading_dp_never_costs_more_than_turn_walk_turn():
    from naokit.plan.headings import optimise_headings

    cfg = PlanConfig()
    pl = RRTPlanner(cfg, rotation_aware=True)
    rng = np.random.default_rng(2)
    for _ in range(25):
        xy = np.cumsum(rng.uniform(-2, 2, (int(rng.integers(2, 6)), 2)), axis=0)
        s, g = rng.uniform(-math.pi, math.pi, 2)
        dp = optimise_headings(xy, s, g, pl._edge_cost, cfg.rot_penalty)
        twt = turn_walk_turn(xy, s, g)
        np.testing.assert_allclose(dp[[0, -1], 2], [s, g])
        np.testing.assert_allclose(np.unique(dp[:, :2], axis=0), np.unique(xy, axis=0))
        assert pl.path_cost(dp) <= pl.path_cost(twt) + 1e-9
    # one metre backwards: keep facing forward (cost 2.0) rather than turn twice (2 * 0.3 * pi + 1)
    back = optimise_headings(np.array([[0.0, 0.0], [-1.0, 0.0]]), 0.0, 0.0, pl._edge_cost, cfg.rot_penalty)
    assert len(back) == 2 and np.allclose(back[:, 2], 0.0)


def test_visgraph_optimal_and_free_with_overlapping_discs():
    """Random clusters of overlapping discs of mixed radii: the visibility-graph path is free
    under the exact checker and never longer than an independent RRT's path."""
    cfg = PlanConfig()
    rng = np.random.default_rng(0)
    for t in range(25):
        k = int(rng.integers(3, 12))
        obs = tuple(Obstacle(float(x), float(y), float(r)) for x, y, r in
                    zip(rng.uniform(-2, 2, k), rng.uniform(-1.5, 1.5, k), rng.uniform(0.1, 0.5, k), strict=True))
        sc = Scene((-4.0, float(rng.uniform(-2, 2)), 0.0), (4.0, float(rng.uniform(-2, 2)), 0.0), obs)
        if sc.pose_problem(sc.start, "s", cfg.clearance) or sc.pose_problem(sc.goal, "g", cfg.clearance):
            continue
        v = plan_visgraph(sc, cfg)
        r = Replanner(cfg.with_(min_iterations=200), np.random.default_rng(t)).plan(sc)
        assert v.found == r.found or (v.found and not r.found)
        if v.found:
            assert DiscWorld.from_scene(sc, cfg.clearance).polyline_free(v.path)
            if r.found:
                assert r.length_m >= v.length_m - 1e-6


@pytest.mark.parametrize("overrides", [dict(batch_size=1), dict(goal_connect=False), dict(nearest="kdtree", batch_size=4),
                                       dict(flip_detours=True), dict(optimize_passes=0, shortcut=False)])
def test_rrt_variants_find_free_paths(overrides):
    cfg = PlanConfig(**overrides)
    for i, sc in enumerate([s for s in generate(40, 21) if is_blocked(s, cfg)][:4]):
        res = plan_path(sc, config=cfg, rng=np.random.default_rng(i))
        assert res.found
        assert _dense_min_clearance(sc, res.path) >= cfg.clearance - 1e-9
        if not cfg.goal_connect or cfg.batch_size == 1:
            assert np.hypot(*np.diff(res.raw_path[:, :2], axis=0).T).max() <= cfg.max_extension + 1e-9


class _Delegate:
    """A validity checker that is not a DiscWorld but answers exactly like one: the planners take
    their generic (numpy) code paths for it, the compiled kernels for the DiscWorld itself."""

    def __init__(self, world):
        self.w = world
        self.bounds = world.bounds
        self.centers = world.centers

    def points_free(self, p):
        return self.w.points_free(p)

    def segments_free(self, a, b):
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        # independent reference: the closest point of each segment to each centre, in numpy
        d = b - a
        dd = (d * d).sum(1)
        dd[dd == 0] = 1.0
        c = self.w.centers[None, :, :] - a[:, None, :]
        t = np.clip((c * d[:, None, :]).sum(-1) / dd[:, None], 0.0, 1.0)
        e = c - t[..., None] * d[:, None, :]
        lo, hi = np.array(self.bounds[::2]), np.array(self.bounds[1::2])
        box = ((np.minimum(a, b) >= lo) & (np.maximum(a, b) <= hi)).all(1)
        return box & ((e * e).sum(-1) >= self.w.radii2[None, :]).all(1)


def test_compiled_kernels_agree_with_the_generic_code():
    from naokit.plan.smoothing import shortcut, tighten

    cfg = PlanConfig()
    rng = np.random.default_rng(5)
    scenes = [s for s in generate(40, 13, "cluttered") if is_blocked(s, cfg)][:8]
    for i, sc in enumerate(scenes):
        w = DiscWorld.from_scene(sc, cfg.clearance)
        ref = _Delegate(w)
        a = rng.uniform(-5, 5, (300, 2))
        b = a + rng.normal(0, 1.5, (300, 2))
        np.testing.assert_array_equal(w.segments_free(a, b), ref.segments_free(a, b))
        fast = RRTPlanner(cfg).solve(w, sc.start, sc.goal, np.random.default_rng(i))
        slow = RRTPlanner(cfg).solve(ref, sc.start, sc.goal, np.random.default_rng(i))
        assert fast.found and slow.found and fast.iterations == slow.iterations
        np.testing.assert_allclose(fast.path, slow.path, atol=1e-9)
        np.testing.assert_allclose(fast.tree, slow.tree, atol=1e-9)
        np.testing.assert_allclose(tighten(fast.raw_path, w, 4), tighten(fast.raw_path, ref, 4), atol=1e-9)
        np.testing.assert_allclose(shortcut(fast.raw_path, w), shortcut(fast.raw_path, ref), atol=1e-9)


def test_compiled_replans_with_cache_agree_with_the_generic_code():
    """Replans with the waypoint cache (replay chain, previous-path winding, hysteresis) and the
    obstacle-memory-free checker: the compiled path (naokit.plan.rrt_disc) must grow the same
    trees and choose the same paths as the numpy loop, replan after replan."""
    from naokit.plan.replan import WaypointCache

    cfg = PlanConfig()
    scenes = [s for s in generate(40, 17, "cluttered") if is_blocked(s, cfg)][:6]
    for i, sc in enumerate(scenes):
        w = DiscWorld.from_scene(sc, cfg.clearance)
        ref = _Delegate(w)
        caches = [WaypointCache.from_config(cfg), WaypointCache.from_config(cfg)]
        rngs = [np.random.default_rng(i), np.random.default_rng(i)]
        jr = np.random.default_rng([i, 7])
        for r in range(4):
            goal = sc.goal if r == 0 else jitter_goal(sc, jr, 0.05, cfg).goal
            fast = RRTPlanner(cfg).solve(w, sc.start, goal, rngs[0], caches[0])
            slow = RRTPlanner(cfg).solve(ref, sc.start, goal, rngs[1], caches[1])
            assert fast.found and slow.found and fast.iterations == slow.iterations
            np.testing.assert_allclose(fast.tree, slow.tree, atol=1e-9)
            np.testing.assert_allclose(fast.path, slow.path, atol=1e-9)
            np.testing.assert_allclose(fast.spline, slow.spline, atol=1e-9)
            assert fast.spline_free == slow.spline_free


def test_compiled_cubic_spline_is_scipys_not_a_knot_interpolant():
    from scipy.interpolate import make_interp_spline

    from naokit.plan.spline import PathSpline

    rng = np.random.default_rng(0)
    for _ in range(40):
        pts = np.cumsum(rng.uniform(-2, 2, (int(rng.integers(2, 9)), 3)), axis=0)
        for heading in (False, True):
            ours = PathSpline(pts, 3, use_heading=heading)
            u = np.linspace(0.0, ours.length_param, 97)
            ref = make_interp_spline(ours.u, ours._y if ours._bs is None else ours._bs(ours.u), k=min(3, len(ours.u) - 1))
            got = ours(u)
            np.testing.assert_allclose(got[:, :2], ref(u)[:, :2], atol=1e-9)
            want_th = ref(u)[:, 2] if heading else np.arctan2(*ref(u, nu=1)[:, 1::-1].T)
            np.testing.assert_allclose(np.angle(np.exp(1j * (got[:, 2] - want_th))), 0.0, atol=1e-7)


def test_compiled_spline_samples_equal_pathspline():
    from naokit.plan.spline import PathSpline, sample_spline

    rng = np.random.default_rng(3)
    for _ in range(40):
        pts = np.cumsum(rng.uniform(-2, 2, (int(rng.integers(2, 8)), 2)), axis=0)
        pts = np.vstack([pts, pts[-1:]]) if rng.random() < 0.2 else pts  # a repeated corner
        a, b = sample_spline(pts, 3, 0.05), PathSpline(pts, 3).sample(0.05)
        assert a.shape == b.shape
        np.testing.assert_allclose(a[:, :2], b[:, :2], atol=1e-9)
        np.testing.assert_allclose(np.angle(np.exp(1j * (a[:, 2] - b[:, 2]))), 0.0, atol=1e-7)
