"""Walking-engine benchmark 'odometry'; see naokit.walk.bench.bench_odometry. The walks go on
the executor (`--workers N`, `--ray [ADDRESS]`, see docs/scale-out.md); the simulated robot is
`--realism realistic` unless told otherwise.

Run: nice .venv/bin/python benchmarks/walk_odometry.py [--json] [--workers N] [options]
"""

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import add_executor_options
from naokit.sim.realism import add_arguments, context_from_args
from naokit.walk.bench import bench_odometry, format_table, run_on_executor


def options(ap) -> None:
    ap.add_argument("--runs", type=cc.positive_int(10000), default=5)
    ap.add_argument("--distance", type=cc.positive_float("mm", 100000), default=3000.0, help="[mm]")
    ap.add_argument("--speed", type=cc.positive_float("mm/s", 1000), default=150.0, help="[mm/s]")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def run(a, progress) -> dict:
    with context_from_args(a):
        return run_on_executor(a, a.runs, lambda ex: bench_odometry(
            a.runs, a.distance, a.speed, a.seed, progress=progress, executor=ex))


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, format_table))
