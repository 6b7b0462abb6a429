"""Bad input to the realism benchmarks: one clear line on stderr, exit 2, no traceback, and
nothing run (each case fails at its options, before the first walk)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

CASES = [
    (["realism_odometry.py", "--sources", "wind"], "expected comma-separated names from sensors"),
    (["realism_odometry.py", "--runs", "24", "--share-runs", "30"], "--share-runs 30 exceeds --runs 24"),
    (["realism_odometry.py", "--speeds", "-5"], "--speeds"),
    (["realism_straight.py", "--realism", "nope"], "unknown profile 'nope'"),
    (["realism_straight.py", "--runs", "2"], "--runs"),
    (["realism_noise.py", "--seeds", "a,b"], "--seeds"),
    (["realism_headlines.py", "--parts", "walk"], "tuning, pareto, guard"),
    (["realism_headlines.py", "--heldout", "1,2"], "differ from --seed"),
]


@pytest.mark.parametrize("argv,message", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_input_is_one_line_and_exit_2(argv, message, tmp_path):
    script, *args = argv
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args, "--state", str(tmp_path / "state")],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and message in lines[0], p.stderr
    assert p.stdout == ""
