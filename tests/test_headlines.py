"""scripts/headlines.py: the README's headline table is read out of the result files, and
results/headlines.json is what the committed results give (a headline is never older than them)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "headlines.py"


def _run(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=120)


def test_committed_headlines_match_the_committed_results():
    r = _run("--check")
    assert r.returncode == 0, r.stderr


def test_a_headline_follows_its_result_file(tmp_path):
    """Change one figure in a copy of a result file: the headline built from it shows the new
    figure and `--check` reports the committed headlines as stale."""
    res = tmp_path / "results"
    shutil.copytree(ROOT / "results", res)
    push = json.loads((res / "walk_push.json").read_text())
    table = next(t for t in push["tables"] if t["name"] == "push_sets")  # the default engine per seed set
    j = table["columns"].index("all")
    new = "17/20" if table["rows"][0][j] != "17/20" else "16/20"  # a figure the committed file does not have
    table["rows"][0][j] = new
    (res / "walk_push.json").write_text(json.dumps(push))
    assert _run("--results", str(res), "--check").returncode == 1
    assert _run("--results", str(res)).returncode == 0
    rows = json.loads((res / "headlines.json").read_text())["tables"][0]["rows"]
    [figure] = [row[2] for row in rows if row[-1] == "results/walk_push.json"]
    assert figure.startswith(f"{new} (1000..1019), ") and figure.endswith(" survived")


def test_a_missing_result_file_is_one_clear_line(tmp_path):
    res = tmp_path / "results"
    shutil.copytree(ROOT / "results", res)
    (res / "sim_getup.json").unlink()
    r = _run("--results", str(res))
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "sim_getup.json" in r.stderr and "Traceback" not in r.stderr
