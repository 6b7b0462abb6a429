"""Walking-engine benchmark 'push'; see naokit.walk.bench.bench_push. The trials run on the
executor (`--workers N`, `--ray [ADDRESS]`, see docs/scale-out.md); the simulated robot is
`--realism realistic` unless told otherwise.

Run: nice .venv/bin/python benchmarks/walk_push.py [--json] [--workers N] [--params FILE] [options]
"""

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import add_executor_options
from naokit.sim.realism import add_arguments, context_from_args
from naokit.walk.bench import bench_push, format_table, run_on_executor


def options(ap) -> None:
    ap.add_argument("--trials", type=cc.positive_int(10000), default=20)
    ap.add_argument("--force", type=cc.nonneg_float("N", 1000), default=20.0, help="push force [N]")
    ap.add_argument("--duration", type=cc.positive_float("s", 10), default=0.1, help="push duration [s]")
    ap.add_argument("--speed", type=cc.nonneg_float("mm/s", 400), default=300.0, help="walking speed [mm/s]")
    ap.add_argument("--directions", choices=["all", "lateral"], default="all",
                    help="all: from the right, left, behind, front in turn; lateral: right and left")
    ap.add_argument("--params", metavar="FILE", default=None,
                    help="walk parameter TOML file the engine variants start from (default: the defaults)")
    ap.add_argument("--variants", choices=["all", "default"], default="all",
                    help="all: the default engine and the three earlier ones on the same pushes; default: it alone")
    ap.add_argument("--also-seed", type=cc.seed, action="append", default=None, metavar="SEED",
                    help="a further seed set (robot seeds 1000 x SEED + k) for the default engine alone; repeatable")
    ap.add_argument("--also-trials", type=cc.positive_int(10000), default=None,
                    help="pushes per --also-seed set (default: --trials)")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def run(a, progress) -> dict:
    from naokit.errors import InputError
    from naokit.walk.params import load_params

    params = load_params(a.params)  # a bad file is its InputError before the trials
    also = a.also_seed or []
    if a.seed in also or len(set(also)) < len(also):
        raise InputError("--also-seed: each seed set once, and not --seed's")
    n_jobs = a.trials * (4 if a.variants == "all" else 1) + len(also) * (a.also_trials or a.trials)
    with context_from_args(a):
        return run_on_executor(a, n_jobs, lambda ex: bench_push(
            a.trials, a.force, a.duration, a.speed / 1000.0, seed=a.seed, progress=progress, executor=ex,
            directions=a.directions, params=params, variants=a.variants, also_seeds=also,
            also_trials=a.also_trials)) | ({"params_file": a.params} if a.params else {})


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, format_table))
