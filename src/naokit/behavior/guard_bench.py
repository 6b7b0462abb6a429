"""Benchmark of the instability stop (report 7.1) on the MuJoCo NAO walking with naokit's
walking engine: the 2026 pushes (20 N for 0.1 s on the torso while walking 300 mm/s).

Per trial the robot walks forward at `speed` for `seconds` and is pushed once, at a random time
3.0-3.5 s after the walk request (a random gait phase), alternately from its right, its left,
from behind and from the front (lateral and frontal pushes); the same scenario (robot seed,
push time and direction) is walked twice - without and with the guard (`InstabilityGuard`,
`GuardConfig` of the behaviour config, by default the capture-point detector with the
immediate halt). The guard reads angleX/angleY and the gyro from the robot's IMU every
control cycle. Speed loss is measured on `free_trials` undisturbed walks (no push) with and
without the guard: 1 - mean speed with / mean speed without (true torso advance / time).
Targets: falls with the guard at most half of those without, speed loss <= 10 %.

Push levels (`levels`, force @ walking speed) walk the same scenarios (robot seeds, push times
and directions); each level is reported apart, the `headline` level gives the top-level figures.
Robot seeds: `seed * 1000 + k` for the pushed trials (push times from rng(seed)),
`seed * 1000 + 500 + k` for the undisturbed ones. Tuning seeds of the current defaults: `seed = 2`
(2000-2119 pushed at 20 N / 300 mm/s, 2000-2039 at 25 N / 300 mm/s and 20 N / 350 mm/s,
2500-2509 undisturbed at 350 mm/s) and, for the thresholds, realistic walks with robot seeds
301-312; held out: `seed = 9` (9000-9079 / 9500-9519, the fresh set of the final measurement),
`seed = 8` (the previous session's fresh set) and `seed = 1` (the default; looked at in several
earlier measurements). The walk is driven through `instability.EngineStop`, the Player's stop. A fall ends that walk (counted). The simulated robot follows the command's realism
(`naokit behavior guard-bench --realism`, default realistic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from naokit.behavior.config import GuardConfig
from naokit.behavior.instability import EngineStop, InstabilityGuard
from naokit.errors import InputError

PUSH_FORCE = 20.0  # [N]
PUSH_DURATION = 0.1  # [s]
DIRECTIONS = (("from the right", math.pi / 2), ("from the left", -math.pi / 2),
              ("from behind", 0.0), ("from the front", math.pi))  # push direction rel. to the heading


@dataclass
class DirectionRow:
    direction: str
    trials: int
    falls_without: int
    falls_with: int
    stops_with: float  # mean guard stops per trial


@dataclass
class LevelRow:
    """One push level: `trials` pushed walks, each walked without and with the guard."""

    name: str  # "20 N at 300 mm/s"
    force: float  # [N]
    speed: float  # [m/s]
    trials: int = 0
    falls_without: int = 0
    falls_with: int = 0
    stops_with: float = 0.0  # mean guard stops per pushed walk
    halved: bool = False  # falls_without > 0 and falls_with <= falls_without / 2
    rows: list[DirectionRow] = field(default_factory=list)
    # seconds from the push: to the first stop (guarded walks that stopped), to each fall
    stop_delays: list[float] = field(default_factory=list)
    fall_delays_without: list[float] = field(default_factory=list)
    fall_delays_with: list[float] = field(default_factory=list)


FAST_FALL_S = 1.0  # a fall within this long after the push: within the step the push lands in


@dataclass
class SpeedRow:
    speed: float  # requested [m/s]
    walks: int = 0
    speed_without: float = 0.0  # achieved, mean [m/s]
    speed_with: float = 0.0
    speed_loss: float = 0.0
    false_stops: int = 0
    falls_without: int = 0
    falls_with: int = 0


@dataclass
class GuardBenchResult:
    """Top-level `falls_without`, `falls_with`, `trials` are the headline push level's
    (`headline`), `speed_loss` the largest over the undisturbed speeds; `levels` has every push
    level, `free` every undisturbed speed."""

    available: bool
    reason: str = ""
    speed: float = 0.0
    force: float = PUSH_FORCE
    push_duration: float = PUSH_DURATION
    headline: str = ""  # the push level of the top-level figures
    trials: int = 0
    falls_without: int = 0
    falls_with: int = 0
    free_trials: int = 0
    speed_without: float = 0.0  # undisturbed at `speed` [m/s]
    speed_with: float = 0.0
    speed_loss: float = 0.0  # max over the undisturbed speeds of 1 - speed_with / speed_without
    false_stops: int = 0  # guard stops on the undisturbed walks (all speeds)
    free_falls_without: int = 0
    free_falls_with: int = 0
    rows: list[DirectionRow] = field(default_factory=list)  # the headline level per direction
    levels: list[LevelRow] = field(default_factory=list)
    free: list[SpeedRow] = field(default_factory=list)
    target_met: bool = False  # headline level halved and speed loss <= 10 %
    seeds: str = ""
    robots: str = ""  # the pushed robot seeds, "1000-1039"
    free_robots: str = ""  # the undisturbed ones, "1500-1519"
    also: list = field(default_factory=list)  # further seed sets (`also_seeds`), each a GuardBenchResult
    plot: str = ""
    guard: dict = field(default_factory=dict)
    tables: list = field(default_factory=list)
    command: str = ""

    def text(self) -> str:
        if not self.available:
            return f"guard benchmark not available: {self.reason}"
        lines = [f"{self.push_duration:.1f} s pushes (robot seeds {self.seeds}); headline: {self.headline}",
                 "push level               trials  falls w/o  falls with  stops/trial  halved"]
        for lv in self.levels:
            lines.append(f"{lv.name:<24} {lv.trials:6d}  {lv.falls_without:9d}  {lv.falls_with:10d}  "
                         f"{lv.stops_with:11.1f}  {'yes' if lv.halved else 'no'}")
        lines.append(f"{self.headline} per direction:")
        for r in self.rows:
            lines.append(f"  {r.direction:<15} {r.trials:6d}  {r.falls_without:9d}  {r.falls_with:10d}  {r.stops_with:11.1f}")
        for f in self.free:
            lines.append(f"undisturbed at {f.speed * 1000:.0f} mm/s ({f.walks} walks): {f.speed_without * 1000:.0f} mm/s "
                         f"without, {f.speed_with * 1000:.0f} with the guard: speed loss {f.speed_loss:.1%}, "
                         f"{f.false_stops} false stops")
        lines.append(f"target {'met' if self.target_met else 'NOT met'} (headline falls halved, speed loss <= 10 %)")
        for a in self.also:
            lines.append(f"also robot seeds {a.seeds}:")
            lines += ["  " + line for line in a.text().splitlines()[1:]]
        if self.plot:
            lines.append(f"plot: {self.plot}")
        return "\n".join(lines)


def level_name(force: float, speed: float) -> str:
    return f"{force:g} N at {speed * 1000:.0f} mm/s"


def parse_levels(text: str) -> list[tuple[float, float]]:
    """`"20@300,25@300"` -> [(20.0, 0.3), (25.0, 0.3)]: push force [N] @ walking speed [mm/s]."""
    out = []
    for part in [p.strip() for p in text.split(",") if p.strip()] or [""]:
        try:
            f, v = (float(x) for x in part.split("@"))
        except ValueError:
            raise InputError(f"push level {part!r}: expected FORCE@SPEED (N@mm/s), e.g. 20@300") from None
        if not (math.isfinite(f) and math.isfinite(v) and 0 < f <= 200 and 0 < v <= 1000):
            raise InputError(f"push level {part!r}: force must be in (0, 200] N, speed in (0, 1000] mm/s")
        out.append((f, v / 1000.0))
    if len(set(out)) != len(out):
        raise InputError(f"push levels {text!r}: a level is given twice")
    return out


def _walk_once(force: float, direction: float, push_at: float, use_guard: bool, seed: int, seconds: float,
               speed: float, cfg: GuardConfig, record: bool = False, params=None):
    """One walk (`params`: walking-engine parameters, default the engine's)."""
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.simio import make_robot

    robot = make_robot(None, (-4.0, 2.0, 0.0), seed=seed)
    eng = WalkingEngine(robot, params)
    eng.start()
    guard = InstabilityGuard(cfg)
    stop = EngineStop(eng, guard, active=use_guard)
    t0 = robot.time()
    p0 = robot.true_pose_torso_to_world()[:2, 3].copy()
    pushed = False
    log = []
    fell = False
    while robot.time() - t0 < seconds:
        t = robot.time() - t0
        if force > 0 and not pushed and t >= push_at:
            t_w = robot.true_pose_torso_to_world()
            yaw = math.atan2(t_w[1, 0], t_w[0, 0]) + direction
            robot.push((force * math.cos(yaw), force * math.sin(yaw), 0.0), PUSH_DURATION)
            pushed = True
        imu = robot.imu()
        s = stop.cycle(imu, t, (speed, 0.0, 0.0))
        info = eng.cycle()
        robot.step()
        if record:
            log.append((t, imu.angle_x, imu.angle_y, s.mean_x, s.mean_y, use_guard and s.stopped))
        if info.fallen or robot.fallen():
            fell = True
            break
    dist = float(robot.true_pose_torso_to_world()[0, 3] - p0[0])
    elapsed = max(robot.time() - t0, 1e-6)
    return fell, dist / elapsed, guard.stops, log


def also_counts(trials: int, free_trials: int, also_trials: int | None = None,
                also_free_trials: int | None = None) -> tuple[int, int]:
    """Pushed and undisturbed walks of each further seed set (default: the main set's)."""
    return (trials if also_trials is None else also_trials,
            free_trials if also_free_trials is None else also_free_trials)


def job_count(trials: int, free_trials: int, n_levels: int, n_free_speeds: int, n_also: int = 0,
              also_trials: int | None = None, also_free_trials: int | None = None) -> int:
    """How many walks `run_guard_bench` runs (each once without and once with the stop)."""
    at, af = also_counts(trials, free_trials, also_trials, also_free_trials)
    return 2 * (n_levels * (trials + n_also * at) + n_free_speeds * (free_trials + n_also * af))


def run_guard_bench(trials: int = 20, seconds: float = 6.0, seed: int = 1, out_dir: Path | None = None,
                    speed: float = 0.3, cfg: GuardConfig | None = None, free_trials: int = 5,
                    force: float = PUSH_FORCE, progress=None, executor=None,
                    levels: list[tuple[float, float]] | None = None, headline: tuple[float, float] | None = None,
                    free_speeds: list[float] | None = None, also_seeds: list[int] | None = None,
                    also_trials: int | None = None, also_free_trials: int | None = None) -> GuardBenchResult:
    """`levels` [(force N, speed m/s)] (default [(force, speed)]): every level walks the same
    scenarios (robot seeds, push times and directions), each without and with the guard;
    `headline` (default the first level) gives the top-level figures. `free_speeds` (default
    [speed]) are the undisturbed walks' speeds. `executor` (naokit.executor, default serial) runs
    the independent walks; the results do not depend on it (each walk is seeded). `also_seeds`:
    further seed sets walked with the same levels and speeds, each reported apart (`also`, and
    their own rows in the levels, timing and speed tables), with `also_trials` pushed and
    `also_free_trials` undisturbed walks (default `trials`, `free_trials`); the top-level figures
    are `seed`'s."""
    from naokit.executor import Job
    from naokit.walk.bench import _sweep

    cfg = cfg or GuardConfig()
    levels = list(levels or [(force, speed)])
    headline = headline or levels[0]
    if headline not in levels:
        raise InputError(f"headline level {level_name(*headline)} is not one of the push levels")
    free_speeds = list(free_speeds or [speed])
    res = GuardBenchResult(True, speed=free_speeds[0], force=headline[0], trials=trials, free_trials=free_trials,
                           guard=dict(vars(cfg)), headline=level_name(*headline),
                           robots=f"{seed * 1000}-{seed * 1000 + trials - 1}",
                           free_robots=f"{seed * 1000 + 500}-{seed * 1000 + 500 + free_trials - 1}",
                           seeds=f"{seed * 1000}..{seed * 1000 + trials - 1} pushed, "
                                 f"{seed * 1000 + 500}..{seed * 1000 + 500 + free_trials - 1} undisturbed")
    rng = np.random.default_rng(seed)
    plan = []
    for k in range(trials):
        name, d = DIRECTIONS[k % len(DIRECTIONS)]
        plan.append((name, d, 3.0 + float(rng.uniform(0.0, 0.5)), seed * 1000 + k))
    jobs = [Job(f"push/{f:g}@{v * 1000:.0f}/{k}/{g}", _walk_once, (f, d, t_push, g, sd, seconds, v, cfg, True), seed=sd)
            for f, v in levels for k, (_n, d, t_push, sd) in enumerate(plan) for g in (False, True)]
    free = [seed * 1000 + 500 + k for k in range(free_trials)]
    jobs += [Job(f"free/{v * 1000:.0f}/{k}/{g}", _walk_once, (0.0, 0.0, math.inf, g, sd, seconds, v, cfg), seed=sd)
             for v in free_speeds for k, sd in enumerate(free) for g in (False, True)]
    out = iter(_sweep(jobs, executor, "guard-bench walk"))
    for f, v in levels:
        lv = LevelRow(level_name(f, v), f, v, trials)
        rows = {name: DirectionRow(name, 0, 0, 0, 0.0) for name, _ in DIRECTIONS}
        for k, (name, _d, t_push, _sd) in enumerate(plan):
            (f0, _, _, log0), (f1, _, st, log1) = next(out), next(out)
            first = next((row[0] for row in log1 if row[5] and row[0] >= t_push), None)
            if first is not None:
                lv.stop_delays.append(round(first - t_push, 3))
            if f0 and log0:
                lv.fall_delays_without.append(round(log0[-1][0] - t_push, 3))
            if f1 and log1:
                lv.fall_delays_with.append(round(log1[-1][0] - t_push, 3))
            r = rows[name]
            r.trials += 1
            r.falls_without += f0
            r.falls_with += f1
            r.stops_with += st
            lv.falls_without += f0
            lv.falls_with += f1
            lv.stops_with += st
            if progress:
                progress(f"{lv.name} trial {k + 1}/{trials} {name}: fell without {f0}, with {f1} ({st} stops)")
        for r in rows.values():
            r.stops_with = r.stops_with / r.trials if r.trials else 0.0
        lv.stops_with = lv.stops_with / trials if trials else 0.0
        lv.rows = [r for r in rows.values() if r.trials]
        lv.halved = lv.falls_without > 0 and lv.falls_with <= 0.5 * lv.falls_without
        res.levels.append(lv)
        if (f, v) == headline:
            res.falls_without, res.falls_with, res.rows = lv.falls_without, lv.falls_with, lv.rows
    for v in free_speeds:
        sr = SpeedRow(v, free_trials)
        v0, v1 = [], []
        for k in range(free_trials):
            (f0, s0, _, _), (f1, s1, st, _) = next(out), next(out)
            sr.falls_without += f0
            sr.falls_with += f1
            sr.false_stops += st
            v0.append(s0)
            v1.append(s1)
            if progress:
                progress(f"undisturbed {v * 1000:.0f} mm/s {k + 1}/{free_trials}: {s0 * 1000:.0f} vs {s1 * 1000:.0f} mm/s "
                         f"({st} stops)")
        if v0:
            sr.speed_without, sr.speed_with = float(np.mean(v0)), float(np.mean(v1))
            sr.speed_loss = 1.0 - sr.speed_with / max(sr.speed_without, 1e-9)
        res.free.append(sr)
        res.false_stops += sr.false_stops
        res.free_falls_without += sr.falls_without
        res.free_falls_with += sr.falls_with
    if res.free:
        res.speed_without, res.speed_with = res.free[0].speed_without, res.free[0].speed_with
        res.speed_loss = max(f.speed_loss for f in res.free)
    head = next(lv for lv in res.levels if (lv.force, lv.speed) == headline)
    res.target_met = head.halved and res.speed_loss <= 0.10
    at, af = also_counts(trials, free_trials, also_trials, also_free_trials)
    for sd in also_seeds or []:
        if sd == seed:
            raise InputError(f"seed set {sd} is given twice")
        sub = run_guard_bench(at, seconds, sd, None, speed, cfg, af, force, progress, executor, levels, headline,
                              free_speeds)
        sub.tables, sub.guard = [], {}  # the top level has them
        res.also.append(sub)
    res.tables = _tables(res)
    if out_dir is not None:
        res.plot = str(plot_guard_trace(out_dir / "guard_trace.png", headline[0], seed, seconds, headline[1], cfg))
    return res


def _tables(res: GuardBenchResult) -> list[dict]:
    def pct(a: int, b: int):
        return round(100.0 * a / b) if b else None

    sets = [res, *res.also]
    return [
        {"name": "levels", "title": f"{res.push_duration:.1f} s pushes, the same scenarios without and with the instability "
                                    f"stop, per robot seed set (headline: {res.headline}, robots {res.robots})",
         "columns": ["push", "robots", "trials", "falls without", "falls with", "falls with / without [%]", "stops per trial",
                     "halved"],
         "rows": [[lv.name, r.robots, lv.trials, lv.falls_without, lv.falls_with, pct(lv.falls_with, lv.falls_without),
                   round(lv.stops_with, 2), "yes" if lv.halved else "no"] for r in sets for lv in r.levels]},
        {"name": "timing", "title": f"When the falls come: within {FAST_FALL_S:g} s of the push (hard: the step the push "
                                    "lands in) or later, and when the stop comes",
         "columns": ["push", "robots", f"falls without, < {FAST_FALL_S:g} s", "falls without, later",
                     f"falls with, < {FAST_FALL_S:g} s", "falls with, later", "stop after the push, median [s]",
                     "stop after the push, max [s]"],
         "rows": [[lv.name, r.robots, sum(t < FAST_FALL_S for t in lv.fall_delays_without),
                   sum(t >= FAST_FALL_S for t in lv.fall_delays_without), sum(t < FAST_FALL_S for t in lv.fall_delays_with),
                   sum(t >= FAST_FALL_S for t in lv.fall_delays_with),
                   round(float(np.median(lv.stop_delays)), 2) if lv.stop_delays else None,
                   round(max(lv.stop_delays), 2) if lv.stop_delays else None] for r in sets for lv in r.levels]},
        {"name": "directions", "title": "Every push level per direction and robot seed set: falls without -> with the stop",
         "columns": ["push", "robots", *[n for n, _ in DIRECTIONS]],
         "rows": [[lv.name, r.robots, *[next((f"{d.falls_without} -> {d.falls_with}" for d in lv.rows if d.direction == n), None)
                                        for n, _ in DIRECTIONS]] for r in sets for lv in r.levels]},
        {"name": "pushes", "title": f"{res.headline} (headline level, robots {res.robots}) per push direction: falls "
                                    "without and with the instability stop",
         "columns": ["push", "trials", "falls without", "falls with", "stops per trial"],
         "rows": [[r.direction, r.trials, r.falls_without, r.falls_with, round(r.stops_with, 2)] for r in res.rows]
         + [["all", res.trials, res.falls_without, res.falls_with, None]]},
        {"name": "speed", "title": "Undisturbed walks: speed with and without the instability stop",
         "columns": ["speed [mm/s]", "robots", "walks", "speed without [mm/s]", "speed with [mm/s]", "speed loss [%]",
                     "false stops", "falls without", "falls with"],
         "rows": [[round(f.speed * 1000), r.free_robots, f.walks, round(f.speed_without * 1000), round(f.speed_with * 1000),
                   round(100 * f.speed_loss, 1), f.false_stops, f.falls_without, f.falls_with]
                  for r in sets for f in r.free]},
    ]


def plot_guard_trace(path: Path, force: float, seed: int, seconds: float, speed: float, cfg: GuardConfig) -> Path:
    """angleX, angleY and the stop decision over one pushed walk with the guard (Figs. 7.1/7.2).
    An illustration, not a measurement: the first of up to 5 seeded walks that the guarded
    robot survives is drawn (the last tried one if it fell in all)."""

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from naokit.fileio import save_figure_png

    for k in range(5):
        fell, _, _, log = _walk_once(force, DIRECTIONS[k % 4][1], 3.2, True, seed * 1000 + 990 + k, seconds, speed, cfg,
                                      record=True)
        if not fell:
            break
    a = np.array(log, dtype=float)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(a[:, 0], np.degrees(a[:, 1]), "k-", lw=0.8, label="angleX")
    ax.plot(a[:, 0], np.degrees(a[:, 2]), "r-", lw=0.8, label="angleY")
    ax.plot(a[:, 0], np.degrees(a[:, 3]), "k--", lw=1.2, label="mean |angleX|")
    ax.plot(a[:, 0], np.degrees(a[:, 4]), "r--", lw=1.2, label="mean |angleY|")
    if cfg.mode == "angle":
        ax.axhline(math.degrees(cfg.threshold_x), color="k", ls=":", lw=1)
        ax.axhline(math.degrees(cfg.threshold_y), color="r", ls=":", lw=1)
    ax.set_ylabel("tilt [deg]")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"instability stop, one {force:.0f} N push (report Figs. 7.1/7.2)")
    ax2.step(a[:, 0], a[:, 5], "b-", where="post")
    ax2.set_ylabel("stop")
    ax2.set_xlabel("time [s]")
    return save_figure_png(fig, path, dpi=90, tight_layout=True)
