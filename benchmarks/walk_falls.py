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
    ap.add_argument("--keep", metavar="FILE", default=None,
                    help="a previous results/walk_falls.json: its rows of the cases not run now are kept "
                         "(marked 'earlier run', with that run's command in \"kept_from\")")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def keep_rows(out: dict, path: str) -> dict:
    """Add the rows of `path` (an earlier falls result) whose cases this run did not walk."""
    from pathlib import Path

    from naokit.fileio import read_json

    if not Path(path).is_file():
        raise InputError(f"--keep {path}: no such file")
    try:
        old = read_json(path)
        old_rows, old_table = old["rows"], old["tables"][0]["rows"]
    except (ValueError, KeyError, IndexError, TypeError) as exc:
        raise InputError(f"--keep {path}: not a walk_falls result ({exc})") from None
    done = {r["case"] for r in out["rows"]}
    kept = [(r, t) for r, t in zip(old_rows, old_table, strict=False) if r.get("case") not in done]
    for r, t in kept:
        first = "kept_from" not in r  # kept twice: the run that measured it
        out["rows"].append({**r, "kept_from": old.get("command") if first else r["kept_from"],
                            "kept_finished_at": old.get("finished_at") if first else r.get("kept_finished_at")})
        label = t[0] if str(t[0]).endswith("(earlier run)") else f"{t[0]} (earlier run)"
        rest = list(t[1:])
        if len(rest) == len(out["tables"][0].get("columns", [None] * 7)) - 2:  # before the goal-post column
            rest.insert(3, r.get("falls_at_goal_post"))
        out["tables"][0]["rows"].append([label, *rest])
    return out


def run(a, progress) -> dict:
    cases = FALL_CASES
    if a.case:
        cases = [c for c in FALL_CASES if any(t in c[0] for t in a.case)]
        if not cases:
            raise InputError(f"--case {a.case}: no case matches (cases: {', '.join(c[0] for c in FALL_CASES)})")
    if a.keep is not None:
        keep_rows({"rows": [], "tables": [{"rows": []}]}, a.keep)  # bad input fails before the runs
    with context_from_args(a):
        out = run_on_executor(a, a.runs * len(cases), lambda ex: bench_falls(
            a.runs, a.seconds, a.seed, cases, progress=progress, executor=ex))
    return keep_rows(out, a.keep) if a.keep is not None else out


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, format_table))
