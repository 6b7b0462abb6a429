"""Walking-engine parameter tuning on the simulator (report 4.2, abandoned there for lack of robots).

Search space: the report's subset (4.2.1), `SearchSpace` dimensions in this order:
legJointHardness[0..4] (the sixth, AnkleRoll, stays as it is: the report knew it must be soft;
here it keeps its default), heightPolygon[0..4] in (0, 1), polygonLeft[0..3] (polygonRight is
mirrored by the engine), footYDistance, doubleSupportRatio, xOffset, and the double-step
duration in {0.4, 0.6, 0.8, 1.0} s (the report's stepDuration is the duration of a *double*
step, left + right; naokit's `stepDuration` is one step, so it gets half the value). Bounds
are chosen inside the engine's validity ranges and away from limp joints (hardness >= 0.4).

Fitness "timing" (the report's; minimised, seconds): walk straight at `speed` for 10 s.
The recording runs longer than the walk (standing `pre_s` before and `post_s` after, as the
report says it must) and holds, every control cycle, the two feet's FSR sums (the Robot
port) and the engine's planned phase. From the recording:
- actual events: a foot lifts off when its share of the total FSR load drops below
  `LIFT_SHARE` and touches down when it rises above `TOUCH_SHARE` (hysteresis), each for at
  least two cycles;
- planned events (target): the single-support phase of foot A starts = planned lift-off of
  the other foot, ends = its planned touch-down;
- walk start / end are detected in the recording as the first actual lift-off and the last
  actual touch-down (both logs come from the same control cycle here, so no clock shift has
  to be compensated; the report's logs were separate);
- each planned event is matched (greedy, in time order) with the nearest unused actual event
  of the same foot and kind within `CAP` s; the fitness is the mean |t_actual - t_planned|
  over the planned events (an unmatched one counts `CAP`), plus `CAP` x (actual events in
  the walk window that match nothing) / (planned events), plus `FALL_PENALTY` (+ the
  unwalked fraction of the 10 s) when the robot falls.

Fitness "speed" (an alternative, more useful one; minimised, dimensionless): walk at a
requested 0.25 m/s for 10 s and take a 15 N lateral push at 6 s; relative error of the
achieved forward speed (simulator ground truth, measured after 3 s) + max torso tilt [rad]
after the start + `FALL_PENALTY` when it falls.

Tuning: `tune(...)` runs an optimiser from `naokit.optimize.make_optimizer` (default the
report's (3+9)-ES, warm-started at the engine defaults) for a small budget on training seed(s);
with `state_path` the optimiser's `state_dict()` and the values of the batch in progress are
written atomically (naokit.fileio) after every evaluation, and a rerun with the same file
continues exactly where it stopped. `evaluate_heldout(...)` compares the defaults and the
tuned parameters on seeds the tuning never saw. Seeds select the simulated robot's sensor
noise streams (the robot itself has zero joint offsets).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from naokit.errors import InputError
from naokit.walk.params import WalkParams, validate_params

LIFT_SHARE = 0.05  # foot off the floor below this share of the total FSR load
TOUCH_SHARE = 0.15  # foot on the floor above this share
CAP = 0.15  # [s] matching window and the cost of a missing event
FALL_PENALTY = 10.0
DOUBLE_STEP_VALUES = [0.4, 0.6, 0.8, 1.0]  # report 4.2.1 [s]
FITNESSES = ("timing", "speed")

# (name, lower, upper) per dimension; the double-step duration is discrete
DIMENSIONS: list[tuple[str, float, float]] = (
    [(f"legJointHardness[{i}]", 0.4, 1.0) for i in range(5)]
    + [(f"heightPolygon[{i}]", 0.05, 0.99) for i in range(5)]
    + [(f"polygonLeft[{i}]", -0.02, 0.02) for i in range(4)]
    + [("footYDistance", 0.088, 0.14), ("doubleSupportRatio", 0.1, 0.5), ("xOffset", -0.02, 0.03),
       ("doubleStepDuration", 0.4, 1.0)]
)


def search_space():
    from naokit.optimize import SearchSpace

    lo = [d[1] for d in DIMENSIONS]
    hi = [d[2] for d in DIMENSIONS]
    return SearchSpace(lo, hi, {len(DIMENSIONS) - 1: DOUBLE_STEP_VALUES}, [d[0] for d in DIMENSIONS])


def params_to_vector(p: WalkParams) -> np.ndarray:
    r = p.report
    return np.array([*r.legJointHardness[:5], *r.heightPolygon, *r.polygonLeft, r.footYDistance,
                     r.doubleSupportRatio, r.xOffset, 2.0 * r.stepDuration], dtype=float)


def vector_to_params(x: np.ndarray, base: WalkParams | None = None) -> WalkParams:
    """Parameters from a search-space vector (other parameters from `base` or the defaults)."""
    x = np.asarray(x, dtype=float).ravel()
    if x.size != len(DIMENSIONS) or not np.all(np.isfinite(x)):
        raise InputError(f"parameter vector: expected {len(DIMENSIONS)} finite values, got {x.size}")
    p = (base or WalkParams()).copy()
    r = p.report
    r.legJointHardness = [float(v) for v in x[0:5]] + [r.legJointHardness[5]]
    r.heightPolygon = [float(v) for v in x[5:10]]
    r.polygonLeft = [float(v) for v in x[10:14]]
    r.footYDistance, r.doubleSupportRatio, r.xOffset = float(x[14]), float(x[15]), float(x[16])
    r.stepDuration = float(x[17]) / 2.0
    return validate_params(p, "tuned parameters")


# ---- recording and the timing fitness ---------------------------------------------------------
@dataclass
class WalkRecording:
    dt: float
    t: np.ndarray  # (n,) recording clock [s]
    load_left: np.ndarray  # (n,) FSR sums [N]
    load_right: np.ndarray
    phase: list[str]  # planned phase per cycle
    walk_start_cmd: float  # when the speed request was made [s]
    walk_stop_cmd: float
    fell: bool
    fell_at: float | None
    achieved_vx: float = math.nan  # ground truth, after 3 s (or half the walk) [m/s]
    max_tilt: float = 0.0  # [rad]


def record_walk(params: WalkParams, seed: int, seconds: float = 10.0, speed: float = 0.15,
                pre_s: float = 1.0, post_s: float = 2.0, push_n: float = 0.0, push_at_s: float = 6.0,
                noise: bool = True) -> WalkRecording:
    """Stand `pre_s`, walk straight at `speed` [m/s] for `seconds`, stop, record `post_s` more."""
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine

    robot = simio.make_robot(simio.faults_for("zero", seed), (-3.0, 0.0, 0.0), seed=seed, noise=noise)
    engine = WalkingEngine(robot, params)
    engine.start()
    dt = engine.dt
    n_pre, n_walk, n_post = (int(round(v / dt)) for v in (pre_s, seconds, post_s))
    t, ll, lr, ph = [], [], [], []
    fell_at = None
    pose0 = None
    max_tilt = 0.0
    k_settle = n_pre + int(round(min(3.0, seconds / 2) / dt))
    achieved = math.nan
    for k in range(n_pre + n_walk + n_post):
        if k == n_pre:
            engine.set_speed(speed, 0.0, 0.0)
        if k == n_pre + n_walk:
            engine.stop()
        if k == k_settle:
            pose0 = simio.true_torso_pose(robot)
        if push_n > 0 and k == n_pre + int(round(push_at_s / dt)):
            yaw = simio.true_torso_pose(robot)[2] + math.pi / 2
            simio.push(robot, (push_n * math.cos(yaw), push_n * math.sin(yaw), 0.0), 0.1)
        fsr = robot.fsr()
        t.append(robot.time())
        ll.append(float(np.sum(fsr.left)))
        lr.append(float(np.sum(fsr.right)))
        info = engine.cycle()
        ph.append(info.phase)
        if info.fallen or robot.fallen():
            fell_at = robot.time()
            break
        robot.step()
        if k > n_pre:
            max_tilt = max(max_tilt, robot.torso_tilt())
        if k == n_pre + n_walk - 1 and pose0 is not None:
            p1 = simio.true_torso_pose(robot)
            span = (k + 1 - k_settle) * dt
            c, s = math.cos(pose0[2]), math.sin(pose0[2])
            achieved = (c * (p1[0] - pose0[0]) + s * (p1[1] - pose0[1])) / span
    t0 = t[0] if t else 0.0
    rec = WalkRecording(dt, np.asarray(t), np.asarray(ll), np.asarray(lr), ph, t0 + n_pre * dt,
                        t0 + (n_pre + n_walk) * dt, fell_at is not None, fell_at, max_tilt=max_tilt)
    if fell_at is None and pose0 is not None:
        rec.achieved_vx = float(achieved)
    return rec


def actual_events(rec: WalkRecording) -> list[tuple[float, str, str]]:
    """(time, foot, "lift"|"touch") from the FSR loads (hysteresis, >= 2 cycles)."""
    total = np.maximum(rec.load_left + rec.load_right, 1e-6)
    out = []
    for foot, load in (("left", rec.load_left), ("right", rec.load_right)):
        share = load / total
        on = True
        k = 0
        n = len(share)
        while k < n - 1:
            if on and share[k] < LIFT_SHARE and share[k + 1] < LIFT_SHARE:
                on = False
                out.append((float(rec.t[k]), foot, "lift"))
            elif not on and share[k] > TOUCH_SHARE and share[k + 1] > TOUCH_SHARE:
                on = True
                out.append((float(rec.t[k]), foot, "touch"))
            k += 1
    return sorted(out)


def planned_events(rec: WalkRecording) -> list[tuple[float, str, str]]:
    """(time, foot, "lift"|"touch") from the engine's planned phases."""
    out = []
    prev = None
    for tk, ph in zip(rec.t, rec.phase, strict=True):
        if ph != prev:
            if prev is not None and prev.startswith("singleSupport"):
                swing = "right" if prev.endswith("Left") else "left"
                out.append((float(tk), swing, "touch"))
            if ph.startswith("singleSupport"):
                swing = "right" if ph.endswith("Left") else "left"
                out.append((float(tk), swing, "lift"))
        prev = ph
    return out


@dataclass
class TimingFitness:
    value: float
    mean_abs_dt_s: float  # over matched planned events
    planned: int
    matched: int
    missing: int
    extra: int
    walk_start_s: float | None  # detected in the recording
    walk_end_s: float | None
    planned_start_s: float | None
    planned_end_s: float | None
    fell: bool


def timing_fitness(rec: WalkRecording, seconds: float = 10.0) -> TimingFitness:
    """The report's FSR timing fitness of one recording (see module docstring)."""
    act = actual_events(rec)
    plan = planned_events(rec)
    lifts = [e for e in act if e[2] == "lift"]
    touches = [e for e in act if e[2] == "touch"]
    start = lifts[0][0] if lifts else None
    end = touches[-1][0] if touches else None
    used = [False] * len(act)
    errs = []
    missing = 0
    for tp, foot, kind in plan:
        best, bi = CAP, -1
        for i, (ta, fa, ka) in enumerate(act):
            if used[i] or fa != foot or ka != kind:
                continue
            d = abs(ta - tp)
            if d <= best:
                best, bi = d, i
        if bi >= 0:
            used[bi] = True
            errs.append(best)
        else:
            missing += 1
    lo = (plan[0][0] if plan else rec.walk_start_cmd) - CAP
    hi = (plan[-1][0] if plan else rec.walk_stop_cmd) + CAP
    extra = sum(1 for i, e in enumerate(act) if not used[i] and lo <= e[0] <= hi)
    n = max(1, len(plan))
    value = (sum(errs) + CAP * missing) / n + CAP * extra / n if plan else CAP * (1 + extra)
    if rec.fell:
        walked = (rec.fell_at - rec.walk_start_cmd) if rec.fell_at is not None else 0.0
        value += FALL_PENALTY + max(0.0, 1.0 - walked / seconds) * FALL_PENALTY
    return TimingFitness(float(value), float(np.mean(errs)) if errs else math.nan, len(plan), len(errs), missing,
                         extra, start, end, plan[0][0] if plan else None, plan[-1][0] if plan else None, rec.fell)


SPEED_REQUEST = 0.25
SPEED_PUSH_N = 15.0


def speed_fitness(rec: WalkRecording, seconds: float = 10.0) -> float:
    """The alternative fitness (see module docstring) of a recording made with
    speed=SPEED_REQUEST and push_n=SPEED_PUSH_N."""
    if rec.fell or not math.isfinite(rec.achieved_vx):
        walked = (rec.fell_at - rec.walk_start_cmd) if rec.fell_at is not None else 0.0
        return 1.0 + FALL_PENALTY * (1.0 + max(0.0, 1.0 - walked / seconds))
    return abs(rec.achieved_vx - SPEED_REQUEST) / SPEED_REQUEST + rec.max_tilt


def evaluate(params: WalkParams, seed: int, fitness: str = "timing", seconds: float = 10.0) -> tuple[float, dict]:
    """One fitness evaluation on the simulator: (value, details)."""
    if fitness == "timing":
        rec = record_walk(params, seed, seconds)
        tf = timing_fitness(rec, seconds)
        return tf.value, asdict(tf)
    if fitness == "speed":
        rec = record_walk(params, seed, seconds, speed=SPEED_REQUEST, push_n=SPEED_PUSH_N)
        v = speed_fitness(rec, seconds)
        return v, {"achieved_vx": rec.achieved_vx, "max_tilt_deg": math.degrees(rec.max_tilt), "fell": rec.fell}
    raise InputError(f"fitness must be one of {', '.join(FITNESSES)}, got {fitness!r}")


def evaluate_vector(x: np.ndarray, seeds: list[int], fitness: str = "timing", seconds: float = 10.0) -> tuple[float, dict]:
    """Mean fitness over `seeds`; parameters the engine rejects count as a fall."""
    try:
        p = vector_to_params(x)
    except InputError as exc:
        return FALL_PENALTY * 2.0, {"error": str(exc)}
    vals, details = [], []
    for s in seeds:
        v, d = evaluate(p, s, fitness, seconds)
        vals.append(v)
        details.append(d)
    return float(np.mean(vals)), {"per_seed": details}


def candidate_jobs(X: np.ndarray, indices, seeds: list[int], fitness: str, seconds: float) -> list:
    """naokit.executor jobs for candidates X[indices]: one evaluate_vector(x, [s]) per (candidate,
    seed), candidate-major; `merge_seeds(results, len(seeds))` turns them back into one result
    per candidate."""
    from naokit.executor import Job

    return [Job(f"candidate{i}-seed{s}", evaluate_vector, (X[i], [s], fitness, seconds), seed=s)
            for i in indices for s in seeds]


def merge_seeds(results: list[tuple[float, dict]], n_seeds: int) -> list[tuple[float, dict]]:
    """Per-(candidate, seed) results of evaluate_vector(x, [s]) -> one evaluate_vector(x, seeds)
    result per candidate (mean over the seeds, details in seed order)."""
    merged = []
    for k in range(0, len(results), n_seeds):
        part = results[k:k + n_seeds]
        if any("per_seed" not in d for _, d in part):  # rejected parameters: same for every seed
            merged.append(part[0])
            continue
        merged.append((float(np.mean([v for v, _ in part])), {"per_seed": [d["per_seed"][0] for _, d in part]}))
    return merged


# ---- the tuning run ---------------------------------------------------------------------------
@dataclass
class TuneResult:
    algorithm: str
    fitness: str
    budget: int
    evaluations: int
    train_seeds: list[int]
    default_value: float | None  # fitness of the engine defaults on the training seeds
    best_value: float
    best_x: list[float]
    best_params: dict  # the report subset
    history: list[float]  # value per evaluation
    resumed: bool
    state_path: str | None
    heldout: dict | None = None
    trace: list[dict] = field(default_factory=list, repr=False)

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("trace")
        return d

    def text(self) -> str:
        lines = [f"walk tuning: {self.algorithm}, fitness {self.fitness}, {self.evaluations}/{self.budget} evaluations, "
                 f"training seeds {self.train_seeds}" + (" (resumed)" if self.resumed else "")]
        if self.default_value is not None:
            lines.append(f"engine defaults on the training seeds: {self.default_value:.4f}")
        lines.append(f"best found: {self.best_value:.4f}")
        for k, v in self.best_params.items():
            lines.append(f"  {k} = {v}")
        if self.heldout:
            h = self.heldout
            lines.append(f"held-out seeds {h['seeds']}: defaults mean {h['default_mean']:.4f} "
                         f"(falls {h['default_falls']}), tuned mean {h['tuned_mean']:.4f} (falls {h['tuned_falls']}); "
                         f"tuned better on {h['tuned_better']}/{len(h['seeds'])} seeds")
        if self.state_path:
            lines.append(f"state: {self.state_path}")
        return "\n".join(lines)


def _report_subset(p: WalkParams) -> dict:
    r = p.report
    return {"legJointHardness": [round(v, 4) for v in r.legJointHardness],
            "heightPolygon": [round(v, 4) for v in r.heightPolygon],
            "polygonLeft": [round(v, 5) for v in r.polygonLeft], "footYDistance": round(r.footYDistance, 4),
            "doubleSupportRatio": round(r.doubleSupportRatio, 4), "xOffset": round(r.xOffset, 4),
            "stepDuration": round(r.stepDuration, 4)}


def _fell(details: dict) -> bool:
    return any(d.get("fell", False) for d in details.get("per_seed", [])) or "error" in details


def tune(budget: int = 24, algorithm: str = "es-3+9", seed: int = 1, train_seeds: list[int] | None = None,
         fitness: str = "timing", state_path: str | Path | None = None, seconds: float = 10.0,
         heldout_seeds: list[int] | None = None, progress=None, evaluator=None, executor=None) -> TuneResult:
    """Tune the report's subset (see module docstring); resumable through `state_path`.

    `evaluator(x) -> (value, details)` replaces the simulator fitness (default:
    `evaluate_vector(x, train_seeds, fitness, seconds)`). `executor` (naokit.executor) evaluates
    each generation's candidates (the optimiser's ask) in parallel, then tells them back in
    order, so the result does not depend on the executor (default simulator fitness only)."""
    from naokit.fileio import atomic_write_json, read_json
    from naokit.optimize import load_state, make_optimizer

    if fitness not in FITNESSES:
        raise InputError(f"--fitness must be one of {', '.join(FITNESSES)}, got {fitness!r}")
    if int(budget) < 1:
        raise InputError(f"--budget must be at least 1, got {budget}")
    train = list(train_seeds) if train_seeds else [seed]
    config = {"algorithm": algorithm, "fitness": fitness, "budget": int(budget), "seed": int(seed),
              "train_seeds": train, "seconds": float(seconds)}
    space = search_space()
    parallel = executor is not None and evaluator is None
    if evaluator is None:
        def evaluator(x):
            return evaluate_vector(x, train, fitness, seconds)
    resumed = False
    batch_vals: list[float] = []
    trace: list[dict] = []
    default_value = None
    path = Path(state_path) if state_path else None
    if path is not None and path.exists():
        st = read_json(path)
        if not isinstance(st, dict) or "optimizer" not in st or "config" not in st:
            raise InputError(f"{path}: not a walk-tuning state file (missing 'optimizer' or 'config')")
        for k, v in config.items():
            if st["config"].get(k) != v:
                raise InputError(f"{path}: config.{k} is {st['config'].get(k)!r}, this run asks for {v!r} "
                                 "(use another --state file or the same options)")
        opt = load_state(st["optimizer"])
        batch_vals = [float(v) for v in st.get("batch_values", [])]
        trace = list(st.get("trace", []))
        default_value = st.get("default_value")
        resumed = True
    else:
        x0 = space.project(params_to_vector(WalkParams()))
        opt = make_optimizer(algorithm, space, np.random.default_rng(seed), maximize=False, max_evals=int(budget), x0=x0)

    def save() -> None:
        if path is not None:
            atomic_write_json(path, {"config": config, "optimizer": opt.state_dict(), "batch_values": batch_vals,
                                     "trace": trace, "default_value": default_value})

    if default_value is None:
        default_value, _ = evaluator(params_to_vector(WalkParams()))
        save()
    while not opt.stop:
        st = opt.state_dict()
        if st["pending"] is not None:
            X = np.asarray(st["pending"], dtype=float)
        else:
            X = opt.ask()
            batch_vals = []
        left = opt.remaining
        if left is not None and left < len(X):
            X = X[:left]
        todo = list(range(len(batch_vals), len(X)))
        if parallel and len(todo) > 1:
            from naokit.executor import run_jobs

            # one job per (candidate, training seed): finer jobs keep every worker busy to the end
            # of the generation; the per-seed values are averaged in seed order exactly as
            # evaluate_vector does, so the result does not depend on the executor
            sweep = run_jobs(candidate_jobs(X, todo, train, fitness, seconds), executor, close=False)
            if sweep.failures:
                raise InputError(f"walk tuning: candidate evaluation failed ({sweep.failures[0]['error']})")
            done = iter(merge_seeds(sweep.results, len(train)))
        else:
            done = None
        for i in todo:
            v, det = next(done) if done is not None else evaluator(X[i])
            batch_vals.append(v)
            trace.append({"x": X[i].tolist(), "value": v, "fell": _fell(det)})
            save()
            if progress:
                progress(f"evaluation {opt.evaluations + len(batch_vals)}/{budget}: {v:.4f}"
                         + (" (fell)" if _fell(det) else ""))
        opt.tell(X, batch_vals[:len(X)])
        batch_vals = []
        save()
    best = opt.best
    res = TuneResult(opt.name, fitness, int(budget), opt.evaluations, train, default_value, float(best.value),
                     best.x.tolist(), _report_subset(vector_to_params(best.x)), [r.value for r in opt.history],
                     resumed, str(path) if path else None, trace=trace)
    if heldout_seeds:
        res.heldout = evaluate_heldout(best.x, heldout_seeds, fitness, seconds, executor if parallel else None)
    return res


def evaluate_heldout(x: np.ndarray, seeds: list[int], fitness: str = "timing", seconds: float = 10.0,
                     executor=None) -> dict:
    """The engine defaults vs the parameters `x` on seeds the tuning did not use (`executor`:
    the 2 x len(seeds) walks as independent jobs; same numbers as serial)."""
    X = np.array([params_to_vector(WalkParams()), np.asarray(x, dtype=float)])
    if executor is not None:
        from naokit.executor import run_jobs

        sweep = run_jobs(candidate_jobs(X, [0, 1], list(seeds), fitness, seconds), executor, close=False)
        if sweep.failures:
            raise InputError(f"walk tuning: held-out evaluation failed ({sweep.failures[0]['error']})")
        flat = sweep.results  # candidate-major: defaults on every seed, then x on every seed
        pairs = [(flat[k], flat[len(seeds) + k]) for k in range(len(seeds))]
    else:
        pairs = [(evaluate_vector(X[0], [s], fitness, seconds), evaluate_vector(X[1], [s], fitness, seconds))
                 for s in seeds]
    d_vals, t_vals, d_falls, t_falls = [], [], 0, 0
    for (dv, dd), (tv, td) in pairs:
        d_vals.append(dv)
        t_vals.append(tv)
        d_falls += _fell(dd)
        t_falls += _fell(td)
    return {"seeds": list(seeds), "default": d_vals, "tuned": t_vals, "default_mean": float(np.mean(d_vals)),
            "tuned_mean": float(np.mean(t_vals)), "default_falls": int(d_falls), "tuned_falls": int(t_falls),
            "tuned_better": int(sum(t < d for t, d in zip(t_vals, d_vals, strict=True)))}
