"""Walking-engine benchmark 'falls'; see naokit.walk.bench.bench_falls. The runs go on the
executor (`--workers N`, `--ray [ADDRESS]`, see docs/scale-out.md); the simulated robot is
`--realism realistic` unless told otherwise.

Run: nice .venv/bin/python benchmarks/walk_falls.py [--json] [--case 350] [--workers N] [options]
"""

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.errors import InputError
from naokit.executor import add_executor_options
from naokit.sim.realism import add_arguments, context_from_args
from naokit.walk.bench import FALL_CASES, bench_falls, format_table, run_on_executor


def options(ap) -> None:
    ap.add_argument("--runs", type=cc.positive_int(10000), default=20, help="runs per case (target: 20)")
    ap.add_argument("--seconds", type=cc.positive_float("s", 3600), default=30.0, help="seconds per run (target: 30)")
    ap.add_argument("--case", action="append", default=None,
                    help="only the cases whose name contains this text (repeatable), e.g. --case 350")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def run(a, progress) -> dict:
    cases = FALL_CASES
    if a.case:
        cases = [c for c in FALL_CASES if any(t in c[0] for t in a.case)]
        if not cases:
            raise InputError(f"--case {a.case}: no case matches (cases: {', '.join(c[0] for c in FALL_CASES)})")
    with context_from_args(a):
        return run_on_executor(a, a.runs * len(cases), lambda ex: bench_falls(
            a.runs, a.seconds, a.seed, cases, progress=progress, executor=ex))


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, format_table))
