"""Leg calibration over LoLA vs on the built-in simulator, per seed (target: the same
accuracy within 0.05 deg RMS on 3 seeds).

For each seed S:
  * lola: `naokit sim serve-lola --tcp 127.0.0.1:P --truth 127.0.0.1:P+1 --inject S --fixture F
    --as-fast-as-client --once` and `naokit legs calibrate --robot lola+tcp://127.0.0.1:P?timeout_ms=10000
    --sim-truth 127.0.0.1:P+1 --fixture F' --out ...` (the NAO V6 body at LoLA's 12 ms cycle,
    every sensor value through the 896-byte float32 packets);
  * sim: `naokit legs calibrate --inject S --fixture F' --out ...` (V5 body, 10 ms cycle).
Both judge the estimate against the injected offsets (the sim-only truth endpoint on the LoLA
side). The two runs of a seed go in parallel (2 cores; the machine is shared and loaded:
wall times are not comparable across runs; the 10 s packet timeout tolerates a starved server).

    nice .venv/bin/python benchmarks/lola_calibrate.py [--seeds 1 2 3] [--fixture torso] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from naokit.robot.serve_lola import ServeLola, naokit_command

SERVER_FIXTURE = {"torso": "template_torso", "feet": "template"}


def run_seed(seed: int, fixture: str, method: str, work: Path) -> dict:
    with ServeLola(["--inject", str(seed), "--fixture", SERVER_FIXTURE[fixture], "--as-fast-as-client", "--once"],
                   truth=True, stderr=subprocess.PIPE) as srv:
        port, tport = srv.port, srv.truth_port
        srv.wait_truth()
        common = ["--method", method, "--fixture", fixture, "--inject", str(seed), "--json", "--quiet"]
        lola_cmd = naokit_command("legs", "calibrate", "--robot", f"lola+tcp://127.0.0.1:{port}?timeout_ms=10000", "--sim-truth",
                          f"127.0.0.1:{tport}", "--out", str(work / f"lola{seed}"), *common)
        sim_cmd = naokit_command("legs", "calibrate", "--out", str(work / f"sim{seed}"), *common)
        t0 = time.perf_counter()
        procs = {k: subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for k, c in (("lola", lola_cmd), ("sim", sim_cmd))}
        out = {}
        for k, p in procs.items():
            so, se = p.communicate(timeout=3600)
            if p.returncode != 0:
                raise RuntimeError(f"{k} seed {seed} failed: {se.strip().splitlines()[-1] if se.strip() else p.returncode}")
            out[k] = json.loads(so)
        wall = time.perf_counter() - t0
    lo, si = out["lola"], out["sim"]
    return {"seed": seed, "lola_rms_deg": round(lo["rms_error_deg"], 4), "sim_rms_deg": round(si["rms_error_deg"], 4),
            "difference_deg": round(lo["rms_error_deg"] - si["rms_error_deg"], 4),
            "lola_rms_all_deg": round(lo["rms_all_deg"], 4), "sim_rms_all_deg": round(si["rms_all_deg"], 4),
            "lola_sim_seconds": lo["sim_seconds"], "sim_sim_seconds": si["sim_seconds"], "wall_seconds": round(wall, 1)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--fixture", default="torso", choices=("torso", "feet"))
    ap.add_argument("--method", default="currents")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in a.seeds:
            r = run_seed(s, a.fixture, a.method, Path(tmp))
            rows.append(r)
            print(f"seed {s}: lola {r['lola_rms_deg']:.4f} deg, sim {r['sim_rms_deg']:.4f} deg RMS", file=sys.stderr, flush=True)
    worst = max(abs(r["difference_deg"]) for r in rows)
    result = {
        "name": "lola_calibrate",
        "command": "nice .venv/bin/python benchmarks/lola_calibrate.py --seeds " + " ".join(map(str, a.seeds))
                   + f" --fixture {a.fixture} --method {a.method} --json",
        "seeds": a.seeds, "scene_set": f"template fixture {a.fixture}, injected offsets N(0, 1 deg) per seed",
        "target": "|lola - sim| <= 0.05 deg RMS (observable joints) on every seed",
        "worst_difference_deg": round(worst, 4), "target_met": worst <= 0.05, "rows": rows,
        "note": "machine shared by several agents (loaded): wall times are indicative only",
        "tables": [{"name": "accuracy", "title": "Leg calibration over LoLA (serve-lola, V6, 12 ms) vs the built-in "
                    f"simulator (V5, 10 ms), method {a.method}, fixture {a.fixture}: RMS error on the observable joints [deg]",
                    "columns": ["seed", "LoLA", "sim", "difference"],
                    "rows": [[r["seed"], r["lola_rms_deg"], r["sim_rms_deg"], r["difference_deg"]] for r in rows]}],
    }
    text = json.dumps(result, indent=2)
    print(text if a.json else "\n".join(f"seed {r['seed']}: LoLA {r['lola_rms_deg']:.4f}, sim {r['sim_rms_deg']:.4f}, "
                                        f"diff {r['difference_deg']:+.4f} deg" for r in rows)
          + ("" if a.json else f"\nworst |difference| {worst:.4f} deg (target <= 0.05): "
             f"{'met' if worst <= 0.05 else 'NOT met'}"))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MUJOCO_GL", "egl")
    raise SystemExit(main())
