"""The one runner behind the scripts in `benchmarks/` (what `naokit bench` and `make bench` run).

A benchmark script is its docstring, its options and one call:

    from naokit.benchmark import run_script

    def options(ap):
        ap.add_argument("--runs", type=cc.positive_int(10000), default=10)

    if __name__ == "__main__":
        raise SystemExit(run_script(__doc__, options, lambda a, progress: bench(a.runs, a.seed, progress),
                                    format_table))

`run_script` gives every benchmark the same `--json` and `--seed` options, validates the options
at the boundary (one-line errors, exit 2, `{"error": ...}` with `--json`), hands a `progress`
printer (stderr) to the run, and prints the result: strict JSON with `--json` (NaN -> null),
else the text of `text(result)` (by default `tables_text`: the result's `"tables"` as plain text).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from naokit import cli_common as cc
from naokit.errors import NaokitError


def progress_printer(quiet: bool = False) -> Callable[[str], None]:
    """A `progress(message)` callback printing to stderr (or nothing when quiet)."""
    if quiet:
        return lambda message: None
    return lambda message: print(message, file=sys.stderr, flush=True)


def tables_text(result: dict) -> str:
    """The `"tables"` of a benchmark result as plain text (per table: title, header, rows)."""
    lines = []
    for t in result.get("tables", []):
        lines += [t["title"], " | ".join(t["columns"])]
        for r in t["rows"]:
            lines.append(" | ".join("-" if x is None else f"{x:g}" if isinstance(x, float) else str(x) for x in r))
        lines.append("")
    return "\n".join(lines).rstrip()


def run_script(doc: str | None, add_options: Callable[[argparse.ArgumentParser], None] | None,
               run: Callable[[argparse.Namespace, Callable[[str], None]], Any],
               text: Callable[[Any], str] | None = tables_text, argv: list[str] | None = None,
               seed_default: int | None = 1, prog: str | None = None) -> int:
    """Parse the options, run the benchmark, print its result; returns the exit status."""
    import os

    from naokit.cli import ArgumentParser

    ap = ArgumentParser(prog=prog or os.path.basename(sys.argv[0]) or "benchmark", description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    cc.add_json_option(ap)
    if seed_default is not None:
        cc.add_seed_option(ap, default=seed_default)
    if add_options is not None:
        add_options(ap)
    try:
        args = ap.parse_args(argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 2
    try:
        result = run(args, progress_printer())
    except NaokitError as exc:
        cc.emit_error(str(exc), args.json)
        return 2
    cc.emit(result, args.json, text(result) if text is not None and not args.json else None)
    return 0
